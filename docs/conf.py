"""Sphinx configuration of ppr's documentation site.

Build it with ``sphinx-build -W -b html docs OUT`` from the repository root, ppr installed
(``pip install '.[docs]'``, or the extension built in place and ``PYTHONPATH=python``). The
gallery's scripts live in ``examples/gallery/`` and are executed at every build.
"""

from __future__ import annotations

import importlib
import os
import shutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # the gallery and the API examples draw off-screen

import ppr  # noqa: E402  (installed, or on PYTHONPATH: the docs document what is importable)
from sphinx.ext import autosummary  # noqa: E402


ROOT = Path(__file__).resolve().parent.parent

# autosummary writes a page per documented object but never removes one: start from none, so a
# renamed or removed object leaves no stale page behind (-W would fail on it)
shutil.rmtree(Path(__file__).resolve().parent / "api" / "generated", ignore_errors=True)

project = "ppr"
author = "the ppr developers"
copyright = "2026, the ppr developers"
release = ppr.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

templates_path = ["_templates"]
exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip"]
root_doc = "index"

# --- API pages -------------------------------------------------------------------------------
#: Every public module; each gets one page (api/index.rst lists the same names, a test checks).
API_MODULES: tuple[str, ...] = (
    "ppr",
    "ppr.simulation",
    "ppr.plant",
    "ppr.friction",
    "ppr.controllers",
    "ppr.pulse_compensators",
    "ppr.pid_compensators",
    "ppr.analysis",
    "ppr.axis",
    "ppr.gym",
    "ppr.monte_carlo",
    "ppr.comparison",
    "ppr.identify",
    "ppr.design",
    "ppr.experiments",
    "ppr.fidelity",
    "ppr.presets",
    "ppr.friction_registry",
    "ppr.report",
    "ppr.errors",
    "ppr.files",
    "ppr.parameter_files",
    "ppr.parameter_description",
    "ppr.progress",
)


def _reexported() -> list[str]:
    """``module.name`` of every member of a module page that ``ppr`` itself exports.

    A module page links such a member to its one page under ``ppr.`` (``ppr.simulate``, not
    a second copy as ``ppr.simulation.simulate``), so every object is documented once.
    """
    names = []
    for modname in API_MODULES[1:]:
        module = importlib.import_module(modname)
        for name in getattr(module, "__all__", ()):
            if name in ppr.__all__ and getattr(ppr, name) is getattr(module, name):
                names.append(f"{modname}.{name}")
    return names


# The docstrings cite the paper as "(Eqs. 1-4)", "Fig. 12", "Sec. 3.4": autosummary's first
# sentence must not end at those periods (it knows only "e.g.", "i.e." and "et al.").
autosummary.WELL_KNOWN_ABBREVIATIONS = (*autosummary.WELL_KNOWN_ABBREVIATIONS,
                                         " Eq.", "(Eq.", " Eqs.", "(Eqs.", " Fig.", "(Fig.",
                                         " Figs.", "(Figs.", " Sec.", "(Sec.", " Secs.", "(Secs.")
autosummary_generate = True
autosummary_ignore_module_all = False  # a module's page lists its __all__, imported or not
autosummary_imported_members = False
autosummary_context = {"reexported": _reexported(), "api_modules": list(API_MODULES)}
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types and units
autodoc_preserve_defaults = True  # ``claims=CLAIMS``, not the repr of seven ClaimSpecs
autodoc_inherit_docstrings = True

numpydoc_show_class_members = False  # the class template lists members itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- Gallery ---------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples" / "gallery"),
    "gallery_dirs": "gallery",
    "filename_pattern": r"plot_",  # every plot_*.py is executed at every build
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "download_all_examples": False,
    "abort_on_example_error": True,
    "min_reported_time": 0,
    "write_computation_times": True,
    "show_signature": False,
}
os.environ.setdefault("MPLBACKEND", "Agg")

# --- HTML ------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"ppr {release}"
html_theme_options = {
    "navbar_align": "left",
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version", "theme-version"],
    "secondary_sidebar_items": ["page-toc"],
}
html_show_sourcelink = False
html_static_path: list[str] = []
