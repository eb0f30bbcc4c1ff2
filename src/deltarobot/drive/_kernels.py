"""Compiled kernels of the drive chain: gear torque, motor, current loop, encoder.

Per joint, on the link side (the motor angle divided by the ratio ``N``): the motor
angle ``q_m`` and rate ``ω`` (``θ_motor = N q_m``), the winding current ``i``. See
docs/drive.md for the equations; the parameter vector is :data:`DRIVE`.
"""

from __future__ import annotations

import math

import numpy as np

from .._jit import njit, njit_kernel
from .._layout import Layout

#: the drive parameter vector (``Drive.params()``); table in docs/drive.md
DRIVE = Layout(
    "drive parameters",
    """
    active               | –         | 1: the drive chain is in the loop, 0: ideal torque mode
    ratio                | –         | N = motor angle / link angle
    efficiency           | –         | η, gear efficiency when the motor drives the link
    backdrive_efficiency | –         | η_b, gear efficiency when the link drives the motor
    backlash             | rad       | total play of the gear, link side
    stiffness            | N m/rad   | torsional stiffness of the gear, link side
    gear_damping         | N m s/rad | damping of the gear's deflection, link side
    resistance           | Ω         | R, winding resistance
    inductance           | H         | L, winding inductance
    torque_constant      | N m/A     | k_t, motor side
    back_emf_constant    | V s/rad   | k_e, motor side
    rotor_inertia        | kg m²     | J_m, rotor (and gear input), motor side
    motor_viscous        | N m s/rad | viscous friction of the motor, motor side
    motor_coulomb        | N m       | Coulomb friction of the motor, motor side
    voltage              | V         | bus voltage: abs(u) <= voltage
    peak_current         | A         | abs(i_cmd) <= peak_current
    continuous_current   | A         | thermal rating, compared with the RMS current
    current_bandwidth    | Hz        | bandwidth of the closed current loop (first order)
    encoder_counts       | –         | encoder counts per motor revolution (0: exact angle and rate)
    velocity_filter      | Hz        | cut-off of the rate estimate's low-pass (0: none)
    notch_frequency      | Hz        | centre of the notch filter on the torque command (0: none)
    notch_damping        | –         | ζ of the notch's poles: its width
    """,
)
(D_ACTIVE, D_RATIO, D_EFFICIENCY, D_BACKDRIVE, D_BACKLASH, D_STIFFNESS, D_GEAR_DAMPING,
 D_RESISTANCE, D_INDUCTANCE, D_KT, D_KE, D_ROTOR_INERTIA, D_MOTOR_VISCOUS, D_MOTOR_COULOMB,
 D_VOLTAGE, D_PEAK_CURRENT, D_CONTINUOUS_CURRENT, D_BANDWIDTH, D_ENCODER_COUNTS,
 D_VELOCITY_FILTER, D_NOTCH_FREQUENCY, D_NOTCH_DAMPING) = DRIVE.indices(*DRIVE.names)  # fmt: skip
N_DRIVE = DRIVE.size

#: link-side rate [rad/s] below which the motor's Coulomb friction is smoothed (tanh)
COULOMB_SMOOTHING = 0.05


@njit_kernel
def gear_torque(d, q, dq, qm, wm):
    """Torque [N m] the gear applies to the link: ``k · dz(q_m - q) + c · (ω - q̇)`` in
    contact, 0 inside the play (``dz`` the dead zone of half-width backlash / 2)."""
    half = 0.5 * d[D_BACKLASH]
    deflection = qm - q
    if deflection > half:
        wound = deflection - half
    elif deflection < -half:
        wound = deflection + half
    else:
        return 0.0
    return d[D_STIFFNESS] * wound + d[D_GEAR_DAMPING] * (wm - dq)


@njit_kernel
def motor_acceleration(d, current, wm, tau_gear):
    """``dω/dt`` [rad/s²] of the motor (link side) with winding ``current`` [A], under the
    gear's reaction ``tau_gear`` [N m] (through the efficiency that the direction of
    power flow selects) and the motor's own friction."""
    n = d[D_RATIO]
    if tau_gear * wm >= 0.0:  # the motor drives the link: the gear takes more
        mesh = tau_gear / d[D_EFFICIENCY]
    else:  # the link drives the motor back
        mesh = tau_gear * d[D_BACKDRIVE]
    friction = n * n * d[D_MOTOR_VISCOUS] * wm + n * d[D_MOTOR_COULOMB] * math.tanh(
        wm / COULOMB_SMOOTHING
    )
    return (n * d[D_KT] * current - mesh - friction) / (n * n * d[D_ROTOR_INERTIA])


