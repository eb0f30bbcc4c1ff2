import numpy as np
import pytest

import deltarobot as dr
from deltarobot import references as R
from deltarobot import trajectories as T


@pytest.fixture(scope="module")
def robot():
    return dr.presets.thesis()


TRAJECTORIES = [
    T.Circle(),
    T.Figure8(),
    T.Rose(),
    T.Spiral3D(),
    T.Helix(),
    T.PickAndPlace(law=T.MotionLaw.QUINTIC),
]


@pytest.mark.parametrize("traj", TRAJECTORIES, ids=lambda tr: type(tr).__name__)
def test_joint_reference_matches_finite_differences_and_fk(robot, traj):
    span = traj.duration if traj.duration is not None else traj.period
    t = np.linspace(0.02 * span, 0.98 * span, 60)
    ref = R.joint_reference(robot, traj, t)
    assert len(ref) == 60 and ref.q.shape == ref.dq.shape == ref.ddq.shape == (60, 3)
    np.testing.assert_allclose(dr.forward_kinematics(robot, ref.q), ref.p, atol=1e-10)
    p, v, a = traj.evaluate(t)
    np.testing.assert_allclose(ref.p, p)
    np.testing.assert_allclose(ref.v, v)
    np.testing.assert_allclose(ref.a, a)
    h = 1e-5
    plus = R.joint_reference(robot, traj, t + h)
    minus = R.joint_reference(robot, traj, t - h)
    scale_dq = max(1.0, np.abs(ref.dq).max())
    scale_ddq = max(1.0, np.abs(ref.ddq).max())
    np.testing.assert_allclose((plus.q - minus.q) / (2 * h), ref.dq, atol=1e-6 * scale_dq)
    np.testing.assert_allclose((plus.dq - minus.dq) / (2 * h), ref.ddq, atol=1e-5 * scale_ddq)
    # second difference of q alone (independent of dq)
    h2 = 1e-4
    p2 = R.joint_reference(robot, traj, t + h2).q
    m2 = R.joint_reference(robot, traj, t - h2).q
    np.testing.assert_allclose((p2 - 2 * ref.q + m2) / h2**2, ref.ddq, atol=1e-3 * scale_ddq)


def test_reference_arrays_are_read_only(robot):
    ref = R.joint_reference(robot, T.Circle(), np.linspace(0, 1, 5))
    with pytest.raises(ValueError):
        ref.q[0, 0] = 1.0
    with pytest.raises(ValueError, match=r"JointReference.dq must have shape \(5, 3\)"):
        R.JointReference(ref.t, ref.q, ref.dq[:4], ref.ddq, ref.p, ref.v, ref.a)


def test_circle_too_large_names_first_time_and_point(robot):
    # shifted so that only the far side leaves the workspace
    traj = T.Circle(radius=0.254, center=(-0.4, 0.0, -0.762))
    t = np.linspace(0.0, 2.0, 201)
    p = traj.evaluate(t)[0]
    first = None
    for i, point in enumerate(p):
        try:
            dr.inverse_kinematics(robot, point)
        except dr.UnreachableError:
            first = i
            break
    assert first is not None and first > 0
    expected = f"t={t[first]:.6g} s (index {first}), p={np.round(p[first], 6).tolist()} m"
    with pytest.raises(dr.UnreachableError, match="workspace") as info:
        R.check_workspace(robot, traj, t)
    assert expected in str(info.value)
    with pytest.raises(dr.UnreachableError):
        R.joint_reference(robot, traj, t)
    with pytest.raises(dr.UnreachableError, match=r"at t=0 s"):
        R.check_workspace(robot, T.Circle(radius=1.0), t)


def test_joint_limits_are_checked(robot):
    narrow = robot.replace(theta_max=1.0)
    t = np.linspace(0.0, 2.0, 101)
    q = dr.inverse_kinematics(robot, T.Circle().evaluate(t)[0])
    first = int(np.flatnonzero((q > 1.0).any(axis=1))[0])
    with pytest.raises(dr.UnreachableError, match=rf"joint range .* t={t[first]:.6g} s"):
        R.joint_reference(narrow, T.Circle(), t)


def test_singularity_threshold(robot):
    t = np.linspace(0.0, 2.0, 101)
    traj = T.Circle()
    q = dr.inverse_kinematics(robot, traj.evaluate(t)[0])
    measures = dr.singularity_measures(robot, q)
    inverse = measures["inverse"]
    tol = float(np.quantile(inverse, 0.5))  # half the circle is "too close"
    first = int(np.flatnonzero(inverse < tol)[0])
    with pytest.raises(dr.SingularityError, match=rf"inverse singularity .* t={t[first]:.6g} s"):
        R.check_workspace(robot, traj, t, singularity_tol=tol)
    lowest = min(inverse.min(), measures["direct"].min())
    R.check_workspace(robot, traj, t, singularity_tol=0.99 * lowest)  # passes
    with pytest.raises(dr.SingularityError, match="a direct singularity"):
        R.check_workspace(robot, traj, t, singularity_tol=1.01 * measures["direct"].min())
    R.check_workspace(robot, traj, t)  # the default threshold passes on the thesis circle
    with pytest.raises(ValueError, match="singularity_tol"):
        R.check_workspace(robot, traj, t, singularity_tol=1.5)


def test_bad_trajectory_type(robot):
    with pytest.raises(TypeError, match="evaluate"):
        R.joint_reference(robot, object(), np.zeros(3))


@pytest.mark.parametrize("name", ["circle", "figure8", "pick-and-place", "helix"])
def test_leg_by_leg_rates_equal_the_jacobian_solves(name):
    """The compiled reference's leg-by-leg closed forms against the 3x3 systems
    ``J q̇ = ṗ`` and ``J q̈ = p̈ - J̇ q̇`` solved by LAPACK."""
    robot = dr.presets.thesis()
    traj = dr.trajectories.get(name)
    t = np.linspace(0.0, 2.0, 401)
    ref = dr.joint_reference(robot, traj, t)
    _, jac, _ = dr.kinematic_state(robot, ref.q)
    dq = np.linalg.solve(jac, ref.v[..., None])[..., 0]
    _, _, jdot = dr.kinematic_state(robot, ref.q, dq)
    ddq = np.linalg.solve(jac, (ref.a - np.einsum("nij,nj->ni", jdot, dq))[..., None])[..., 0]
    np.testing.assert_allclose(ref.dq, dq, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(ref.ddq, ddq, rtol=1e-10, atol=1e-10)
