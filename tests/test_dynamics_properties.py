"""Structural properties of the analytic models over the workspace of every preset."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import deltarobot as dr
from deltarobot.dynamics import ConstantLumpedModel, Friction, LumpedModel, RigidModel

MODELS = (LumpedModel, RigidModel)
unit = st.floats(0.0, 1.0)
rate = st.floats(-3.0, 3.0)
PROPERTY = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@functools.cache
def _box(name: str) -> tuple[np.ndarray, np.ndarray]:
    """The box centred on the home position with 60 % of the extent that the platform
    covers over the joint range of preset ``name`` (most of it is reachable)."""
    robot = dr.presets.get(name)
    grid = np.linspace(robot.theta_min, robot.theta_max, 9)
    theta = np.stack(np.meshgrid(grid, grid, grid), axis=-1).reshape(-1, 3)
    p = dr.forward_kinematics(robot, theta)
    half = 0.3 * (p.max(axis=0) - p.min(axis=0))
    home = robot.home_position()
    return home - half, home + half


def _reachable_pose(robot: dr.DeltaRobot, u: tuple[float, float, float]) -> np.ndarray:
    """Joint angles of the point at fractions ``u`` of the box, or an ``assume`` failure."""
    lo, hi = _box(robot.name)
    try:
        theta = dr.inverse_kinematics(robot, lo + np.asarray(u) * (hi - lo))
        dr.jacobian(robot, theta)  # raises at a direct singularity
    except (dr.UnreachableError, dr.SingularityError):
        assume(False)
    assume(np.all((theta >= robot.theta_min) & (theta <= robot.theta_max)))
    return theta


@pytest.mark.parametrize("name", dr.presets.NAMES)
@PROPERTY
@given(u=st.tuples(unit, unit, unit))
def test_mass_matrix_is_symmetric_positive_definite(name, u):
    robot = dr.presets.get(name)
    theta = _reachable_pose(robot, u)
    # the arms' own inertia bounds M from below: every other term is a Gram matrix
    floor = robot.motor_inertia + (robot.m_arm / 3.0 + robot.m_elbow) * robot.rf**2
    for model in MODELS:
        m = model(robot).mass_matrix(theta)
        np.testing.assert_allclose(m, m.T, rtol=0, atol=1e-14 * np.abs(m).max())
        assert np.linalg.eigvalsh(m).min() >= floor * (1.0 - 1e-12)


@pytest.mark.parametrize("name", dr.presets.NAMES)
@PROPERTY
@given(u=st.tuples(unit, unit, unit), qd=st.tuples(rate, rate, rate))
def test_mdot_minus_2c_is_skew_symmetric(name, u, qd):
    robot = dr.presets.get(name).replace(damping=0.0)
    theta = _reachable_pose(robot, u)
    qd = np.asarray(qd)
    assume(np.abs(qd).max() > 1e-3)
    h = 1e-6
    for model in map(lambda cls: cls(robot), MODELS):
        try:
            mdot = (model.mass_matrix(theta + h * qd) - model.mass_matrix(theta - h * qd)) / (
                2.0 * h
            )
        except (dr.UnreachableError, dr.SingularityError):
            assume(False)
        n = mdot - 2.0 * model.coriolis(theta, qd)
        # Relative to Ṁ: the central difference's truncation error, h² |d³M| |q̇|³ / 6, is
        # far below 1e-6 |Ṁ|. Absolute: each M(θ ± h q̇) is rounded to a few ulps of its
        # largest entry, and dividing their difference by 2h makes that ~ε |M| / h
        # whatever q̇ is (about 3e-10 here; measured up to 5.4 ε |M| / h at |q̇| ~ 1e-3
        # rad/s, where 1e-6 |Ṁ| falls below it). 50 ε |M| / h leaves a tenfold margin.
        noise = 50.0 * np.finfo(float).eps * np.abs(model.mass_matrix(theta)).max() / h
        assert np.abs(n + n.T).max() <= 1e-6 * np.abs(mdot).max() + noise
        # the damping is diagonal, outside the skew part, and only in C
        damped = type(model)(robot.replace(damping=0.3))
        np.testing.assert_allclose(
            damped.coriolis(theta, qd) - model.coriolis(theta, qd), 0.3 * np.eye(3), atol=1e-12
        )


def _energy(robot: dr.DeltaRobot, model, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """T + V, with V from heights alone: half of each arm and rod pair at the elbows."""
    t = 0.5 * np.einsum("ni,nij,nj->n", qd, model.mass_matrix(q), qd)
    z_elbow = -robot.rf * np.sin(q)
    z_platform = dr.forward_kinematics(robot, q)[:, 2]
    m_elbow = 0.5 * robot.m_arm + robot.m_rod + robot.m_elbow
    v = robot.gravity * (m_elbow * z_elbow.sum(axis=1) + robot.moving_mass * z_platform)
    return t, t + v


def _free_motion_drift(robot, model, q, qd, duration, dt, tau0=None):
    """Largest |ΔE| / max T over ``duration``; a constant torque ``tau0`` is conservative
    too, with potential -τ0·θ, so E = T + V - τ0·θ is what stays constant then."""
    tau = np.zeros_like(q) if tau0 is None else np.broadcast_to(tau0, q.shape)

    def f(q, qd):
        return qd, model.forward_dynamics(q, qd, tau)

    def energy(q, qd):
        t, e = _energy(robot, model, q, qd)
        return t, e - np.einsum("ni,ni->n", tau, q)

    t0, e0 = energy(q, qd)
    t_max, drift = t0.copy(), np.zeros(len(q))
    for _ in range(round(duration / dt)):
        k1 = f(q, qd)
        k2 = f(q + 0.5 * dt * k1[0], qd + 0.5 * dt * k1[1])
        k3 = f(q + 0.5 * dt * k2[0], qd + 0.5 * dt * k2[1])
        k4 = f(q + dt * k3[0], qd + dt * k3[1])
        q = q + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
        qd = qd + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
        t, e = energy(q, qd)
        t_max = np.maximum(t_max, t)
        drift = np.maximum(drift, np.abs(e - e0))
    return drift / t_max, t_max


@pytest.mark.parametrize("name", dr.presets.NAMES)
@pytest.mark.parametrize("model_cls", MODELS)
def test_energy_is_conserved_in_free_motion(name, model_cls):
    robot = dr.presets.get(name).replace(damping=0.0)
    home = dr.inverse_kinematics(robot, robot.home_position())
    q = np.stack([home, home + np.array([0.1, -0.05, 0.0]), home - 0.1])
    # without gravity: 1 s of coasting from three states with random rates
    coast = model_cls(robot.replace(gravity=0.0))
    qd = np.random.default_rng(7).normal(0.0, 0.6, (3, 3))
    drift, t_max = _free_motion_drift(robot.replace(gravity=0.0), coast, q, qd, 1.0, 1e-3)
    assert np.all(t_max > 0) and np.all(drift <= 1e-8)
    # with gravity: falling from rest turns potential into kinetic energy (0.2 s, before
    # the fall reaches the stretched-out singularity at the bottom of the workspace)
    drift, t_max = _free_motion_drift(robot, model_cls(robot), q, np.zeros((3, 3)), 0.2, 1e-3)
    assert np.all(t_max > 1e-3 * robot.moving_mass) and np.all(drift <= 1e-8)
    # with gravity for 1 s: the torque that holds the home pose makes it an equilibrium,
    # and the robot swings about it from the three states with random rates
    model = model_cls(robot)
    tau0 = model.gravity(home)
    drift, t_max = _free_motion_drift(robot, model, q, 0.3 * qd, 1.0, 1e-3, tau0)
    assert np.all(t_max > 0) and np.all(drift <= 1e-8)


def test_energy_check_detects_a_gravity_slip():
    """Halving the platform's share of gravity breaks the balance of T and V."""
    robot = dr.presets.thesis().replace(damping=0.0)
    model = LumpedModel(robot)
    model.params = model.params.copy()
    model.params[5] *= 0.5  # P_MG_PLATFORM
    home = dr.inverse_kinematics(robot, robot.home_position())
    drift, _ = _free_motion_drift(robot, model, home[None], np.zeros((1, 3)), 0.25, 1e-3)
    assert drift[0] > 1e-3