@njit_kernel
def current_command(d, tau_cmd):
    """The current [A] a link torque command [N m] asks for, within ±peak_current."""
    i_cmd = tau_cmd / (d[D_RATIO] * d[D_KT])
    peak = d[D_PEAK_CURRENT]
    return min(max(i_cmd, -peak), peak)


@njit_kernel
def voltage_needed(d, current, di_dt, wm):
    """Winding voltage [V] for ``di/dt`` at motor speed ``N ω``: ``R i + L di/dt + k_e N ω``."""
    return d[D_RESISTANCE] * current + d[D_INDUCTANCE] * di_dt + d[D_KE] * d[D_RATIO] * wm


@njit_kernel
def current_segment(d, current, i_cmd, wm):
    """The current over a substep that starts at ``current`` [A] under the held command
    ``i_cmd`` at the motor speed ``wm`` (link side): ``i(t) = a + (current - a) e^{-λ t}``.

    The closed current loop (first order, ``λ = 2π f_c``, ``a = i_cmd``) where the bus can
    supply the voltage it needs at the start; else the winding at ``u = ±voltage``, an
    R-L circuit (``λ = R / L``, ``a = (u - k_e N ω) / R``). Returns ``(a, λ, u)`` with
    ``u`` NaN in the first case (the voltage then follows the motion).
    """
    wc = 2.0 * math.pi * d[D_BANDWIDTH]
    u = voltage_needed(d, current, wc * (i_cmd - current), wm)
    vmax = d[D_VOLTAGE]
    if abs(u) <= vmax:
        return i_cmd, wc, math.nan
    u = vmax if u > 0.0 else -vmax
    return (u - d[D_KE] * d[D_RATIO] * wm) / d[D_RESISTANCE], d[D_RESISTANCE] / d[D_INDUCTANCE], u


#: fields of a current trajectory over one step (:func:`current_pieces`)
P_A1, P_LAM1, P_U1, P_T1, P_I1, P_A2, P_LAM2, P_U2 = 0, 1, 2, 3, 4, 5, 6, 7
N_PIECE = 8


@njit_kernel
def _loop_current_at_voltage(d, i_cmd, wm, u):
    """The current at which the closed loop needs exactly the voltage ``u``."""
    wc = 2.0 * math.pi * d[D_BANDWIDTH]
    r, ell = d[D_RESISTANCE], d[D_INDUCTANCE]
    return (u - d[D_KE] * d[D_RATIO] * wm - ell * wc * i_cmd) / (r - ell * wc)


@njit_kernel
def _reached(i0, a, target):
    """Whether ``i(t) = a + (i0 - a) e^{-λt}`` passes ``target`` (strictly after t = 0)."""
    return (target - a) * (i0 - a) > 0.0 and abs(target - a) < abs(i0 - a)


@njit_kernel
def current_pieces(d, current, i_cmd, wm, h, out):
    """The current over ``[0, h]`` as at most two pieces of :func:`current_segment`'s
    form, into ``out`` (N_PIECE,): piece 1 (``a1, λ1, u1``) from ``current`` until ``t1``
    (``= h`` when the bus's limit is neither met nor left), then piece 2 (``a2, λ2, u2``)
    from ``i1``: the loop saturates on its way to the command, or the R-L circuit at
    ±voltage reaches the current at which the loop can take over again. Exact for a held
    command and motor speed (the needed voltage is linear in the current along either
    piece, so there is at most one switch)."""
    a1, lam1, u1 = current_segment(d, current, i_cmd, wm)
    vmax = d[D_VOLTAGE]
    t1 = h
    a2, lam2, u2 = a1, lam1, u1
    switch = math.nan
    if math.isnan(u1):  # the closed loop: may the bus run short on the way?
        for u in (vmax, -vmax):
            target = _loop_current_at_voltage(d, i_cmd, wm, u)
            if _reached(current, a1, target):
                switch, u2 = target, u
    else:  # the R-L circuit at the bus voltage until the loop can follow again
        target = _loop_current_at_voltage(d, i_cmd, wm, u1)
        if _reached(current, a1, target):
            switch, u2 = target, math.nan
    if not math.isnan(switch):
        t_switch = -math.log((switch - a1) / (current - a1)) / lam1
        if t_switch < h:
            t1 = t_switch
            if math.isnan(u2):
                a2, lam2 = i_cmd, 2.0 * math.pi * d[D_BANDWIDTH]
            else:
                a2 = (u2 - d[D_KE] * d[D_RATIO] * wm) / d[D_RESISTANCE]
                lam2 = d[D_RESISTANCE] / d[D_INDUCTANCE]
        else:
            u2 = u1
    out[P_A1], out[P_LAM1], out[P_U1], out[P_T1] = a1, lam1, u1, t1
    out[P_I1] = a1 + (current - a1) * math.exp(-lam1 * t1)
    out[P_A2], out[P_LAM2], out[P_U2] = a2, lam2, u2


