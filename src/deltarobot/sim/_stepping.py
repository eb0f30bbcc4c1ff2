"""Closed loop on a stepping plant (MuJoCo): the loop steps at the physics step.

MuJoCo holds the torque over each physics step ``spec.h``. The controller is sampled:
every ``spec.ratio`` physics steps (one for a controller that is continuous on an
analytic plant), through the same measurement chain and control-law kernels as the
compiled loop (``_compiled.measure``, ``_compiled.controller_step``), its internal
states advanced by forward Euler over the control period, as on a digital drive.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..dynamics.friction import friction_torque
from . import _stages as C
from ._drive_loop import drive_command, drive_measure, drive_motor_step, new_drive_state
from ._generic import LoopStopped
from .records import (
    DIVERGED,
    R_DELAY,
    R_FRICTION,
    R_NOISE_Q,
    LoopSpec,
    Outputs,
    has_drive,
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
    w = new_scratch(spec)
    h, n, ratio = spec.h, spec.n_steps, spec.ratio
    friction = spec.run[R_FRICTION:]
    has_friction = bool(np.any(friction != 0.0))
    x = spec.x0.copy()
    plant.reset(x[0:3], x[3:6])
    measured = bool(np.any(spec.run[R_NOISE_Q : R_DELAY + 1] != 0.0))
    C.seed_noise(spec)
    z = x[6:]
    td = np.empty(3)
    drive = new_drive_state(spec) if has_drive(spec) else None
    current_payload = 0.0
    for k in range(n + 1):
        out.x[k] = x
        t = k * h
        if k % ratio == 0:
            if drive is not None:
                drive_measure(spec, w, drive, k)
            elif measured:
                C.measure(spec, w, k, x)
            else:
                w.q[:] = x[0:3]
                w.dq[:] = x[3:6]
            w.z[:] = z
            st = C.controller_step(spec, w, t, 2 * k)
            if st != 0:
                raise LoopStopped(int(st), k)
            z += ratio * h * w.zdot
            if drive is not None:
                drive_command(spec, w, drive)
        if drive is not None and drive_motor_step(spec, drive, x[0:3], x[3:6], k, out):
            raise LoopStopped(DIVERGED, k)
        out.tau[k] = w.tau
        out.s[k] = w.s
        out.p[k] = plant.platform_position()
        if k == n:
            break
        payload = C.payload_mass(spec.run, t)
        if payload != current_payload:
            current_payload = payload
            plant.set_payload(payload)
        C.disturbance(spec.dist, t, td)
        td += w.tau if drive is None else drive.tau_gear
        if has_friction:  # joint friction at the step's start, held like the torque
            friction_torque(friction, x[0:3], x[3:6], w.fr)
            td -= w.fr
        q, dq = plant.step(td, h)
        x[0:3] = q
        x[3:6] = dq
        if not C.finite_state(x):
            out.x[k + 1] = x
            raise LoopStopped(DIVERGED, k + 1)