@pytest.mark.parametrize("name", dr.presets.NAMES)
@PROPERTY
@given(
    u=st.tuples(unit, unit, unit),
    qd=st.tuples(rate, rate, rate),
    qdd=st.tuples(*(st.floats(-50.0, 50.0),) * 3),
)
def test_forward_and_inverse_dynamics_invert_each_other(name, u, qd, qdd):
    robot = dr.presets.get(name)
    theta = _reachable_pose(robot, u)
    friction = Friction(viscous=0.02, coulomb=0.3, static=0.5, ripple_amplitude=0.2)
    models = [cls(robot, friction) for cls in MODELS]
    models.append(ConstantLumpedModel(robot, theta + 0.01, np.ones(3), friction))
    for model in models:
        tau = model.inverse_dynamics(theta, qd, qdd)
        back = model.forward_dynamics(theta, qd, tau)
        np.testing.assert_allclose(back, qdd, rtol=1e-9, atol=1e-9 * (1.0 + np.abs(qdd).max()))


def test_batched_calls_match_single_calls():
    robot = dr.presets.thesis()
    model = RigidModel(robot, Friction(coulomb=0.1))
    home = dr.inverse_kinematics(robot, robot.home_position())
    theta = home + np.random.default_rng(1).normal(0, 0.1, (2, 4, 3))
    qd = np.random.default_rng(2).normal(0, 1, (2, 4, 3))
    tau = np.random.default_rng(3).normal(0, 1, (2, 4, 3))
    acc = model.forward_dynamics(theta, qd, tau)
    assert acc.shape == (2, 4, 3)
    for idx in np.ndindex(2, 4):
        np.testing.assert_allclose(
            acc[idx], model.forward_dynamics(theta[idx], qd[idx], tau[idx]), rtol=1e-13
        )


