"""The analytic models against an independent Lagrangian built from positions only.

The reference below knows nothing of the kernel: it places the joints, elbows and
platform attachments from the robot's side lengths, finds the platform by Newton's
method on the three loop-closure equations (in complex arithmetic), takes every
velocity by complex-step differentiation of positions, builds the kinetic energy of
the stated idealisation body by body, gets ``M`` by polarisation of ``T``, the bias
``C θ̇`` from Christoffel symbols of a finite-differenced ``M``, and ``G`` by complex
step of the potential energy.

Idealisations: every rod (upper arm, each of the six forearm rods) is uniform with
``T = m/6 (|v1|² + v1·v2 + |v2|²)`` from its end velocities (rigid model), or, for
the forearm rods of the lumped model, two point masses m/2 at the ends; the platform
is a translating point mass; point masses at the elbows; rotor inertia at the joints.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.dynamics import LumpedModel, RigidModel

H_CS = 1e-30  # complex step
H_FD = 1e-5  # central differences of M
PHI = np.deg2rad([0.0, 120.0, -120.0])


def _rot(phi: float, v: np.ndarray) -> np.ndarray:
    c, s = math.cos(phi), math.sin(phi)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


class Reference:
    """Positions, energies and equations of motion of one robot, from scratch."""

    def __init__(self, robot: dr.DeltaRobot, rods: str) -> None:
        self.robot = robot
        self.rods = rods
        big_r = robot.f / (2.0 * math.sqrt(3.0))
        small_r = robot.e / (2.0 * math.sqrt(3.0))
        self.joints = [_rot(p, np.array([0.0, -big_r, 0.0])) for p in PHI]
        self.outward = [_rot(p, np.array([0.0, -1.0, 0.0])) for p in PHI]
        self.attach = [_rot(p, np.array([0.0, -small_r, 0.0])) for p in PHI]

    def elbows(self, theta: np.ndarray) -> list[np.ndarray]:
        rf = self.robot.rf
        down = np.array([0.0, 0.0, -1.0])
        return [
            self.joints[i] + rf * (np.cos(theta[i]) * self.outward[i] + np.sin(theta[i]) * down)
            for i in range(3)
        ]

    def platform(self, theta: np.ndarray) -> np.ndarray:
        """Platform centre: Newton on |p + a_i - e_i|² = re², works in complex numbers."""
        centres = [e - a for e, a in zip(self.elbows(theta), self.attach, strict=True)]
        mean = sum(centres) / 3.0
        p = mean + np.array([0.0, 0.0, -0.9 * self.robot.re])  # below: the platform branch
        for _ in range(60):
            d = [p - c for c in centres]
            f = np.array([np.sum(di * di) - self.robot.re**2 for di in d])
            jac = 2.0 * np.array(d)
            step = np.linalg.solve(jac, f)
            p = p - step
            if np.max(np.abs(step)) < 1e-15:
                break
        return p

    def points(self, theta: np.ndarray) -> tuple[list[np.ndarray], np.ndarray]:
        return self.elbows(theta), self.platform(theta)

    def velocities(self, theta: np.ndarray, theta_dot: np.ndarray):
        e, p = self.points(theta.astype(complex) + 1j * H_CS * theta_dot)
        return [np.imag(x) / H_CS for x in e], np.imag(p) / H_CS

    def kinetic_energy(self, theta: np.ndarray, theta_dot: np.ndarray) -> float:
        r = self.robot
        va, vb = self.velocities(theta, theta_dot)
        t = 0.5 * r.motor_inertia * float(theta_dot @ theta_dot) + 0.5 * r.m_platform * (vb @ vb)
        for v in va:
            t += r.m_arm / 6.0 * (v @ v)  # uniform arm, its joint end at rest
            t += 0.5 * r.m_elbow * (v @ v)
            if self.rods == "rigid":
                t += 2.0 * r.m_rod / 6.0 * (v @ v + v @ vb + vb @ vb)
            else:
                t += 2.0 * r.m_rod / 4.0 * (v @ v + vb @ vb)
        return float(t)

    def potential_energy(self, theta: np.ndarray):
        r = self.robot
        e, p = self.points(theta)
        z_elbows = sum(x[2] for x in e)
        return r.gravity * (
            (0.5 * r.m_arm + r.m_elbow + r.m_rod) * z_elbows  # half of each rod pair at B_i
            + (r.m_platform + 3.0 * r.m_rod) * p[2]
        )

    def mass_matrix(self, theta: np.ndarray) -> np.ndarray:
        eye = np.eye(3)
        t = [self.kinetic_energy(theta, eye[k]) for k in range(3)]
        m = np.diag([2.0 * x for x in t])
        for j in range(3):
            for k in range(j + 1, 3):
                m[j, k] = m[k, j] = self.kinetic_energy(theta, eye[j] + eye[k]) - t[j] - t[k]
        return m

    def bias(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """Σ_jk c_ijk θ̇_j θ̇_k with c_ijk = ½(∂_k M_ij + ∂_j M_ik - ∂_i M_jk)."""
        eye = np.eye(3)
        dm = np.array(
            [
                (self.mass_matrix(theta + H_FD * eye[k]) - self.mass_matrix(theta - H_FD * eye[k]))
                / (2.0 * H_FD)
                for k in range(3)
            ]
        )  # dm[k, i, j] = ∂M_ij/∂θ_k
        c = 0.5 * (
            np.einsum("kij->ijk", dm) + np.einsum("jik->ijk", dm) - np.einsum("ijk->ijk", dm)
        )
        return np.einsum("ijk,j,k->i", c, theta_dot, theta_dot)

    def gravity(self, theta: np.ndarray) -> np.ndarray:
        eye = np.eye(3)
        return np.array(
            [
                np.imag(self.potential_energy(theta.astype(complex) + 1j * H_CS * eye[k])) / H_CS
                for k in range(3)
            ]
        )


def _samples(robot: dr.DeltaRobot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Reachable poses around the home position and random joint rates."""
    rng = np.random.default_rng(seed)
    home = robot.home_position()
    span = 0.25 * robot.re
    thetas = []
    while len(thetas) < n:
        p = home + rng.uniform(-span, span, 3) * np.array([1.0, 1.0, 0.6])
        try:
            theta = dr.inverse_kinematics(robot, p)
        except dr.UnreachableError:
            continue
        if dr.singularity_measures(robot, theta)["direct"] > 0.1:
            thetas.append(theta)
    return np.array(thetas), rng.normal(0.0, 1.5, (n, 3))


