"""The rig user's path without code: logs (CSV) -> ppr identify -> plant file -> ppr design ->
ppr simulate / compare / sweep (issue 20, part 2)."""

from __future__ import annotations

import dataclasses
import re
import warnings

import numpy as np
import pytest

import ppr
from ppr import identify
from ppr.cli import main
from ppr.identify import LOG_NAMES, Log
from ppr.parameter_files import read_plant


def changed_plant() -> ppr.Plant:
    """The issue's rig: J +20 %, static friction +30 %."""
    p = ppr.Plant.paper()
    f = p.friction
    return dataclasses.replace(p, inertia=1.2 * p.inertia, friction=dataclasses.replace(
        f, static_forward=1.3 * f.static_forward, static_backward=1.3 * f.static_backward))


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """The changed plant's six logs, and the plant file ppr identify wrote from them."""
    base = tmp_path_factory.mktemp("rig")
    identify.write_logs(changed_plant(), base / "logs")
    return base


@pytest.fixture(scope="module")
def identified(rig):
    out = rig / "plant.toml"
    assert main(["identify", str(rig / "logs"), "--out", str(out)]) == 0
    return out


# ---------------------------------------------------------------- logs


def test_log_csv_round_trip_is_exact(tmp_path):
    log = Log(time=np.arange(5) / 3.0, voltage=np.array([0.1, -1 / 7, 0.0, 1e-300, 2.0]),
              position=np.array([0.0, 1e-3, np.pi, -2.5e-7, 1 / 3]))
    path = tmp_path / "x.csv"
    log.to_csv(path)
    assert path.read_text().splitlines()[0] == "time [s],voltage [V],position [mm]"
    back = Log.from_csv(path)
    for a, b in ((log.time, back.time), (log.voltage, back.voltage), (log.position, back.position)):
        assert a.tobytes() == b.tobytes()


@pytest.mark.parametrize("header,column", [
    ("time [s],voltage [V],position [um]", "position"),
    ("time [ms],voltage [V],position [mm]", "time"),
    ("time [s],voltage [mV],position [mm]", "voltage"),
    ("time [s],position [mm],voltage [V]", "voltage"),
    ("time [s],voltage [V]", "position"),
    ("time [s],voltage [V],position [mm],current [A]", "columns"),
])
def test_other_headers_or_units_are_refused_naming_the_column(tmp_path, header, column):
    path = tmp_path / "x.csv"
    path.write_text(header + "\n0,0,0\n")
    with pytest.raises(ppr.InvalidParameter) as info:
        Log.from_csv(path)
    assert info.value.name == column
    assert str(path) in str(info.value)


def test_a_bad_row_is_refused_naming_the_line(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("time [s],voltage [V],position [mm]\n0,0,0\n0.001,0.1,abc\n")
    with pytest.raises(ppr.InvalidParameter, match="line 3"):
        Log.from_csv(path)


def test_write_logs_writes_the_six_logs_of_the_protocol(rig):
    folder = rig / "logs"
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        [f"{n}.csv" for n in LOG_NAMES] + ["ppr-manifest.json"])
    logs = identify.read_logs(folder)
    steps = logs["step_forward"]
    assert len(steps.time) == 3001 and steps.time[1] == 1 / 2000
    levels = sorted(set(np.round(steps.voltage, 12)))
    assert levels == sorted(identify.protocol.STEP_LEVELS)
    assert np.all(logs["step_backward"].voltage <= 0)
    ramp = logs["breakaway_forward"]
    assert np.allclose(np.diff(ramp.voltage), identify.protocol.RAMP_SLOPE / 1000)
    # the sensor's reading is logged: whole counts of 1 um
    assert np.allclose(logs["presliding_forward"].position * 1e3,
                       np.round(logs["presliding_forward"].position * 1e3))