def test_friction_enters_inverse_dynamics_additively():
    robot = dr.presets.thesis()
    friction = Friction(viscous=0.05, coulomb=0.4)
    home = dr.inverse_kinematics(robot, robot.home_position())
    qd, qdd = np.array([0.2, -0.7, 0.0]), np.array([1.0, 0.5, -2.0])
    for cls in MODELS:
        diff = cls(robot, friction).inverse_dynamics(home, qd, qdd) - cls(robot).inverse_dynamics(
            home, qd, qdd
        )
        np.testing.assert_allclose(diff, friction.torque(home, qd), rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="friction must be a Friction"):
        LumpedModel(robot, friction=0.3)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", dr.presets.NAMES)
def test_lumped_minus_rigid_mass_matrix_is_the_rod_term(name):
    """Per rod T_lumped - T_rigid = m/12 |v_a - v_b|², so M_L - M_R = m_rod/3 Σ D_iᵀ D_i
    with D_i = u_i e_iᵀ - J: positive semi-definite, the lumped model is heavier."""
    robot = dr.presets.get(name)
    lo, hi = _box(name)
    rng = np.random.default_rng(11)
    points = lo + rng.uniform(0.0, 1.0, (40, 3)) * (hi - lo)
    theta = []
    for p in points:
        try:
            theta.append(dr.inverse_kinematics(robot, p))
        except dr.UnreachableError:
            continue
    theta = np.array(theta)
    assert len(theta) > 5
    jac = dr.jacobian(robot, theta)
    phi = np.deg2rad([0.0, 120.0, -120.0])
    # u_i = ∂(elbow_i)/∂θ_i from the elbow (-R - rf cos θ) ŷ_i - rf sin θ ẑ, ŷ_i = (-sin φ, cos φ)
    s, c = np.sin(theta), np.cos(theta)
    u = np.stack([-np.sin(phi) * robot.rf * s, np.cos(phi) * robot.rf * s, -robot.rf * c], -1)
    dm = np.zeros((len(theta), 3, 3))
    for i in range(3):
        d = -jac.copy()
        d[..., :, i] += u[..., i, :]
        dm += np.einsum("nki,nkj->nij", d, d)
    dm *= robot.m_rod / 3.0
    m_l = LumpedModel(robot).mass_matrix(theta)
    m_r = RigidModel(robot).mass_matrix(theta)
    np.testing.assert_allclose(m_l - m_r, dm, rtol=0, atol=1e-12 * np.abs(m_r).max())
    assert np.linalg.eigvalsh(m_l - m_r).min() >= -1e-12 * np.abs(m_r).max()


def test_constant_model_is_frozen_and_matches_lumped_at_its_pose():
    robot = dr.presets.thesis()
    home = dr.inverse_kinematics(robot, robot.home_position())
    qd0 = np.array([0.4, -0.2, 0.1])
    frozen = ConstantLumpedModel(robot, home, qd0)
    lumped = LumpedModel(robot)
    m, c, g = lumped.terms(home, qd0)
    np.testing.assert_array_equal(frozen.m0, m)
    np.testing.assert_array_equal(frozen.c0, c)
    np.testing.assert_array_equal(frozen.g0, g)
    elsewhere = dr.inverse_kinematics(robot, robot.home_position() + np.array([0.1, 0.05, -0.05]))
    qd = np.array([[1.0, 2.0, 3.0], [-1.0, 0.0, 0.5]])
    mf, cf, gf = frozen.terms(np.stack([elsewhere, home]), qd)
    assert mf.shape == (2, 3, 3) and gf.shape == (2, 3)
    np.testing.assert_array_equal(mf[0], m)
    np.testing.assert_array_equal(cf[1], c)
    np.testing.assert_array_equal(gf[0], g)
    assert not np.allclose(lumped.mass_matrix(elsewhere), m)
    # without θ̇0 only the damping is left in C0
    np.testing.assert_allclose(ConstantLumpedModel(robot, home).c0, robot.damping * np.eye(3))
    np.testing.assert_allclose(
        frozen.inverse_dynamics(elsewhere, qd[0], np.ones(3)), m @ np.ones(3) + c @ qd[0] + g
    )
    for bad in ([0.1, 0.2], [[0.1, 0.2, 0.3]] * 2, [math.nan, 0.0, 0.0]):
        with pytest.raises(ValueError, match="theta0"):
            ConstantLumpedModel(robot, bad)
    with pytest.raises(dr.UnreachableError):
        ConstantLumpedModel(robot, [3.0, 0.0, 0.0])
