"""``ppr compare`` with presets of the friction registry as friction entries (issue 22): the
searched ``gms_constant_lag`` in the default set, a stochastic preset's tables drawn per trial."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import ppr
from ppr import presets
from ppr.cli import main
from ppr.comparison import (DEFAULT_FRICTION, FRICTION, PRESET_FRICTION, VARIED_FIELDS, compare, entries,
                            write)
from ppr.comparison.run import TABLE_SEED, sweep_of, table_fields
from ppr.fidelity.robust import stochastic
from ppr.friction_registry import MODELS, PRESETS

#: Two controllers on a deterministic model, the default preset and the stochastic one.
SMALL = dict(builtin=["PPR (Table 2)", "P (Eq. 10)"], steps=[0.01, 0.1], trials_per_step=2, progress=False)
STOCHASTIC = "gms_keeps_levels"


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.tobytes() == b.tobytes()


def same_rows(a: np.ndarray, b: np.ndarray) -> bool:
    """Every column of ``a`` is ``b``'s bit for bit (``b`` may have more columns)."""
    return len(a) == len(b) and all(np.array_equal(a[n], b[n]) if a.dtype[n].kind == "U"
                                    else same_bits(a[n], b[n]) for n in a.dtype.names)


@pytest.fixture(scope="module")
def mixed() -> ppr.comparison.Comparison:
    return compare(friction=["lugre", STOCHASTIC, presets.GMS_CONSTANT_LAG], threads=2, **SMALL)


def test_the_registry_gives_the_presets_and_the_default_set():
    assert PRESET_FRICTION == ("gms_keeps_levels", "gms_keeps_table1", "gms_measures_table1", "gms_constant_lag")
    assert all(PRESETS[n].model in FRICTION and n not in MODELS for n in PRESET_FRICTION)
    assert DEFAULT_FRICTION == (*FRICTION, "gms_constant_lag")
    # of the presets, only gms_keeps_levels is random along the table; the default one is not
    assert [n for n in PRESET_FRICTION if stochastic(presets.get(n))] == [STOCHASTIC]
    assert PRESETS[presets.GMS_CONSTANT_LAG].source == "searched"


def test_a_preset_entry_runs_its_plant_on_its_models_stepper(mixed):
    assert mixed.friction == ("lugre", STOCHASTIC, "gms_constant_lag")
    for name in (STOCHASTIC, "gms_constant_lag"):
        spec = mixed.specs[("PPR (Table 2)", name)]
        assert spec.plant == presets.get(name) and spec.stepper == MODELS["gms"].compare_stepper
        rows = mixed.rows("PPR (Table 2)", name)
        assert len(rows) == 8 and np.all(rows["status"] == 0)
        for field in VARIED_FIELDS:  # every varied field of the models is a GMS field too
            v = rows[f"plant.friction.{field}"] / getattr(spec.plant.friction, field)
            assert v.min() >= 0.9 and v.max() <= 1.1 and v.std() > 0, (name, field)


def test_a_deterministic_preset_draws_no_table_and_adds_no_column(mixed):
    spec = mixed.specs[("PPR (Table 2)", "gms_constant_lag")]
    assert not stochastic(spec.plant)
    assert not any(d == TABLE_SEED for d in spec.vary.values())
    alone = compare(friction=["lugre", "gms_constant_lag"], **SMALL)
    assert "plant.friction.seed" not in alone.trials.dtype.names
    assert same_rows(alone.rows("PPR (Table 2)", "gms_constant_lag"), mixed.rows("PPR (Table 2)", "gms_constant_lag"))


def test_a_stochastic_preset_draws_its_own_table_per_trial(mixed):
    spec = mixed.specs[("PPR (Table 2)", STOCHASTIC)]
    assert table_fields(spec.plant) == ("seed",)  # asperities, no position field
    assert spec.vary["plant.friction.seed"] == TABLE_SEED
    seeds = mixed.rows("PPR (Table 2)", STOCHASTIC)["plant.friction.seed"]
    # integers below 2**53 (what a seed field takes), every trial its own
    assert np.all(seeds == np.floor(seeds)) and np.all((seeds >= 0) & (seeds < 2.0**53))
    assert len(set(seeds.tolist())) == len(seeds)
    # the same table in every controller's cell: trial i draws the same seed
    assert same_bits(seeds, mixed.rows("P (Eq. 10)", STOCHASTIC)["plant.friction.seed"])
    # a column only this entry has: NaN in the other cells' rows
    assert np.all(np.isnan(mixed.rows("PPR (Table 2)", "lugre")["plant.friction.seed"]))
    # the seed is the trial's table: a trial replays to its row, and on another trial's table
    # (its own draws otherwise) it runs differently
    rows = mixed.rows("PPR (Table 2)", STOCHASTIC)
    for i in range(len(rows)):
        run = mixed.replay("PPR (Table 2)", STOCHASTIC, i)
        assert run.step_metrics().final_error == rows["final_error"][i]
    values = dict(spec.trial_values(1))
    assert values["plant.friction.seed"] == seeds[1]
    plant, controller, reference = ppr.monte_carlo.paths.apply(spec.plant, spec.controller, spec.reference,
                                                               spec.trial_values(1))
    kwargs = dict(controller=controller, reference=reference, duration=spec.duration,
                  seed=spec.trial_seed(1), stepper=spec.stepper)
    own = ppr.simulate(plant, **kwargs)
    other = ppr.simulate(dataclasses.replace(plant, friction=dataclasses.replace(
        plant.friction, seed=int(seeds[0]))), **kwargs)
    assert own.step_metrics().final_error == rows["final_error"][1]
    assert not np.array_equal(own.position, other.position)


