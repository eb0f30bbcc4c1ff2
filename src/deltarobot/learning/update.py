"""The learning law and the corrected reference it gives.

After trial ``j`` with the correction ``Δ_j`` and the error ``e_j`` (both (M + 1, 3) [rad]
at the control samples ``t_i = i T``), the next correction is

    Δ_{j+1} = Q[Δ_j − L e_j(· + λ T)]

with ``L`` the learning gain, ``λ`` the lead in samples (the error ``λ`` samples later,
the last sample held beyond the end) and ``Q`` a zero-phase low-pass: a Butterworth of
order :data:`Q_ORDER` at ``cutoff_hz`` run forwards and backwards (``sosfiltfilt``; its
gain is the square of the Butterworth's, −6 dB at the cut-off, and it adds no lag).

The corrected reference is ``q_d + Δ`` with ``Δ`` the quintic interpolating spline of
its samples (``scipy.interpolate.make_interp_spline``), so that its rate and
acceleration are the spline's exact derivatives.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..references import JointReference

FloatArray = NDArray[np.float64]

#: order of the Butterworth of the Q-filter (run twice: zero phase, twice the roll-off)
Q_ORDER = 4
#: degree of the spline that carries the correction between samples
SPLINE_DEGREE = 5


def q_filter(x: FloatArray, cutoff_hz: float, period: float) -> FloatArray:
    """``x`` (M + 1, 3), sampled every ``period`` [s], low-passed at ``cutoff_hz`` [Hz]
    forwards and backwards (zero phase)."""
    # imported here: scipy.signal takes about 1 s to import, which every command would pay
    from scipy.signal import butter, sosfiltfilt

    sos = butter(Q_ORDER, cutoff_hz, fs=1.0 / period, output="sos")
    return np.asarray(sosfiltfilt(sos, x, axis=0))


def shifted(e: FloatArray, lead: int) -> FloatArray:
    """``e`` (M + 1, 3) read ``lead`` samples later: ``e[i + lead]``, the last row held."""
    if lead == 0:
        return e
    return np.concatenate([e[lead:], np.repeat(e[-1:], min(lead, len(e)), axis=0)])[: len(e)]


def next_correction(
    correction: FloatArray,
    error: FloatArray,
    *,
    gain: float,
    lead: int,
    cutoff_hz: float,
    period: float,
) -> FloatArray:
    """``Q[Δ − L e(· + λ T)]`` (module docstring), (M + 1, 3) [rad]."""
    return q_filter(correction - gain * shifted(error, lead), cutoff_hz, period)


def corrected_reference(
    nominal: JointReference, t: FloatArray, correction: FloatArray
) -> JointReference:
    """``nominal`` (on any grid inside ``t``'s span) plus the spline through ``correction``
    (M + 1, 3) [rad] at ``t`` (M + 1,) [s] and its first two derivatives; the platform's
    path (``p``, ``v``, ``a``) stays the nominal one, the desired path."""
    from scipy.interpolate import make_interp_spline

    spline = make_interp_spline(t, correction, k=SPLINE_DEGREE, axis=0)
    tt = nominal.t
    return JointReference(
        t=tt,
        q=nominal.q + spline(tt),
        dq=nominal.dq + spline(tt, 1),
        ddq=nominal.ddq + spline(tt, 2),
        p=nominal.p,
        v=nominal.v,
        a=nominal.a,
    )
