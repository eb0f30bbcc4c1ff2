"""What a controller does about its known measurement delay and its gear: the options
``controller.delay_compensation`` and ``controller.gear_compensation``."""

import dataclasses
import tomllib

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.control import DOBCSMC, DOBCSMCGains
from deltarobot.drive._kernels import gear_torque
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import DelayCompensation, load_scenario, scenario_from_dict
from deltarobot.scenarios.scenario import GEAR_SIDE_TORQUE
from deltarobot.sim import simulate
from deltarobot.sim._drive_loop import gear_deflection
from deltarobot.studies.batch import Job, run_jobs

HOLD = dr.trajectories.get("circle", radius=1e-9, frequency=1e-6)  # a pose held still


def test_aligning_the_reference_removes_the_delay_error():
    """Ideal torque mode, 1 ms measurement delay: CSMC compares the delayed reading with
    today's reference (0.80 mm XY measured), unless it aligns them (0.02 mm)."""
    base = dataclasses.replace(
        load_scenario("thesis-circle-drive"), drive=dr.drive_preset("ideal"), duration=3.0
    ).with_controller("csmc")
    xy = {}
    for mode in DelayCompensation:
        m = simulate(dataclasses.replace(base, delay_compensation=mode)).metrics
        xy[mode] = float(np.hypot(*m.rms_xyz_error_m[:2]))
    assert xy[DelayCompensation.NONE] > 4e-4
    assert xy[DelayCompensation.ALIGN] < 0.1 * xy[DelayCompensation.NONE]


def test_without_a_delay_aligning_changes_nothing():
    base = dataclasses.replace(
        load_scenario("thesis-circle-digital"), duration=0.5
    ).with_controller("csmc")
    a = simulate(base)
    b = simulate(dataclasses.replace(base, delay_compensation=DelayCompensation.ALIGN))
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize("tau", [0.4, 2.0, -3.0])
def test_the_expected_deflection_inverts_the_gear(tau):
    d = dr.drive_preset("maxon-re40-precision").params()
    q = 0.7
    # the drive's own gear model, at rest, gives back the torque away from zero
    got = gear_torque(d, q, 0.0, q + gear_deflection(d, tau, GEAR_SIDE_TORQUE), 0.0)
    assert got == pytest.approx(tau, rel=1e-5)  # tanh(8) = 1 - 2e-7
    assert GEAR_SIDE_TORQUE < 0.2 * abs(tau)


def test_gear_compensation_puts_the_link_on_the_reference():
    """Holding a pose with an exact motor encoder: the controller holds the motor reading,
    so the link sits off by the gear's wind-up and half the play (4.2e-4 rad measured),
    unless the controller takes that deflection off its reading (2e-7 rad)."""
    sc = dataclasses.replace(
        load_scenario("thesis-circle-drive"),
        duration=1.5,
        trajectory=HOLD,
        disturbance=None,
        mismatch=dr.ModelMismatch(),
    )
    sc = dataclasses.replace(
        sc,
        drive=sc.drive.replace(encoder_counts=0),
        sensor=dataclasses.replace(sc.sensor, delay=0.0),
        controller=DOBCSMC(DOBCSMCGains(lam=50.0, k_pd=3.0, k_s=0.0, observer_bandwidth=50.0)),
    )
    off = simulate(sc)
    on = simulate(dataclasses.replace(sc, gear_compensation=True))
    half_play = 0.5 * sc.drive.backlash
    assert np.abs(off.q[-1] - off.q_ref[-1]).min() > 0.3 * half_play
    assert np.abs(on.q[-1] - on.q_ref[-1]).max() < 0.01 * half_play


def test_the_options_read_and_write_in_toml():
    text = load_scenario("thesis-circle-drive").to_toml()
    data = tomllib.loads(text)
    assert data["controller"]["delay_compensation"] == "none"
    assert data["controller"]["gear_compensation"] is False
    data["controller"].update(delay_compensation="align", gear_compensation=True)
    sc = scenario_from_dict(data, "file")
    assert sc.delay_compensation is DelayCompensation.ALIGN and sc.gear_compensation
    again = scenario_from_dict(tomllib.loads(sc.to_toml()), "file")
    assert (again.delay_compensation, again.gear_compensation) == (DelayCompensation.ALIGN, True)
    assert again.gear_side_torque == GEAR_SIDE_TORQUE
    # the default is not written: files and study definitions from before the key read the same
    assert "gear_side_torque" not in sc.to_dict()["controller"]
    data["controller"]["gear_side_torque"] = 3.0
    wide = scenario_from_dict(tomllib.loads(scenario_from_dict(data, "file").to_toml()), "file")
    assert wide.gear_side_torque == 3.0


def test_the_side_torque_acts_on_every_path():
    """A wide side torque changes the compensated loop (compiled and batch alike, the batch
    equal to simulate) and is refused where nothing is compensated."""
    sc = dataclasses.replace(load_scenario("thesis-circle-drive-compensated"), duration=2.1)
    narrow, wide = (dataclasses.replace(sc, gear_side_torque=side) for side in (0.05, 3.0))
    a, b = simulate(narrow), simulate(wide)
    assert np.max(np.abs(a.q - b.q)) > 1e-5
    outcomes = run_jobs([Job(0, narrow), Job(1, wide)])
    for outcome, result in zip(outcomes, (a, b), strict=True):
        assert outcome.metrics is not None
        np.testing.assert_allclose(
            outcome.metrics.rms_joint_error_rad, result.metrics.rms_joint_error_rad, rtol=1e-9
        )
    with pytest.raises(ScenarioError, match=r"gear_side_torque = 3 N m shapes the gear comp"):
        dataclasses.replace(wide, gear_compensation=False)


@pytest.mark.parametrize(
    ("key", "value", "match"),
    [
        ("delay_compensation", "predict", r"controller.delay_compensation = 'predict' .* 'align'"),
        ("gear_compensation", 1, "controller.gear_compensation must be true or false"),
        ("gear_side_torque", 0.0, r"controller.gear_side_torque must be a finite number > 0 N m"),
        ("gear_side_torque", "wide", r"controller.gear_side_torque must be a number, got 'wide'"),
        ("gear_side_torque", -1.0, r"controller.gear_side_torque must be .* > 0 N m, got -1.0"),
    ],
)
def test_bad_options_are_named(key, value, match):
    data = tomllib.loads(load_scenario("thesis-circle-drive").to_toml())
    data["controller"][key] = value
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict(data, "file")


def test_the_first_reading_is_compensated_too():
    """Before the first command the held torque is 0, but the gear already holds the
    start's gravity: the first reading takes that deflection off, so the observer sees
    no kick (f̂ after one sample ≈ 0 instead of the wind-up's 0.2–0.3 rad/s²)."""
    sc = dataclasses.replace(load_scenario("thesis-circle-drive-compensated"), duration=0.005)
    on = simulate(sc).z[1, 6:9]
    off = simulate(dataclasses.replace(sc, gear_compensation=False)).z[1, 6:9]
    assert np.abs(off).min() > 0.1
    assert np.abs(on).max() < 0.05 * np.abs(off).max()


def test_gear_compensation_needs_a_drive():
    sc = load_scenario("thesis-circle-digital")
    with pytest.raises(ScenarioError, match=r"gear_compensation .* has no drive"):
        dataclasses.replace(sc, gear_compensation=True)
