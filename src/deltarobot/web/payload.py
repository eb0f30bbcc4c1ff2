"""A run as the JSON the browser viewer draws: scopes, 3-D frames and tables.

Arrays travel as base64 of little-endian float32 (``{"f32": "..."}``), about a third of
the size of decimal text and decoded by the page without parsing; NaN marks breaks
between polyline segments. Lengths in the 3-D frames are metres; the scopes carry their
own units (mrad, mm, N m, A).
"""

from __future__ import annotations

import base64
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..metrics import Metrics
from ..report.skeleton import skeleton
from ..report.tables import claims_not_applicable, metrics_rows, precision_claims
from ..run_folder import sliding_unit
from ..sim.result import SimulationResult

#: most 3-D frames per run (the time slider's steps)
MAX_FRAMES = 401
#: colours of joint / axis 1, 2, 3 in every scope (colour-blind safe)
COLOURS = ("#0072B2", "#D55E00", "#009E73")


def f32(values: ArrayLike) -> dict[str, str]:
    """``values`` flattened as ``{"f32": base64 of little-endian float32}``."""
    arr = np.ascontiguousarray(np.asarray(values, dtype="<f4").ravel())
    return {"f32": base64.b64encode(arr.tobytes()).decode("ascii")}


def _stride(n: int, max_points: int | None) -> int:
    return 1 if not max_points or n <= max_points else math.ceil(n / max_points)


def scopes(result: SimulationResult, max_points: int | None = None) -> list[dict[str, Any]]:
    """The scope panels of one run: joint errors [mrad], XYZ errors [mm], torques [N m],
    sliding variables (rad/s for CSMC, rad for the terminal surfaces and baselines, ""
    for a Python controller), drive currents [A] where a drive ran; every ``stride``-th sample
    when ``max_points`` is given (the same ``t`` for every panel)."""
    k = _stride(len(result.t), max_points)
    controller = str(result.info.get("controller", ""))
    panels: list[tuple[str, str, str, Any, float]] = [
        ("joint_errors", "Joint tracking error", "mrad", result.q - result.q_ref, 1e3),
        ("xyz_errors", "Platform position error", "mm", result.p - result.p_ref, 1e3),
        ("torques", "Joint torque", "N m", result.tau, 1.0),
        ("sliding", "Sliding variable σ", sliding_unit(controller), result.s, 1.0),
    ]
    if result.current is not None:
        panels.append(("currents", "Motor current", "A", result.current, 1.0))
    names = {"xyz_errors": ("x", "y", "z")}
    out = []
    for key, title, unit, data, scale in panels:
        labels = names.get(key, ("joint 1", "joint 2", "joint 3"))
        series = [
            {"name": labels[j], "color": COLOURS[j], "y": f32(scale * data[::k, j])}
            for j in range(3)
        ]
        out.append({"id": key, "title": title, "unit": unit, "series": series})
    return out


def finite_samples(result: SimulationResult) -> int:
    """How many samples from the start have finite ``q`` and ``p`` (at least 1)."""
    ok = np.asarray(np.isfinite(result.q).all(axis=1) & np.isfinite(result.p).all(axis=1))
    return max(1, ok.size if ok.all() else int(np.argmin(ok)))


def frames(result: SimulationResult, max_frames: int = MAX_FRAMES) -> dict[str, Any]:
    """The robot at up to ``max_frames`` evenly spaced samples, for the time slider (of
    a diverged run, only the samples before the first non-finite one).

    ``arms`` (n, 8, 3), ``forearms`` (n, 17, 3), ``platform`` (n, 4, 3) and ``elbows``
    (n, 3, 3) [m], flattened; ``t`` (n,) [s]; ``base`` (4, 3) and ``joints`` (3, 3) fixed.
    """
    n = finite_samples(result)
    idx = np.unique(np.round(np.linspace(0, n - 1, min(n, max_frames))).astype(int))
    sk = skeleton(result.robot, result.q[idx], result.p[idx])
    return {
        "n": len(idx),
        "t": f32(result.t[idx]),
        "arms": f32(sk.arm_polyline()),
        "forearms": f32(sk.forearm_polyline()),
        "platform": f32(sk.platform),
        "elbows": f32(sk.elbows),
        "base": sk.base.tolist(),
        "joints": sk.joints.tolist(),
    }


def metrics_table(metrics: Mapping[str, Metrics]) -> dict[str, Any]:
    """The standard metrics table (header, rows of text), as the terminal prints it."""
    header, rows = metrics_rows(metrics)
    return {"header": header, "rows": rows}


def claims_rows(m: Metrics) -> list[dict[str, Any]]:
    """The thesis's precision claims against one run's metrics: claim, measured, holds."""
    return [
        {"claim": c.claim, "measured": c.measured, "holds": c.holds} for c in precision_claims(m)
    ]


def run_payload(
    result: SimulationResult,
    label: str,
    *,
    max_points: int | None = None,
    max_frames: int = MAX_FRAMES,
) -> dict[str, Any]:
    """One run for the viewer: ``t`` [s], ``scopes``, 3-D ``frames``, the path (desired
    and actual [m], at most ``4 * max_frames`` points each), metrics, and the thesis's
    claims (or, where they do not apply to the run, ``claims_note`` says why).

    ``max_points`` thins the scopes to every k-th sample (None: every sample; the report
    keeps them all for zooming, the live page thins them for speed).
    """
    n = len(result.t)
    k = _stride(n, max_points)
    kp = _stride(n, 4 * max_frames)
    m = result.metrics
    why = claims_not_applicable(result.info)
    return {
        "label": label,
        "t": f32(result.t[::k]),
        "scopes": scopes(result, max_points),
        "frames": frames(result, max_frames),
        "path": f32(result.p[::kp]),
        "path_ref": f32(result.p_ref[::kp]),
        "metrics": metrics_table({label: m}),
        "claims": [] if why else claims_rows(m),
        "claims_note": f"Thesis claims not checked: {why}." if why else "",
    }


def page_payload(
    runs: Sequence[dict[str, Any]],
    *,
    title: str,
    subtitle: str = "",
    tables: Sequence[Mapping[str, Any]] = (),
    notes: Sequence[str] = (),
) -> dict[str, Any]:
    """What one page shows: a title, one or more runs (a selector when several), extra
    ``tables`` (``{"caption", "header", "rows"}``) and notes."""
    if not runs:
        raise ValueError("page_payload needs at least one run")
    return {
        "title": title,
        "subtitle": subtitle,
        "runs": list(runs),
        "tables": [dict(t) for t in tables],
        "notes": list(notes),
    }
