"""Scenario overrides: ``--set KEY=VALUE``, ``--controller`` with a file's gains, the run
folder's scenario.toml reproducing the run, the torque limit kept as given, the loop's
timing per plant, and ``python -m deltarobot``."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.cli import build_parser, main
from deltarobot.cli._scenario import scenario_from_args
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import (
    ControlMode,
    PlantKind,
    apply_overrides,
    load_scenario,
    read_scenario_dict,
    scenario_from_dict,
    switch_controller,
)


def overridden(*items: str, name: str = "thesis-circle"):
    """The scenario ``deltarobot run NAME --set ITEM ...`` runs."""
    args = argparse.Namespace(scenario=name, overrides=list(items), command="run")
    return scenario_from_args(args)


# --- --set -------------------------------------------------------------------------------


def test_set_good_keys_change_the_scenario_and_not_the_file_dictionary():
    data, _ = read_scenario_dict("thesis-circle")
    items = [
        "controller.gains.k=400",
        "simulation.duration=4",
        "controller.mode=sampled",
        "sensor.delay=0.001",
        "trajectory.name=figure8",
        "simulation.torque_limit=inf",
        "simulation.initial_error=[0.01, 0, -0.01]",
    ]
    changed = apply_overrides(data, items)
    assert data == read_scenario_dict("thesis-circle")[0]  # the input is not modified
    sc = scenario_from_dict(changed, "test")
    assert sc.controller.gains.k == 400.0
    assert sc.duration == 4.0 and sc.mode is ControlMode.SAMPLED
    assert sc.sensor.delay == 0.001 and sc.timing.delay_cycles == 1
    assert dr.trajectories.name_of(sc.trajectory) == "figure8"
    assert sc.torque_limit == math.inf
    assert sc.initial_error == (0.01, 0.0, -0.01)
    # later items win
    assert overridden("simulation.duration=4", "simulation.duration=3").duration == 3.0


def test_set_nested_gains_and_switching_table():
    sc = overridden(
        "controller.gains.switching.kind=tanh",
        "controller.gains.switching.parameter=0.02",
        "controller.gains.eta=50",
    )
    assert sc.controller.gains.switching == dr.control.Switching.tanh(0.02)
    assert sc.controller.gains.eta == 50.0
    assert sc.controller.gains.k == dr.control.get("anftsmc").gains.k  # the rest untouched


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("simulation.durration=3", r"unknown key\(s\) \['durration'\] in \[simulation\]"),
        ("controller.gains.kay=1", r"unknown gain\(s\) \['kay'\] for controller 'anftsmc'"),
        ("foo.bar=1", r"--set 'foo.bar=1': unknown top-level key 'foo'; allowed: controller"),
        ("foo", r"--set 'foo': expected KEY=VALUE"),
        ("=3", r"expected KEY=VALUE"),
        ("simulation..dt=3", r"expected KEY=VALUE"),
        ("simulation.dt.x=3", r"simulation\.dt is a value \(0\.001\), not a table"),
    ],
)
def test_set_unknown_or_malformed_keys(item, message):
    with pytest.raises(ScenarioError, match=message):
        overridden(item)


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("simulation.dt=-0.001", r"simulation\.dt must be a finite number > 0 s, got -0\.001"),
        ("simulation.duration=abc", r"simulation\.duration must be a number, got 'abc'"),
        ("sensor.seed=1.5", r"sensor\.seed must be an integer >= 0, got 1\.5"),
        ("plant.model=simscape", r"plant\.model = 'simscape' is not allowed; choose one of"),
        ("simulation.torque_limit=0", r"simulation\.torque_limit must be a number > 0 N m, got 0"),
    ],
)
def test_set_bad_values_name_key_value_and_range(item, message):
    with pytest.raises(ScenarioError, match=message) as info:
        overridden(item)
    assert str(info.value).startswith(f"built-in scenario 'thesis-circle' with --set {item}")


def test_set_is_on_every_command_that_takes_a_scenario():
    parser = build_parser()
    for argv in (
        ["run"],
        ["compare"],
        ["reproduce"],
        ["montecarlo"],
        ["sweep", "--grid", "k=1:2:2"],
        ["tune"],
        ["pareto"],
    ):
        args = parser.parse_args([*argv, "--set", "a.b=1", "--set", "c.d=2"])
        assert args.overrides == ["a.b=1", "c.d=2"], argv
    with pytest.raises(SystemExit):
        parser.parse_args(["animate", "runs/x", "--set", "a.b=1"])


def test_cli_set_errors_exit_2_with_the_message(capsys):
    assert main(["run", "--set", "simulation.dt=-1"]) == 2
    err = capsys.readouterr().err
    assert "deltarobot run: error:" in err
    assert "simulation.dt must be a finite number > 0 s, got -1.0" in err
    assert main(["montecarlo", "--n", "1", "--set", "foo"]) == 2
    assert "expected KEY=VALUE" in capsys.readouterr().err


def test_run_folder_scenario_reproduces_the_run(tmp_path, capsys):
    first, again = tmp_path / "first", tmp_path / "again"
    argv = ["run", "--duration", "2.5", "--set", "controller.gains.k=400"]
    assert main([*argv, "--set", "disturbance.thesis_scale=0.5", "--out", str(first)]) == 0
    saved = tomllib.loads((first / "scenario.toml").read_text())
    assert saved["controller"]["gains"]["k"] == 400.0
    assert saved["simulation"]["duration"] == 2.5
    assert saved["disturbance"]["thesis_scale"] == 0.5
    assert main(["run", str(first / "scenario.toml"), "--out", str(again)]) == 0
    capsys.readouterr()
    a, b = (json.loads((d / "metrics.json").read_text()) for d in (first, again))
    for m in (a, b):  # wall-clock times differ
        for key in ("wall_time_s", "loop_time_s", "compile_time_s"):
            m["info"].pop(key)
    assert a == b
    assert (first / "timeseries.csv").read_bytes() == (again / "timeseries.csv").read_bytes()


# --- --controller and the file's gains ---------------------------------------------------


def test_switch_controller_keeps_gains_of_the_new_gain_class():
    data = {"controller": {"name": "anftsmc", "gains": {"k": 400.0, "eta": 50.0}}}
    kept, note = switch_controller(data, "anftsmc-thesis")
    assert note is None and kept["controller"]["gains"] == {"k": 400.0, "eta": 50.0}
    sc = scenario_from_dict(kept, "test")
    assert sc.controller_name == "anftsmc-thesis"
    thesis = dr.control.get("anftsmc-thesis").gains
    assert sc.controller.gains == dataclasses.replace(thesis, k=400.0, eta=50.0)
    replaced, note = switch_controller(data, "csmc")
    assert "gains" not in replaced["controller"]
    assert note is not None and "replaces the file's [controller.gains] (k, eta)" in note
    assert scenario_from_dict(replaced, "test").controller.gains == dr.control.get("csmc").gains
    assert data["controller"]["name"] == "anftsmc"  # the input is not modified


def test_cli_controller_with_file_gains(tmp_path, capsys):
    path = tmp_path / "gains.toml"
    path.write_text(
        '[controller]\nname = "anftsmc"\n[controller.gains]\nk = 400.0\n'
        "[simulation]\nduration = 2.5\n"
    )
    assert main(["run", str(path), "--controller", "rnftsmc", "--out", str(tmp_path / "a")]) == 0
    out = capsys.readouterr()
    assert "note" not in out.err
    saved = tomllib.loads((tmp_path / "a" / "scenario.toml").read_text())
    assert saved["controller"]["name"] == "rnftsmc" and saved["controller"]["gains"]["k"] == 400
    assert main(["run", str(path), "--controller", "pd", "--out", str(tmp_path / "b")]) == 0
    err = capsys.readouterr().err
    assert "deltarobot run: note: --controller pd replaces the file's [controller.gains]" in err
    assert len(err.strip().splitlines()) == 1
    saved = tomllib.loads((tmp_path / "b" / "scenario.toml").read_text())
    pd = dr.control.get("pd").gains
    assert saved["controller"]["gains"] == {k: list(v) for k, v in dataclasses.asdict(pd).items()}


# --- the torque limit --------------------------------------------------------------------


def test_torque_limit_kept_as_given_and_the_effective_one_a_property():
    base = load_scenario()
    sc = dataclasses.replace(
        base, robot=base.robot.replace(torque_limit=5.0), torque_limit=math.inf
    )
    assert sc.torque_limit == math.inf and sc.effective_torque_limit == 5.0
    data = sc.to_dict()
    assert data["simulation"]["torque_limit"] == "inf"
    assert data["robot"]["torque_limit"] == 5.0
    again = scenario_from_dict(tomllib.loads(sc.to_toml()), "round trip")
    assert again.torque_limit == math.inf and again.effective_torque_limit == 5.0
    assert again.robot == sc.robot
    # the tighter one acts, whichever it is
    assert dataclasses.replace(sc, torque_limit=3.0).effective_torque_limit == 3.0
    assert base.effective_torque_limit == base.torque_limit == 10.0


# --- the loop's timing -------------------------------------------------------------------


def test_timing_per_plant():
    sc = load_scenario()
    t = sc.timing
    assert (t.step, t.n_steps, t.sampled, t.ratio) == (1e-3, 10_000, False, 1)
    assert (sc.n_steps, sc.control_ratio) == (10_000, 1)
    digital = load_scenario("thesis-circle-digital")
    assert (digital.timing.sampled, digital.timing.ratio) == (True, 1)
    mj = dataclasses.replace(sc, plant=PlantKind.MUJOCO)
    assert (mj.timing.step, mj.timing.n_steps, mj.timing.ratio) == (2.5e-4, 40_000, 1)
    assert (mj.n_steps, mj.control_ratio) == (10_000, 1)  # the analytic grid, as before
    mj = dataclasses.replace(
        digital, plant=PlantKind.MUJOCO, sensor=dr.scenarios.Sensor(delay=2e-3)
    )
    assert (mj.timing.step, mj.timing.ratio, mj.timing.delay_cycles) == (2.5e-4, 4, 2)


@pytest.mark.parametrize(
    ("items", "message"),
    [
        (["plant.model=mujoco", "plant.timestep=0.0003"], r"in steps of plant\.timestep"),
        (
            ["plant.model=mujoco", "plant.timestep=0.0004", "simulation.duration=4"],
            r"controller\.period 0\.001 s in steps of plant\.timestep = 0\.0004 s is 2\.5",
        ),
        (["plant.model=mujoco", "simulation.dt=0.0003"], r"in steps of simulation\.dt"),
    ],
)
def test_bad_grid_fails_at_construction_naming_the_key(items, message):
    with pytest.raises(ScenarioError, match=message):
        overridden(*items, name="thesis-circle-digital")


def test_scenario_arrays_unchanged_by_the_split():
    """The built-ins still validate the sensor fields to plain numbers."""
    s = dr.scenarios.Sensor(noise_q=np.float64(1e-4), seed=np.int64(3))
    assert type(s.noise_q) is float and type(s.seed) is int


# --- python -m deltarobot ----------------------------------------------------------------


def test_python_dash_m_deltarobot():
    out = subprocess.run(
        [sys.executable, "-m", "deltarobot", "--help"], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert "usage: deltarobot" in out.stdout and "montecarlo" in out.stdout


def test_help_keeps_hyphenated_words_whole(monkeypatch):
    """No command's help breaks a flag or a name at its hyphen (``--no-`` / ``safeguard``)."""
    monkeypatch.setenv("COLUMNS", "80")
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, parser in sub.choices.items():
        broken = [line for line in parser.format_help().splitlines() if line.endswith("-")]
        assert not broken, f"deltarobot {name} --help breaks a word at a hyphen: {broken}"
