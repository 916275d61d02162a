"""Every error ppr raises on purpose is a ``ppr.PprError``, and keeps its builtin kind."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import pytest

import ppr
from ppr.files import WriteError
from ppr.monte_carlo.config import ConfigError, parse_config


def _modules() -> list[str]:
    return sorted(m.name for m in pkgutil.walk_packages(ppr.__path__, prefix="ppr."))


def test_every_exception_class_defined_in_ppr_derives_from_ppr_error():
    defined = {}
    for name in _modules():
        module = importlib.import_module(name)  # every module imports (optional deps are lazy)
        for _, cls in inspect.getmembers(module, inspect.isclass):
            # a warning category (ppr.monte_carlo.ReplayMismatch) is not an error
            if issubclass(cls, BaseException) and not issubclass(cls, Warning) \
                    and cls.__module__.startswith("ppr."):
                defined[f"{cls.__module__}.{cls.__qualname__}"] = cls
    # the walk sees the house's own errors and the two bottom-layer ones
    assert {"ppr.files.WriteError", "ppr.monte_carlo.config.ConfigError", "ppr.errors.InvalidParameter",
            "ppr.ppr_error.PprError"} <= set(defined), sorted(defined)
    outside = sorted(n for n, cls in defined.items() if not issubclass(cls, ppr.PprError))
    assert outside == [], outside


def test_the_bottom_errors_keep_their_builtin_kind():
    assert issubclass(WriteError, OSError) and issubclass(ConfigError, ValueError)
    assert ppr.errors.PprError is ppr.PprError
    with pytest.raises(ppr.PprError, match="base.plant"):
        parse_config({"base": {"plant": "no_such_preset"}})
    try:
        raise WriteError("/no/such/folder/x.csv", "folder /no/such/folder does not exist")
    except OSError as exc:  # existing ``except OSError`` code still catches it
        assert isinstance(exc, ppr.PprError) and exc.path == "/no/such/folder/x.csv"