def test_write_logs_refuses_a_folder_with_files_of_the_user(tmp_path):
    folder = tmp_path / "logs"
    folder.mkdir()
    mine = folder / "notes.txt"
    mine.write_text("mine")
    with pytest.raises(ppr.files.WriteError, match="notes.txt"):
        identify.write_logs(ppr.Plant.paper(), folder)
    assert mine.read_text() == "mine" and sorted(p.name for p in folder.iterdir()) == ["notes.txt"]


def test_read_logs_names_a_missing_log(tmp_path, rig):
    folder = tmp_path / "some"
    folder.mkdir()
    for n in LOG_NAMES[:-1]:
        (folder / f"{n}.csv").write_bytes((rig / "logs" / f"{n}.csv").read_bytes())
    with pytest.raises(ppr.InvalidParameter, match="missing: presliding_backward.csv"):
        identify.read_logs(folder)


# ---------------------------------------------------------------- identify


def test_identify_recovers_j_d_and_t_c_of_the_changed_plant(identified):
    true = changed_plant()
    got = ppr.Plant.load(identified)
    for name, a, b in [
        ("J", got.inertia, true.inertia),
        ("D forward", got.damping_forward, true.damping_forward),
        ("D backward", got.damping_backward, true.damping_backward),
        ("T_c forward", got.friction.coulomb_forward, true.friction.coulomb_forward),
        ("T_c backward", got.friction.coulomb_backward, true.friction.coulomb_backward),
    ]:
        assert abs(a / b - 1) < 0.02, (name, a, b)
    assert got.sensor.resolution == 1e-3


def test_the_plant_file_names_what_was_assumed(identified):
    f = read_plant(identified)
    assert "plant.friction.bristle_damping" in f.assumed
    assert "plant.friction.stribeck_velocity" in f.assumed
    assert "plant.friction.static_forward" not in f.assumed
    assert "plant.inertia" not in f.assumed
    text = identified.read_text()
    assert re.search(r"^bristle_damping = .*ASSUMED", text, re.M)
    assert re.search(r"^static_forward = .*identified", text, re.M)
    # the assumed values are the preset's
    assert f.plant.friction.bristle_damping == ppr.LuGre.paper().bristle_damping


def test_identify_prints_fit_quality_and_the_measured_bias(rig, tmp_path, capsys):
    out = tmp_path / "plant.toml"
    assert main(["identify", str(rig / "logs"), "--out", str(out)]) == 0
    printed = capsys.readouterr()
    for name in LOG_NAMES:
        assert re.search(rf"{name}: .*R\^2 = [0-9.]+", printed.out), name
    # the bias printed is the one measured on Table 1's plant with the LuGre preset
    bias = identify.procedure_bias("lugre")
    fwd, bwd = bias["static"]
    assert -0.40 < fwd < -0.25 and -0.40 < bwd < -0.25  # LuGre's creep reads T_s low
    expected = f"reads T_s {100 * abs(fwd):.1f} % low forward and {100 * abs(bwd):.1f} % low backward"
    assert expected in printed.err
    assert expected in out.read_text().replace("\n#     ", " ")
    # J, D, T_c are not biased on LuGre: no warning for them
    assert "reads J " not in printed.err and "reads T_c " not in printed.err


def test_procedure_bias_is_measured_for_every_model():
    for model in ("lugre", "elastoplastic", "coulomb", "stiction_spring", "gms"):
        bias = identify.procedure_bias(model)
        assert abs(bias["inertia"][0]) < 1e-3 and abs(bias["coulomb"][1]) < 1e-3
        assert ("stiffness" in bias) == (model != "coulomb")
    # a linear spring up to a sharp breakaway is what the procedure assumes: no warning
    assert identify.bias_warnings("stiction_spring") == []


