"""Closed-form kinematics against independent derivations.

The references in this file are written from the thesis and from first principles,
not from the package: the sphere centres of eq. (3.4) (with its sign slips mended),
the three sphere equations (3.5) solved by ``scipy.optimize.fsolve``, a brute-force
inverse kinematics that root-finds each leg's loop closure over θ, and the MATLAB code
of appendices A and B transcribed line by line in inches and degrees.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq, fsolve

import deltarobot as dr
from deltarobot import kinematics as kin
from deltarobot.errors import InvalidInputError
from deltarobot.presets import INCH

# fsolve, the independent check, warns when it stalls at the tolerance; results are asserted
pytestmark = pytest.mark.filterwarnings("ignore:The iteration is not making good progress")

PRESETS = dr.presets.NAMES
SETTINGS = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)

# --- an independent model of the geometry ------------------------------------------------

PHI = np.radians([0.0, 120.0, -120.0])  # leg i is leg 1 turned by PHI[i] about +z
DOWN = np.array([0.0, 0.0, -1.0])


def outward(i: int) -> np.ndarray:
    """Horizontal unit vector from the base centre towards actuated joint i."""
    return np.array([math.sin(PHI[i]), -math.cos(PHI[i]), 0.0])


def joint_axis(i: int) -> np.ndarray:
    return np.array([math.cos(PHI[i]), math.sin(PHI[i]), 0.0])


def radii(robot: dr.DeltaRobot) -> tuple[float, float]:
    """Thesis eq. (3.1)-(3.2): |OF_i| = f/2 tan 30°, |EE_i| = e/2 tan 30°."""
    tan30 = math.tan(math.radians(30.0))
    return robot.f / 2 * tan30, robot.e / 2 * tan30


def thesis_centres(robot: dr.DeltaRobot, theta: np.ndarray) -> np.ndarray:
    """Sphere centres of eq. (3.4), rows i = 1, 2, 3 [m].

    The printed equation repeats ``cos 30`` for the y components of legs 2 and 3 and
    drops the sign of x_3; appendix A has the intended ``(t + rf cos θ) sin 30`` and
    ``x_3 = -z_3 tan 60``.
    """
    big_r, r = radii(robot)
    t = big_r - r
    rf = robot.rf
    c30, s30 = math.cos(math.radians(30)), math.sin(math.radians(30))
    t1, t2, t3 = theta
    return np.array(
        [
            [0.0, -(t + rf * math.cos(t1)), -rf * math.sin(t1)],
            [(t + rf * math.cos(t2)) * c30, (t + rf * math.cos(t2)) * s30, -rf * math.sin(t2)],
            [-(t + rf * math.cos(t3)) * c30, (t + rf * math.cos(t3)) * s30, -rf * math.sin(t3)],
        ]
    )


def elbow(robot: dr.DeltaRobot, i: int, angle: float) -> np.ndarray:
    big_r, _ = radii(robot)
    out = outward(i)
    return big_r * out + robot.rf * (math.cos(angle) * out + math.sin(angle) * DOWN)


def attachment(robot: dr.DeltaRobot, i: int, p: np.ndarray) -> np.ndarray:
    _, r = radii(robot)
    return p + r * outward(i)


def fsolve_fk(robot: dr.DeltaRobot, theta: np.ndarray) -> np.ndarray:
    """Lower intersection of the three spheres (3.5), by fsolve from below and above."""
    c = thesis_centres(robot, theta)

    def residual(p: np.ndarray) -> np.ndarray:
        return np.sum((p - c) ** 2, axis=1) - robot.re**2

    def jac(p: np.ndarray) -> np.ndarray:
        return 2.0 * (p - c)

    mid = c.mean(axis=0)
    normal = np.cross(c[1] - c[0], c[2] - c[0])
    normal /= np.linalg.norm(normal)
    starts = [mid + k * robot.re * d for d in (normal, -normal) for k in (0.5, 1.0, 2.0)]
    sols = []
    for start in starts:
        # ier may report "no further improvement" at machine precision: judge the residual
        sol = fsolve(residual, start, fprime=jac, xtol=1e-13)
        if np.abs(residual(sol)).max() < 1e-12 * robot.re**2:
            sols.append(sol)
    assert sols, "reference fsolve did not converge"
    lowest = min(sols, key=lambda s: s[2])
    # the two intersections lie on either side of the centres' plane: both must be found
    assert max(s[2] for s in sols) - lowest[2] > 1e-9 * robot.re, "only one solution found"
    return lowest


def leg_closure(robot: dr.DeltaRobot, i: int, p: np.ndarray, angle):
    """Loop closure of leg i: |attachment - elbow|² - re² [m²], vectorised over ``angle``."""
    big_r, _ = radii(robot)
    out = outward(i)
    a = np.asarray(angle, dtype=float)[..., None]
    elbows = big_r * out + robot.rf * (np.cos(a) * out + np.sin(a) * DOWN)
    d = attachment(robot, i, p) - elbows
    return np.sum(d * d, axis=-1) - robot.re**2


ANGLE_GRID = np.linspace(-math.pi, math.pi, 1441)


def reaching_legs(robot: dr.DeltaRobot, p: np.ndarray) -> list[bool]:
    """Whether each leg's closure has a root on the circle of θ (it changes sign)."""
    out = []
    for i in range(3):
        g = leg_closure(robot, i, p, ANGLE_GRID)
        out.append(bool(g.min() <= 0.0 <= g.max()))
    return out


