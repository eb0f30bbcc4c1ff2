"""The records the loop kernels take: the specification, the outputs, the work arrays.

:class:`LoopSpec` holds everything constant over one run (built by
:func:`deltarobot.sim.spec.build_spec`), :class:`Outputs` the logged time series, and
:class:`Scratch` the work arrays a loop allocates once (:func:`new_scratch`): the
model / data split of Pinocchio. Named tuples of arrays pass into ``njit`` kernels as
one argument, also into those compiled without numba's runtime.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .._jit import njit
from .._kinematics_kernels import N_WORK, W_U, W_W
from .._layout import Layout
from .._metric_kernels import N_METRICS
from ..drive._kernels import D_ACTIVE
from ..dynamics._kernels import N_PARAMS
from ..dynamics.friction import N_FRICTION_PARAMS

FloatArray = NDArray[np.float64]

#: loop status of a non-finite or runaway state (kinematics statuses are below it)
DIVERGED = 100
#: loop status of a control law that refused to run (an unknown kind, or a sampled-only
#: law without its control period)
CONTROL_FAILED = 101
#: rad/s: a joint faster than this is a runaway, not a robot
MAX_RATE = 1.0e3
#: controller code of a controller written in Python (the generic path)
PYTHON_CONTROLLER = -1

#: the per-run settings, a float vector so that a batch can vary them run by run
RUN = Layout(
    "run settings",
    f"""
    payload_mass                  | kg    | extra platform mass of the square-wave payload (0: none)
    payload_period                | s     | period of the payload's pick and drop
    payload_duty                  | –     | fraction of the period the payload is carried
    payload_phase                 | –     | phase of the square wave, in periods
    noise_q                       | rad   | standard deviation of the angle noise
    noise_dq                      | rad/s | standard deviation of the rate noise
    quantum                       | rad   | encoder step (0: no quantisation)
    delay                         | –     | measurement delay in control periods
    align                         | –     | 1: reading moved by the reference over the delay
    gear_compensation             | –     | 1: the drive's reading less the expected gear deflection
    gear_side_torque              | N m   | torque width of the compensation's tanh across the play
    seed                          | –     | seed of the noise generator
    friction[{N_FRICTION_PARAMS}] | –     | the plant's joint friction (zeros: none)
    """,
)
(R_PAYLOAD_MASS, R_PAYLOAD_PERIOD, R_PAYLOAD_DUTY, R_PAYLOAD_PHASE, R_NOISE_Q, R_NOISE_DQ,
 R_QUANTUM, R_DELAY, R_ALIGN, R_GEAR_COMPENSATION, R_GEAR_SIDE_TORQUE, R_SEED,
 R_FRICTION) = RUN.indices(*RUN.names)  # fmt: skip
N_RUN = RUN.size


class LoopSpec(NamedTuple):
    """One closed loop, constant over the run (SI units).

    Attributes
    ----------
    geom : (4,) ``[R, r, rf, re]`` [m]
    plant_params, model_params : (N_PARAMS,) coefficients of the plant and of the
        controller's model
    frozen : bool, the controller uses ``fixed = [M0, C0, [G0, 0, 0]]`` (3, 3, 3)
        instead of ``model_params``
    kind : int, built-in controller code (``PYTHON_CONTROLLER`` for the generic path)
    gains : (G,) gain vector of a built-in controller
    nz : int, controller states
    torque_limit : float, the effective actuator limit [N m]
    run : (N_RUN,) per-run settings (payload, sensor chain, seed, friction)
    dist : (3, K, 3) sinusoidal disturbance (amplitude [N m], ω [rad/s], phase [rad])
    x0 : (6 + nz,) initial ``[q, q̇, z]``
    h : float, loop step [s]; n_steps : int
    sampled : bool, zero-order-hold control every ``ratio`` steps; ratio : int
    q_ref, dq_ref, ddq_ref : (2 n_steps + 1, 3) the reference on the half-step grid
    drive : (N_DRIVE,) the drive chain (layout ``drive._kernels.DRIVE``; ``active`` 0: ideal
        torque mode); xd0 : (9,) its initial ``[q_m, ω, i]``; substeps : int, plant
        substeps per step with the drive on
    """

    geom: FloatArray
    plant_params: FloatArray
    model_params: FloatArray
    frozen: bool
    fixed: FloatArray
    kind: int
    gains: FloatArray
    nz: int
    torque_limit: float
    run: FloatArray
    dist: FloatArray
    x0: FloatArray
    h: float
    n_steps: int
    sampled: bool
    ratio: int
    q_ref: FloatArray
    dq_ref: FloatArray
    ddq_ref: FloatArray
    drive: FloatArray
    xd0: FloatArray
    substeps: int


#: the columns of ``Outputs.stats`` (per joint): the drive's peak current [A] and its
#: integrals ∫ i² [A² s], electrical, copper and shaft energy [J]
S_PEAK_CURRENT, S_CURRENT_SQUARED, S_ELECTRICAL, S_COPPER, S_SHAFT = 0, 1, 2, 3, 4
N_STATS = 5


class Outputs(NamedTuple):
    """The logged series of one run (rows past a failure are left untouched).

    x : (N + 1, 6 + nz) ``[q, q̇, z]``; tau : (N + 1, 3) torque [N m]; s : (N + 1, 3)
    sliding variable; p : (N + 1, 3) platform position [m]. In a batch that keeps its
    series each has a leading run axis (:func:`batch_outputs`).
    """

    x: FloatArray
    tau: FloatArray
    s: FloatArray
    p: FloatArray
    i: FloatArray
    u: FloatArray
    qm: FloatArray
    stats: FloatArray


@njit
def new_outputs(n_steps, nz, drive=False):
    """Zeroed :class:`Outputs` of one run of ``n_steps`` steps: the drive's series one row
    each unless ``drive``, its per-joint statistics (3, N_STATS)."""
    rows = n_steps + 1 if drive else 1
    return Outputs(
        np.zeros((n_steps + 1, 6 + nz)),
        np.zeros((n_steps + 1, 3)),
        np.zeros((n_steps + 1, 3)),
        np.zeros((n_steps + 1, 3)),
        np.zeros((rows, 3)),
        np.zeros((rows, 3)),
        np.zeros((rows, 3)),
        np.zeros((3, N_STATS)),
    )


def batch_outputs(n_steps: int, nz: int, batch: int, drive: bool) -> Outputs:
    """Zeroed :class:`Outputs` of ``batch`` runs with a leading run axis (a batch that
    keeps its series)."""
    one = new_outputs(n_steps, nz, drive)
    return Outputs(*(np.zeros((batch, *a.shape)) for a in one))


class MetricGrid(NamedTuple):
    """What the in-loop metrics of a batch share: the sample times ``t`` (N + 1,) [s], the
    platform reference ``p_ref`` (N + 1, 3) [m], the steady window's start [s] and the
    convergence tolerance [rad] (``deltarobot.metrics``)."""

    t: FloatArray
    p_ref: FloatArray
    t_steady: float
    tol: float


class Summaries(NamedTuple):
    """What a batch keeps of each run instead of its series (leading run axis B).

    metrics : (B, N_METRICS) metric vectors (``_metric_kernels.METRICS``; finished runs);
    x_last : (B, 6 + nz) state at the last good step; stats : (B, 3, N_STATS) drive
    statistics; current_ends : (B, 2, 3) drive current [A] at the first and last step;
    status, last_step : (B,) int64 loop status and last good step.
    """

    metrics: FloatArray
    x_last: FloatArray
    stats: FloatArray
    current_ends: FloatArray
    status: NDArray[np.int64]
    last_step: NDArray[np.int64]


def new_summaries(batch: int, nz: int) -> Summaries:
    """Zeroed :class:`Summaries` of ``batch`` runs with ``nz`` controller states."""
    return Summaries(
        np.zeros((batch, N_METRICS)),
        np.zeros((batch, 6 + nz)),
        np.zeros((batch, 3, N_STATS)),
        np.zeros((batch, 2, 3)),
        np.zeros(batch, dtype=np.int64),
        np.zeros(batch, dtype=np.int64),
    )


def has_drive(spec: LoopSpec) -> bool:
    """Whether ``spec`` has the drive chain in the loop."""
    return bool(spec.drive[D_ACTIVE] != 0.0)


class Scratch(NamedTuple):
    """Work arrays of one loop (shapes in :func:`new_scratch`)."""

    kin: FloatArray  # (N_WORK, 3, 3) kinematics work; u, w are two of its rows
    u: FloatArray
    w: FloatArray
    p: FloatArray  # platform position [m]
    jac: FloatArray
    jdot: FloatArray
    m: FloatArray  # plant terms
    c: FloatArray
    g: FloatArray
    m0: FloatArray  # controller-model terms (a frozen model's, from the spec, for good)
    c0: FloatArray
    g0: FloatArray
    pp: FloatArray  # plant coefficients with the payload of the moment
    rhs: FloatArray
    acc: FloatArray
    td: FloatArray  # disturbance (less friction) torque [N m]
    fr: FloatArray  # friction torque [N m]
    q: FloatArray  # the state the kernels evaluate at
    dq: FloatArray
    z: FloatArray
    zdot: FloatArray
    qd: FloatArray  # the reference there
    dqd: FloatArray
    ddqd: FloatArray
    tau: FloatArray  # held (sampled) or stage-0 (continuous) torque and sliding variable
    s: FloatArray
    tau_stage: FloatArray
    s_stage: FloatArray
    x: FloatArray  # (6 + nz,) state and RK4 stage state
    xt: FloatArray
    kbuf: FloatArray  # (4, 6 + nz) RK4 slopes
    meas: FloatArray  # (n_samples, 6) measured [q, q̇] at each control sample


@njit
def new_scratch(spec):
    """The :class:`Scratch` of ``spec``'s loop, allocated once per run."""
    n = 6 + spec.nz
    kin = np.empty((N_WORK, 3, 3))
    fixed = spec.fixed
    return Scratch(
        kin,
        kin[W_U],
        kin[W_W],
        np.empty(3),
        np.empty((3, 3)),
        np.empty((3, 3)),
        np.empty((3, 3)),
        np.empty((3, 3)),
        np.empty(3),
        fixed[0].copy(),
        fixed[1].copy(),
        fixed[2, 0].copy(),
        np.empty(N_PARAMS),
        np.empty(3),
        np.empty(3),
        np.empty(3),
        np.zeros(3),
        np.empty(3),
        np.empty(3),
        np.empty(spec.nz),
        np.zeros(spec.nz),
        np.empty(3),
        np.empty(3),
        np.empty(3),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        np.zeros(3),
        spec.x0.copy(),
        np.empty(n),
        np.zeros((4, n)),
        np.zeros((spec.n_steps // spec.ratio + 2, 6)),
    )
