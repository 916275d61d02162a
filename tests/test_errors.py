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


def test_the_lookups_refuse_an_unknown_name_with_an_invalid_parameter():
    from ppr.fidelity.claims import CLAIMS, by_id
    from ppr.fidelity.evidence import gather

    with pytest.raises(ppr.InvalidParameter, match="claim_id = 'C9': must be one of C1, C2") as info:
        by_id("C9")
    assert info.value.name == "claim_id"
    with pytest.raises(ppr.InvalidParameter, match="needs") as info:
        gather(ppr.Plant.paper(), ["nope"])
    assert info.value.name == "needs" and "ppr_steps" in info.value.allowed
    per_table = next(c for c in CLAIMS if c.pooled is None)
    with pytest.raises(ppr.InvalidParameter, match="per table") as info:
        per_table.decide_tables([])
    assert info.value.name == "tables"
    c = ppr.compare(builtin=["P (Eq. 10)"], friction=["stiction_spring"], steps=[0.1], trials_per_step=1,
                    progress=False)
    with pytest.raises(ppr.InvalidParameter, match="not a cell") as info:
        c.cell("P (Eq. 10)", "lugre")
    assert "('P (Eq. 10)', 'stiction_spring')" in info.value.allowed
    from ppr.experiments.pid_search import Candidate, PidSearch

    search = PidSearch((Candidate(1.0, 10.0, 0.003, (0.5,), (1.0,)),), (0.1,), 2.0)
    assert search.rank_of((1.0, 10.0, 0.003)) == 1
    with pytest.raises(ppr.InvalidParameter, match="not a candidate") as info:
        search.rank_of((2.0, 0.0, 0.0))
    assert info.value.name == "gains"
