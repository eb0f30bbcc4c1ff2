"""Elementary functions the loop calls at every stage, written out so that they inline.

libm's ``tanh`` goes through ``expm1`` for every argument and cost about a tenth of the
closed loop; :func:`tanh` here is a polynomial near zero and one ``exp`` further out,
within 2 ulp of the correctly rounded value everywhere (tests/test_elementary.py
measures it against extended precision: 1.74 ulp at most below 0.55, 1.47 above).
"""

from __future__ import annotations

import math

from ._jit import njit_kernel

#: below this |x|, tanh(x) = x to double precision (x² / 3 < 2⁻⁵³)
TANH_TINY = 1e-8
#: below this |x|, tanh(x) = x + x³ P(x²); above it 1 - 2 / (exp(2|x|) + 1)
TANH_SPLIT = 0.55
#: above this |x|, tanh(x) rounds to ±1
TANH_ONE = 22.0
# P: least-squares fit of (tanh(x) - x) / x³ in u = x² on [0, 0.55²], 4001 Chebyshev
# nodes, extended-precision data; coefficients of u⁰ … u¹⁰
_T0, _T1, _T2, _T3 = (
    -0.3333333333333402,
    0.13333333333495426,
    -0.05396825408359567,
    0.021869492295803927,
)
_T4, _T5, _T6 = -0.008863302803096395, 0.0035928501701086653, -0.0014606765495582426
_T7, _T8, _T9, _T10 = (
    0.0006104000268636765,
    -0.00029096089351998195,
    0.00016783933834380504,
    -7.267419779374525e-05,
)


@njit_kernel
def tanh(x):
    """``tanh(x)`` within 2 ulp (NaN for NaN)."""
    ax = abs(x)
    if ax < TANH_TINY:  # tanh(x) rounds to x (and keeps the sign of a zero)
        return x
    if ax < TANH_SPLIT:
        u = x * x
        p = _T10
        p = p * u + _T9
        p = p * u + _T8
        p = p * u + _T7
        p = p * u + _T6
        p = p * u + _T5
        p = p * u + _T4
        p = p * u + _T3
        p = p * u + _T2
        p = p * u + _T1
        p = p * u + _T0
        return x + x * u * p
    if ax < TANH_ONE:
        r = 1.0 - 2.0 / (math.exp(2.0 * ax) + 1.0)
    elif ax == ax:
        r = 1.0
    else:
        return x
    return r if x > 0.0 else -r