@pytest.mark.parametrize("name", dr.presets.NAMES)
@pytest.mark.parametrize(("model", "rods"), [(RigidModel, "rigid"), (LumpedModel, "lumped")])
def test_model_matches_independent_lagrangian(name, model, rods):
    robot = dr.presets.get(name).replace(damping=0.0, m_elbow=0.013)
    ref = Reference(robot, rods)
    mdl = model(robot)
    thetas, rates = _samples(robot, 6, seed=sum(map(ord, name)))
    for theta, rate in zip(thetas, rates, strict=True):
        # the reference's own forward kinematics agrees with the package's
        np.testing.assert_allclose(
            ref.platform(theta), dr.forward_kinematics(robot, theta), atol=1e-12
        )
        m, c, g = mdl.terms(theta, rate)
        m_ref = ref.mass_matrix(theta)
        np.testing.assert_allclose(m, m_ref, rtol=1e-10, atol=1e-12 * np.abs(m_ref).max())
        h_ref = ref.bias(theta, rate)
        np.testing.assert_allclose(c @ rate, h_ref, rtol=0, atol=1e-8 * np.abs(h_ref).max())
        g_ref = ref.gravity(theta)
        np.testing.assert_allclose(g, g_ref, rtol=1e-10, atol=1e-12 * np.abs(g_ref).max())


def test_reference_detects_a_wrong_coefficient():
    """The comparison is sharp enough to see a 1 % change in one rod coefficient."""
    robot = dr.presets.thesis()
    ref = Reference(robot, "rigid")
    mdl = RigidModel(robot)
    mdl.params = mdl.params.copy()
    mdl.params[2] *= 1.01  # P_K_AB
    theta, rate = (a[0] for a in _samples(robot, 1, seed=3))
    m, c, _ = mdl.terms(theta, rate)
    assert np.abs(m - ref.mass_matrix(theta)).max() > 1e-6 * np.abs(m).max()
    assert np.abs(c @ rate - ref.bias(theta, rate)).max() > 1e-5 * np.abs(c @ rate).max()


def test_gravity_holds_a_horizontal_arm_with_a_negative_torque():
    robot = dr.presets.thesis()
    theta = np.zeros(3)  # horizontal arms: gravity pulls them down (θ > 0)
    for model in (LumpedModel(robot), RigidModel(robot)):
        g = model.gravity(theta)
        assert np.all(g < 0)
        np.testing.assert_allclose(g, g[0])  # symmetric pose
