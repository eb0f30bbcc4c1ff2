"""``learn(scenario)``: iterative learning of a reference correction over repeated trials.

Each trial is the whole run of the scenario (its path repeated identically, the robot
starting at rest on the desired start pose); between trials the correction ``Δ`` of the
joint reference is updated from the trial's error (:mod:`.update`, :mod:`.signals`). The
loop itself is untouched: the controller tracks ``q_d + Δ`` as it would any reference, so
this works for every controller, plant and path (indirect, reference-update ILC; Bristow,
Tharayil & Alleyne, IEEE Control Systems Magazine 26(3), 2006).
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import _validate
from ..errors import InvalidInputError, ResultWarning
from ..metrics import T_STEADY, rms
from ..scenarios import PlantKind, Scenario
from ..sim import SimulationResult, simulate
from ..sim.simulator import half_step_reference
from .signals import SIGNALS, sample_times, trial_error
from .update import corrected_reference, next_correction

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FloatArray = NDArray[np.float64]


#: the lead per cycle of the loop's measurement delay [control samples] (at least one cycle)
LEAD_PER_DELAY_CYCLE = 5


@dataclass(frozen=True)
class LearningSettings:
    """How to learn: ``iterations`` updates (integer ≥ 1), learning ``gain`` L in (0, 2],
    the Q-filter's ``cutoff_hz`` [Hz] (> 0, below the control rate's Nyquist), the
    ``lead`` λ [control samples] (integer ≥ 0; None: :data:`LEAD_PER_DELAY_CYCLE` per
    cycle of the scenario's measurement delay, at least one cycle), the error ``signal``
    (``SIGNALS``), ``start_s`` [s] (≥ 0): the error before it is not learnt (the start
    from rest onto a moving path, where the torque limit holds the error and learning
    would wind up), and ``safeguard``: a trial whose error grew is not learnt from (the
    correction goes back to the one before it and the gain is halved).

    Raises
    ------
    InvalidInputError
        A value out of range; the message names it and what is allowed.
    """

    iterations: int = 8
    gain: float = 0.5
    cutoff_hz: float = 12.0
    lead: int | None = None
    signal: str = "measured"
    start_s: float = 0.1
    safeguard: bool = True

    def __post_init__(self) -> None:
        err = InvalidInputError
        _validate.integer(self.iterations, "iterations", low=1, error=err)
        _validate.real(self.gain, "gain", low=0.0, high=2.0, low_open=True, error=err)
        _validate.positive(self.cutoff_hz, "cutoff_hz", unit="Hz", error=err)
        if self.lead is not None:
            _validate.integer(self.lead, "lead", low=0, error=err)
        _validate.nonnegative(self.start_s, "start_s", unit="s", error=err)
        if self.signal not in SIGNALS:
            raise err(f"signal must be one of {', '.join(SIGNALS)}, got {self.signal!r}")
        if not isinstance(self.safeguard, bool):
            raise err(f"safeguard must be True or False, got {self.safeguard!r}")

    def lead_for(self, scenario: Scenario) -> int:
        """The lead [control samples] used on ``scenario``: ``lead``, or from its delay."""
        if self.lead is not None:
            return self.lead
        return LEAD_PER_DELAY_CYCLE * max(scenario.timing.delay_cycles, 1)

    def check_rate(self, period: float) -> None:
        """Refuse a cut-off at or above the Nyquist of control samples ``period`` [s] apart."""
        nyquist = 0.5 / period
        if self.cutoff_hz >= nyquist:
            raise InvalidInputError(
                f"cutoff_hz must be below the Nyquist frequency {nyquist:g} Hz of the "
                f"{period:g} s control samples, got {self.cutoff_hz!r}"
            )


@dataclass(frozen=True)
class Trial:
    """One trial's figures (worst joint or axis, over t ≥ 2 s where it says RMS): joint RMS
    of the link [rad] and of the controller's reading [rad] against the desired path, X and
    Y RMS [m], chattering [N m/s], peak torque [N m], convergence time [s], RMS current [A]
    (None in torque mode), the RMS of the correction it ran with [rad], and whether it was
    ``kept`` (learnt from; False: the safeguard found its error grown and went back)."""

    index: int
    joint_rms_rad: float
    measured_rms_rad: float
    x_rms_m: float
    y_rms_m: float
    chattering_Nm_per_s: float
    peak_torque_Nm: float
    convergence_time_s: float
    rms_current_A: float | None
    correction_rms_rad: float
    kept: bool


@dataclass(frozen=True, eq=False)
class LearningResult:
    """What :func:`learn` learnt: ``t`` (M + 1,) [s] the control samples, ``correction``
    (M + 1, 3) [rad] the correction Δ of the last kept trial, ``trials`` (iterations + 1)
    from the plain run (0) on, ``final`` the run with Δ (errors against the desired path)."""

    scenario: Scenario
    settings: LearningSettings
    t: FloatArray
    correction: FloatArray
    trials: tuple[Trial, ...]
    final: SimulationResult

    def columns(self) -> dict[str, FloatArray]:
        """The per-trial table, one column (iterations + 1,) per :class:`Trial` field (NaN
        for a missing current)."""
        return {
            f.name: np.array([getattr(tr, f.name) for tr in self.trials], dtype=float)
            for f in dataclasses.fields(Trial)
        }

    def run(self, plant: PlantKind | str | None = None) -> SimulationResult:
        """The scenario run with the learnt correction, on ``plant`` (default: the one it
        was learnt on), errors against the desired path."""
        return run_corrected(with_plant(self.scenario, plant), self.t, self.correction)

    def figure(self) -> Figure:
        """The RMS errors against the trial (log scale) as a matplotlib Figure."""
        from ..report.learning_figures import learning_figure

        return learning_figure(self.columns(), self.title())

    def title(self) -> str:
        """What was learnt, how: the figure's title."""
        s = self.settings
        return (
            f"{self.scenario.name}, {self.scenario.controller_name}: learning on the "
            f"{s.signal} signal, L = {s.gain:g}, Q at {s.cutoff_hz:g} Hz, lead "
            f"{s.lead_for(self.scenario)}"
        )


def with_plant(scenario: Scenario, plant: PlantKind | str | None) -> Scenario:
    """``scenario`` on ``plant`` (a :class:`PlantKind` or its value; None: unchanged).

    Raises
    ------
    InvalidInputError
        An unknown plant.
    """
    if plant is None:
        return scenario
    allowed = [k.value for k in PlantKind]
    try:
        kind = PlantKind(plant)
    except ValueError:
        raise InvalidInputError(
            f"plant must be one of {', '.join(allowed)}, got {plant!r}"
        ) from None
    return dataclasses.replace(scenario, plant=kind)


def run_corrected(
    scenario: Scenario, t: FloatArray, correction: FloatArray, trial: int = 0
) -> SimulationResult:
    """Run ``scenario`` tracking its path plus ``correction`` (M + 1, 3) [rad] at ``t``
    [s], starting at rest on the desired start pose; the result's ``q_ref``, ``dq_ref`` are
    the desired path's, so its metrics are errors against it. ``trial`` > 0 draws fresh
    sensor noise (where the scenario has any), as each real trial has its own."""
    nominal = half_step_reference(scenario)
    reference = corrected_reference(nominal, t, correction)
    start = np.asarray(scenario.initial_error) - (reference.q[0] - nominal.q[0])
    changes: dict[str, Any] = {"initial_error": tuple(float(v) for v in start)}
    sensor = scenario.sensor
    if trial and (sensor.noise_q or sensor.noise_dq):
        changes["sensor"] = dataclasses.replace(sensor, seed=(sensor.seed + trial) % 2**32)
    result = simulate(dataclasses.replace(scenario, **changes), reference)
    return dataclasses.replace(result, q_ref=nominal.q[::2].copy(), dq_ref=nominal.dq[::2].copy())


def _trial(
    index: int, result: SimulationResult, measured: FloatArray, t: FloatArray,
    correction: FloatArray, kept: bool,
) -> Trial:  # fmt: skip
    """The :class:`Trial` of one run; ``measured`` (M + 1, 3) the reading's error at ``t``."""
    m = result.metrics
    steady = result.t >= T_STEADY - 1e-12
    current = None
    if result.current is not None:
        current = float(np.max(rms(result.current[steady])))
    return Trial(
        index=index,
        joint_rms_rad=max(m.rms_joint_error_rad),
        measured_rms_rad=float(np.max(rms(measured[t >= T_STEADY - 1e-12]))),
        x_rms_m=m.rms_xyz_error_m[0],
        y_rms_m=m.rms_xyz_error_m[1],
        chattering_Nm_per_s=m.chattering_Nm_per_s,
        peak_torque_Nm=max(m.peak_torque_Nm),
        convergence_time_s=m.convergence_time_s,
        rms_current_A=current,
        correction_rms_rad=float(np.max(rms(correction))),
        kept=kept,
    )


def learn(
    scenario: Scenario,
    settings: LearningSettings | None = None,
    *,
    plant: PlantKind | str | None = None,
    progress: Callable[[Trial], None] | None = None,
) -> LearningResult:
    """Learn a correction of ``scenario``'s joint reference over ``settings.iterations``
    updates (``iterations + 1`` runs) on ``plant`` (default: the scenario's);
    ``progress(trial)`` is called after each run. With ``settings.safeguard`` a trial
    whose learnt error (RMS over joints and samples from ``start_s`` on) exceeds the last
    kept trial's is not learnt from: the next update starts again from the kept trial's
    correction and error with half the gain.

    Raises
    ------
    InvalidInputError
        Not a scenario, bad settings or plant, a cut-off at or above the control rate's
        Nyquist, or ``start_s`` at or after the end of the run.
    SimulationDivergedError
        A trial blew up (the message gives the time and the state).
    """
    if not isinstance(scenario, Scenario):
        raise InvalidInputError(
            f"scenario must be a Scenario (dr.load_scenario(...)), got {type(scenario).__name__}"
        )
    settings = LearningSettings() if settings is None else settings
    if not isinstance(settings, LearningSettings):
        raise InvalidInputError(
            f"settings must be a LearningSettings, got {type(settings).__name__}"
        )
    scenario = with_plant(scenario, plant)
    period = scenario.timing.control_period
    settings.check_rate(period)
    if settings.start_s >= scenario.duration:
        raise InvalidInputError(
            f"start_s must be below the run's {scenario.duration:g} s (nothing would be "
            f"learnt), got {settings.start_s!r}"
        )
    t = sample_times(scenario)
    desired = half_step_reference(scenario).q[:: 2 * scenario.timing.ratio]
    learnt = t[:, None] >= settings.start_s
    gain, lead = settings.gain, settings.lead_for(scenario)
    correction = np.zeros((t.size, 3))
    kept: tuple[float, FloatArray, FloatArray, SimulationResult] | None = None
    trials = []
    for j in range(settings.iterations + 1):
        last = j == settings.iterations
        with warnings.catch_warnings():
            if not last:  # a saturated trial on the way is said by its figures
                warnings.simplefilter("ignore", ResultWarning)
            result = run_corrected(scenario, t, correction, trial=j)
        measured = trial_error(scenario, result, desired, "measured", j)
        error = np.where(
            learnt,
            measured
            if settings.signal == "measured"
            else trial_error(scenario, result, desired, "link", j),
            0.0,
        )
        size = float(np.sqrt(np.mean(error**2)))
        grew = settings.safeguard and kept is not None and size > kept[0]
        if grew:
            gain *= 0.5
        else:
            kept = (size, correction, error, result)
        trials.append(_trial(j, result, measured, t, correction, not grew))
        if progress is not None:
            progress(trials[-1])
        if last:
            break
        assert kept is not None  # trial 0 is always kept
        correction = next_correction(
            kept[1], kept[2], gain=gain, lead=lead, cutoff_hz=settings.cutoff_hz, period=period
        )
    assert kept is not None
    _, correction, _, result = kept
    return LearningResult(scenario, settings, t, correction, tuple(trials), result)