def brute_force_ik(robot: dr.DeltaRobot, p: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """θ of the outer elbow for each leg (NaN if none) and the legs (1-based) that fail."""
    theta = np.full(3, np.nan)
    failing = []
    for i in range(3):
        g = leg_closure(robot, i, p, ANGLE_GRID)
        roots = [
            brentq(
                lambda a, i=i: float(leg_closure(robot, i, p, a)),
                ANGLE_GRID[k],
                ANGLE_GRID[k + 1],
                xtol=1e-15,
            )
            for k in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:]))
        ]
        if not roots:
            failing.append(i + 1)
            continue
        # appendix B: "choosing outer point", the elbow farthest out along the leg
        theta[i] = max(roots, key=lambda a, i=i: elbow(robot, i, a) @ outward(i))
    return theta, failing


def elbow_out_margin(robot: dr.DeltaRobot, theta: np.ndarray, p: np.ndarray) -> float:
    """Smallest (p - c_i)·∂c_i/∂θ_i / (re rf) over the legs; > 0 on the elbow-out branch."""
    c = thesis_centres(robot, theta)
    margins = []
    for i in range(3):
        out = outward(i)
        dc = robot.rf * (-math.sin(theta[i]) * out + math.cos(theta[i]) * DOWN)
        margins.append((p - c[i]) @ dc / (robot.re * robot.rf))
    return min(margins)


def theta_strategy(robot: dr.DeltaRobot) -> st.SearchStrategy[np.ndarray]:
    angle = st.floats(robot.theta_min, robot.theta_max, allow_nan=False)
    return st.tuples(angle, angle, angle).map(np.array)


def elbow_out_theta(robot: dr.DeltaRobot, theta: np.ndarray, margin: float = 2e-2) -> np.ndarray:
    """FK of ``theta``, rejecting the sample unless it is elbow-out and well inside."""
    p = dr.forward_kinematics(robot, theta)
    assume(elbow_out_margin(robot, theta, p) > margin)
    return p


# --- forward kinematics ----------------------------------------------------------------


@pytest.mark.parametrize("name", PRESETS)
@SETTINGS
@given(data=st.data())
def test_fk_matches_fsolve_on_sphere_equations(name, data):
    robot = dr.presets.get(name)
    theta = data.draw(theta_strategy(robot))
    p = dr.forward_kinematics(robot, theta)
    np.testing.assert_allclose(p, fsolve_fk(robot, theta), atol=1e-10 * robot.re)


@pytest.mark.parametrize("name", PRESETS)
@SETTINGS
@given(data=st.data())
def test_fk_then_ik_returns_theta(name, data):
    robot = dr.presets.get(name)
    theta = data.draw(theta_strategy(robot))
    p = elbow_out_theta(robot, theta)
    np.testing.assert_allclose(dr.inverse_kinematics(robot, p), theta, atol=1e-9)


def safe_box(robot: dr.DeltaRobot) -> tuple[np.ndarray, np.ndarray]:
    """A box around the home pose that every preset reaches comfortably."""
    home = robot.home_position()
    half = np.array([0.2, 0.2, 0.1]) * robot.re
    return home - half, home + half


