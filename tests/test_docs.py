"""The documentation site's sources (docs/, examples/gallery/) agree with the package.

The real check is ``sphinx-build -W -b html docs OUT`` in ``.ci/run`` (every page, every
docstring, every gallery script executed); these are the cheap structural checks.
"""

from __future__ import annotations

import ast
import importlib
import pkgutil
import re
import tomllib
from pathlib import Path

import pytest

import ppr

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
GALLERY = ROOT / "examples" / "gallery"

#: Modules of ppr without an API page, and why.
UNDOCUMENTED = {
    "cli": "the command line: its --help and the user guide document it",
    "rig_commands": "the command line of ppr identify and ppr design: their --help and the user guide document them",
    "formatting": "internal: number and table formatting for the report and compare",
    "documents": "internal: markdown to HTML for the report and compare",
    "numeric_fields": "internal: the type check every parameter dataclass runs in __post_init__",
    "parameter_toml": "internal: the generic TOML form of the parameter objects; ppr.parameter_files documents the files",
    "ppr_error": "internal: where PprError is defined, below every layer; documented as ppr.errors.PprError",
}


def _conf_api_modules() -> tuple[str, ...]:
    tree = ast.parse((DOCS / "conf.py").read_text())
    for node in tree.body:
        target = node.target if isinstance(node, ast.AnnAssign) else (
            node.targets[0] if isinstance(node, ast.Assign) else None)
        if isinstance(target, ast.Name) and target.id == "API_MODULES":
            return tuple(ast.literal_eval(node.value))
    raise AssertionError("docs/conf.py defines no API_MODULES")


def _index_api_modules() -> tuple[str, ...]:
    text = (DOCS / "api" / "index.rst").read_text()
    block = text.split(".. autosummary::", 1)[1]
    return tuple(re.findall(r"^   (ppr(?:\.\w+)*)\s*$", block, flags=re.M))


def test_the_api_index_lists_the_modules_conf_py_knows():
    assert _index_api_modules() == _conf_api_modules()


def test_every_public_module_has_an_api_page():
    listed = set(_conf_api_modules())
    public = {f"ppr.{m.name}" for m in pkgutil.iter_modules(ppr.__path__) if not m.name.startswith("_")}
    missing = public - listed - {f"ppr.{name}" for name in UNDOCUMENTED}
    assert not missing, f"modules without an API page (add them to docs/conf.py and docs/api/index.rst): {sorted(missing)}"
    assert listed - {"ppr"} <= public, sorted(listed - {"ppr"} - public)


@pytest.mark.parametrize("name", _conf_api_modules())
def test_every_api_module_imports_and_declares_all(name):
    if name == "ppr.gym":
        pytest.importorskip("gymnasium")
    module = importlib.import_module(name)
    names = getattr(module, "__all__", None)
    assert names, f"{name} has no __all__: its API page lists __all__"
    for member in names:
        assert hasattr(module, member), f"{name}.__all__ names {member!r}, which it lacks"


def _examples() -> list[Path]:
    return sorted(GALLERY.glob("*.py"))


def test_the_gallery_has_at_least_six_executed_examples():
    examples = _examples()
    assert len(examples) >= 6, [p.name for p in examples]
    # sphinx-gallery executes only files matching conf.py's filename_pattern, "plot_"
    assert all(p.name.startswith("plot_") for p in examples), [p.name for p in examples]
    assert (GALLERY / "GALLERY_HEADER.rst").is_file()


@pytest.mark.parametrize("path", _examples(), ids=lambda p: p.name)
def test_every_gallery_example_opens_with_a_titled_docstring(path):
    doc = ast.get_docstring(ast.parse(path.read_text()), clean=False)
    assert doc, f"{path.name} has no module docstring (sphinx-gallery needs its title there)"
    lines = doc.strip("\n").splitlines()
    assert len(lines) >= 3, f"{path.name}: a title, its underline and a paragraph"
    title, underline = lines[0], lines[1]
    assert title.strip() and re.fullmatch(r"=+", underline), f"{path.name}: the first line must be a title underlined with ="
    assert len(underline) >= len(title), f"{path.name}: the title's underline is shorter than the title"


def test_the_gallery_draws_off_screen():
    conf = (DOCS / "conf.py").read_text()
    assert 'matplotlib.use("Agg")' in conf


def test_the_docs_extra_is_declared_and_ci_builds_the_site():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    docs = {re.split(r"[<>=\[ ]", r, maxsplit=1)[0] for r in extras["docs"]}
    assert {"sphinx", "numpydoc", "pydata-sphinx-theme", "sphinx-gallery"} <= docs, docs
    assert "ppr[docs]" in extras["test"], "CI installs the test extra; it must bring the docs extra"
    assert "sphinx-build -W -b html docs" in (ROOT / ".ci" / "run").read_text()
