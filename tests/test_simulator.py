"""The simulator: compiled and generic paths agree; errors name what went wrong."""

import dataclasses
import tomllib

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

    def sliding_variable(self, *args):
        return self.inner.sliding_variable(*args)


@pytest.fixture(scope="module")
def short():
    return dataclasses.replace(load_scenario("thesis-circle"), duration=0.3)


@pytest.mark.parametrize("mode", [ControlMode.CONTINUOUS, ControlMode.SAMPLED])
def test_generic_path_matches_compiled(short, mode):
    # a smooth boundary layer, so that rounding differences are not amplified by switching
    smooth = short.with_controller("anftsmc", switching={"kind": "tanh", "parameter": 0.02})
    sc = dataclasses.replace(smooth, mode=mode)
    fast = simulate(sc)
    slow = simulate(dataclasses.replace(sc, controller=PythonController(sc.controller)))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-10)
    np.testing.assert_allclose(slow.tau, fast.tau, atol=1e-7)
    np.testing.assert_allclose(slow.s, fast.s, atol=1e-8)


def test_generic_path_matches_compiled_with_every_loop_feature():
    """Payload, model mismatch, frozen controller model, a 2-step control period and the
    torque limit, on both paths (smooth switching, see above)."""
    sc = dataclasses.replace(
        load_scenario("thesis-circle-digital"),
        duration=2.5,
        control_period=2e-3,
        controller_model=dr.scenarios.ControllerModel.LUMPED_FROZEN,
        payload=dr.PayloadSquareWave(mass=0.3, period=0.8, duty=0.5),
        mismatch=dr.ModelMismatch(mass_scale=1.15, inertia_scale=0.9),
        torque_limit=6.0,
    ).with_controller("anftsmc", switching={"kind": "tanh", "parameter": 0.02})
    fast = simulate(sc)
    slow = simulate(dataclasses.replace(sc, controller=PythonController(sc.controller)))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-10)
    np.testing.assert_allclose(slow.tau, fast.tau, atol=1e-7)
    assert np.abs(fast.tau).max() == pytest.approx(6.0)  # the start transient saturates
    # held over two steps: the logged torque changes only every other step
    np.testing.assert_array_equal(fast.tau[1::2], fast.tau[0:-1:2])


def test_generic_path_has_the_sensor_chain_of_the_compiled_path(short):
    """Noise, quantisation and delay come from the same kernel and the same seeded
    generator on both paths, so the runs agree as closely as without them."""
    sc = dataclasses.replace(
        short,
        mode=ControlMode.SAMPLED,
        sensor=dr.scenarios.Sensor(noise_q=1e-5, noise_dq=1e-3, counts_per_rev=2**16, delay=1e-3),
    ).with_controller("anftsmc", switching={"kind": "tanh", "parameter": 0.02})
    fast = simulate(sc)
    slow = simulate(dataclasses.replace(sc, controller=PythonController(sc.controller)))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-10)
    np.testing.assert_allclose(slow.tau, fast.tau, atol=1e-7)
    clean = simulate(dataclasses.replace(sc, sensor=dr.scenarios.Sensor()))
    assert np.abs(clean.tau - fast.tau).max() > 1e-3  # the chain really acts


def test_sensor_chain_seeded_quantised_and_delayed(short):
    base = dataclasses.replace(short, mode=ControlMode.SAMPLED, duration=2.5)
    clean = simulate(base).metrics.rms_joint_error_rad

    def rms(**sensor):
        sc = dataclasses.replace(base, sensor=dr.scenarios.Sensor(**sensor))
        return simulate(sc)

    a, b, c = rms(noise_q=2e-4, seed=1), rms(noise_q=2e-4, seed=1), rms(noise_q=2e-4, seed=2)
    np.testing.assert_array_equal(a.q, b.q)  # the same seed, the same run
    assert np.abs(a.q - c.q).max() > 0  # another seed, another noise realisation
    coarse = rms(counts_per_rev=2**10).metrics.rms_joint_error_rad  # 6.1 mrad steps
    assert max(coarse) > 2 * max(clean)
    late = rms(delay=5e-3).metrics.rms_joint_error_rad
    assert max(late) > 2 * max(clean)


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
    with pytest.raises(dr.SimulationDivergedError, match=r"diverged at t = .* s.*q = ") as err:
        simulate(sc)
    # the state reported is the one the loop reached, never a row it had not written
    assert "q = [0.0, 0.0, 0.0]" not in str(err.value)


