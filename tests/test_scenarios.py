"""Scenario files: built-ins load, TOML round-trips, and bad input names the key."""

import tomllib

import pytest

import deltarobot as dr
from deltarobot.control import SwitchingKind
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import builtin_names, load_scenario, scenario_from_dict


@pytest.mark.parametrize("name", builtin_names())
def test_builtins_load_and_round_trip_through_toml(name):
    sc = load_scenario(name)
    again = scenario_from_dict(tomllib.loads(sc.to_toml()), "round trip")
    assert again.robot == sc.robot
    assert again.trajectory == sc.trajectory
    assert again.controller.gains == sc.controller.gains
    assert again.drive == sc.drive and again.mismatch == sc.mismatch
    assert (again.mode, again.control_period, again.torque_limit) == (
        sc.mode,
        sc.control_period,
        sc.torque_limit,
    )


def test_default_scenario_is_the_thesis_experiment():
    sc = load_scenario()
    assert sc.name == "thesis-circle"
    assert sc.plant is dr.scenarios.PlantKind.RIGID
    assert sc.controller_model is dr.scenarios.ControllerModel.LUMPED
    assert sc.mode is dr.scenarios.ControlMode.CONTINUOUS
    assert (sc.duration, sc.dt) == (10.0, 1e-3)
    assert sc.disturbance is not None and sc.disturbance.scale == 1.0
    assert "thesis-circle-digital" in builtin_names()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"bogus": 1}, "unknown top-level key"),
        ({"plant": {"model": "simscape"}}, "plant.model = 'simscape' is not allowed"),
        ({"controller": {"name": "lqr"}}, "unknown controller"),
        ({"controller": {"name": "anftsmc", "gains": {"beta": 2.5}}}, "beta"),
        ({"controller": {"name": "anftsmc", "gains": {"kay": 1}}}, "unknown gain"),
        ({"trajectory": {"name": "circle", "radius": -1}}, "radius"),
        ({"robot": {"preset": "thesis", "re": 0.01}}, "re"),
        ({"robot": {"wheel": 3}}, "unknown robot field"),
        (
            {"simulation": {"dt": 0.001, "duration": 1.0005}},
            r"duration 1\.0005 s in steps of simulation\.dt = 0\.001 s is 1000\.5, not a whole",
        ),
        ({"sensor": {"noise_q": 1e-4}}, "sampled controller"),
        ({"drive": {"preset": "am8063-planetary"}}, r"digital drive.* controller\.mode"),
        ({"drive": {"gear": 1}}, r"unknown key\(s\) \['gear'\] in \[drive\]"),
        ({"drive": {"preset": "maxon"}}, "not a drive preset"),
        ({"drive": {"stiffness": 1e4}}, "'ideal' is torque mode"),
        (
            {"controller": {"mode": "sampled", "period": 0.0015}},
            r"controller\.period 0\.0015 s in steps of simulation\.dt = 0\.001 s is 1\.5, not a",
        ),
    ],
)
def test_bad_scenarios_name_the_key(data, message):
    with pytest.raises(ScenarioError, match=message):
        scenario_from_dict(data, "test")


def test_malformed_file_and_unknown_name(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\npreset = 'thesis'")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="no scenario 'nope'"):
        load_scenario("nope")


def test_epsilon_is_the_switching_parameter_in_with_controller_and_toml():
    sc = load_scenario("thesis-circle").with_controller("csmc", epsilon=50.0)
    assert sc.controller.gains.switching.kind is SwitchingKind.ARCTAN  # the kind kept
    assert sc.controller.gains.switching.parameter == 50.0
    data = tomllib.loads(load_scenario("thesis-circle").to_toml())
    data["controller"]["gains"] = {"epsilon": 0.004}
    assert scenario_from_dict(data, "file").controller.gains.switching.parameter == 0.004
    with pytest.raises(ScenarioError, match=r"epsilon for 'anftsmc': tanh switching ε must be > 0"):
        load_scenario("thesis-circle").with_controller("anftsmc", epsilon=0.0)
