"""The Python layers import downwards only: the import-linter contract in pyproject.toml."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_import_linter_contract_is_kept():
    exe = shutil.which("lint-imports")
    assert exe is not None, "import-linter is a test dependency (pip install '.[test]')"
    run = subprocess.run([exe, "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "1 kept, 0 broken" in run.stdout


def test_the_parameter_layer_imports_nothing_above_it():
    """Importing the parameter types (and the presets leaf) loads no higher layer."""
    code = ("import sys; import ppr.presets; "
            "print(sorted(m for m in sys.modules if m.startswith('ppr.')))")
    # ppr/__init__ imports everything; load the submodules without it.
    stub = ("import importlib.util, sys, types, pathlib; "
            "import ppr as real; path = list(real.__path__); "
            "[sys.modules.pop(m) for m in list(sys.modules) if m == 'ppr' or m.startswith('ppr.')]; "
            "pkg = types.ModuleType('ppr'); pkg.__path__ = path; sys.modules['ppr'] = pkg; ")
    run = subprocess.run([sys.executable, "-c", stub + code], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    loaded = set(eval(run.stdout))
    assert loaded <= {"ppr._core", "ppr.errors", "ppr.ppr_error", "ppr.friction", "ppr.numeric_fields",
                      "ppr.plant", "ppr.presets", "ppr.friction_registry", "ppr.parameter_toml",
                      "ppr.files", "ppr.parameter_description"}, loaded


@pytest.mark.parametrize("module", ["plant", "friction", "controllers", "errors", "presets",
                                    "friction_registry", "pulse_compensators", "numeric_fields",
                                    "parameter_toml"])
def test_no_parameter_module_imports_the_package_root(module):
    """``from . import X``, ``from ppr import X`` or ``import ppr.x`` would run ``ppr/__init__``
    and pull every layer in; a parameter module imports its siblings by ``from .x import``."""
    tree = ast.parse((ROOT / "python" / "ppr" / f"{module}.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            assert not any(a.name == "ppr" or a.name.startswith("ppr.") for a in node.names), \
                ast.unparse(node)
        elif isinstance(node, ast.ImportFrom):
            absolute = node.level == 0 and (node.module or "").split(".")[0] == "ppr"
            assert not absolute and not (node.level and node.module is None), ast.unparse(node)


@pytest.mark.parametrize("module", ["files", "formatting", "documents", "ppr_error"])
def test_the_bottom_utilities_import_only_the_standard_library(module):
    """files, formatting, documents and ppr_error import nothing outside the standard library,
    and from ppr only the error base (files: ``from .ppr_error import PprError``)."""
    tree = ast.parse((ROOT / "python" / "ppr" / f"{module}.py").read_text())
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree)
                 if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
    relative = [ast.unparse(n) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level]
    assert relative == (["from .ppr_error import PprError"] if module == "files" else []), relative
    assert imported <= set(sys.stdlib_module_names) | {"__future__"}, imported