def test_sampled_period_must_be_whole_steps(short):
    with pytest.raises(ScenarioError, match=r"controller\.period 0\.0015 s .* not a whole number"):
        dataclasses.replace(short, mode=ControlMode.SAMPLED, control_period=0.0015)


def test_plant_friction_acts_in_both_paths(short):
    """Joint friction the controller's model does not know: the same on both paths, and it
    costs torque: with a PD controller (no robustness) it raises the tracking error."""
    friction = dr.Friction(viscous=0.05, coulomb=0.3)
    sc = dataclasses.replace(short, friction=friction).with_controller(
        "anftsmc", switching={"kind": "tanh", "parameter": 0.02}
    )
    fast = simulate(sc)
    slow = simulate(dataclasses.replace(sc, controller=PythonController(sc.controller)))
    np.testing.assert_allclose(slow.q, fast.q, atol=1e-10)
    pd = dataclasses.replace(short, duration=2.5, disturbance=None).with_controller("pd")
    without = max(simulate(pd).metrics.rms_joint_error_rad)
    with_friction = max(
        simulate(dataclasses.replace(pd, friction=friction)).metrics.rms_joint_error_rad
    )
    assert with_friction > 1.5 * without


def test_friction_table_in_a_scenario_file():
    data = {"friction": {"viscous": 0.05, "coulomb": 0.3}, "simulation": {"duration": 2.5}}
    sc = dr.scenarios.scenario_from_dict(data, "test")
    assert sc.friction == dr.Friction(viscous=0.05, coulomb=0.3)
    again = dr.scenarios.scenario_from_dict(tomllib.loads(sc.to_toml()), "round trip")
    assert again.friction == sc.friction
    with pytest.raises(ScenarioError, match="unknown key"):
        dr.scenarios.scenario_from_dict({"friction": {"viscus": 1.0}}, "test")


def test_the_loop_saturates_at_the_effective_torque_limit(short):
    """A robot limited to 2 N m under a scenario without a limit runs at 2 N m."""
    robot = dataclasses.replace(short.robot, torque_limit=2.0)
    sc = dataclasses.replace(short, robot=robot, torque_limit=np.inf)
    assert sc.torque_limit == np.inf and sc.effective_torque_limit == 2.0
    tau = simulate(sc).tau
    assert np.abs(tau).max() == pytest.approx(2.0)  # the start transient saturates


def test_a_python_controller_that_returns_the_wrong_shape_is_named(short):
    class FiveTorques(PythonController):
        def output(self, *args):
            return np.zeros(5)

    sc = dataclasses.replace(short, controller=FiveTorques(short.controller))
    with pytest.raises(ScenarioError, match=r"FiveTorques\.output must return 3 finite numbers"):
        simulate(sc)


def test_simulate_compiles_on_a_short_copy_only_the_first_time(monkeypatch):
    from deltarobot.sim import simulator

    sc = dataclasses.replace(load_scenario("thesis-circle"), duration=0.05)
    copies = []
    real = simulator.short_copy
    monkeypatch.setattr(simulator, "short_copy", lambda s: copies.append(real(s)) or copies[-1])
    for scenario in (sc, dataclasses.replace(sc, controller=PythonController(sc.controller))):
        simulate(scenario)  # compiles (or loads) on a copy unless this process did already
        assert all(c.duration == 2 * c.timing.control_period for c in copies)
        copies.clear()
        again = simulate(scenario)
        assert copies == [] and again.info["compile_time_s"] >= 0
