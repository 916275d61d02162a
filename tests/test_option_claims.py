"""The physics options tried on the base presets (ppr.fidelity.option_claims), their recorded
scores and the report section that reads them (ppr.report.option_claims_section)."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

import ppr
from ppr import presets
from ppr.fidelity import option_claims, recording
from ppr.fidelity.claims import CLAIMS
from ppr.fidelity.robust import stochastic
from ppr.report.option_claims_section import changes, option_claims_section


@pytest.fixture(scope="module")
def record() -> dict:
    return option_claims.load()


def test_the_recorded_option_scores_describe_this_code(record):
    """Fails when an option, a base, the draws or the claims change without
    ``python -m ppr.fidelity.option_claims --rescore``."""
    assert option_claims.stale(record) == []
    assert record["points"] == recording.POINTS and record["tables"] == recording.TABLES
    assert record["threads"] == option_claims.THREADS and record["seconds"] > 0
    assert [n for n, _ in record["options"]] == [o.name for o in option_claims.OPTIONS]
    assert option_claims.OPTIONS[0].name == "none"


def test_stale_names_a_changed_option_and_changed_claims(record, monkeypatch):
    texture = option_claims.option("texture")
    louder = dataclasses.replace(texture, change=lambda p: option_claims._variation(
        p, static_amplitude=0.25, coulomb_amplitude=0.25))
    monkeypatch.setattr(option_claims, "OPTIONS", tuple(louder if o is texture else o
                                                        for o in option_claims.OPTIONS))
    reasons = option_claims.stale(record)
    assert reasons == [f"option 'texture' on {b!r}: its fingerprint changed since" for b in option_claims.BASES]
    changed = json.loads(json.dumps(record))
    changed["claims_fingerprint"] = "0" * 16
    del changed["scores"]["ripple"]["paper"]
    monkeypatch.undo()
    assert option_claims.stale(changed) == ["the claims (definitions, their code or decisions) changed since",
                                            "option 'ripple' on 'paper' was not scored"]


def _undo(name: str, plant: ppr.Plant) -> ppr.Plant:
    """``plant`` with the fields option ``name`` sets put back off."""
    f = plant.friction
    if name in ("periodic", "texture"):
        return dataclasses.replace(plant, friction=dataclasses.replace(f, variation=None))
    if name == "dwell":
        return dataclasses.replace(plant, friction=dataclasses.replace(f, dwell=None))
    if name == "constant_rate":
        return dataclasses.replace(plant, friction=dataclasses.replace(f, lag_law="lampaert"))
    if name == "ripple":
        return dataclasses.replace(plant, ripple_amplitude=0.0)
    if name == "d_a_12_bit":
        return dataclasses.replace(plant, command_resolution=0.0)
    if name == "sensor_noise":
        return dataclasses.replace(plant, sensor=dataclasses.replace(plant.sensor, noise_std=0.0))
    if name == "amplifier_1_khz":
        return dataclasses.replace(plant, amplifier_time_constant=0.0)
    if name == "sensor_1_khz":
        return dataclasses.replace(plant, sensor=dataclasses.replace(plant.sensor, time_constant=0.0))
    return plant


@pytest.mark.parametrize("base_name", option_claims.BASES)
def test_each_option_changes_the_plant_as_described_and_none_is_the_base(base_name):
    base = presets.get(base_name)
    for o in option_claims.OPTIONS:
        if o.skipped(base):
            continue
        plant = o.plant(base)
        assert _undo(o.name, plant) == base, o.name  # it changes only what it says
        assert (plant == base) == (o.name in ("none", "ramp_unwind", "ramp_flip", "computation_delay")), o.name
        assert o.computation_delay == (o.name == "computation_delay"), o.name
        rule = {"ramp_unwind": "unwind", "ramp_flip": "flip"}.get(o.name)
        assert o.controller() == (ppr.PPR.paper() if rule is None
                                  else dataclasses.replace(ppr.PPR.paper(), ramp_on_sign_change=rule)), o.name
    v = option_claims.option("periodic").plant(base).friction.variation
    assert (v.periodic_amplitude, v.period, v.static_amplitude, v.coulomb_amplitude) == (0.05, 4.0, 0.0, 0.0)
    v = option_claims.option("texture").plant(base).friction.variation
    assert (v.static_amplitude, v.coulomb_amplitude, v.stiffness_amplitude, v.correlation_length, v.modes,
            v.periodic_amplitude) == (0.2, 0.2, 0.0, 0.1, 32, 0.0)
    assert stochastic(option_claims.option("texture").plant(base))
    assert not stochastic(option_claims.option("periodic").plant(base))
    assert option_claims.option("dwell").plant(base).friction.dwell == ppr.DwellStiction(gain=0.2, time_constant=0.3)
    p = option_claims.option("ripple").plant(base)
    assert (p.ripple_amplitude, p.ripple_period, p.ripple_phase) == (0.02, math.tau / 24, 0.0)
    assert option_claims.option("d_a_12_bit").plant(base).command_resolution == 20.0 / 2**12
    s = option_claims.option("sensor_noise").plant(base).sensor
    assert (s.resolution, s.noise_std) == (1e-3, 3e-4)
    # the delay is the runs' option, recorded with its row only (the other rows read as before)
    assert option_claims._fingerprints(option_claims.option("computation_delay"), base)["computation_delay"] \
        == "one sample"
    assert "computation_delay" not in option_claims._fingerprints(option_claims.option("none"), base)
    # the bandwidths: 1 kHz first-order lags, tau = 1 / (2 pi f)
    tau = 1.0 / (2.0 * math.pi * 1000.0)
    assert option_claims.option("amplifier_1_khz").plant(base).amplifier_time_constant == tau
    assert option_claims.option("sensor_1_khz").plant(base).sensor.time_constant == tau
    assert option_claims.NOT_TRIED == {}
    # ``none`` is the "restart" reading: the catalogue's ramp rows are the other two
    assert ppr.PPR.paper().ramp_on_sign_change == "restart"


def test_the_lag_law_applies_to_gms_only_and_is_skipped_on_lugre(record):
    o = option_claims.option("constant_rate")
    gms = o.plant(presets.get(presets.GMS_KEEPS_TABLE1)).friction
    assert (gms.lag_law, gms.relaxation_rate) == ("constant_rate", 300.0)
    paper = presets.get(presets.PAPER)
    assert o.skipped(paper) == "applies to GMS only, not LuGre"
    with pytest.raises(ValueError, match="constant_rate"):
        o.plant(paper)
    assert record["scores"]["constant_rate"]["paper"] == {"skipped": "applies to GMS only, not LuGre"}
    skipped = [(o.name, b) for o in option_claims.OPTIONS for b in option_claims.BASES
               if o.skipped(presets.get(b))]
    assert skipped == [("constant_rate", "paper")]


@pytest.mark.parametrize("base_name", option_claims.BASES)
def test_none_on_a_base_is_the_recorded_preset_score(record, base_name):
    """The same criterion and the same draws as ``fidelity_scores.json``: ``none`` on a base
    is that preset's recorded score, claim by claim."""
    preset = recording.load()["presets"][base_name]
    none = record["scores"]["none"][base_name]
    assert none["fingerprint"] == preset["fingerprint"] and none["neighbourhood"] == preset["neighbourhood"]
    assert none["claims"] == preset["claims"]
    for key in ("claims_holding", "claims_holding_stretch", "points", "tables", "stochastic", "invalid_draws",
                "diverged_draws", "mean_pass_rate"):
        assert none[key] == preset[key], key


