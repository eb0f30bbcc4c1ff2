"""Closed loop on a stepping plant (MuJoCo): the controller runs at the physics rate.

MuJoCo holds the torque over each physics step, so the control law is sampled once
per step of ``scenario.plant_timestep`` (zero-order hold) and its internal states
advance by forward Euler, as on a drive running at that rate. The law itself is the
compiled kernel of the analytic path (``_compiled.controller_step``), called once per step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._kinematics_kernels import N_WORK
from ..control import CompiledController
from ..dynamics.friction import friction_torque
from ..errors import ScenarioError
from ..scenarios import Scenario
from . import _compiled as C

if TYPE_CHECKING:
    from .simulator import LoopInputs

FloatArray = NDArray[np.float64]


def run_stepping(scenario: Scenario, inputs: LoopInputs) -> tuple[FloatArray, ...]:
    """Simulate ``scenario`` on :class:`~deltarobot.plants.mujoco.MujocoPlant`.

    ``scenario.dt`` must equal ``scenario.plant_timestep`` (the simulator arranges it).
    Returns ``(x, tau, s, p)`` as the compiled loop.

    Raises
    ------
    ScenarioError
        A Python controller or a sensor chain (not supported on this path yet).
    SimulationDivergedError
        MuJoCo or the controller blew up.
    """
    from ..plants.mujoco import MujocoPlant
    from .simulator import diverged, plant_robot

    ctrl = scenario.controller
    if not isinstance(ctrl, CompiledController):
        raise ScenarioError("the MuJoCo plant runs built-in controllers only (for now)")
    measure = _MeasurementChain(scenario) if scenario.sensor.active else None
    friction = scenario.friction.params() if scenario.friction is not None else None
    fr = np.zeros(3)
    h = scenario.dt
    n = scenario.n_steps
    nz = ctrl.n_states
    ref = inputs.reference
    plant = MujocoPlant(plant_robot(scenario), timestep=h)
    x = inputs.x0.copy()
    plant.reset(x[0:3], x[3:6])
    t = np.arange(n + 1) * h
    # the same sinusoid table as the compiled loop (phase offsets included), per step
    tab = inputs.dist
    td = np.einsum(
        "jk,njk->nj", tab[:, :, 0], np.sin(t[:, None, None] * tab[:, :, 1] + tab[:, :, 2])
    )
    payload = scenario.payload.mass_at(t) if scenario.payload is not None else None
    out_x = np.zeros((n + 1, 6 + nz))
    out_tau = np.zeros((n + 1, 3))
    out_s = np.zeros((n + 1, 3))
    out_p = np.zeros((n + 1, 3))
    kin = np.empty((N_WORK, 3, 3))
    work3 = np.empty(3)
    jac = np.empty((3, 3))
    jdot = np.empty((3, 3))
    m0 = np.empty((3, 3))
    c0 = np.empty((3, 3))
    g0 = np.empty(3)
    z = x[6:].copy()
    zdot = np.zeros(nz)
    tau = np.zeros(3)
    s = np.zeros(3)
    q, dq = x[0:3].copy(), x[3:6].copy()
    law = C.controller_step
    args = (
        inputs.geom,
        inputs.model_params,
        inputs.frozen,
        inputs.fixed,
        ctrl.kind,
        ctrl.gain_vector,
        scenario.torque_limit,
    )
    current_payload = 0.0
    for k in range(n + 1):
        row = out_x[k]
        row[0:3] = q
        row[3:6] = dq
        row[6:] = z
        i = 2 * k
        qm, dqm = (q, dq) if measure is None else measure(q, dq)
        st = law(*args, k * h, qm, dqm, ref.q[i], ref.dq[i], ref.ddq[i], z, zdot, tau, s, kin,
                 work3, jac, jdot, m0, c0, g0)  # fmt: skip
        if st != 0:
            raise diverged(scenario, st, k, row)
        out_tau[k] = tau
        out_s[k] = s
        out_p[k] = plant.platform_position()
        if k == n:
            break
        z += h * zdot
        if payload is not None and payload[k] != current_payload:
            current_payload = float(payload[k])
            plant.set_payload(current_payload)
        td[k] += tau
        if friction is not None:  # joint friction at the step's start, held like the torque
            friction_torque(friction, q, dq, fr)
            td[k] -= fr
        q, dq = plant.step(td[k], h)
        if k % 64 == 0 and not (np.isfinite(q).all() and np.abs(dq).max() < C.MAX_RATE):
            raise diverged(scenario, C.DIVERGED, k + 1, np.concatenate([q, dq, z]))
    if not (np.isfinite(out_x).all() and np.abs(out_x[:, 3:6]).max() < C.MAX_RATE):
        bad = int(
            np.flatnonzero(
                ~np.isfinite(out_x).all(axis=1) | (np.abs(out_x[:, 3:6]).max(axis=1) >= C.MAX_RATE)
            )[0]
        )
        raise diverged(scenario, C.DIVERGED, bad, out_x[bad])
    return out_x, out_tau, out_s, out_p


class _MeasurementChain:
    """Noise, encoder quantisation and delay of the measured (θ, θ̇), one sample per
    physics step, as the compiled loop's chain (NumPy's generator, seeded by the
    scenario; the realisation differs from the compiled loop's)."""

    def __init__(self, scenario: Scenario) -> None:
        sensor = scenario.sensor
        self.noise_q, self.noise_dq = sensor.noise_q, sensor.noise_dq
        cpr = sensor.counts_per_rev
        self.quantum = 2.0 * np.pi / cpr if cpr else 0.0
        self.delay = round(sensor.delay / scenario.control_period)
        self.rng = np.random.default_rng(sensor.seed)
        self.history: list[tuple[FloatArray, FloatArray]] = []

    def __call__(self, q: FloatArray, dq: FloatArray) -> tuple[FloatArray, FloatArray]:
        qm = q + self.noise_q * self.rng.standard_normal(3) if self.noise_q else q.copy()
        dqm = dq + self.noise_dq * self.rng.standard_normal(3) if self.noise_dq else dq.copy()
        if self.quantum:
            qm = self.quantum * np.floor(qm / self.quantum + 0.5)
        self.history.append((qm, dqm))
        return self.history[max(0, len(self.history) - 1 - self.delay)]
