"""Time of the cycle planner, and where it goes.

Measures, on the thesis robot with ``maxon-re40-precision`` and 0.1 kg (CPU time, best
of ``--repeat``):

* ``plan_cycle`` end to end (workspace check, both moves by TOPP-RA on ``--grid``
  intervals each);
* the torque coefficients along one move (IK, Jacobians, the rigid model's terms on the
  grid), what the planner spends most on;
* ``time_optimal`` on one move (TOPP-RA with the coefficients it asks for);
* the five classic-law baselines (closed-form shortest times on 1,001 samples each).

Run: ``.venv/bin/python benchmarks/bench_cycle.py [--grid 4000] [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import deltarobot as dr
from deltarobot.cycle import baselines, plan_cycle, time_optimal


def best_cpu(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grid", type=int, default=4000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    robot, drive = dr.presets.thesis(), dr.drive_preset("maxon-re40-precision")
    plan = plan_cycle(robot, drive, grid=args.grid)  # warm: compilation, caches
    center = plan.gate.center
    path = plan.moves[0].path
    s = np.linspace(0.0, path.length, args.grid + 1)
    rows = [
        ("plan_cycle, both moves", lambda: plan_cycle(robot, drive, center=center, grid=args.grid)),
        ("torque coefficients, one move", lambda: path.coefficients(s)),
        ("time_optimal (TOPP-RA), one move", lambda: time_optimal(path, grid=args.grid)),
        ("five baselines, both moves", lambda: baselines((path, plan.moves[1].path))),
    ]
    print(
        f"thesis robot, maxon-re40-precision, 0.1 kg, grid {args.grid} (CPU, best of {args.repeat})"
    )
    for name, fn in rows:
        print(f"  {name:<36} {1e3 * best_cpu(fn, args.repeat):8.1f} ms")
    print(f"  cycle time {plan.cycle_time:.4f} s")


if __name__ == "__main__":
    main()