@njit_kernel
def piece_current(pieces, current, t):
    """The current ``t`` into the step of :func:`current_pieces` that started at ``current``."""
    if t <= pieces[P_T1]:
        a = pieces[P_A1]
        return a + (current - a) * math.exp(-pieces[P_LAM1] * t)
    a = pieces[P_A2]
    return a + (pieces[P_I1] - a) * math.exp(-pieces[P_LAM2] * (t - pieces[P_T1]))


@njit_kernel
def start_voltage(d, pieces, current, i_cmd, wm):
    """The winding voltage [V] at the start of a step of :func:`current_pieces`: the bus
    voltage where it limits the loop, else what the loop needs."""
    u = pieces[P_U1]
    if math.isnan(u):
        u = voltage_needed(d, current, pieces[P_LAM1] * (pieces[P_A1] - current), wm)
    return u


@njit
def current_step(d, current, i_cmd, wm, h):
    """The current after ``h`` [s] of the current loop at a held command and motor speed,
    exactly (:func:`current_pieces`). Returns ``(current, di/dt at the start, u at the
    start)``."""
    pieces = np.empty(N_PIECE)
    current_pieces(d, current, i_cmd, wm, h, pieces)
    di_dt = pieces[P_LAM1] * (pieces[P_A1] - current)
    return piece_current(pieces, current, h), di_dt, start_voltage(d, pieces, current, i_cmd, wm)


@njit_kernel
def segment_integrals(a, lam, i0, h):
    """``(∫ i dt, ∫ t i dt, ∫ i² dt)`` over ``[0, h]`` of ``i(t) = a + (i0 - a) e^{-λ t}``."""
    b = i0 - a
    e = math.exp(-lam * h)
    one = (1.0 - e) / lam
    integral = a * h + b * one
    moment = 0.5 * a * h * h + b * (one / lam - h * e / lam)
    squares = a * a * h + 2.0 * a * b * one + b * b * (1.0 - e * e) / (2.0 * lam)
    return integral, moment, squares


@njit_kernel
def notch_coefficients(f0, zeta, period):
    """The digital notch ``(b0, b1, b2, a1, a2)`` (``a0 = 1``) of the analog
    ``(s² + ω²) / (s² + 2ζω s + ω²)``, ``ω = 2π f0``, by the bilinear transform prewarped
    at ``f0`` for the sample ``period``: zero gain at ``f0``, unit gain at 0 Hz."""
    w = 2.0 * math.pi * f0
    k = w / math.tan(0.5 * w * period)
    a0 = k * k + 2.0 * zeta * w * k + w * w
    b0 = (k * k + w * w) / a0
    b1 = 2.0 * (w * w - k * k) / a0
    return b0, b1, b0, b1, (k * k - 2.0 * zeta * w * k + w * w) / a0


@njit_kernel
def notch_step(d, period, state, u):
    """One sample of the torque command's notch filter (transposed direct form II):
    ``state = [s1, s2, started]`` of one joint, updated; returns the filtered ``u``. The
    first sample starts the filter at rest on ``u`` (its output is ``u``)."""
    b0, b1, b2, a1, a2 = notch_coefficients(d[D_NOTCH_FREQUENCY], d[D_NOTCH_DAMPING], period)
    if state[2] == 0.0:
        state[1] = (b2 - a2) * u
        state[0] = (b1 - a1) * u + state[1]
        state[2] = 1.0
    y = b0 * u + state[0]
    state[0] = b1 * u - a1 * y + state[1]
    state[1] = b2 * u - a2 * y
    return y
