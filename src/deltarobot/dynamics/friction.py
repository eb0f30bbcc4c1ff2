"""Joint friction (thesis §3.6.2, eq. 3.69-3.73).

The friction torque enters the equations of motion on the left,
``M θ̈ + C θ̇ + G + F(θ, θ̇) = τ``, with, per joint,

    F = V θ̇ + [F_c + (F_s - F_c) exp(-(θ̇/v_st)²)] (1 + a cos(n θ + φ)) tanh(θ̇/v_s):

viscous (eq. 3.69), Coulomb with a smooth sign (eq. 3.70-3.71), an optional Stribeck
peak at low speed (the thesis's static coefficient) and an optional position
ripple of order ``n`` per joint revolution (eq. 3.72, an eccentric gear). The ripple
scales the Coulomb/Stribeck part only. ``tanh`` keeps the model smooth, so an explicit
integrator can step through zero velocity; ``v_s`` sets the width of that transition.
With ``a < 1`` the friction never feeds energy in: ``F θ̇ >= 0``.

The viscous term here is in addition to the joint damping ``c_d`` that the thesis puts
in ``C`` (eq. 3.66, ``DeltaRobot.damping``); use one or the other for a viscous term.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._elementary import tanh
from .._jit import njit, njit_kernel
from .._layout import Layout
from .._validate import checked
from ..kinematics import as_vectors

FloatArray = NDArray[np.float64]

#: the friction parameter vector (``Friction.params()``); table in docs/dynamics.md
FRICTION = Layout(
    "friction parameters",
    """
    viscous            | N m s/rad | V, viscous coefficient
    coulomb            | N m       | F_c, dynamic Coulomb torque
    static             | N m       | F_s, breakaway torque (F_c when no Stribeck effect)
    stribeck_velocity  | rad/s     | v_st, Stribeck velocity
    smoothing_velocity | rad/s     | v_s in tanh(θ̇/v_s), the smooth sign
    ripple_amplitude   | –         | a, relative position ripple, in [0, 1)
    ripple_order       | –         | n, ripple periods per joint revolution
    ripple_phase       | rad       | φ, ripple phase
    """,
)
F_VISCOUS, F_COULOMB, F_STATIC = FRICTION.indices("viscous", "coulomb", "static")
F_STRIBECK_VELOCITY, F_SMOOTHING_VELOCITY = FRICTION.indices(
    "stribeck_velocity", "smoothing_velocity"
)
F_RIPPLE_AMPLITUDE, F_RIPPLE_ORDER, F_RIPPLE_PHASE = FRICTION.indices(
    "ripple_amplitude", "ripple_order", "ripple_phase"
)
N_FRICTION_PARAMS = FRICTION.size


@njit_kernel
def friction_torque(fparams, theta, dtheta, out):
    """Friction torque of the three joints at ``(θ, θ̇)`` into ``out`` (3,) [N m].

    ``fparams`` is :meth:`Friction.params` (an all-zero vector gives no friction);
    theta, dtheta : (3,) [rad], [rad/s]. No allocation.
    """
    viscous = fparams[F_VISCOUS]
    coulomb = fparams[F_COULOMB]
    stribeck = fparams[F_STATIC] - coulomb
    v_st = fparams[F_STRIBECK_VELOCITY]
    v_s = fparams[F_SMOOTHING_VELOCITY]
    ripple = fparams[F_RIPPLE_AMPLITUDE]
    order = fparams[F_RIPPLE_ORDER]
    phase = fparams[F_RIPPLE_PHASE]
    for i in range(3):
        w = dtheta[i]
        dry = coulomb
        if stribeck != 0.0:
            x = w / v_st
            dry += stribeck * math.exp(-x * x)
        if ripple != 0.0:
            dry *= 1.0 + ripple * math.cos(order * theta[i] + phase)
        out[i] = viscous * w + (dry * tanh(w / v_s) if dry != 0.0 else 0.0)


@njit
def friction_batch(fparams, theta, dtheta, out):
    """:func:`friction_torque` over rows of theta, dtheta (N, 3) into out (N, 3)."""
    for n in range(theta.shape[0]):
        friction_torque(fparams, theta[n], dtheta[n], out[n])


# ripple_amplitude < 1: the friction must not change sign
@dataclass(frozen=True)
@checked(
    """
    viscous            | >= 0         | N m s/rad
    coulomb            | >= 0         | N m
    static             | >= 0 or None | N m
    stribeck_velocity  | > 0          | rad/s
    smoothing_velocity | > 0          | rad/s
    ripple_amplitude   | in [0, 1)    | –
    ripple_order       | >= 0         | periods per revolution
    ripple_phase       | real         | rad
    """,
    store=False,
)
class Friction:
    """Joint friction, the same law at each of the three joints; all zero by default.

    Parameters
    ----------
    viscous : float
        ``V`` [N m s/rad], >= 0.
    coulomb : float
        Dynamic Coulomb torque ``F_c`` [N m], >= 0.
    static : float or None
        Breakaway torque ``F_s`` [N m], >= 0; ``None`` means ``F_s = F_c`` (no Stribeck
        effect).
    stribeck_velocity : float
        ``v_st`` [rad/s] > 0, the speed over which the torque falls from ``F_s`` to ``F_c``.
    smoothing_velocity : float
        ``v_s`` [rad/s] > 0 in ``tanh(θ̇/v_s)``, the smooth sign.
    ripple_amplitude : float
        ``a`` in [0, 1), relative position ripple of the Coulomb/Stribeck torque.
    ripple_order : float
        ``n`` >= 0, ripple periods per joint revolution.
    ripple_phase : float
        ``φ`` [rad].

    Raises
    ------
    ValueError
        A value is not finite or outside the range given above.
    """

    viscous: float = 0.0
    coulomb: float = 0.0
    static: float | None = None
    stribeck_velocity: float = 0.1
    smoothing_velocity: float = 0.01
    ripple_amplitude: float = 0.0
    ripple_order: float = 1.0
    ripple_phase: float = 0.0

    def params(self) -> FloatArray:
        """Parameter vector for :func:`friction_torque`, shape (N_FRICTION_PARAMS,)."""
        return FRICTION.vector(
            viscous=self.viscous,
            coulomb=self.coulomb,
            static=self.coulomb if self.static is None else self.static,
            stribeck_velocity=self.stribeck_velocity,
            smoothing_velocity=self.smoothing_velocity,
            ripple_amplitude=self.ripple_amplitude,
            ripple_order=self.ripple_order,
            ripple_phase=self.ripple_phase,
        )

    def torque(self, theta: ArrayLike, theta_dot: ArrayLike) -> FloatArray:
        """Friction torque ``F(θ, θ̇)`` [N m], shape (..., 3).

        Parameters
        ----------
        theta, theta_dot : array_like, shape (..., 3)
            Joint angles [rad] and rates [rad/s]; broadcast against each other.

        Raises
        ------
        ValueError
            An input is not of shape (..., 3) or not finite.
        """
        th = as_vectors(theta, "theta", "rad")
        td = as_vectors(theta_dot, "theta_dot", "rad/s")
        th, td = np.broadcast_arrays(th, td)
        flat = np.ascontiguousarray(th.reshape(-1, 3))
        flat_d = np.ascontiguousarray(td.reshape(-1, 3))
        out = np.empty_like(flat)
        friction_batch(self.params(), flat, flat_d, out)
        return out.reshape(th.shape)


def friction_params(friction: Friction | None) -> FloatArray:
    """:meth:`Friction.params` of ``friction``, or of ``Friction()`` (none) for ``None``."""
    return (Friction() if friction is None else friction).params()
