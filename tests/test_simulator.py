"""The simulator: compiled and generic paths agree; errors name what went wrong."""

import dataclasses

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.errors import ScenarioError
from deltarobot.scenarios import ControlMode, load_scenario
from deltarobot.sim import simulate


class PythonController:
    """A user-style controller in plain Python that delegates to a built-in one."""

    def __init__(self, inner):
        self.inner = inner
        self.n_states = inner.n_states

    def initial_state(self):
        return self.inner.initial_state()

    def output(self, *args):
        return self.inner.output(*args)

    def state_derivative(self, *args):
        return self.inner.state_derivative(*args)


@pytest.fixture(scope="module")
def short():
    return dataclasses.replace(load_scenario("thesis-circle"), duration=0.3)


@pytest.mark.parametrize("mode", [ControlMode.CONTINUOUS, ControlMode.SAMPLED])
def test_generic_path_matches_compiled(short, mode):
    sc = dataclasses.replace(short, mode=mode)
    fast = simulate(sc)
    slow = simulate(dataclasses.replace(sc, controller=PythonController(sc.controller)))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-12)
    np.testing.assert_allclose(slow.tau, fast.tau, atol=1e-9)


def test_lumped_plant_with_exact_model_and_computed_torque_tracks(short):
    sc = dataclasses.replace(
        short, plant=dr.scenarios.PlantKind.LUMPED, disturbance=None
    ).with_controller("computed-torque")
    res = simulate(sc)
    # the reference starts moving while the robot is at rest: error decays like ë + Kd ė + Kp e = 0
    assert np.abs(res.e[-1]).max() < 1e-2 * np.abs(res.e).max()


def test_platform_position_is_forward_kinematics_of_q(short):
    res = simulate(short)
    np.testing.assert_allclose(res.p, dr.forward_kinematics(short.robot, res.q), atol=1e-12)


def test_divergence_raises_with_time_and_state(short):
    sc = short.with_controller("anftsmc", k=5000.0)  # k dt >> 2 at 1 kHz sampling
    sc = dataclasses.replace(sc, mode=ControlMode.SAMPLED, torque_limit=np.inf)
    with pytest.raises(dr.SimulationDivergedError, match=r"diverged at t = .* s.*q = "):
        simulate(sc)


def test_sampled_period_must_be_whole_steps(short):
    with pytest.raises(ScenarioError, match="whole multiple"):
        dataclasses.replace(short, mode=ControlMode.SAMPLED, control_period=0.0015)
