"""MuJoCo plant: a consistent chain after reset, the conventions, and agreement with
the exact rigid model (RigidModel) on the same open-loop torques."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import deltarobot as dr
from deltarobot import RigidModel, forward_kinematics, inverse_kinematics, presets
from deltarobot.errors import MissingExtraError, SimulationDivergedError
from deltarobot.plants import mujoco as mjplant
from deltarobot.plants.validation import validate_against_rigid

needs_mujoco = pytest.mark.skipif(
    importlib.util.find_spec("mujoco") is None, reason="needs the mujoco extra"
)

PRESETS = ["thesis", "autonox-rl5-1450"]


def random_pose(robot, rng):
    """A reachable joint configuration around the home position, and random rates."""
    home = robot.home_position()
    scale = 0.25 * robot.re
    while True:
        p = home + rng.uniform(-scale, scale, 3)
        try:
            theta = inverse_kinematics(robot, p)
        except ValueError:
            continue
        return theta, rng.uniform(-2.0, 2.0, 3)


@pytest.fixture(scope="module", params=PRESETS)
def robot(request):
    return presets.get(request.param)


@pytest.mark.parametrize("name", PRESETS)
@needs_mujoco
def test_open_loop_agrees_with_rigid_model_default_settings(name):
    # the targets: 1e-3 rad over 1 s, 0.1 mm constraint gaps
    r = validate_against_rigid(presets.get(name), 1.0)
    assert r["integrator"] == mjplant.DEFAULT_INTEGRATOR.value
    assert r["max_joint_deviation_rad"] <= 1e-3
    assert r["max_constraint_error_m"] <= 1e-4
    # the comparison is not trivial: the run moves the joints by tenths of a radian
    # while the rigid model stays on the circle it was driven along
    assert r["max_reference_deviation_rad"] < 1e-5


@pytest.mark.parametrize("name", PRESETS)
@needs_mujoco
def test_open_loop_rk4_is_much_tighter(name):
    r = validate_against_rigid(presets.get(name), 1.0, timestep=1e-3, integrator="RK4")
    assert r["max_joint_deviation_rad"] <= 1e-5
    assert r["max_constraint_error_m"] <= 1e-6


@needs_mujoco
def test_soft_default_constraints_would_fail_the_targets():
    # the validation can fail: MuJoCo's default solref/solimp are far too soft
    r = validate_against_rigid(
        presets.autonox_rl5_1450(),
        0.5,
        timestep=1e-3,
        integrator="RK4",
        solref=(0.02, 1.0),
        solimp=(0.9, 0.95, 0.001, 0.5, 2.0),
    )
    assert r["max_joint_deviation_rad"] > 1e-3


@needs_mujoco
def test_reset_places_a_consistent_chain(robot):
    rng = np.random.default_rng(7)
    plant = mjplant.MujocoPlant(robot)
    for _ in range(3):
        theta, theta_dot = random_pose(robot, rng)
        plant.reset(theta, theta_dot)
        assert plant.constraint_error() < 1e-12
        # velocities too: every connect constraint has zero relative velocity
        import mujoco

        d = plant.data
        eq_rows = d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        assert eq_rows.sum() == 18
        assert np.abs(d.efc_vel[eq_rows]).max() < 1e-10
        np.testing.assert_allclose(plant.platform_position(), forward_kinematics(robot, theta))
        th, td = plant.state()
        np.testing.assert_allclose(th, theta, atol=1e-14)
        np.testing.assert_allclose(td, theta_dot, atol=1e-14)
        assert plant.time == 0.0


@needs_mujoco
def test_accelerations_match_rigid_model(robot):
    # M, C, G through MuJoCo's constraint solver vs M⁻¹(τ - Cθ̇ - G) of the rigid model:
    # a central difference of θ̇ over 1 ms against the rigid model at the mid-state
    rng = np.random.default_rng(3)
    plant = mjplant.MujocoPlant(robot, integrator="RK4")
    model = RigidModel(robot)
    theta, theta_dot = random_pose(robot, rng)
    tau = model.gravity(theta) + rng.uniform(-1, 1, 3) * np.abs(model.gravity(theta)).max()
    plant.reset(theta, theta_dot)
    th1, td1 = plant.step(tau, 2e-3)  # lets the stiff constraints settle
    dt = 1e-3
    th2, td2 = plant.step(tau, dt)
    expected = model.forward_dynamics(0.5 * (th1 + th2), 0.5 * (td1 + td2), tau)
    np.testing.assert_allclose(
        (td2 - td1) / dt, expected, rtol=1e-3, atol=1e-3 * abs(expected).max()
    )


@needs_mujoco
def test_positive_torque_turns_the_arm_down(robot):
    plant = mjplant.MujocoPlant(robot)
    model = RigidModel(robot)
    theta = inverse_kinematics(robot, robot.home_position())
    t = 0.01
    for joint in range(3):
        plant.reset(theta, np.zeros(3))
        extra = np.zeros(3)
        extra[joint] = 0.05 * np.abs(model.gravity(theta)).max() + 0.1
        th, _ = plant.step(model.gravity(theta) + extra, t)
        expected = 0.5 * np.linalg.solve(model.mass_matrix(theta), extra) * t * t
        assert th[joint] - theta[joint] > 0  # positive θ is the arm going down
        np.testing.assert_allclose(th - theta, expected, rtol=0.05, atol=1e-3 * abs(expected).max())
        # and the platform went down with it
        assert plant.platform_position()[2] < forward_kinematics(robot, theta)[2]


@needs_mujoco
def test_gravity_torque_holds_the_robot_still(robot):
    rng = np.random.default_rng(11)
    theta, _ = random_pose(robot, rng)
    plant = mjplant.MujocoPlant(robot)
    plant.reset(theta, np.zeros(3))
    hold = RigidModel(robot).gravity(theta)
    for _ in range(100):
        th, td = plant.step(hold, 1e-3)
    assert plant.time == pytest.approx(0.1)
    np.testing.assert_allclose(th, theta, atol=1e-6)
    np.testing.assert_allclose(td, 0.0, atol=1e-5)
    # without the torque it falls by far more than that
    plant.reset(theta, np.zeros(3))
    for _ in range(100):
        th, _ = plant.step(np.zeros(3), 1e-3)
    assert np.abs(th - theta).max() > 1e-3


@needs_mujoco
def test_payload_changes_the_holding_torque():
    robot = presets.thesis()
    theta = inverse_kinematics(robot, robot.home_position())
    payload = 0.5
    heavy = RigidModel(robot.replace(m_platform=robot.m_platform + payload)).gravity(theta)
    plant = mjplant.MujocoPlant(robot)
    plant.set_payload(payload)
    plant.reset(theta, np.zeros(3))
    for _ in range(50):
        th, _ = plant.step(heavy, 1e-3)
    np.testing.assert_allclose(th, theta, atol=1e-6)
    # the unloaded holding torque now lets it sink
    plant.reset(theta, np.zeros(3))
    for _ in range(50):
        th, _ = plant.step(RigidModel(robot).gravity(theta), 1e-3)
    assert np.all(th - theta > 1e-4)
    with pytest.raises(ValueError, match="payload"):
        plant.set_payload(-1.0)


@needs_mujoco
def test_step_returns_copies_and_checks_its_inputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo logs its instability warning to the cwd
    plant = mjplant.MujocoPlant(presets.thesis(), timestep=2.5e-4)
    th, _ = plant.step(np.zeros(3), 5e-4)
    th[:] = 99.0
    assert np.all(plant.state()[0] < 99.0)
    with pytest.raises(ValueError, match=r"dt = 0.0003 s .* timestep 0.00025 s"):
        plant.step(np.zeros(3), 3e-4)
    with pytest.raises(ValueError, match="dt"):
        plant.step(np.zeros(3), -1e-3)
    with pytest.raises(ValueError, match="tau"):
        plant.step([1.0, 2.0], 5e-4)
    with pytest.raises(SimulationDivergedError):
        plant.step([np.nan, 0.0, 0.0], 5e-4)
    with pytest.raises(ValueError, match="integrator"):
        mjplant.MujocoPlant(presets.thesis(), integrator="leapfrog")
    with pytest.raises(ValueError, match="timestep"):
        mjplant.MujocoPlant(presets.thesis(), timestep=0.0)


@needs_mujoco
def test_generated_model_has_the_rigid_model_masses():
    robot = presets.clavel1991()  # has elbow masses
    plant = mjplant.MujocoPlant(robot)
    m = plant.model
    total = robot.m_platform + 3 * (robot.m_arm + robot.m_elbow) + 6 * robot.m_rod
    assert m.body_mass.sum() == pytest.approx(total, rel=1e-9)
    np.testing.assert_allclose(m.dof_armature[plant._dadr], robot.motor_inertia)
    # gravity torques at rest: MuJoCo's bias forces through the constraint solver
    theta = inverse_kinematics(robot, robot.home_position() + np.array([0.02, -0.01, 0.03]))
    plant.reset(theta, np.zeros(3))
    hold = RigidModel(robot).gravity(theta)
    for _ in range(40):
        th, _ = plant.step(hold, 1e-3)
    np.testing.assert_allclose(th, theta, atol=1e-6)


def test_missing_mujoco_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # makes `import mujoco` fail
    with pytest.raises(MissingExtraError, match=r"pip install 'deltarobot\[mujoco\]'"):
        mjplant.MujocoPlant(presets.thesis())
    assert issubclass(MissingExtraError, ImportError)


def test_package_imports_without_mujoco():
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "import deltarobot, deltarobot.plants.mujoco as m\n"
        "from deltarobot.cli import build_parser; build_parser()\n"
        "try:\n    m.MujocoPlant(deltarobot.presets.thesis())\n"
        "except deltarobot.MissingExtraError as e:\n    print('MISSING', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "MISSING" in out.stdout and "deltarobot[mujoco]" in out.stdout


@needs_mujoco
def test_cli_json(capsys):
    from deltarobot.cli import main

    rc = main(["validate-plant", "--json", "--duration", "0.2", "--preset", "thesis"])
    assert rc == 0
    result = json.loads(capsys.readouterr().out)
    assert result["duration_s"] == pytest.approx(0.2)
    assert 0 < result["max_joint_deviation_rad"] <= 1e-3
    assert 0 < result["max_constraint_error_m"] <= 1e-4


@needs_mujoco
def test_cli_rejects_a_timestep_that_does_not_divide_the_hold(capsys):
    from deltarobot.cli import main

    rc = main(["validate-plant", "--duration", "0.01", "--timestep", "0.0003"])
    assert rc == 2
    assert "timestep" in capsys.readouterr().err


@needs_mujoco
def test_compiled_code_steps_the_engine_as_mujoco_does(robot):
    """The simulator's loop calls mj_step through its address (plants/_engine.py): the
    same steps as MuJoCo's own Python binding, bit for bit."""
    import mujoco

    from deltarobot._jit import njit
    from deltarobot.plants._engine import mj_step

    @njit
    def steps(eng, tau, n):
        for _ in range(n):
            for j in range(3):
                eng.qfrc[eng.dadr[j]] = tau[j]
            mj_step(eng.step, eng.model, eng.data)

    a, b = mjplant.MujocoPlant(robot), mjplant.MujocoPlant(robot)
    tau = np.array([0.4, -0.2, 0.3])
    steps(a.engine(), tau, 200)
    for _ in range(200):
        b.data.qfrc_applied[b._dadr] = tau
        mujoco.mj_step(b.model, b.data)
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
    assert a.time == b.time == pytest.approx(200 * a.timestep)


@needs_mujoco
def test_a_blow_up_on_the_mujoco_plant_is_a_divergence():
    sc = dataclasses.replace(
        dr.load_scenario("thesis-circle"),
        plant=dr.scenarios.PlantKind.MUJOCO,
        duration=0.2,
        torque_limit=math.inf,
    ).with_controller("pd", kp=1e9, kd=1e7)
    with pytest.raises(SimulationDivergedError, match="diverged at t = "):
        dr.simulate(sc)