@pytest.mark.parametrize("name", PRESETS)
@SETTINGS
@given(u=st.tuples(*[st.floats(0.0, 1.0)] * 3))
def test_ik_then_fk_returns_point(name, u):
    robot = dr.presets.get(name)
    lo, hi = safe_box(robot)
    p = lo + np.array(u) * (hi - lo)
    theta = dr.inverse_kinematics(robot, p)
    assert np.all((theta >= robot.theta_min) & (theta <= robot.theta_max))
    np.testing.assert_allclose(dr.forward_kinematics(robot, theta), p, atol=1e-11 * robot.re)


@pytest.mark.parametrize("name", PRESETS)
@settings(max_examples=25, deadline=None)
@given(u=st.tuples(*[st.floats(0.0, 1.0)] * 3))
def test_ik_matches_brute_force_root_finding(name, u):
    robot = dr.presets.get(name)
    lo, hi = safe_box(robot)
    p = lo + np.array(u) * (hi - lo)
    expected, failing = brute_force_ik(robot, p)
    assert failing == []
    np.testing.assert_allclose(dr.inverse_kinematics(robot, p), expected, atol=1e-10)


def test_round_trip_vectorised_batch_shapes():
    robot = dr.presets.clavel1991()
    rng = np.random.default_rng(7)
    lo, hi = safe_box(robot)
    p = rng.uniform(lo, hi, size=(4, 5, 3))
    theta = dr.inverse_kinematics(robot, p)
    assert theta.shape == (4, 5, 3)
    np.testing.assert_allclose(dr.forward_kinematics(robot, theta), p, atol=1e-12)
    # each element equals its own single-point solution
    np.testing.assert_allclose(theta[2, 3], dr.inverse_kinematics(robot, p[2, 3]), atol=0)
    p_state, jac, jdot = dr.kinematic_state(robot, theta, np.ones_like(theta))
    assert jac.shape == jdot.shape == (4, 5, 3, 3)
    np.testing.assert_allclose(p_state, p, atol=1e-12)


# --- the thesis's MATLAB code, appendices A and B ---------------------------------------


def delta_calc_forward(theta1, theta2, theta3):
    """Appendix A, in inches and degrees. Its y axis is vertical and its z is our y."""
    f, e, rf, re = 27.30, 7.79, 14.50, 26.79

    def tand(a):
        return math.tan(math.radians(a))

    def sind(a):
        return math.sin(math.radians(a))

    t = (f - e) * tand(30) / 2
    dtr = math.pi / 180
    theta1 = theta1 * dtr
    theta2 = theta2 * dtr
    theta3 = theta3 * dtr
    z1 = -(t + rf * math.cos(theta1))
    y1 = -rf * math.sin(theta1)
    z2 = (t + rf * math.cos(theta2)) * sind(30)
    x2 = z2 * tand(60)
    y2 = -rf * math.sin(theta2)
    z3 = (t + rf * math.cos(theta3)) * sind(30)
    x3 = -z3 * tand(60)
    y3 = -rf * math.sin(theta3)
    dnm = (z2 - z1) * x3 - (z3 - z1) * x2
    w1 = z1 * z1 + y1 * y1
    w2 = x2 * x2 + z2 * z2 + y2 * y2
    w3 = x3 * x3 + z3 * z3 + y3 * y3
    a1 = (y2 - y1) * (z3 - z1) - (y3 - y1) * (z2 - z1)
    b1 = -((w2 - w1) * (z3 - z1) - (w3 - w1) * (z2 - z1)) / 2.0
    a2 = -(y2 - y1) * x3 + (y3 - y1) * x2
    b2 = ((w2 - w1) * x3 - (w3 - w1) * x2) / 2.0
    a = a1 * a1 + a2 * a2 + dnm * dnm
    b = 2 * (a1 * b1 + a2 * (b2 - z1 * dnm) - y1 * dnm * dnm)
    c = (b2 - z1 * dnm) * (b2 - z1 * dnm) + b1 * b1 + dnm * dnm * (y1 * y1 - re * re)
    d = b * b - 4 * a * c
    if d < 0:
        return 0.0, 0.0, 0.0
    y0 = -0.5 * (b + math.sqrt(d)) / a
    x0 = (a1 * y0 + b1) / dnm
    z0 = (a2 * y0 + b2) / dnm
    return x0, z0, y0  # [x0, z0, y0], as the MATLAB function returns


