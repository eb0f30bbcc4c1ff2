"""The analytic-model interface and its shared implementation.

``M(θ) θ̈ + C(θ, θ̇) θ̇ + G(θ) + F(θ, θ̇) = τ`` with SI units; ``C`` includes the viscous
joint damping (thesis eq. 3.66), ``G`` is the torque that holds the robot still and
``F`` the optional joint friction (:class:`~deltarobot.dynamics.friction.Friction`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..kinematics import DIRECT_SINGULARITY_TOL, _raise_for_status, as_vectors
from ..robot import DeltaRobot
from . import _kernels as K
from .friction import Friction, friction_params

FloatArray = NDArray[np.float64]


def model_coefficients(robot: DeltaRobot, *, k_aa: float, k_ab: float, k_bb: float) -> FloatArray:
    """The kernel's coefficient vector (layout :data:`~deltarobot.dynamics._kernels.MODEL`)
    with the kinetic-energy weights of one model and what every model shares: the joint
    inertia ``motor_inertia + (m_arm/3 + m_elbow) rf²``, gravity (half the arm, one rod
    and the elbow mass at each elbow; the moving mass at the platform) and damping."""
    return K.MODEL.vector(
        i_joint=robot.motor_inertia + (robot.m_arm / 3.0 + robot.m_elbow) * robot.rf**2,
        k_aa=k_aa,
        k_ab=k_ab,
        k_bb=k_bb,
        mg_elbow=0.5 * robot.m_arm + robot.m_rod + robot.m_elbow,
        mg_platform=robot.moving_mass,
        damping=robot.damping,
        g=robot.gravity,
    )


def broadcast_states(
    theta: ArrayLike, theta_dot: ArrayLike | None
) -> tuple[NDArray[Any], NDArray[Any]]:
    """``θ`` [rad] and ``θ̇`` [rad/s] (zero when ``None``) checked and broadcast, (..., 3)."""
    th = as_vectors(theta, "theta", "rad")
    td = np.zeros_like(th) if theta_dot is None else as_vectors(theta_dot, "theta_dot", "rad/s")
    th, td = np.broadcast_arrays(th, td)
    return th, td


class AnalyticModel:
    """Shared implementation of the model interface over the compiled kernel.

    Subclasses set the coefficient vector through :meth:`_coefficients`. Every method
    accepts a single configuration, shape (3,), or a batch, shape (..., 3).

    Parameters
    ----------
    robot : DeltaRobot
    friction : Friction or None
        Joint friction included in :meth:`inverse_dynamics` and
        :meth:`forward_dynamics`; ``None`` (default) for none.

    Attributes
    ----------
    params : ndarray, shape (N_PARAMS,)
        Coefficients for :func:`~deltarobot.dynamics._kernels.model_terms`.
    friction_params : ndarray
        :meth:`Friction.params` for the friction kernels (zero friction when ``None``).
    """

    def __init__(self, robot: DeltaRobot, friction: Friction | None = None) -> None:
        if friction is not None and not isinstance(friction, Friction):
            raise ValueError(f"friction must be a Friction or None, got {friction!r}")
        self.robot = robot
        self.friction = friction
        self.params = self._coefficients(robot)
        self.friction_params = friction_params(friction)

    @staticmethod
    def _coefficients(robot: DeltaRobot) -> FloatArray:
        raise NotImplementedError

    def __repr__(self) -> str:
        extra = "" if self.friction is None else f", friction={self.friction!r}"
        return f"{type(self).__name__}({self.robot.name!r}{extra})"

    def terms(
        self, theta: ArrayLike, theta_dot: ArrayLike | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(M, C, G)`` at ``(θ, θ̇)``: shapes (..., 3, 3), (..., 3, 3), (..., 3).

        Raises
        ------
        ValueError, UnreachableError, SingularityError
            Bad input, a pose the forearms cannot close, or a direct singularity.
        """
        th, td = broadcast_states(theta, theta_dot)
        flat = np.ascontiguousarray(th.reshape(-1, 3))
        flat_d = np.ascontiguousarray(td.reshape(-1, 3))
        n = flat.shape[0]
        m = np.empty((n, 3, 3))
        c = np.empty((n, 3, 3))
        g = np.empty((n, 3))
        status = np.empty(n, dtype=np.int64)
        K.terms_batch(
            self.robot.geometry(),
            self.params,
            flat,
            flat_d,
            m,
            c,
            g,
            status,
            DIRECT_SINGULARITY_TOL,
        )
        _raise_for_status(status, flat, th.shape, "theta", self.robot)
        lead = th.shape[:-1]
        return m.reshape(*lead, 3, 3), c.reshape(*lead, 3, 3), g.reshape(*lead, 3)

    def mass_matrix(self, theta: ArrayLike) -> FloatArray:
        """Joint-space inertia ``M(θ)`` [kg m²], shape (..., 3, 3), symmetric positive definite."""
        return self.terms(theta)[0]

    def coriolis(self, theta: ArrayLike, theta_dot: ArrayLike) -> FloatArray:
        """``C(θ, θ̇)`` [N m s/rad], (..., 3, 3): the bias torque is ``C @ θ̇`` (damping included)."""
        return self.terms(theta, theta_dot)[1]

    def gravity(self, theta: ArrayLike) -> FloatArray:
        """Holding torque against gravity ``G(θ)`` [N m], shape (..., 3)."""
        return self.terms(theta)[2]

    def friction_torque(self, theta: ArrayLike, theta_dot: ArrayLike) -> FloatArray:
        """Joint friction ``F(θ, θ̇)`` [N m], shape (..., 3); zero without friction."""
        if self.friction is None:
            return np.zeros(broadcast_states(theta, theta_dot)[0].shape)
        return self.friction.torque(theta, theta_dot)

    def _dynamics_terms(
        self, theta: ArrayLike, theta_dot: ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(M, C θ̇, G, F)`` at ``(θ, θ̇)``, what both dynamics directions combine."""
        m, c, g = self.terms(theta, theta_dot)
        qd = as_vectors(theta_dot, "theta_dot", "rad/s")
        return m, np.einsum("...ij,...j->...i", c, qd), g, self.friction_torque(theta, qd)

    def inverse_dynamics(
        self, theta: ArrayLike, theta_dot: ArrayLike, theta_ddot: ArrayLike
    ) -> FloatArray:
        """Joint torques ``τ = M θ̈ + C θ̇ + G + F`` [N m], shape (..., 3).

        ``theta`` [rad], ``theta_dot`` [rad/s] and ``theta_ddot`` [rad/s²] are each of
        shape (3,) or (..., 3).

        Raises
        ------
        ValueError, UnreachableError, SingularityError
            As :meth:`terms`, or ``theta_ddot`` is not a finite (..., 3) array.
        """
        m, cqd, g, f = self._dynamics_terms(theta, theta_dot)
        qdd = as_vectors(theta_ddot, "theta_ddot", "rad/s^2")
        return np.einsum("...ij,...j->...i", m, qdd) + cqd + g + f

    def forward_dynamics(
        self, theta: ArrayLike, theta_dot: ArrayLike, tau: ArrayLike
    ) -> FloatArray:
        """Joint accelerations ``θ̈ = M⁻¹ (τ - C θ̇ - G - F)`` [rad/s²], shape (..., 3).

        The state ``(theta [rad], theta_dot [rad/s])`` under the joint torques ``tau`` [N m].

        Raises
        ------
        ValueError, UnreachableError, SingularityError
            As :meth:`terms`, or ``tau`` is not a finite array of shape (..., 3).
        """
        m, cqd, g, f = self._dynamics_terms(theta, theta_dot)
        t = as_vectors(tau, "tau", "N m")
        rhs: Any = t - cqd - g - f  # (solve is typed floating[Any])
        return np.linalg.solve(m, rhs[..., None])[..., 0]
