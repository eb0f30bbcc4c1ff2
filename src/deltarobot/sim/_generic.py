"""The generic (slower) path: the same algorithm as the compiled loop, in Python.

It runs any object that satisfies :class:`deltarobot.control.Controller`, such as a
controller a user wrote in plain Python. The plant and the controller's model still
use the compiled kernels (each called from Python, a few µs per call); the
controller is called with ``(t, q, dq, ref, z, (M0, C0, G0))``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._kinematics_kernels import N_WORK
from ..control import ReferenceSample
from ..dynamics._kernels import P_K_BB, P_MG_PLATFORM, model_terms
from ..dynamics.friction import friction_torque
from ..errors import ScenarioError
from ..scenarios import ControlMode, Scenario
from . import _compiled as C

if TYPE_CHECKING:
    from .simulator import LoopInputs

FloatArray = NDArray[np.float64]


class _Model:
    """Kernel terms for one coefficient vector, with its own scratch."""

    def __init__(self, geom: FloatArray, params: FloatArray) -> None:
        self.geom = geom
        self.params = params.copy()
        self.base = params.copy()
        self.kin = np.empty((N_WORK, 3, 3))
        self.p = np.empty(3)
        self.jac = np.empty((3, 3))
        self.jdot = np.empty((3, 3))

    def terms(
        self, q: FloatArray, dq: FloatArray
    ) -> tuple[int, FloatArray, FloatArray, FloatArray]:
        m = np.empty((3, 3))
        c = np.empty((3, 3))
        g = np.empty(3)
        st = model_terms(
            self.geom,
            self.params,
            q,
            dq,
            self.kin,
            self.p,
            self.jac,
            self.jdot,
            m,
            c,
            g,
            C.SING_TOL,
        )
        return int(st), m, c, g


def run_generic(scenario: Scenario, inputs: LoopInputs) -> tuple[FloatArray, ...]:
    """Simulate with a Python controller; returns ``(x, tau, s, p)`` as the compiled loop.

    Raises
    ------
    SimulationDivergedError
        As the compiled path.
    """
    from .simulator import diverged

    ctrl = scenario.controller
    if scenario.sensor.active:
        raise ScenarioError(
            "the generic (Python-controller) path does not model the [sensor] chain; run a "
            "built-in controller or remove the [sensor] settings"
        )
    sliding = getattr(ctrl, "sliding_variable", None)
    nz = int(ctrl.n_states)
    n = scenario.n_steps
    h = scenario.dt
    ref = inputs.reference
    plant = _Model(inputs.geom, inputs.plant_params)
    model = _Model(inputs.geom, inputs.model_params)
    fixed = (inputs.fixed[0], inputs.fixed[1], inputs.fixed[2, 0])
    td = np.empty(3)
    fr = np.empty(3)
    fric = inputs.run[C.R_FRICTION :]
    s_now = np.zeros(3)  # sliding variable of the last control evaluation at a step
    tlim = scenario.torque_limit

    def control(
        t: float, q: FloatArray, dq: FloatArray, i: int, z: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        if inputs.frozen:
            terms = fixed
        else:
            st, m0, c0, g0 = model.terms(q, dq)
            if st:
                raise _Stop(st)
            terms = (m0, c0, g0)
        sample = ReferenceSample(ref.q[i], ref.dq[i], ref.ddq[i])
        tau = np.clip(np.asarray(ctrl.output(t, q, dq, sample, z, terms), dtype=float), -tlim, tlim)
        zdot = np.asarray(ctrl.state_derivative(t, q, dq, sample, z, terms), dtype=float)
        s_now[:] = q - ref.q[i] if sliding is None else sliding(t, q, dq, sample, z, terms)
        return tau, zdot

    def derivative(
        t: float, x: FloatArray, i: int, tau: FloatArray | None
    ) -> tuple[FloatArray, FloatArray]:
        q, dq, z = x[0:3], x[3:6], x[6:]
        if tau is None:
            tau, zdot = control(t, q, dq, i, z)
        else:
            zdot = np.zeros(nz)
        extra = C.payload_mass(inputs.run, t)
        plant.params[P_K_BB] = plant.base[P_K_BB] + extra
        plant.params[P_MG_PLATFORM] = plant.base[P_MG_PLATFORM] + extra
        st, m, c, g = plant.terms(q, dq)
        if st:
            raise _Stop(st)
        C.disturbance(inputs.dist, t, td)
        friction_torque(fric, q, dq, fr)
        ddq = np.linalg.solve(m, tau + td - fr - c @ dq - g)
        return np.concatenate([dq, ddq, zdot]), tau

    out_x = np.zeros((n + 1, 6 + nz))
    out_tau = np.zeros((n + 1, 3))
    out_s = np.zeros((n + 1, 3))
    out_p = np.zeros((n + 1, 3))
    x = inputs.x0.copy()
    out_x[0] = x
    continuous = scenario.mode is ControlMode.CONTINUOUS
    ratio = scenario.control_ratio
    held: FloatArray | None = None
    k = 0
    try:
        for k in range(n + 1):
            t = k * h
            if not continuous and k % ratio == 0:
                held, zdot = control(t, x[0:3], x[3:6], 2 * k, x[6:])
                x[6:] += ratio * h * zdot
            k1, tau = derivative(t, x, 2 * k, held)
            out_tau[k] = tau
            out_p[k] = plant.p
            out_s[k] = s_now
            if k == n:
                break
            k2, _ = derivative(t + h / 2, x + h / 2 * k1, 2 * k + 1, held)
            k3, _ = derivative(t + h / 2, x + h / 2 * k2, 2 * k + 1, held)
            k4, _ = derivative(t + h, x + h * k3, 2 * k + 2, held)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            if not C._finite(x):
                raise _Stop(C.DIVERGED, k + 1)
            out_x[k + 1] = x
    except _Stop as stop:
        raise diverged(
            scenario, stop.status, stop.step if stop.step is not None else k, x
        ) from None
    return out_x, out_tau, out_s, out_p


class _Stop(Exception):
    def __init__(self, status: int, step: int | None = None) -> None:
        self.status = status
        self.step = step