def test_the_draws_do_not_depend_on_threads_or_chunks(mixed):
    one = compare(friction=["lugre", STOCHASTIC, presets.GMS_CONSTANT_LAG], threads=1, **SMALL)
    assert same_bits(one.trials, mixed.trials)  # mixed ran on 2 threads
    spec = mixed.specs[("PPR (Table 2)", STOCHASTIC)]
    chunked = spec.run(8, threads=2, chunk_size=3, progress=False).data
    rows = mixed.rows("PPR (Table 2)", STOCHASTIC)
    assert all(same_bits(chunked[n], rows[n]) for n in chunked.dtype.names)


def test_the_table_fields_are_those_the_fidelity_tables_replace():
    lugre = ppr.Plant.paper()
    field = ppr.FrictionVariation(static_amplitude=0.05)
    assert table_fields(lugre) == ()
    assert table_fields(dataclasses.replace(lugre, friction=dataclasses.replace(lugre.friction, variation=field))) \
        == ("variation.seed",)
    assert table_fields(presets.get(STOCHASTIC)) == ("seed",)
    g = presets.get(presets.GMS_CONSTANT_LAG)
    assert table_fields(g) == ("seed", "variation.seed")  # it has both, but draws neither:
    assert not stochastic(g)  # its one field part is the periodic level, no random texture


def test_a_users_stochastic_plant_keeps_its_own_table():
    plant = presets.get(STOCHASTIC)
    spec = sweep_of(ppr.comparison.Settings(steps=(0.01,), trials_per_step=1, variation=0.1, duration=0.5,
                                            settled_within=0.5, tolerance=1e-3, seed=0, plant=plant),
                    ppr.PPR.paper(), "gms")
    assert "plant.friction.seed" not in spec.vary


@pytest.mark.parametrize("name", ["gms_nope", "gms", "paper", "lugre_x"])
def test_an_unknown_entry_is_refused_naming_the_allowed_ones(name):
    if name == "gms":  # the model, not the calibrated preset of that name: accepted
        compare(friction=[name], **{**SMALL, "builtin": ["P (Eq. 10)"], "steps": [0.01], "trials_per_step": 1})
        return
    with pytest.raises(ppr.InvalidParameter) as info:
        compare(friction=["lugre", name], **SMALL)
    assert info.value.name == "friction" and repr(name) in str(info.value)
    for allowed in (*FRICTION, *PRESET_FRICTION):
        assert allowed in str(info.value)


def test_the_models_rows_do_not_change_beside_a_preset(mixed):
    """The models' rows are those of a run without the presets, bit for bit."""
    alone = compare(friction=["lugre"], **SMALL)
    for c in SMALL["builtin"]:
        assert same_rows(alone.rows(c, "lugre"), mixed.rows(c, "lugre"))
        assert dataclasses.asdict(alone.cell(c, "lugre")) == dataclasses.asdict(mixed.cell(c, "lugre"))


def test_the_folder_says_which_tables_are_drawn(mixed, tmp_path):
    write(mixed, tmp_path / "o")
    md = (tmp_path / "o" / "compare.md").read_text()
    assert "preset (Table 1's levels); and the presets gms_keeps_levels, gms_constant_lag as friction entries:" in md
    assert "The friction of gms_keeps_levels is random along the table" in md
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    models = summary["friction_models"]
    assert models[STOCHASTIC]["parameters"]["seed"] == "drawn per trial (its own table)"
    assert models["gms_constant_lag"]["parameters"]["seed"] == "0"
    periodic = presets.get("gms_constant_lag").friction.variation.periodic_amplitude
    assert models["gms_constant_lag"]["parameters"]["variation.periodic_amplitude [1]"] == f"{periodic:.4g}"
    header = (tmp_path / "o" / "trials.csv").read_text().splitlines()[0]
    assert "plant.friction.seed" in header


def test_the_cli_runs_a_preset_entry_and_refuses_an_unknown_one(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["compare", "--friction", "gms_constant_lag", "--trials-per-step", "1", "--out", str(out)]) == 0
    summary = json.loads(out.joinpath("summary.json").read_text())
    assert summary["friction"] == ["gms_constant_lag"]
    assert summary["trials"] == len(entries.CONTROLLERS) * 2 * len(entries.STEP_SIZES)
    capsys.readouterr()
    assert main(["compare", "--friction", "gms_nope", "--out", str(tmp_path / "p")]) == 2
    err = capsys.readouterr().err
    assert "friction" in err and "'gms_nope'" in err and "gms_constant_lag" in err
    assert not (tmp_path / "p").exists()
