"""Scalar building blocks of the compiled control laws: switching functions, signed
powers, ``M0 a + C0 v + G0`` and a 3 × 3 solve. They allocate nothing."""

from __future__ import annotations

import math

from .._elementary import tanh
from .._jit import njit_kernel

# switching functions
SW_SIGN = 0
SW_SATURATION = 1
SW_TANH = 2
SW_ARCTAN = 3


@njit_kernel
def switch(code, param, x):
    """The switching function ``code`` (``SW_*``) with parameter ``param`` at ``x``."""
    if code == SW_TANH:
        return tanh(x / param)
    if code == SW_ARCTAN:
        return math.atan(param * x)
    if code == SW_SATURATION:
        y = x / param
        if y > 1.0:
            return 1.0
        if y < -1.0:
            return -1.0
        return y
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit_kernel
def sig(x, p):
    """``|x|^p sign(x)`` (thesis eq. 4.10); 0 at ``x = 0`` for ``p > 0``."""
    if x > 0.0:
        return x**p
    if x < 0.0:
        return -((-x) ** p)
    return 0.0


@njit_kernel
def apow(x, p):
    """``|x|^p`` for ``p > 0``, exactly 0 at ``x = 0``."""
    ax = abs(x)
    if ax == 0.0:
        return 0.0
    return ax**p


@njit_kernel
def apply_model(m0, c0, g0, a0, a1, a2, v0, v1, v2, tau_out):
    """``τ = M0 a + C0 v + G0`` for scalar vectors ``a``, ``v``."""
    for i in range(3):
        tau_out[i] = (
            m0[i, 0] * a0
            + m0[i, 1] * a1
            + m0[i, 2] * a2
            + c0[i, 0] * v0
            + c0[i, 1] * v1
            + c0[i, 2] * v2
            + g0[i]
        )


@njit_kernel
def solve3(m, r0, r1, r2):
    """``m⁻¹ r`` for a (3, 3) ``m`` by cofactors: ``(ok, x0, x1, x2)``, ``ok`` False (and
    zeros) unless ``m`` has a positive determinant (a mass matrix)."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    if not det > 0.0:
        return False, 0.0, 0.0, 0.0
    c11 = m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]
    c12 = m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]
    c22 = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    c10 = m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]
    c20 = m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]
    c21 = m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]
    return (
        True,
        (c00 * r0 + c10 * r1 + c20 * r2) / det,
        (c01 * r0 + c11 * r1 + c21 * r2) / det,
        (c02 * r0 + c12 * r1 + c22 * r2) / det,
    )


@njit_kernel
def solve_spd(m, rhs, out):
    """``out = m⁻¹ rhs`` for a (3, 3) ``m`` (:func:`solve3`); False unless ``m`` has a
    positive determinant (``out`` then untouched)."""
    ok, x0, x1, x2 = solve3(m, rhs[0], rhs[1], rhs[2])
    if ok:
        out[0] = x0
        out[1] = x1
        out[2] = x2
    return ok


@njit_kernel
def saturate(tau, tlim):
    """Clip the three torques ``tau`` to ``±tlim`` in place."""
    for i in range(3):
        if tau[i] > tlim:
            tau[i] = tlim
        elif tau[i] < -tlim:
            tau[i] = -tlim
