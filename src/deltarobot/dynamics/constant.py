"""The thesis's appendix-D practice: the lumped model frozen at one pose."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..kinematics import as_vectors
from ..robot import DeltaRobot
from .base import AnalyticModel, FloatArray, broadcast_states
from .friction import Friction
from .lumped import lumped_coefficients


class ConstantLumpedModel(AnalyticModel):
    """:class:`~deltarobot.dynamics.LumpedModel`'s ``M``, ``C`` and ``G`` evaluated once,
    at ``(θ0, θ̇0)``, and used unchanged at every state.

    Appendix D of the thesis computes ``M``, ``C`` (from one sample of θ̇ and θ̈) and ``G``
    at a single pose and feeds those constants to the controller. The bias is then
    ``C0 θ̇`` for every θ̇, with ``C0`` the matrix at ``θ̇0`` (damping included).

    Parameters
    ----------
    robot : DeltaRobot
    theta0 : array_like, shape (3,)
        Pose at which the model is frozen [rad].
    theta_dot0 : array_like, shape (3,), optional
        Joint rates at which ``C`` is frozen [rad/s]; zero by default (then ``C0`` is the
        damping alone).
    friction : Friction or None
        Joint friction, evaluated at the actual state (it is not frozen).

    Attributes
    ----------
    m0, c0 : ndarray, shape (3, 3)
        Frozen ``M`` [kg m²] and ``C`` [N m s/rad].
    g0 : ndarray, shape (3,)
        Frozen ``G`` [N m].

    Raises
    ------
    ValueError, UnreachableError, SingularityError
        ``theta0``/``theta_dot0`` are not finite 3-vectors, or ``theta0`` is not a pose
        the robot can take.

    Notes
    -----
    ``params`` holds the lumped coefficients the constants came from; the compiled
    kernel ``model_terms`` would recompute the configuration-dependent terms from them,
    so a compiled loop must use ``m0``, ``c0``, ``g0`` for this model.
    """

    def __init__(
        self,
        robot: DeltaRobot,
        theta0: ArrayLike,
        theta_dot0: ArrayLike | None = None,
        friction: Friction | None = None,
    ) -> None:
        super().__init__(robot, friction)
        th0 = as_vectors(theta0, "theta0", "rad")
        td0 = np.zeros(3) if theta_dot0 is None else as_vectors(theta_dot0, "theta_dot0", "rad/s")
        if th0.shape != (3,) or td0.shape != (3,):
            raise ValueError(
                f"theta0 and theta_dot0 must have shape (3,), got {th0.shape} and {td0.shape}"
            )
        self.theta0 = th0.copy()
        self.theta_dot0 = td0.copy()
        self.m0, self.c0, self.g0 = super().terms(th0, td0)
        for a in (self.theta0, self.theta_dot0, self.m0, self.c0, self.g0):
            a.flags.writeable = False

    @staticmethod
    def _coefficients(robot: DeltaRobot) -> FloatArray:
        return lumped_coefficients(robot)

    def terms(
        self, theta: ArrayLike, theta_dot: ArrayLike | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The frozen ``(M0, C0, G0)`` broadcast to the batch shape of ``theta``.

        Raises
        ------
        ValueError
            ``theta`` or ``theta_dot`` is not a finite array of shape (..., 3).
        """
        th, _ = broadcast_states(theta, theta_dot)
        lead = th.shape[:-1]
        return (
            np.broadcast_to(self.m0, (*lead, 3, 3)).copy(),
            np.broadcast_to(self.c0, (*lead, 3, 3)).copy(),
            np.broadcast_to(self.g0, (*lead, 3)).copy(),
        )

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.robot.name!r}, theta0={self.theta0.tolist()})"
