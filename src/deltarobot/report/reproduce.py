"""``deltarobot reproduce``: the thesis's claims beside what this project measures."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import MissingExtraError
from ..metrics import Metrics
from ..run_folder import write_text
from ..scenarios import PlantKind, Scenario, load_with_overrides
from ..sim import simulate
from ..sim.result import SimulationResult
from .figures import compare_figures
from .outputs import check_folder
from .tables import (
    CLAIM_CONVERGENCE_S,
    CLAIM_JOINT_RMS_RAD,
    CLAIM_XY_RMS_M,
    claims_table,
    markdown_table,
    metrics_rows,
    precision_claims,
)

#: the drive as a servo engineer sets it up: a notch at the gear's mode, delay and gear
#: compensation (the rows of the controllers beyond the thesis, docs/controllers.md)
SERVO = "thesis-circle-drive-compensated"

#: (label, scenario, controller, plant) of every run the reproduction makes; the drive rows
#: (docs/drive.md) leave the thesis's ideal world: a 1 kHz drive with one cycle of delay,
#: a motor encoder behind a gear, an unknown 0.3 kg payload
RUNS: tuple[tuple[str, str, str, PlantKind], ...] = (
    ("anftsmc (tuned)", "thesis-circle", "anftsmc", PlantKind.RIGID),
    ("anftsmc-thesis (published gains)", "thesis-circle", "anftsmc-thesis", PlantKind.RIGID),
    ("csmc (tuned)", "thesis-circle", "csmc", PlantKind.RIGID),
    ("csmc-thesis (Table 5.2, SI)", "thesis-circle", "csmc-thesis", PlantKind.RIGID),
    ("anftsmc (tuned), figure-8", "thesis-figure8", "anftsmc", PlantKind.RIGID),
    ("anftsmc (tuned), 1 kHz sampled", "thesis-circle-digital", "anftsmc", PlantKind.RIGID),
    (
        "anftsmc (tuned), maxon drive, precision gear",
        "thesis-circle-drive",
        "anftsmc",
        PlantKind.RIGID,
    ),
    ("csmc (tuned), maxon drive, precision gear", "thesis-circle-drive", "csmc", PlantKind.RIGID),
    ("anftsmc (tuned), MuJoCo plant", "thesis-circle", "anftsmc", PlantKind.MUJOCO),
    *(
        (f"{name}, compensated drive", SERVO, name, PlantKind.RIGID)
        for name in ("dob-csmc", "dob-anftsmc", "tde-nftsmc", "super-twisting", "tv-nftsmc")
    ),
    ("dob-csmc, compensated drive, MuJoCo plant", SERVO, "dob-csmc", PlantKind.MUJOCO),
)


@dataclass(frozen=True)
class Reproduction:
    """The runs of a reproduction and the Markdown report written from them."""

    results: dict[str, SimulationResult]
    markdown: str

    @property
    def metrics(self) -> dict[str, Metrics]:
        """Metrics of every run by label."""
        return {k: r.metrics for k, r in self.results.items()}


def _chattering_claim(m: dict[str, Metrics], anftsmc: str, csmc: str) -> str:
    a, c = m[anftsmc], m[csmc]
    ja, jc = max(a.rms_joint_error_rad), max(c.rms_joint_error_rad)
    holds = a.chattering_Nm_per_s < c.chattering_Nm_per_s
    verdict = "holds" if holds else "**does not hold**"
    return (
        f"| less chattering than CSMC: {anftsmc} vs {csmc} | {a.chattering_Nm_per_s:.3g} vs "
        f"{c.chattering_Nm_per_s:.3g} N m/s at joint RMS {ja:.2e} vs {jc:.2e} rad | {verdict} |"
    )


def _scenario(
    name: str, controller: str, plant: PlantKind, duration: float | None, overrides: Sequence[str]
) -> Scenario:
    """One run of :data:`RUNS`: the built-in ``name`` with ``controller`` (its own gains),
    ``plant`` and ``duration``, then ``overrides`` (``--set KEY=VALUE``)."""
    values: dict[str, object] = {"plant.model": plant.value}
    if duration is not None:
        values["simulation.duration"] = duration
    return load_with_overrides(name, controller=controller, values=values, items=overrides)[0]


def reproduce(
    out: str | Path, duration: float | None = None, overrides: Sequence[str] = ()
) -> Reproduction:
    """Run every configuration of :data:`RUNS`, write figures and ``reproduce.md`` into ``out``.

    ``duration`` shortens the runs (for quick checks); the claims need at least 2 s.
    ``overrides`` (``KEY=VALUE`` items, see :func:`~deltarobot.scenarios.apply_overrides`)
    change every run's scenario.
    """
    out = Path(out)
    check_folder(out)  # before the runs: an unusable folder is reported at once
    results: dict[str, SimulationResult] = {}
    skipped = []
    for label, scenario, controller, plant in RUNS:
        sc = _scenario(scenario, controller, plant, duration, overrides)
        try:
            results[label] = simulate(sc)
        except MissingExtraError as exc:  # the MuJoCo row needs the optional extra
            skipped.append(f"{label}: skipped ({exc})")
    m = {k: r.metrics for k, r in results.items()}
    circle = [
        k
        for k, (_, s, _, plant) in zip(results, RUNS, strict=True)
        if s == "thesis-circle" and plant is PlantKind.RIGID
    ]
    compare_figures([results[k] for k in circle], circle, out)
    header, rows = metrics_rows(m)
    lines = [
        "# Reproducing the thesis's claims",
        "",
        "Every run: thesis robot in SI, exact rigid plant, nominal lumped model in the "
        "controller, §5.8 disturbance (N·in read and converted), RK4 at 1 ms, start at rest on "
        "the path (the MuJoCo row: the closed-chain plant at 0.25 ms, the controller at that "
        "rate; the drive rows: `thesis-circle-drive`, the thesis's maxon RE 40 with its "
        "amplifier behind a precision planetary gear, 1 kHz position loop with one cycle of "
        "measurement delay, 4,096-count motor encoder, unknown 0.3 kg payload, docs/drive.md). "
        "Claims: converged before "
        f"{CLAIM_CONVERGENCE_S:g} s, joint RMS ≤ {CLAIM_JOINT_RMS_RAD:g} rad, X and Y RMS ≤ "
        f"{CLAIM_XY_RMS_M * 1e3:.3f} mm (0.01 in).",
        "",
        "## Metrics",
        "",
        markdown_table(header, rows),
        "",
    ]
    for label in results:
        lines += [f"## {label}", "", claims_table(precision_claims(m[label])), ""]
    lines += [
        "## Chattering, at each pair's own precision",
        "",
        "| claim | measured | verdict |",
        "|---|---|---|",
        _chattering_claim(m, "anftsmc (tuned)", "csmc (tuned)"),
        _chattering_claim(m, "anftsmc-thesis (published gains)", "csmc-thesis (Table 5.2, SI)"),
        "",
        "The two rows compare controllers at their own precision (see the RMS column); "
        "the fair comparison at equal precision is over the gains: `deltarobot pareto` "
        "(docs/studies.md) finds CSMC dominating when both are sampled at 1 kHz and "
        "ANFTSMC chattering less only in a band of precision when both run continuously. "
        "The published ANFTSMC gains fall short in consistent SI units: their steady error "
        "scales with disturbance / (M k), and η = 1.3 rad/s² is far below the disturbance's "
        "≈ 7 rad/s² at the joints. Table 5.2's CSMC gains, rescaled like the inertias, are "
        "stable but weak. See docs/thesis-readings.md.",
        "",
    ]
    lines += [
        "## Beyond the thesis, on the real drive",
        "",
        f"The rows `… compensated drive` run `{SERVO}`: `thesis-circle-drive` with a notch "
        "filter at the gear's 127 Hz mode, the controller aligning its reference with its "
        "delayed measurement and taking the gear's expected deflection off the motor "
        "encoder's reading, and the controllers beyond the thesis with their sets tuned on "
        "the drive (docs/controllers.md: the tuning, the fronts, the Monte Carlo study and "
        "why the targets of 0.1 mrad and 0.05 mm are out of feedback's reach on this drive; "
        'its "Iterative learning" reaches them by learning over repeated circles on a '
        "link-side signal, `deltarobot learn`). "
        "Super-twisting and TV-NFTSMC are at their best without the notch, whose phase lag "
        "their loops bear worse (13.4 and 39.8 mrad with delay and gear compensation alone, "
        "docs/controllers.md).",
        "",
    ]
    lines += [f"- {line}" for line in skipped]
    text = "\n".join(lines)
    write_text(out / "reproduce.md", text)
    return Reproduction(results, text)