def delta_calc_angle_zy(x0, y0, z0):
    """Appendix B's Delta_calcAnglezy, inches and degrees; here z is vertical."""
    e = 7.79
    f = 27.30
    re = 26.79
    rf = 14.50
    y1 = -0.5 * 0.57735 * f
    y0 = y0 - 0.5 * 0.57735 * e
    a = (x0 * x0 + y0 * y0 + z0 * z0 + rf * rf - re * re - y1 * y1) / (2 * z0)
    b = (y1 - y0) / z0
    d = -(a + b * y1) * (a + b * y1) + rf * (b * b * rf + rf)
    if d > 0:
        yj = (y1 - a * b - math.sqrt(d)) / (b * b + 1)
        zj = a + b * yj
        if yj > y1:
            return 180 * math.atan(-zj / (y1 - yj)) / math.pi + 180
        return 180 * math.atan(-zj / (y1 - yj)) / math.pi
    return 0.0


def delta_inverse(x0, y0, z0):
    """Appendix B's Delta_inverse: degrees of legs 1, 2 (+120°) and 3 (-120°)."""
    cosd = math.cos(math.radians(120))
    sind = math.sin(math.radians(120))
    theta1 = delta_calc_angle_zy(x0, y0, z0)
    x01 = x0 * cosd + y0 * sind
    x02 = x0 * cosd - y0 * sind
    y01 = y0 * cosd - x0 * sind
    y02 = y0 * cosd + x0 * sind
    theta2 = delta_calc_angle_zy(x01, y01, z0)
    theta3 = delta_calc_angle_zy(x02, y02, z0)
    return theta1, theta2, theta3


@SETTINGS
@given(data=st.data())
def test_fk_matches_thesis_appendix_a(data):
    robot = dr.presets.thesis()
    theta = data.draw(theta_strategy(robot))
    x0, z0, y0 = delta_calc_forward(*np.degrees(theta))
    expected = INCH * np.array([x0, z0, y0])  # appendix A's (x, z, y) is our (x, y, z)
    np.testing.assert_allclose(dr.forward_kinematics(robot, theta), expected, atol=1e-12)


@SETTINGS
@given(data=st.data())
def test_ik_matches_thesis_appendix_b(data):
    robot = dr.presets.thesis()
    theta = data.draw(theta_strategy(robot))
    p = elbow_out_theta(robot, theta)
    expected = np.radians(delta_inverse(*(p / INCH)))
    # appendix B rounds tan 30° to 0.57735 (relative error 5e-7)
    np.testing.assert_allclose(dr.inverse_kinematics(robot, p), expected, atol=2e-5)


def test_thesis_circle_centre_is_reachable_in_inches():
    # §5.8: the circle is centred at (0, 0, -30 in); appendix B's angles bring FK back
    robot = dr.presets.thesis()
    p = INCH * np.array([10.0, 0.0, -30.0])
    theta = np.radians(delta_inverse(10.0, 0.0, -30.0))
    np.testing.assert_allclose(dr.forward_kinematics(robot, theta), p, atol=1e-5 * INCH)


# --- Jacobians ---------------------------------------------------------------------------