def test_a_reduced_rescoring_has_the_recordings_shape(monkeypatch):
    options = (option_claims.option("none"), option_claims.option("constant_rate"))
    small = option_claims.score(points=2, tables=1, threads=2, options=options, bases=(presets.PAPER,))
    assert small["scores"]["constant_rate"]["paper"] == {"skipped": "applies to GMS only, not LuGre"}
    row = small["scores"]["none"]["paper"]
    assert [c["id"] for c in row["claims"]] == [c.id for c in CLAIMS] and row["points"] == 2
    assert small["seconds"] > 0 and small["threads"] == 2


def test_a_partial_rescoring_merges_its_rows_and_notes_them(record):
    rows = {"scores": {"sensor_1_khz": {"paper": {"claims_holding": 0}}}, "scored_utc": "2026-12-24T00:00:00+00:00",
            "seconds": 3.0, "threads": 2}
    out = option_claims.merged(record, rows)
    assert out["scores"]["sensor_1_khz"] == {"paper": {"claims_holding": 0}}
    assert out["scores"]["none"] == record["scores"]["none"]
    assert out["partial_rescorings"][-1] == {"options": ["sensor_1_khz"], "scored_utc": rows["scored_utc"],
                                             "seconds": 3.0, "threads": 2}
    # the merged row no longer describes the code: stale says so
    assert any("sensor_1_khz" in r for r in option_claims.stale(out))


def test_the_section_renders_from_the_recording_without_rescoring(record, monkeypatch):
    from ppr.fidelity import robust

    def refuse(*args, **kwargs):
        raise AssertionError("the section must not rescore")

    monkeypatch.setattr(robust, "robust_claims", refuse)
    monkeypatch.setattr(option_claims, "robust_claims", refuse)
    s = option_claims_section()
    assert s.key == "option_claims" and s.data["stale"] == []
    lines = [ln for ln in s.body.splitlines() if ln.startswith("| `")]
    assert [ln.split("|")[1].strip() for ln in lines] == [f"`{o.name}`" for o in option_claims.OPTIONS]
    for line, o in zip(lines, option_claims.OPTIONS):
        for b in option_claims.BASES:
            row = record["scores"][o.name][b]
            held = "skipped" if "skipped" in row else f"{row['claims_holding']} of {len(CLAIMS)}"
            assert held in line, (o.name, b)
    found = changes(record)
    for b in option_claims.BASES:
        none = {c["id"] for c in record["scores"]["none"][b]["claims"] if c["holds"]}
        for name, change in found[b].items():
            held = {c["id"] for c in record["scores"][name][b]["claims"] if c["holds"]}
            assert set(change["adds"]) == held - none and set(change["removes"]) == none - held
    assert "computation delay" in s.body


@pytest.mark.parametrize("base_name", option_claims.BASES)
def test_every_option_row_draws_the_bases_parameters_as_none_does(base_name):
    """Paired draws: the neighbourhood scales the base's friction parameters by the same
    factors in every row (an option's own parameters are scaled besides), so a row differs
    from ``none`` by the option alone. The one exception, ``relaxation_rate``, moves after a
    GMS's ``variation`` and ``dwell`` in the draw order, and the base's Lampaert lag law does
    not use it."""
    from ppr.fidelity.parameter_neighbourhood import neighbourhood

    base = presets.get(base_name)
    none = neighbourhood(base, recording.POINTS)
    for o in option_claims.OPTIONS:
        if o.skipped(base):
            continue
        plant = o.plant(base)
        unused = {"plant.friction.relaxation_rate"} if getattr(plant.friction, "lag_law", "") == "lampaert" else set()
        for (v0, _), (v1, _) in zip(none, neighbourhood(plant, recording.POINTS)):
            assert {k: v for k, v in v0.items() if k not in unused} \
                == {k: v1[k] for k in v0 if k not in unused}, o.name