@pytest.mark.parametrize("friction", ["lugre", "elastoplastic", "coulomb", "stiction_spring", "gms"])
def test_identification_becomes_a_plant_of_every_model(rig, friction):
    ident = identify.from_folder(rig / "logs")
    plant = ident.plant(friction)
    assert plant.friction._kind == friction
    assert plant.inertia == ident.inertia and plant.friction.static_backward == ident.static_backward
    if friction != "coulomb":
        assert plant.friction.stiffness_forward == ident.stiffness_forward
    preset = ppr.friction_registry.model(friction).preset()
    for key in ident.assumed(friction):
        if key.startswith("plant.friction."):
            name = key.split(".")[-1]
            assert getattr(plant.friction, name) == getattr(preset, name)
    with pytest.raises(ppr.InvalidParameter) as info:
        ident.plant("stribeck")
    assert info.value.name == "friction"


@pytest.mark.parametrize("name", LOG_NAMES)
def test_positions_in_um_are_named_in_one_line(rig, tmp_path, name, capsys):
    folder = tmp_path / "logs"
    folder.mkdir()
    for n in LOG_NAMES:
        log = Log.from_csv(rig / "logs" / f"{n}.csv")
        if n == name:
            log = Log(log.time, log.voltage, 1e3 * log.position)
        log.to_csv(folder / f"{n}.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy or LAPACK warning on the way
        with pytest.raises(ppr.InvalidParameter) as info:
            identify.from_folder(folder)
    assert info.value.name == f"{name}.position"
    assert "um" in str(info.value) and "\n" not in str(info.value)
    assert main(["identify", str(folder), "--out", str(tmp_path / "p.toml")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and f"{name}.position" in err
    assert not (tmp_path / "p.toml").exists()


def test_identify_refuses_a_folder_without_logs(tmp_path, capsys):
    assert main(["identify", str(tmp_path), "--out", str(tmp_path / "p.toml")]) == 2
    assert "missing: step_forward.csv" in capsys.readouterr().err


# ---------------------------------------------------------------- design, simulate, compare


def test_design_writes_each_rule_beside_its_parameter(identified, tmp_path):
    ctrl = tmp_path / "ctrl.toml"
    assert main(["design", str(identified), "--out", str(ctrl)]) == 0
    lines = {line.split(" = ", 1)[0]: line for line in ctrl.read_text().splitlines() if " = " in line}
    rules = ppr.design.controller(ppr.Plant.load(identified)).parameter_rules()
    for name, rule in rules.items():
        if name != "breakaway_voltage":
            assert rule in lines[name], (name, lines[name])
    assert rules["breakaway_voltage"] in lines["pulse_level"]


def test_design_simulate_and_compare_run_on_the_identified_file(identified, tmp_path, capsys):
    ctrl = tmp_path / "ctrl.toml"
    assert main(["design", str(identified), "--out", str(ctrl)]) == 0
    text = ctrl.read_text()
    assert re.search(r"^pulse_level = .*Sec\. 3\.4", text, re.M)
    assert re.search(r"^pulse_error_limit = .*Sec\. 3\.5\.1", text, re.M)
    assert re.search(r"^ramp_slope = .*Eq\. 28", text, re.M)
    designed = ppr.PPR.load(ctrl)
    assert designed == ppr.design.controller(ppr.Plant.load(identified)).controller
    capsys.readouterr()
    assert main(["simulate", "--plant", str(identified), "--controller-file", str(ctrl),
                 "--step", "0.05"]) == 0
    printed = capsys.readouterr().out
    assert str(identified) in printed and "pulse_level=" + repr(designed.pulse_level) in printed
    # the run is the designed controller on the identified plant
    r = ppr.simulate(ppr.Plant.load(identified), designed, reference=0.05, duration=2.0)
    settling = r.step_metrics().settling_time
    assert f"{settling:.3f}" in printed
    assert main(["compare", "--quick", "--plant", str(identified), "--out", str(tmp_path / "cmp")]) == 0
    printed = capsys.readouterr().out
    assert "x 1 friction models" in printed and "| PPR (Table 2) | lugre |" in printed
    assert "The given plant" in (tmp_path / "cmp" / "compare.md").read_text()


def test_controller_file_excludes_other_controller_options(identified, tmp_path, capsys):
    ctrl = tmp_path / "ctrl.toml"
    ppr.PPR.paper().save(ctrl)
    assert main(["simulate", "--controller-file", str(ctrl), "--kp", "2"]) == 2
    assert "--kp" in capsys.readouterr().err
    assert main(["simulate", "--controller-file", str(ctrl), "--controller", "pid"]) == 2
    assert "--controller" in capsys.readouterr().err
    assert main(["simulate", "--plant", str(identified), "--preset", "gms"]) == 2
    assert "--preset" in capsys.readouterr().err


def test_a_bad_plant_file_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "p.toml"
    ppr.Plant.paper().save(path)
    path.write_text(path.read_text().replace("inertia = 0.00202", "inertia = -1.0"))
    assert main(["simulate", "--plant", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "plant.inertia" in err


def test_compare_with_a_plant_uses_it_and_varies_around_it():
    plant = changed_plant()
    c = ppr.compare(builtin=["PPR (Table 2)"], plant=plant, steps=[0.01], trials_per_step=2,
                    progress=False)
    assert c.friction == ("lugre",)
    spec = c.specs[("PPR (Table 2)", "lugre")]
    assert spec.plant == plant
    rows = c.trials
    static = rows["plant.friction.static_forward"]
    assert np.all(np.abs(static / plant.friction.static_forward - 1) <= 0.10)
    with pytest.raises(ppr.InvalidParameter) as info:
        ppr.compare(plant=plant, friction=["gms"])
    assert info.value.name == "friction"


def test_sweep_config_takes_a_plant_file_relative_to_it(identified, tmp_path, capsys):
    from ppr.monte_carlo.config import ConfigError, load_config

    folder = tmp_path / "cfg"
    folder.mkdir()
    (folder / "plant.toml").write_bytes(identified.read_bytes())
    config = folder / "sweep.toml"
    config.write_text('[base]\nplant = "plant.toml"\nreference = 0.05\ntrials = 2\n')
    assert load_config(str(config)).spec.plant == ppr.Plant.load(identified)
    assert main(["sweep", str(config)]) == 0
    config.write_text('[base]\nplant = "nowhere.toml"\n')
    with pytest.raises(ConfigError) as info:
        load_config(str(config))
    assert info.value.key == "base.plant"


def test_reproduce_runs_on_a_plant_file(identified, tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["reproduce", "--quick", "--plant", str(identified), "--out", str(out)]) == 0
    assert (out / "report.md").is_file()
    assert main(["reproduce", "--quick", "--plant", str(identified), "--preset", "gms",
                 "--out", str(tmp_path / "r2")]) == 2
    assert not (tmp_path / "r2").exists()


def test_the_user_guide_states_the_measured_bias():
    from pathlib import Path

    page = Path(__file__).parents[1] / "docs" / "user_guide" / "own_rig.rst"
    text = " ".join(page.read_text().split())
    pct = {m: {q: tuple(f"{100 * abs(v):.1f}" for v in fb) for q, fb in identify.procedure_bias(m).items()}
           for m in ("lugre", "gms", "elastoplastic")}
    lugre, gms, ep = pct["lugre"], pct["gms"], pct["elastoplastic"]
    assert (f"T_s reads {lugre['static'][0]} / {lugre['static'][1]} % low and K_s "
            f"{lugre['stiffness'][0]} / {lugre['stiffness'][1]} % low") in text
    assert (f"on GMS T_s {gms['static'][0]} / {gms['static'][1]} % and K_s {gms['stiffness'][0]} / "
            f"{gms['stiffness'][1]} % low") in text
    assert f"elasto-plastic model T_s {ep['static'][0]} / {ep['static'][1]} % low" in text
