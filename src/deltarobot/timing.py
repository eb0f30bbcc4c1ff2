"""The time grid of one closed loop, validated once.

A loop advances in steps of ``step`` [s] (the integration step of an analytic plant, the
physics step of a stepping plant such as MuJoCo) for ``n_steps`` steps; a sampled
controller runs every ``ratio`` steps (its control period) and sees measurements
``delay_cycles`` control periods old; a continuous one runs at every RK4 stage
(``ratio = 1``). Every "a whole number of" check of the package is :func:`whole_multiple`,
with one relative tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass

from ._validate import positive, real
from .errors import ScenarioError

#: relative tolerance of every "is a whole multiple" check (float round-off only)
TOLERANCE = 1e-9


def whole_multiple(value: float, unit: float, what: str, *, minimum: int = 1) -> int:
    """``value / unit`` as an integer >= ``minimum``, or a ScenarioError that says ``what``.

    ``what`` reads as the subject of the sentence, e.g.
    ``"duration 10.0005 s (simulation.duration) in steps of dt = 0.001 s"``.

    Raises
    ------
    ScenarioError
        ``value / unit`` is not an integer to within :data:`TOLERANCE` or is below
        ``minimum``.
    """
    ratio = value / unit
    n = round(ratio)
    if n < minimum or abs(ratio - n) > TOLERANCE * max(1.0, abs(ratio)):
        raise ScenarioError(
            f"{what} is {ratio:.10g}, not a whole number >= {minimum} "
            f"(choose a value that is k × {unit:g} s for an integer k >= {minimum})"
        )
    return n


@dataclass(frozen=True)
class Timing:
    """The loop's time grid (build it with :meth:`build`).

    Attributes
    ----------
    step : float
        Loop step ``h`` [s]: the log step of the result.
    duration : float
        Simulated time [s], ``n_steps * step``.
    n_steps : int
        Steps of the run (the log has ``n_steps + 1`` rows).
    sampled : bool
        Whether the controller is sampled (zero-order hold) rather than continuous.
    ratio : int
        Control period in steps (1 for a continuous controller).
    delay_cycles : int
        Measurement delay in control periods (0 for a continuous controller).
    """

    step: float
    duration: float
    n_steps: int
    sampled: bool
    ratio: int
    delay_cycles: int

    @property
    def control_period(self) -> float:
        """The control period [s] (the step for a continuous controller)."""
        return self.ratio * self.step

    @classmethod
    def build(
        cls,
        duration: float,
        step: float,
        *,
        sampled: bool,
        control_period: float | None = None,
        delay: float = 0.0,
        step_name: str = "simulation.dt",
    ) -> Timing:
        """Check the grid and derive its integers.

        Parameters
        ----------
        duration, step : float
            [s], > 0; ``duration`` a whole number of steps.
        sampled : bool
            A sampled controller: ``control_period`` [s] must then be a whole multiple
            of ``step`` and ``delay`` [s] a whole number of control periods.
        step_name : str
            The key the step comes from, for the messages.

        Raises
        ------
        ScenarioError
            A value that is not a finite positive number, or a grid that does not fit.
        """
        duration = positive(duration, "simulation.duration", unit="s", error=ScenarioError)
        step = positive(step, step_name, unit="s", error=ScenarioError)
        n_steps = whole_multiple(
            duration, step, f"duration {duration:g} s in steps of {step_name} = {step:g} s"
        )
        if not sampled:
            return cls(step, duration, n_steps, False, 1, 0)
        period = positive(control_period, "controller.period", unit="s", error=ScenarioError)
        ratio = whole_multiple(
            period, step, f"controller.period {period:g} s in steps of {step_name} = {step:g} s"
        )
        delay = real(delay, "sensor.delay", low=0.0, unit="s", error=ScenarioError)
        cycles = (
            whole_multiple(
                delay, ratio * step, f"sensor.delay {delay:g} s in control periods", minimum=0
            )
            if delay
            else 0
        )
        return cls(step, duration, n_steps, True, ratio, cycles)
