"""Closed loop on a stepping plant (MuJoCo): the loop steps at the physics step.

MuJoCo holds the torque over each physics step ``spec.h``. The controller is sampled:
every ``spec.ratio`` physics steps (one for a controller that is continuous on an
analytic plant), through the same measurement chain and control-law kernels as the
compiled loop (``_stages.measure``, ``_stages.controller_step``), its internal states
advanced by forward Euler over the control period, as on a digital drive.

The whole loop is one compiled kernel, :func:`stepping_loop`, that calls MuJoCo's
``mj_step`` itself (:mod:`deltarobot.plants._engine`): no Python between physics steps.
"""

from __future__ import annotations

from typing import Any

from .._jit import njit
from ..drive._kernels import D_ACTIVE
from ..dynamics.friction import N_FRICTION_PARAMS, friction_torque
from ..plants._engine import mj_step
from . import _stages as C
from ._drive_loop import drive_command, drive_measure, drive_motor_step, new_drive_state
from ._generic import LoopStopped
from .records import (
    DIVERGED,
    MAX_RATE,
    R_DELAY,
    R_FRICTION,
    R_NOISE_Q,
    LoopSpec,
    Outputs,
    new_scratch,
)


def run_stepping(spec: LoopSpec, plant: Any, out: Outputs) -> None:
    """Simulate ``spec`` into ``out`` on ``plant`` (a :class:`~deltarobot.plants.mujoco.MujocoPlant`
    whose timestep is ``spec.h``).

    Raises
    ------
    LoopStopped
        The controller's model or MuJoCo blew up (status and step).
    """
    plant.reset(spec.x0[0:3], spec.x0[3:6])
    plant.set_payload(0.0)  # the loop sets the payload's mass itself, from none
    status, step = stepping_loop(spec, plant.engine(), out)
    plant.set_payload(0.0)  # and the plant is left as built
    if status == 0 and plant.diverged():  # MuJoCo reset itself without a visible jump
        status, step = DIVERGED, spec.n_steps
    if status != 0:
        raise LoopStopped(int(status), int(step))


@njit
def _set_payload(mj, mass):
    """The platform body carrying ``mass`` [kg] (its inertia scaled with its mass), as
    :meth:`MujocoPlant.set_payload` sets it."""
    total = max(mj.platform_mass + mass, mj.min_mass)
    mj.body_mass[mj.platform] = total
    for i in range(3):
        mj.body_inertia[mj.platform, i] = mj.inertia0[i] * (total / mj.mass0)


@njit
def stepping_loop(spec, mj, out):
    """The closed loop on the MuJoCo engine ``mj`` (:class:`~deltarobot.plants._engine.Engine`,
    reset to ``spec.x0``) into ``out``; returns ``(status, step)``: 0 and the last step,
    or the loop status and the step at which it stopped (a non-finite state, a joint
    faster than ``MAX_RATE``, or a jump of the state when MuJoCo resets itself)."""
    w = new_scratch(spec)
    ds = new_drive_state(spec)
    drive = spec.drive[D_ACTIVE] != 0.0
    h, n, ratio, nz = spec.h, spec.n_steps, spec.ratio, spec.nz
    friction = spec.run[R_FRICTION : R_FRICTION + N_FRICTION_PARAMS]
    has_friction = False
    for i in range(N_FRICTION_PARAMS):
        if friction[i] != 0.0:
            has_friction = True
    measured = False
    for i in range(R_NOISE_Q, R_DELAY + 1):
        if spec.run[i] != 0.0:
            measured = True
    x = spec.x0.copy()
    C.seed_noise(spec)
    payload = 0.0
    for k in range(n + 1):
        for i in range(x.shape[0]):
            out.x[k, i] = x[i]
        t = k * h
        if k % ratio == 0:
            if drive:
                drive_measure(spec, w, ds, k)
            elif measured:
                C.measure(spec, w, k, x)
            else:
                for i in range(3):
                    w.q[i] = x[i]
                    w.dq[i] = x[3 + i]
            for i in range(nz):
                w.z[i] = x[6 + i]
            st = C.controller_step(spec, w, t, 2 * k)
            if st != 0:
                return st, k
            for i in range(nz):
                x[6 + i] += ratio * h * w.zdot[i]
            if drive:
                drive_command(spec, w, ds)
        if drive and drive_motor_step(spec, ds, x[0:3], x[3:6], k, out) != 0:
            return DIVERGED, k
        for i in range(3):
            out.tau[k, i] = w.tau[i]
            out.s[k, i] = w.s[i]
            out.p[k, i] = mj.qpos[mj.free + i]
        if k == n:
            break
        mass = C.payload_mass(spec.run, t)
        if mass != payload:
            payload = mass
            _set_payload(mj, mass)
        C.disturbance(spec.dist, t, w.td)
        if has_friction:  # joint friction at the step's start, held like the torque
            friction_torque(friction, x[0:3], x[3:6], w.fr)
        for j in range(3):
            held = ds.tau_gear[j] if drive else w.tau[j]
            mj.qfrc[mj.dadr[j]] = w.td[j] + held - (w.fr[j] if has_friction else 0.0)
        mj_step(mj.step, mj.model, mj.data)
        jump = False
        for j in range(3):
            q = mj.qpos[mj.qadr[j]]
            if abs(q - x[j]) > MAX_RATE * h:  # MuJoCo reset its state
                jump = True
            x[j] = q
            x[3 + j] = mj.qvel[mj.dadr[j]]
        if jump or not C.finite_state(x):
            for i in range(x.shape[0]):
                out.x[k + 1, i] = x[i]
            return DIVERGED, k + 1
    return 0, n
