"""The closed loop at the plan's speed: each controller tracks the cycle on the drive.

The scenario is ``thesis-circle-drive`` (1 kHz sampled position loop, one cycle of
measurement delay, the drive chain with its encoder on the motor shaft, the rigid plant)
with the plan as its trajectory (:class:`PlanTrajectory`, a rest of ``dwell`` at the pick
and the place point in which settling is measured), the plan's robot and drive, the
payload on the plant, and no §5.8 disturbance (the cycle is the test here). The
controller's model (``rigid``) knows the payload and the drive's rotor (its reflected
inertia added to the model's joint inertia), so a model-based law's feed-forward is the
plan's torque; the torque limit is the amplifier's, ``N k_t i_peak``.

Measured over the last cycle (:func:`cycle_metrics`): the path error along the two moves,
the settling time at the place point to 0.1 mm and 0.05 mm (the time after the plan
arrives from which the platform stays within the tolerance of the place point until
the dwell ends; ``None`` if it does not settle in the dwell), the residual vibration (the
largest distance from the place point in the last half of the dwell), the RMS motor
current over the cycle against the continuous rating, and the picks per minute of the
moves with a rest of the settling time at each end, per tolerance (settling at the pick
point taken as long as at the place point).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._atomic import write_text
from ..disturbances import ModelMismatch
from ..drive import Drive, drive_preset
from ..dynamics import RigidModel
from ..run_folder import write_json
from ..scenarios import ControllerModel, load_scenario
from ..sim import simulate
from .plan import CyclePlan

FloatArray = NDArray[np.float64]
#: settling tolerances [m]
TOLERANCES = (1e-4, 5e-5)
#: the built-in scenario whose compensation and notch width the compensated drive takes
COMPENSATED = "thesis-circle-drive-compensated"
#: ``deltarobot cycle --closed-loop`` without a list: the controllers for the real drive
#: first, then the thesis's and computed torque for comparison
DEFAULT_CONTROLLERS = (
    "dob-csmc",
    "dob-anftsmc",
    "tde-nftsmc",
    "super-twisting",
    "tv-nftsmc",
    "csmc",
    "anftsmc",
    "computed-torque",
    "computed-torque:kp=40000:kd=400",
)
#: the loops a row can name
LOOPS = ("drive", "compensated drive", "torque mode")


@dataclasses.dataclass(frozen=True)
class PlanTrajectory:
    """A :class:`CyclePlan` as a periodic Cartesian trajectory (the simulator's protocol)."""

    plan: CyclePlan

    @property
    def period(self) -> float:
        """The cycle time [s]."""
        return self.plan.cycle_time

    @property
    def duration(self) -> None:
        """Unbounded: it repeats."""
        return None

    def evaluate(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position [m], velocity [m/s], acceleration [m/s²], each (N, 3), at ``t`` (N,)."""
        st = self.plan.states(np.asarray(t, dtype=float))
        return st["p"], st["v"], st["a"]


def parse_controller(spec: str) -> tuple[str, dict[str, float]]:
    """``"name"`` or ``"name:key=value:key=value"`` as the controller's name and gains."""
    name, *pairs = spec.strip().split(":")
    gains = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        try:
            gains[key.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not key.strip():
            raise ValueError(
                f"controller {spec!r}: gains are written name:key=value:key=value, got {pair!r}"
            )
    return name.strip(), gains


def gear_notch(plan: CyclePlan, drive: Drive | None = None) -> float:
    """The gear's mode at the place point [Hz]: ``drive.gear_frequency(J_l)`` (the plan's
    drive by default) with ``J_l`` the mean over the joints of the diagonal of the rigid
    model's mass matrix there, payload on, without the robot's own ``motor_inertia`` (as
    docs/drive.md takes the home pose's for ``thesis-circle-drive-compensated``)."""
    drive = drive_preset(plan.limits.preset) if drive is None else drive
    q = plan.states(np.array([plan.moves[0].duration]))["q"][0]
    m, _, _ = RigidModel(plan.robot).terms(q, np.zeros(3))
    link = float(np.mean(np.diag(m))) - plan.robot.motor_inertia
    return drive.gear_frequency(link)


def cycle_scenario(
    plan: CyclePlan,
    controller: str,
    *,
    cycles: int,
    torque_mode: bool = False,
    compensated: bool = False,
) -> Any:
    """The closed-loop scenario of ``plan`` (module docs) with ``controller`` (a name, or
    ``name:key=value...`` with gains), ``cycles`` cycles long (at least 2.5 s, the run
    metrics' window). ``torque_mode``: the reference loop without the drive chain, an
    ideal torque source within ``N k_t i_peak`` with the drive's rotor on the link (the
    same delay, no gear, no encoder). ``compensated``: the drive with delay and gear
    compensation and the notch at :func:`gear_notch` (module docs)."""
    if torque_mode and compensated:
        raise ValueError("the compensated drive is a drive: not with torque_mode")
    name, gains = parse_controller(controller)
    base = load_scenario("thesis-circle-drive")
    lim = plan.limits
    drive = drive_preset(lim.preset)
    extra: dict[str, Any] = {}
    if compensated:
        comp = load_scenario(COMPENSATED)
        drive = drive.replace(
            notch_frequency=gear_notch(plan, drive), notch_damping=comp.drive.notch_damping
        )
        extra = {
            "delay_compensation": comp.delay_compensation,
            "gear_compensation": comp.gear_compensation,
            "gear_side_torque": comp.gear_side_torque,
        }
    n = max(cycles, math.ceil(2.5 / plan.cycle_time))
    # the scenario's robot is the controller's model: with the payload and the rotor;
    # on the drive the plant gets its own rotor back through the mismatch's inertia scale
    own = plan.robot.motor_inertia
    model_robot = plan.robot.replace(motor_inertia=own + lim.reflected_inertia)
    scale = 1.0 if torque_mode else own / (own + lim.reflected_inertia)
    sc = dataclasses.replace(
        base,
        name=f"cycle-{name}",
        robot=model_robot,
        trajectory=PlanTrajectory(plan),
        drive=drive_preset("ideal") if torque_mode else drive,
        mismatch=ModelMismatch(inertia_scale=scale),
        disturbance=None,
        controller_model=ControllerModel.RIGID,
        torque_limit=drive.ratio * drive.torque_constant * drive.peak_current,
        duration=math.ceil(n * plan.cycle_time / base.dt) * base.dt,
        description=f"pick-and-place cycle of {plan.robot.name} on {lim.preset}"
        + (", compensated" if compensated else ""),
        **extra,
    )
    return sc.with_controller(name, **gains)


def _settling(t: FloatArray, dist: FloatArray, tol: float) -> float | None:
    """Time from ``t[0]`` after which ``dist`` stays below ``tol`` [s]; None if it never
    does (the last sample above it)."""
    above = np.nonzero(dist >= tol)[0]
    if above.size == 0:
        return 0.0
    if above[-1] == dist.size - 1:
        return None
    return float(t[above[-1] + 1] - t[0])


def cycle_metrics(result: Any, plan: CyclePlan) -> dict[str, Any]:
    """The closed loop's numbers over its last full cycle (module docs)."""
    period = plan.cycle_time
    t = result.t
    start = (math.floor((t[-1] + 1e-9) / period) - 1) * period
    t1, dwell = plan.moves[0].duration, plan.dwell
    t3 = t1 + dwell + plan.moves[1].duration
    local = t - start
    in_cycle = (local >= 0) & (local < period)
    moving = in_cycle & ((local < t1) | ((local >= t1 + dwell) & (local < t3)))
    err = np.linalg.norm(result.p - result.p_ref, axis=1)
    place = plan.gate.end
    at_place = in_cycle & (local >= t1) & (local < t1 + dwell)
    dist = np.linalg.norm(result.p[at_place] - place, axis=1)
    tp = t[at_place]
    late = tp >= tp[0] + 0.5 * dwell
    out: dict[str, Any] = {
        "path_error_max_mm": 1e3 * float(err[moving].max()),
        "path_error_rms_mm": 1e3 * float(np.sqrt(np.mean(err[moving] ** 2))),
        "residual_vibration_mm": 1e3 * float(dist[late].max()),
    }
    for tol in TOLERANCES:
        s = _settling(tp, dist, tol)
        out[f"settle_{tol * 1e3:g}mm_s"] = s
    lim = plan.limits
    # torque mode: the current an ideal gear of the drive's ratio would need
    current = (
        result.current
        if result.current is not None
        else result.tau / (lim.ratio * lim.torque_constant)
    )
    if current is not None:
        rms = np.sqrt(np.mean(current[in_cycle] ** 2, axis=0))
        out["rms_current_A"] = rms.tolist()
        out["continuous_current_A"] = plan.limits.continuous_current
        out["thermally_sustainable"] = bool(rms.max() <= plan.limits.continuous_current)
    moves = sum(m.duration for m in plan.moves)
    for tol in TOLERANCES:  # picks per minute against the placing precision
        settle = out[f"settle_{tol * 1e3:g}mm_s"]
        cycle = None if settle is None else moves + 2.0 * settle
        out[f"picks_per_minute_{tol * 1e3:g}mm"] = None if cycle is None else 60.0 / cycle
        if tol == TOLERANCES[0]:
            out["settled_cycle_time_s"] = cycle
    return out


def track_cycle(
    plan: CyclePlan,
    controllers: list[str],
    out: str | Path | None = None,
    *,
    dwell: float = 0.3,
    cycles: int = 3,
    loop: str = "drive",
) -> list[dict[str, Any]]:
    """Track ``plan`` (with a rest of ``dwell`` [s] at each end) with each of
    ``controllers`` (names, or ``name:key=value...``) on ``loop`` (one of :data:`LOOPS`);
    one row of :func:`cycle_metrics` each, and a run folder ``out/<controller>[-loop]``
    each when ``out`` is given."""
    if loop not in LOOPS:
        raise ValueError(f"loop must be one of {', '.join(LOOPS)}, got {loop!r}")
    held = plan.with_dwell(dwell)
    rows = []
    for spec in controllers:
        sc = cycle_scenario(
            held,
            spec,
            cycles=cycles,
            torque_mode=loop == "torque mode",
            compensated=loop == "compensated drive",
        )
        result = simulate(sc)
        row = {"controller": spec, "loop": loop, **cycle_metrics(result, held)}
        if sc.drive.notch_frequency > 0:
            row["notch_frequency_Hz"] = sc.drive.notch_frequency
        if out is not None:
            tail = "" if loop == "drive" else "-" + loop.replace(" ", "-")
            folder = spec.replace(":", "_").replace("=", "-") + tail
            result.save(Path(out) / folder)
        rows.append(row)
    return rows


def _fmt(value: Any, scale: float = 1.0, digits: str = ".3f") -> str:
    return "–" if value is None else format(scale * value, digits)


def closed_loop_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table."""
    lines = [
        "| controller | loop | settle 0.1 mm [ms] | settle 0.05 mm [ms] "
        "| path error max / RMS [mm] "
        "| residual vibration [mm] | RMS current [A] (rating) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        cur = r.get("rms_current_A")
        current = "–" if cur is None else f"{max(cur):.2f} ({r['continuous_current_A']:.2f})"
        lines.append(
            f"| {r['controller']} | {r['loop']} | {_fmt(r['settle_0.1mm_s'], 1e3, '.1f')} | "
            f"{_fmt(r['settle_0.05mm_s'], 1e3, '.1f')} | {r['path_error_max_mm']:.2f} / "
            f"{r['path_error_rms_mm']:.2f} | {r['residual_vibration_mm']:.3f} | {current} |"
        )
    return "\n".join(lines)


def write_closed_loop(folder: str | Path, rows: list[dict[str, Any]]) -> None:
    """``closed_loop.json`` (the rows) and ``closed_loop.md`` (the table) in ``folder``."""
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "closed_loop.json", {"runs": rows})
    write_text(out / "closed_loop.md", closed_loop_table(rows) + "\n")
