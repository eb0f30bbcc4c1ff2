"""The error a trial leaves for the learning: what a real machine can log.

At every control sample ``t_i = i T`` the error is the logged angle less the desired one,
``e_i = y(t_i) − q_d(t_i)`` (M + 1, 3) [rad], with ``y`` one of

* ``"measured"``: the controller's own reading, taken at ``t_i`` (before the loop's
  measurement delay): with a drive, the motor encoder's quantised angle at the link
  (angle / ratio), less the gear deflection its held torque command expects when the
  scenario compensates it (``drive_measure``); without one, the link angle; then the
  ``[sensor]`` chain's quantum. Sensor noise is drawn afresh per trial (``trial``), as
  a real log has its own noise;
* ``"link"``: the true link angle, as a link-side encoder or a laser tracker used
  during commissioning would give it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..scenarios import Scenario
from ..sim._drive_loop import gear_deflections
from ..sim.result import SimulationResult

FloatArray = NDArray[np.float64]

#: the signals the learning can use
SIGNALS = ("measured", "link")


def sample_times(scenario: Scenario) -> FloatArray:
    """The control samples ``t_i = i T``, ``i = 0 … M`` (M + 1,) [s] of ``scenario``'s loop."""
    timing = scenario.timing
    return np.arange(timing.n_steps // timing.ratio + 1, dtype=float) * timing.control_period


def _quantised(angle: FloatArray, quantum: float) -> FloatArray:
    """``angle`` rounded to whole ``quantum`` as the loop rounds it (half up); 0: as it is."""
    return np.asarray(quantum * np.floor(angle / quantum + 0.5) if quantum > 0.0 else angle)


def measured_angles(scenario: Scenario, result: SimulationResult, trial: int = 0) -> FloatArray:
    """The controller's reading at each control sample, (M + 1, 3) [rad] (module docstring);
    sensor noise, when on, is drawn here (seeded by the sensor's seed and ``trial``), of the
    loop's size but not the loop's draws."""
    ratio = scenario.timing.ratio
    drive = scenario.drive
    if drive.ideal:
        angle = result.q[::ratio].copy()
    else:
        assert result.motor_angle is not None and result.current is not None  # a drive run
        angle = _quantised(result.motor_angle[::ratio], drive.encoder_quantum)
        if scenario.gear_compensation:
            held = np.empty_like(angle)  # the command held over the sample before
            held[0] = drive.efficiency * drive.ratio * drive.torque_constant * result.current[0]
            held[1:] = result.tau[::ratio][:-1]
            angle -= gear_deflections(drive.params(), held, scenario.gear_side_torque)
    sensor = scenario.sensor
    if sensor.noise_q > 0.0:
        rng = np.random.default_rng([sensor.seed, trial])
        angle = angle + sensor.noise_q * rng.standard_normal(angle.shape)
    quantum = 2.0 * math.pi / sensor.counts_per_rev if sensor.counts_per_rev else 0.0
    return _quantised(angle, quantum)


def trial_error(
    scenario: Scenario, result: SimulationResult, q_desired: FloatArray, signal: str, trial: int
) -> FloatArray:
    """``y − q_d`` at the control samples (M + 1, 3) [rad] for ``signal`` (:data:`SIGNALS`);
    ``q_desired`` (M + 1, 3) is the desired path, not the corrected reference."""
    ratio = scenario.timing.ratio
    y = measured_angles(scenario, result, trial) if signal == "measured" else result.q[::ratio]
    return np.asarray(y - q_desired)
