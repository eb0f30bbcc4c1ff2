"""The generic (slower) path: the compiled loop's algorithm driven from Python.

It runs any object that satisfies :class:`deltarobot.control.Controller`, such as a
controller a user wrote in plain Python. The measurement chain, the plant and the
controller's model are the compiled loop's kernels on the same
:class:`~deltarobot.sim.records.LoopSpec` (each called from Python, a few µs per
call); the controller is called with ``(t, q, dq, ref, z, (M0, C0, G0))``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._kinematics_kernels import kinematic_state
from ..control import Controller, ReferenceSample
from ..dynamics._kernels import model_terms
from ..errors import ScenarioError
from . import _stages as C
from ._drive_loop import drive_advance, drive_command, drive_measure, new_drive_state
from .records import DIVERGED, LoopSpec, Outputs, has_drive, new_scratch

FloatArray = NDArray[np.float64]


class LoopStopped(Exception):
    """The loop stopped with a kinematics or divergence ``status`` at ``step``."""

    def __init__(self, status: int, step: int) -> None:
        super().__init__(status, step)
        self.status = status
        self.step = step


def _returned(ctrl: Controller, method: str, value: object, size: int, unit: str) -> FloatArray:
    """What a Python controller's ``method`` returned, as ``size`` finite floats.

    Raises
    ------
    ScenarioError
        Another shape, or values that are not finite numbers.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        array = np.full(0, np.nan)
    if array.shape != (size,) or not np.isfinite(array).all():
        raise ScenarioError(
            f"{type(ctrl).__name__}.{method} must return {size} finite numbers [{unit}], "
            f"got {value!r}"
        )
    return array


def run_generic(spec: LoopSpec, ctrl: Controller, out: Outputs) -> None:
    """Simulate ``spec`` with the Python controller ``ctrl`` into ``out``.

    Raises
    ------
    LoopStopped
        The loop stopped (status and step as the compiled loop reports them).
    """
    w = new_scratch(spec)
    sliding = getattr(ctrl, "sliding_variable", None)
    n, h, ratio, nz = spec.n_steps, spec.h, spec.ratio, spec.nz
    tlim = spec.torque_limit
    fixed = (w.m0, w.c0, w.g0)  # a frozen model's terms (new_scratch)
    state = {"k": 0}

    def control(t: float, q: FloatArray, dq: FloatArray, i: int, z: FloatArray) -> FloatArray:
        """τ at a measured state; ż into w.zdot, the sliding variable into w.s."""
        terms = fixed
        if not spec.frozen:
            st = model_terms(
                spec.geom, spec.model_params, q, dq, w.kin, w.p, w.jac, w.jdot, w.m0, w.c0,
                w.g0, C.SING_TOL,
            )  # fmt: skip
            if st:
                raise LoopStopped(int(st), state["k"])
            terms = (w.m0.copy(), w.c0.copy(), w.g0.copy())
        sample = ReferenceSample(spec.q_ref[i], spec.dq_ref[i], spec.ddq_ref[i])
        tau = _returned(ctrl, "output", ctrl.output(t, q, dq, sample, z, terms), 3, "N m")
        tau = np.clip(tau, -tlim, tlim)
        w.zdot[:] = _returned(
            ctrl, "state_derivative", ctrl.state_derivative(t, q, dq, sample, z, terms), nz, "1/s"
        )
        w.s[:] = q - spec.q_ref[i] if sliding is None else sliding(t, q, dq, sample, z, terms)
        return tau

    def derivative(t: float, x: FloatArray, i: int, held: FloatArray | None) -> FloatArray:
        """[q̇, q̈, ż] at the stage state ``x`` (the law evaluated there unless held)."""
        if held is None:
            w.tau_stage[:] = control(t, x[0:3].copy(), x[3:6].copy(), i, x[6:].copy())
            zdot = w.zdot.copy()
        else:
            w.tau_stage[:] = held
            zdot = np.zeros(nz)
        w.q[:] = x[0:3]
        w.dq[:] = x[3:6]
        st = kinematic_state(spec.geom, w.q, w.dq, w.kin, w.p, w.jac, w.jdot, C.SING_TOL)
        if st:
            raise LoopStopped(int(st), state["k"])
        if not C.plant_acceleration(spec, w, t):
            raise LoopStopped(DIVERGED, state["k"])
        return np.concatenate([x[3:6], w.acc, zdot])

    C.seed_noise(spec)
    if has_drive(spec):
        _run_with_drive(spec, w, out, control, state)
        return
    x = spec.x0.copy()
    out.x[0] = x
    held: FloatArray | None = None
    for k in range(n + 1):
        state["k"] = k
        t = k * h
        if spec.sampled and k % ratio == 0:
            C.measure(spec, w, k, x)
            held = control(t, w.q.copy(), w.dq.copy(), 2 * k, x[6:].copy())
            x[6:] += ratio * h * w.zdot
        k1 = derivative(t, x, 2 * k, held)
        out.tau[k] = w.tau_stage
        out.p[k] = w.p
        out.s[k] = w.s
        if k == n:
            break
        k2 = derivative(t + h / 2, x + h / 2 * k1, 2 * k + 1, held)
        k3 = derivative(t + h / 2, x + h / 2 * k2, 2 * k + 1, held)
        k4 = derivative(t + h, x + h * k3, 2 * k + 2, held)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.x[k + 1] = x
        if not C.finite_state(x):
            raise LoopStopped(DIVERGED, k + 1)


def _run_with_drive(
    spec: LoopSpec,
    w: Any,
    out: Outputs,
    control: Callable[[float, FloatArray, FloatArray, int, FloatArray], FloatArray],
    state: dict[str, int],
) -> None:
    """The loop with the drive chain: the compiled path's drive kernels around the
    Python controller ``control``."""
    ds = new_drive_state(spec)
    n, h, ratio = spec.n_steps, spec.h, spec.ratio
    x = spec.x0.copy()
    out.x[0] = x
    for k in range(n + 1):
        state["k"] = k
        if k % ratio == 0:
            drive_measure(spec, w, ds, k)
            w.tau[:] = control(k * h, w.q.copy(), w.dq.copy(), 2 * k, x[6:].copy())
            x[6:] += ratio * h * w.zdot
            drive_command(spec, w, ds)
        st = drive_advance(spec, w, ds, x, k, out)
        if st:
            raise LoopStopped(int(st), k)
        if k == n:
            break
        out.x[k + 1] = x
        if not C.finite_state(x):
            raise LoopStopped(DIVERGED, k + 1)
