"""The closed loop at the plan's speed, the thermal check, and their helpers."""

from __future__ import annotations

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.cycle import plan_cycle, plan_table
from deltarobot.cycle.closed_loop import (
    COMPENSATED,
    DEFAULT_CONTROLLERS,
    PlanTrajectory,
    _settling,
    closed_loop_table,
    cycle_scenario,
    gear_notch,
    parse_controller,
    track_cycle,
)
from deltarobot.cycle.thermal import thermal
from deltarobot.dynamics import RigidModel
from deltarobot.scenarios import DelayCompensation


@pytest.fixture(scope="module")
def plan():
    return plan_cycle(dr.presets.thesis(), dr.drive_preset("maxon-re40-precision"), grid=600)


def test_plan_trajectory_repeats_the_plan(plan):
    traj = PlanTrajectory(plan.with_dwell(0.1))
    assert traj.period == pytest.approx(plan.cycle_time + 0.2)
    t = np.array([0.0, 0.05, traj.period, traj.period + 0.05])
    p, v, _ = traj.evaluate(t)
    np.testing.assert_allclose(p[:2], p[2:], atol=1e-12)
    np.testing.assert_allclose(v[0], 0.0, atol=1e-12)
    # the dwell at the place point is at rest there
    p_dwell, v_dwell, _ = traj.evaluate(np.array([plan.moves[0].duration + 0.05]))
    np.testing.assert_allclose(p_dwell[0], plan.gate.end, atol=1e-12)
    np.testing.assert_allclose(v_dwell, 0.0, atol=1e-15)


def test_settling_time_is_the_last_exit_from_the_band():
    t = np.arange(10) * 0.01
    assert _settling(t, np.array([5, 4, 3, 0.5, 2, 0.5, 0.4, 0.3, 0.2, 0.1]), 1.0) == pytest.approx(
        0.05
    )
    assert _settling(t, np.full(10, 0.1), 1.0) == 0.0
    assert _settling(t, np.full(10, 2.0), 1.0) is None


def test_parse_controller():
    assert parse_controller("csmc") == ("csmc", {})
    assert parse_controller("computed-torque:kp=4e4:kd=400") == (
        "computed-torque",
        {"kp": 40000.0, "kd": 400.0},
    )
    with pytest.raises(ValueError, match="key=value"):
        parse_controller("csmc:k")


def test_fast_computed_torque_settles_the_place_point_in_torque_mode(plan, tmp_path):
    rows = track_cycle(
        plan, ["computed-torque:kp=40000:kd=400"], tmp_path, dwell=0.1, loop="torque mode"
    )
    row = rows[0]
    assert row["loop"] == "torque mode"
    assert row["settle_0.1mm_s"] is not None and row["settle_0.1mm_s"] < 0.05
    assert row["settle_0.05mm_s"] >= row["settle_0.1mm_s"]
    assert row["residual_vibration_mm"] < 0.05
    assert row["settled_cycle_time_s"] == pytest.approx(
        sum(m.duration for m in plan.moves) + 2 * row["settle_0.1mm_s"]
    )
    assert row["picks_per_minute_0.1mm"] == pytest.approx(60.0 / row["settled_cycle_time_s"])
    assert row["picks_per_minute_0.05mm"] <= row["picks_per_minute_0.1mm"]
    assert (tmp_path / "computed-torque_kp-40000_kd-400-torque-mode" / "metrics.json").exists()
    assert "computed-torque" in closed_loop_table(rows)


def test_thermal_rms_is_that_of_the_plan(plan):
    th = thermal(plan)
    table = plan_table(plan, dt=1e-5)
    kt = dr.drive_preset("maxon-re40-precision").torque_constant
    current = np.column_stack([table[f"tau_motor{j}"] for j in (1, 2, 3)]) / kt
    rms = np.sqrt(np.trapezoid(current**2, table["t"], axis=0) / plan.cycle_time)
    np.testing.assert_allclose(th["rms_current_A"], rms, rtol=2e-3)
    assert not th["sustainable"]
    # resting the dwell it names brings the worst joint's RMS current to the rating
    rested = thermal(plan.with_dwell(th["sustainable_dwell_s"]))
    assert max(rested["rms_current_A"]) == pytest.approx(th["continuous_current_A"], rel=1e-3)


def test_the_compensated_drive_is_the_compensated_scenarios_set_up(plan):
    held = plan.with_dwell(0.1)
    plain = cycle_scenario(held, "dob-csmc", cycles=1)
    comp = cycle_scenario(held, "dob-csmc", cycles=1, compensated=True)
    ref = dr.load_scenario(COMPENSATED)
    assert plain.drive.notch_frequency == 0.0
    assert plain.delay_compensation is DelayCompensation.NONE and not plain.gear_compensation
    assert comp.delay_compensation is ref.delay_compensation is DelayCompensation.ALIGN
    assert comp.gear_compensation and ref.gear_compensation
    assert comp.drive.notch_damping == ref.drive.notch_damping
    same = {"notch_frequency": 0.0, "notch_damping": plain.drive.notch_damping}
    assert comp.drive.replace(**same) == plain.drive  # the same drive otherwise
    # the notch at the gear's mode of the plan's robot at the place point, by hand
    q = plan.states(np.array([plan.moves[0].duration]))["q"][0]
    m, _, _ = RigidModel(plan.robot).terms(q, np.zeros(3))
    link = np.mean(np.diag(m)) - plan.robot.motor_inertia
    drive = dr.drive_preset("maxon-re40-precision")
    jm = drive.rotor_inertia * drive.ratio**2
    f0 = np.sqrt(drive.stiffness * (1 / jm + 1 / link)) / (2 * np.pi)
    assert comp.drive.notch_frequency == pytest.approx(f0, rel=1e-12) == gear_notch(plan)
    # lower than the home pose's 126.6 Hz: the arm is heavier to turn at the place point
    assert 100.0 < f0 < ref.drive.notch_frequency
    with pytest.raises(ValueError, match="torque_mode"):
        cycle_scenario(held, "csmc", cycles=1, compensated=True, torque_mode=True)
    with pytest.raises(ValueError, match="loop must be one of"):
        track_cycle(plan, ["csmc"], loop="ideal")
    assert DEFAULT_CONTROLLERS[0] == "dob-csmc" and {"csmc", "anftsmc"} <= set(DEFAULT_CONTROLLERS)


def test_dob_csmc_on_the_compensated_drive_settles_where_csmc_on_the_drive_does_not(plan):
    """The plan at full torque, 0.3 s at rest at each end: on the plain drive CSMC does not
    settle to 0.1 mm (it chatters against the gear's mode); DOB-CSMC on the compensated drive
    settles to it (in some 0.19 s), and stays more than ten times closer in the last half
    of the rest."""
    (csmc,) = track_cycle(plan, ["csmc"], dwell=0.3, cycles=2)
    (dob,) = track_cycle(plan, ["dob-csmc"], dwell=0.3, cycles=2, loop="compensated drive")
    assert dob["loop"] == "compensated drive" and csmc["loop"] == "drive"
    assert dob["notch_frequency_Hz"] == pytest.approx(gear_notch(plan))
    assert csmc["settle_0.1mm_s"] is None and csmc["residual_vibration_mm"] > 1.0
    assert dob["settle_0.1mm_s"] is not None and 0.05 < dob["settle_0.1mm_s"] < 0.3
    assert dob["residual_vibration_mm"] < 0.5  # the last half of the rest: the tail of it
    assert 10 * dob["residual_vibration_mm"] < csmc["residual_vibration_mm"]
    assert max(dob["rms_current_A"]) < max(csmc["rms_current_A"])
