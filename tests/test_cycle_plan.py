"""The time-optimal plan: torques of the rigid model, bang-bang structure, open loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import deltarobot as dr
from deltarobot.cycle import (
    baselines,
    drive_limits,
    link_torque,
    plan_cycle,
    plan_table,
    utilisation,
)
from deltarobot.dynamics import RigidModel

DRIVE = "maxon-re40-precision"
PAYLOAD = 0.1


@pytest.fixture(scope="module")
def plan():
    return plan_cycle(dr.presets.thesis(), dr.drive_preset(DRIVE), payload=PAYLOAD)


@pytest.fixture(scope="module")
def table(plan):
    return plan_table(plan, dt=2e-4)


def _cols(table, key):
    return np.column_stack([table[f"{key}{j}"] for j in (1, 2, 3)])


def test_the_limits_come_from_the_drive():
    d = dr.drive_preset(DRIVE)
    lim = drive_limits(d)
    assert lim.torque_limit == pytest.approx(d.stall_torque)
    assert lim.reflected_inertia == pytest.approx(d.rotor_inertia * d.ratio**2)
    assert lim.speed_limit == pytest.approx(
        (d.voltage - d.resistance * d.peak_current) / (d.back_emf_constant * d.ratio)
    )
    assert lim.speed_limit < d.no_load_speed


def test_plan_torques_are_the_rigid_inverse_dynamics_with_the_payload(plan, table):
    robot = dr.presets.thesis()
    carried = robot.replace(m_platform=robot.m_platform + PAYLOAD)
    q, dq, ddq = _cols(table, "q"), _cols(table, "dq"), _cols(table, "ddq")
    tau = RigidModel(carried).inverse_dynamics(q, dq, ddq)
    np.testing.assert_allclose(_cols(table, "tau"), tau, rtol=0, atol=1e-9)
    # without the payload the torques differ: the payload is in
    bare = RigidModel(robot).inverse_dynamics(q, dq, ddq)
    assert np.abs(bare - tau).max() > 0.1
    # the motor torque: through the gear's efficiency, with the rotor and its friction
    d = dr.drive_preset(DRIVE)
    expected = (
        tau / d.efficiency
        + d.rotor_inertia * d.ratio**2 * ddq
        + d.ratio * d.motor_coulomb * np.sign(dq)
    ) / d.ratio
    np.testing.assert_allclose(_cols(table, "tau_motor"), expected, atol=1e-9)


def test_plan_is_kinematically_consistent(plan, table):
    robot = plan.robot
    q, dq = _cols(table, "q"), _cols(table, "dq")
    p = np.column_stack([table["x"], table["y"], table["z"]])
    np.testing.assert_allclose(dr.forward_kinematics(robot, q), p, atol=1e-9)
    t = table["t"]
    np.testing.assert_allclose(
        np.gradient(q, t, axis=0)[1:-1], dq[1:-1], atol=2e-3 * np.abs(dq).max()
    )
    # starts and ends at rest on the pick point
    np.testing.assert_allclose(p[0], plan.gate.start, atol=1e-12)
    np.testing.assert_allclose(dq[[0, -1]], 0.0, atol=1e-12)


def test_plan_is_bang_bang_and_within_the_limits(plan):
    for move in plan.moves:
        t = np.linspace(0.0, move.duration, 3001)
        u = utilisation(move.states(t), plan.limits)
        most = np.maximum(u["torque"].max(axis=1), u["speed"].max(axis=1))
        assert most.max() <= 1.01  # no limit exceeded by more than 1 %
        assert np.mean(most >= 0.99) >= 0.9  # at almost every sample some limit is active


def test_open_loop_forward_simulation_follows_the_plan(plan):
    """The plan's link torques, integrated through the rigid model's forward dynamics
    from the pick point at rest, arrive at the place point."""
    move = plan.moves[0]
    model = RigidModel(plan.robot)
    grid = np.linspace(0.0, move.duration, 20001)  # the plan's torques, 6 µs apart
    tau = move.states(grid)["tau"]

    def rhs(t, x):
        torque = [np.interp(t, grid, tau[:, j]) for j in range(3)]
        return np.concatenate([x[3:], model.forward_dynamics(x[:3], x[3:], torque)])

    x0 = np.concatenate([move.states(np.array([0.0]))["q"][0], np.zeros(3)])
    t_eval = np.linspace(0.0, move.duration, 25)
    sol = solve_ivp(rhs, (0.0, move.duration), x0, t_eval=t_eval, rtol=1e-8, atol=1e-10)
    ref = move.states(t_eval)
    p = dr.forward_kinematics(plan.robot, sol.y[:3].T)
    assert np.abs(p - ref["p"]).max() < 1e-4  # 0.1 mm along the whole move (open loop)
    assert np.abs(sol.y[3:].T - ref["dq"]).max() < 1e-2


def test_time_optimal_beats_every_classic_law(plan):
    rows = baselines(tuple(m.path for m in plan.moves))
    assert {r["law"] for r in rows} >= {"trapezoid", "s-curve", "quintic"}
    for r in rows:
        assert r["cycle_time_s"] > plan.cycle_time


def test_cycle_time_grows_with_the_payload():
    robot, drive = dr.presets.thesis(), dr.drive_preset(DRIVE)
    light = plan_cycle(robot, drive, payload=0.0, grid=400)
    heavy = plan_cycle(robot, drive, payload=1.0, grid=400)
    assert heavy.cycle_time > light.cycle_time
    assert math.isclose(heavy.picks_per_minute, 60.0 / heavy.cycle_time)


def test_link_torque_helper_matches_the_model(plan):
    q = np.array([[0.3, 0.4, 0.5]])
    np.testing.assert_allclose(
        link_torque(plan.robot, q, q, q), RigidModel(plan.robot).inverse_dynamics(q, q, q)
    )


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"payload": -0.1}, ValueError, "payload must be a finite number >= 0 kg"),
        ({"payload": math.nan}, ValueError, "payload"),
        ({"dwell": -1.0}, ValueError, "dwell"),
        ({"center": (0.0, 0.0, -2.0)}, dr.UnreachableError, "the gate from"),
        ({"speed_limit": 0.0}, ValueError, "speed_limit"),
    ],
)
def test_bad_input_is_named(kwargs, error, match):
    with pytest.raises(error, match=match):
        plan_cycle(dr.presets.thesis(), dr.drive_preset(DRIVE), grid=50, **kwargs)


def test_an_ideal_drive_is_refused():
    with pytest.raises(ValueError, match="not 'ideal'"):
        plan_cycle(dr.presets.thesis(), dr.drive_preset("ideal"))
