"""A Monte Carlo study end to end through the CLI, this engine beside an earlier one.

Runs ``deltarobot montecarlo SCENARIO --n N --seed 1 --vary mass_scale=0.2 --out D`` as a
user does (a new process: imports, cache load, the study, its CSV, summary, report and
figures) and prints simulated robot-seconds per wall-second (``N × duration / wall``)
for this checkout's ``src`` and for the ``src`` of an earlier commit (``--baseline``,
taken with ``git archive`` into a temporary folder, so the repository is not touched),
alternating the two so that both see the same load. Each process's numba cache is warmed
by a first, short study that is not timed. The wall time includes process start and
writing the results; the rate the CLI itself prints (compilation left out) is shown too.

Run: ``.venv/bin/python benchmarks/bench_montecarlo_cli.py [--n 1000] [--scenario
thesis-circle] [--baseline 09bc462] [--repeat 2]``.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import deltarobot as dr

ROOT = Path(__file__).resolve().parents[1]
RATE = re.compile(r"\((\d+) simulated robot-seconds per wall-second")


def export_src(ref: str, into: Path) -> Path:
    """The ``src`` folder of commit ``ref``, extracted under ``into``."""
    archive = into / "src.tar"
    subprocess.run(
        ["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(archive), ref, "src"],
        check=True,
    )
    with tarfile.open(archive) as tar:
        tar.extractall(into, filter="data")
    return into / "src"


def study(src: Path, scenario: str, n: int, out: Path) -> tuple[float, str]:
    """Wall seconds of one CLI study with ``src`` on the path, and the rate it printed."""
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, "-m", "deltarobot", "montecarlo", scenario, "--n", str(n)]
    cmd += ["--seed", "1", "--vary", "mass_scale=0.2", "--out", str(out)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{src}: montecarlo failed\n{done.stderr}")
    printed = RATE.search(done.stdout)
    return wall, printed.group(1) if printed else "?"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="thesis-circle")
    ap.add_argument("--n", type=int, default=1000, help="runs of the timed study")
    ap.add_argument("--baseline", default="09bc462", help="commit of the engine to compare")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        (work / "base").mkdir()
        engines = {
            "this checkout": ROOT / "src",
            f"baseline {args.baseline}": export_src(args.baseline, work / "base"),
        }
        for e, src in enumerate(engines.values()):  # warm each engine's numba cache
            study(src, args.scenario, 4, work / f"warm-{e}")
        best = dict.fromkeys(engines, (float("inf"), "?"))
        for r in range(args.repeat):
            for e, (label, src) in enumerate(engines.items()):
                wall, printed = study(src, args.scenario, args.n, work / f"run-{r}-{e}")
                if wall < best[label][0]:
                    best[label] = (wall, printed)
        duration = dr.load_scenario(args.scenario).duration
        robot_s = args.n * duration
        print(
            f"montecarlo {args.scenario} --n {args.n} (x {duration:g} s), end to end "
            f"through the CLI, best of {args.repeat}; load average {os.getloadavg()[0]:.2f}"
        )
        for label, (wall, printed) in best.items():
            print(
                f"  {label:<22} {wall:6.1f} s  {robot_s / wall:6.0f} robot-s per wall-s "
                f"(the CLI's own rate: {printed})"
            )


if __name__ == "__main__":
    main()