def fd_jacobian(robot: dr.DeltaRobot, theta: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for k in range(3):
        d = np.zeros(3)
        d[k] = h
        cols.append(
            (dr.forward_kinematics(robot, theta + d) - dr.forward_kinematics(robot, theta - d))
            / (2 * h)
        )
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("name", PRESETS)
@SETTINGS
@given(data=st.data())
def test_jacobian_matches_finite_differences_of_fk(name, data):
    robot = dr.presets.get(name)
    theta = data.draw(theta_strategy(robot))
    elbow_out_theta(robot, theta, margin=0.05)
    jac = dr.jacobian(robot, theta)
    np.testing.assert_allclose(jac, fd_jacobian(robot, theta), atol=1e-7 * np.abs(jac).max())


@pytest.mark.parametrize("name", PRESETS)
@SETTINGS
@given(data=st.data(), rate=st.tuples(*[st.floats(-5.0, 5.0)] * 3))
def test_jacobian_dot_matches_finite_differences_of_j(name, data, rate):
    robot = dr.presets.get(name)
    theta = data.draw(theta_strategy(robot))
    elbow_out_theta(robot, theta, margin=0.05)
    td = np.array(rate)
    h = 1e-6
    expected = (dr.jacobian(robot, theta + h * td) - dr.jacobian(robot, theta - h * td)) / (2 * h)
    got = dr.jacobian_dot(robot, theta, td)
    scale = np.abs(dr.jacobian(robot, theta)).max() * max(np.abs(td).max(), 1e-3)
    np.testing.assert_allclose(got, expected, atol=1e-6 * scale)


def test_kinematic_state_without_rates_has_zero_jdot():
    robot = dr.presets.thesis()
    theta = np.array([0.3, 0.5, 0.1])
    p, jac, jdot = dr.kinematic_state(robot, theta)
    np.testing.assert_allclose(p, fsolve_fk(robot, theta), atol=1e-12)
    np.testing.assert_array_equal(jdot, 0.0)
    np.testing.assert_allclose(jac, fd_jacobian(robot, theta), atol=1e-8)


def passive_angles_from_geometry(
    robot: dr.DeltaRobot, theta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """θ_2i, θ_3i of Fig. 3.12 from the elbow and attachment points."""
    p = fsolve_fk(robot, theta)
    big_r, _ = radii(robot)
    t2, t3 = np.empty(3), np.empty(3)
    for i in range(3):
        b = attachment(robot, i, p) - elbow(robot, i, theta[i])
        arm = elbow(robot, i, theta[i]) - big_r * outward(i)
        axis = joint_axis(i)
        t3[i] = math.acos(np.clip(b @ axis / np.linalg.norm(b), -1, 1))
        proj = b - (b @ axis) * axis
        cos2 = arm @ proj / (np.linalg.norm(arm) * np.linalg.norm(proj))
        t2[i] = math.acos(np.clip(cos2, -1, 1))
    return t2, t3


@pytest.mark.parametrize("name", PRESETS)
@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_thesis_jacobians_and_passive_angles(name, data):
    robot = dr.presets.get(name)
    theta = data.draw(theta_strategy(robot))
    p = dr.forward_kinematics(robot, theta)
    jp, jt = dr.thesis_jacobians(robot, theta)
    # J_p rows: unit forearm directions b̂_i (eq. 3.47-3.48)
    c = thesis_centres(robot, theta)
    np.testing.assert_allclose(jp, (p - c) / robot.re, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(jp, axis=-1), 1.0, atol=1e-12)
    # J_θ diagonal (eq. 3.53), |J_θ,ii| = rf |sin θ2i sin θ3i|
    assert np.count_nonzero(jt - np.diag(np.diagonal(jt))) == 0
    t2, t3 = dr.passive_angles(robot, theta)
    g2, g3 = passive_angles_from_geometry(robot, theta)
    np.testing.assert_allclose(t2, g2, atol=1e-7)
    np.testing.assert_allclose(t3, g3, atol=1e-7)
    np.testing.assert_allclose(
        np.abs(np.diagonal(jt)), robot.rf * np.abs(np.sin(t2) * np.sin(t3)), atol=1e-12
    )
    # J_p ṗ = J_θ θ̇ (eq. 3.51) with ṗ = J θ̇
    if elbow_out_margin(robot, theta, p) > 0.05:
        np.testing.assert_allclose(jp @ dr.jacobian(robot, theta), jt, atol=1e-10)


# --- singularities -----------------------------------------------------------------------


def stretched_leg_one(robot: dr.DeltaRobot) -> np.ndarray:
    """θ with leg 1 fully stretched (joint, elbow and attachment collinear)."""
    big_r, r = radii(robot)
    out = outward(0)
    for angle in np.linspace(0.0, math.pi, 181):
        direction = math.cos(angle) * out + math.sin(angle) * DOWN
        p = big_r * out + (robot.rf + robot.re) * direction - r * out
        if not all(reaching_legs(robot, p)[1:]):
            continue
        theta, _ = brute_force_ik(robot, p)
        theta[0] = angle
        # the construction really is stretched: the loop closes with a straight leg
        assert abs(leg_closure(robot, 0, p, angle)) < 1e-12
        return theta
    raise AssertionError("no stretched pose of leg 1 found")


@pytest.mark.parametrize("name", PRESETS)
def test_stretched_leg_is_an_inverse_singularity(name):
    robot = dr.presets.get(name)
    theta = stretched_leg_one(robot)
    code = dr.classify_singularity(robot, theta)
    assert code == dr.Singularity.INVERSE
    m = dr.singularity_measures(robot, theta)
    assert m["inverse"] < 1e-9
    assert m["sigma_min"] < 1e-9 * robot.rf
    assert m["condition"] > 1e8
    t2, _ = dr.passive_angles(robot, theta)
    assert abs(math.sin(t2[0])) < 1e-6  # eq. (3.55): θ_21 = 0
    # J has a zero column there: ṗ does not depend on θ̇_1 to first order
    jac = dr.jacobian(robot, theta)
    assert np.abs(jac[:, 0]).max() < 1e-9 * np.abs(jac).max()
    # bending the arm back by a milliradian leaves the singularity
    bent = theta + np.array([-1e-3, 0.0, 0.0])
    assert dr.classify_singularity(robot, bent) == dr.Singularity.NONE


def test_home_pose_is_not_singular_and_measures_agree_with_svd():
    robot = dr.presets.thesis()
    theta = dr.inverse_kinematics(robot, robot.home_position() + np.array([0.05, -0.02, 0.01]))
    assert dr.classify_singularity(robot, theta) == dr.Singularity.NONE
    m = dr.singularity_measures(robot, theta)
    jp, jt = dr.thesis_jacobians(robot, theta)
    sv = np.linalg.svd(dr.jacobian(robot, theta), compute_uv=False)
    np.testing.assert_allclose(m["condition"], sv[0] / sv[-1], rtol=1e-10)
    np.testing.assert_allclose(m["sigma_min"], sv[-1], rtol=1e-10)
    np.testing.assert_allclose(m["direct"], np.linalg.svd(jp, compute_uv=False)[-1], rtol=1e-12)
    np.testing.assert_allclose(m["inverse"], np.abs(np.diagonal(jt)).min() / robot.rf, rtol=1e-12)


def fk_closes(robot: dr.DeltaRobot, theta: np.ndarray) -> bool:
    try:
        dr.forward_kinematics(robot, theta)
    except dr.UnreachableError:
        return False
    return True


def near_direct_singularity(robot: dr.DeltaRobot) -> np.ndarray:
    """θ at the edge of the assembly domain, where the platform meets the centres' plane."""
    rng = np.random.default_rng(11)
    inside = np.array([0.3, 0.3, 0.3])
    for _ in range(100):
        outside = rng.uniform(-math.pi, math.pi, 3)
        if fk_closes(robot, outside):
            continue
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if fk_closes(robot, inside + mid * (outside - inside)):
                lo = mid
            else:
                hi = mid
        return inside + lo * (outside - inside)
    raise AssertionError("no boundary of the assembly domain found")


@pytest.mark.parametrize("name", PRESETS)
def test_direct_singularity_raises_with_the_configuration(name):
    robot = dr.presets.get(name)
    theta = near_direct_singularity(robot)
    jp, _ = dr.thesis_jacobians(robot, theta)
    # the forearms are (nearly) coplanar: eq. (3.57)-(3.58), det J_p -> 0
    assert abs(np.linalg.det(jp)) < 1e-6
    assert dr.classify_singularity(robot, theta) & dr.Singularity.DIRECT
    assert dr.singularity_measures(robot, theta)["condition"] > 1e6
    for call in (
        lambda: dr.jacobian(robot, theta),
        lambda: dr.jacobian_dot(robot, theta, np.ones(3)),
        lambda: dr.kinematic_state(robot, np.stack([np.zeros(3), theta])),
    ):
        with pytest.raises(dr.SingularityError, match="direct") as info:
            call()
        assert repr(float(theta[0]))[:8] in str(info.value)
    # a step back into the domain is invertible again
    assert np.isfinite(dr.jacobian(robot, 0.9 * theta + 0.1 * np.array([0.3, 0.3, 0.3]))).all()


# --- errors ------------------------------------------------------------------------------


def test_unreachable_point_names_index_and_leg():
    robot = dr.presets.thesis()
    home = robot.home_position()
    # push a point away from leg 2 (outward direction (sin 120°, -cos 120°)) until only
    # leg 2 fails, as decided by the brute-force root finder
    direction = -outward(1)
    for s in np.linspace(0.0, 2 * robot.re, 401):
        p = home + s * direction
        reach = reaching_legs(robot, p)
        if not all(reach):
            break
    assert reach == [True, False, True]
    assert brute_force_ik(robot, p)[1] == [2]
    pts = np.stack([home, home + 0.01, p, home])
    with pytest.raises(dr.UnreachableError) as info:
        dr.inverse_kinematics(robot, pts)
    msg = str(info.value)
    assert "index (2,)" in msg and "leg 2" in msg and "1 point(s)" in msg
    assert isinstance(info.value, ValueError)


def test_unreachable_batch_names_every_bad_index():
    robot = dr.presets.clavel1991()
    pts = np.tile(robot.home_position(), (3, 4, 1))
    pts[0, 1] = [5.0, 0.0, -0.3]
    pts[2, 3] = [0.0, 0.0, 5.0]
    with pytest.raises(dr.UnreachableError) as info:
        dr.inverse_kinematics(robot, pts)
    msg = str(info.value)
    assert "2 point(s)" in msg and "(0, 1)" in msg and "(2, 3)" in msg


def circumradius(c: np.ndarray) -> float:
    a, b = c[0] - c[2], c[1] - c[2]
    return float(
        np.linalg.norm(a)
        * np.linalg.norm(b)
        * np.linalg.norm(a - b)
        / (2 * np.linalg.norm(np.cross(a, b)))
    )


def test_fk_unreachable_names_the_configuration():
    robot = dr.presets.clavel1991()
    rng = np.random.default_rng(5)
    # the three spheres have no common point when their centres' circumradius exceeds re
    far = next(
        t
        for t in rng.uniform(-math.pi, math.pi, size=(1000, 3))
        if circumradius(thesis_centres(robot, t)) > 1.01 * robot.re
    )
    theta = np.stack([[0.2, 0.2, 0.2], [0.1, 0.4, 0.3], far])
    with pytest.raises(dr.UnreachableError, match=r"index \(2,\)") as info:
        dr.forward_kinematics(robot, theta)
    assert repr(float(far[1])) in str(info.value)


@pytest.mark.parametrize(
    "func", [dr.inverse_kinematics, dr.forward_kinematics, dr.jacobian, dr.thesis_jacobians]
)
def test_non_finite_input_names_indices(func):
    robot = dr.presets.thesis()
    value = np.tile([0.1, 0.2, -0.6] if func is dr.inverse_kinematics else [0.3, 0.3, 0.3], (6, 1))
    value[1, 2] = np.nan
    value[4, 0] = np.inf
    with pytest.raises(InvalidInputError, match=r"NaN or inf at index 1, 4") as info:
        func(robot, value)
    assert not isinstance(info.value, dr.UnreachableError)
    assert isinstance(info.value, ValueError | dr.DeltaRobotError)


@pytest.mark.parametrize("shape", [(), (2,), (4,), (3, 2), (2, 3, 4)])
def test_wrong_shape_is_a_value_error(shape):
    robot = dr.presets.thesis()
    with pytest.raises(InvalidInputError, match="shape"):
        dr.inverse_kinematics(robot, np.zeros(shape))
    with pytest.raises(InvalidInputError, match="shape"):
        dr.forward_kinematics(robot, np.zeros(shape))


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([0.0, 0.0, np.nan], r"p must be finite \[m\]; got NaN or inf"),
        ([0.0, 1e-3j, -0.6], "p must be real .*complex.*imaginary part is not dropped"),
        (np.array([0, 0, -0.6]) + 0j, "complex"),  # even with a zero imaginary part
        (["0", "0", "-0.6"], "p must be real numbers .*got strings"),
        ([True, False, True], "got booleans"),
        ([0.0, None, -0.6], "not all real numbers"),
        ([[0.0, 0.0, -0.6], [0.0, 0.0]], r"shape \(\.\.\., 3\)"),
    ],
)
def test_points_that_are_not_real_numbers_are_the_packages_error(value, message):
    """NaN, complex and strings are refused at the public function with the package's
    error (a ValueError too); a complex point is never silently cut to its real part."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no NumPy ComplexWarning on the way
        with pytest.raises(InvalidInputError, match=message):
            dr.inverse_kinematics(dr.presets.thesis(), value)


def test_object_arrays_of_real_numbers_are_accepted():
    p = np.array([0.0, 0, -0.6], dtype=object)
    np.testing.assert_array_equal(
        dr.inverse_kinematics(dr.presets.thesis(), p),
        dr.inverse_kinematics(dr.presets.thesis(), [0.0, 0.0, -0.6]),
    )


def test_theta_dot_is_validated():
    robot = dr.presets.thesis()
    with pytest.raises(InvalidInputError, match="theta_dot"):
        dr.jacobian_dot(robot, np.zeros(3), [0.0, np.nan, 0.0])


def test_as_vectors_accepts_lists_and_keeps_shape():
    arr = kin.as_vectors([[1, 2, 3]], "p", "m")
    assert arr.dtype == np.float64 and arr.shape == (1, 3)


# --- command line ------------------------------------------------------------------------


def run_cli(capsys, *argv):
    from deltarobot.cli import main

    rc = main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cli_ik_json_matches_the_api(capsys):
    robot = dr.presets.clavel1991()
    p = robot.home_position() + np.array([0.03, -0.02, 0.01])
    rc, out, _ = run_cli(capsys, "ik", *map(str, p), "--preset", "clavel1991", "--json")
    assert rc == 0
    data = json.loads(out)
    np.testing.assert_allclose(data["theta"], dr.inverse_kinematics(robot, p), atol=1e-15)
    assert data["theta_unit"] == "rad" and data["robot"] == "clavel1991"
    assert data["singularity"] == "none" and data["within_joint_limits"] is True
    np.testing.assert_allclose(
        data["condition"], np.linalg.cond(dr.jacobian(robot, data["theta"])), rtol=1e-9
    )
    rc, out, _ = run_cli(capsys, "ik", *map(str, p), "--preset", "clavel1991", "--json", "--deg")
    np.testing.assert_allclose(
        json.loads(out)["theta"], np.degrees(dr.inverse_kinematics(robot, p)), atol=1e-12
    )


def test_cli_fk_degrees_and_text(capsys):
    robot = dr.presets.thesis()
    rc, out, _ = run_cli(capsys, "fk", "20", "30", "-10", "--deg")
    assert rc == 0
    p = dr.forward_kinematics(robot, np.radians([20, 30, -10]))
    assert f"{p[2]:.6f}" in out and "thesis" in out and "deg" in out
    rc, out, _ = run_cli(capsys, "fk", "0.2", "0.3", "0.1", "--json")
    np.testing.assert_allclose(
        json.loads(out)["p"], dr.forward_kinematics(robot, [0.2, 0.3, 0.1]), atol=1e-15
    )


def test_cli_unreachable_exits_2_with_the_message(capsys):
    rc, out, err = run_cli(capsys, "ik", "5", "0", "-0.5")
    assert rc == 2 and out == ""
    assert err.startswith("deltarobot ik: error:") and "outside the workspace" in err
    assert "leg 1" in err
    robot = dr.presets.clavel1991()
    assert circumradius(thesis_centres(robot, np.radians([0, 0, 180]))) > robot.re
    rc, _, err = run_cli(capsys, "fk", "0", "0", "180", "--deg", "--preset", "clavel1991")
    assert rc == 2 and "cannot close the loops" in err


def test_point_above_the_base_is_refused(capsys):
    rc, _, err = run_cli(capsys, "ik", "0", "0", "0.3")
    assert rc == 2 and "not below the base plane" in err
    with pytest.raises(dr.UnreachableError, match=r"index \(1,\).*z >= 0"):
        dr.inverse_kinematics(dr.presets.thesis(), [[0.0, 0.0, -0.7], [0.0, 0.0, 0.3]])


def test_cli_rejects_bad_numbers(capsys):
    from deltarobot.cli import main

    for argv in (["ik", "0", "x", "-0.5"], ["fk", "0", "nan", "0"], ["ik", "0", "0"]):
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2


# --- any valid geometry, not only the presets --------------------------------------------


@st.composite
def any_robot(draw: st.DrawFn) -> dr.DeltaRobot:
    rf = draw(st.floats(0.05, 1.0))
    re = rf * draw(st.floats(1.2, 3.5))
    big_r = draw(st.floats(0.02, 1.0))
    r = big_r * draw(st.floats(0.05, 0.9))
    try:
        return dr.DeltaRobot(
            f=2 * math.sqrt(3) * big_r,
            e=2 * math.sqrt(3) * r,
            rf=rf,
            re=re,
            m_arm=0.1,
            m_rod=0.05,
            m_platform=0.2,
        )
    except ValueError:
        assume(False)
        raise


@SETTINGS
@given(robot=any_robot(), data=st.data())
def test_round_trip_and_jacobian_for_random_geometries(robot, data):
    theta = data.draw(theta_strategy(robot))
    try:
        p = dr.forward_kinematics(robot, theta)
    except (dr.UnreachableError, dr.SingularityError):
        assume(False)
    assume(elbow_out_margin(robot, theta, p) > 5e-2)
    np.testing.assert_allclose(dr.inverse_kinematics(robot, p), theta, atol=1e-8)
    jac = dr.jacobian(robot, theta)
    h = 1e-6
    fd = np.column_stack(
        [
            (
                dr.forward_kinematics(robot, theta + h * e)
                - dr.forward_kinematics(robot, theta - h * e)
            )
            / (2 * h)
            for e in np.eye(3)
        ]
    )
    np.testing.assert_allclose(jac, fd, atol=1e-6 * robot.re, rtol=1e-5)
