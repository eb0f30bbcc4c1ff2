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

from .._jit import njit, njit_kernel
from ..kinematics import as_vectors

FloatArray = NDArray[np.float64]

# indices into the friction parameter vector (``Friction.params()``)
(
    F_VISCOUS,
    F_COULOMB,
    F_STATIC,
    F_STRIBECK_VELOCITY,
    F_SMOOTHING_VELOCITY,
    F_RIPPLE_AMPLITUDE,
    F_RIPPLE_ORDER,
    F_RIPPLE_PHASE,
) = range(8)
N_FRICTION_PARAMS = 8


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
        out[i] = viscous * w + (dry * math.tanh(w / v_s) if dry != 0.0 else 0.0)


@njit
def friction_batch(fparams, theta, dtheta, out):
    """:func:`friction_torque` over rows of theta, dtheta (N, 3) into out (N, 3)."""
    for n in range(theta.shape[0]):
        friction_torque(fparams, theta[n], dtheta[n], out[n])


def _check(name: str, value: object, unit: str, *, positive: bool = False) -> None:
    """Raise unless ``value`` is a finite number >= 0 (> 0 when ``positive``)."""
    ok = isinstance(value, int | float) and math.isfinite(value)
    if ok and (value <= 0 if positive else value < 0):  # type: ignore[operator]
        ok = False
    if not ok:
        rel = "> 0" if positive else ">= 0"
        raise ValueError(f"Friction.{name} must be finite and {rel} {unit}, got {value!r}")


@dataclass(frozen=True)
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

    def __post_init__(self) -> None:
        _check("viscous", self.viscous, "N m s/rad")
        _check("coulomb", self.coulomb, "N m")
        if self.static is not None:
            _check("static", self.static, "N m")
        _check("stribeck_velocity", self.stribeck_velocity, "rad/s", positive=True)
        _check("smoothing_velocity", self.smoothing_velocity, "rad/s", positive=True)
        _check("ripple_amplitude", self.ripple_amplitude, "")
        if self.ripple_amplitude >= 1.0:
            raise ValueError(
                "Friction.ripple_amplitude must be < 1 (the friction must not change sign), "
                f"got {self.ripple_amplitude!r}"
            )
        _check("ripple_order", self.ripple_order, "periods per revolution")
        if not (isinstance(self.ripple_phase, int | float) and math.isfinite(self.ripple_phase)):
            raise ValueError(
                f"Friction.ripple_phase must be finite [rad], got {self.ripple_phase!r}"
            )

    def params(self) -> FloatArray:
        """Parameter vector for :func:`friction_torque`, shape (N_FRICTION_PARAMS,)."""
        p = np.empty(N_FRICTION_PARAMS)
        p[F_VISCOUS] = self.viscous
        p[F_COULOMB] = self.coulomb
        p[F_STATIC] = self.coulomb if self.static is None else self.static
        p[F_STRIBECK_VELOCITY] = self.stribeck_velocity
        p[F_SMOOTHING_VELOCITY] = self.smoothing_velocity
        p[F_RIPPLE_AMPLITUDE] = self.ripple_amplitude
        p[F_RIPPLE_ORDER] = self.ripple_order
        p[F_RIPPLE_PHASE] = self.ripple_phase
        return p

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
