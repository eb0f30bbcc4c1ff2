"""Throughput of a Monte Carlo study on two local Ray nodes against the local backend.

Starts a Ray head and a second node on this machine as users start them (``ray start
--head``, ``ray start --address``; one CPU each by default), in a loopback-only network
namespace (tests/ray_two_nodes.py, which the two-node test uses too), runs
``deltarobot montecarlo`` with ``--backend ray --ray-address`` and then the same study
with the local backend, in the same minutes, and prints both side by side: simulated
robot-seconds per wall-second, runs × duration / wall time, for the whole command
(start-up, joining the cluster, loading the kernels, writing the folder) and as the
study itself reports it (its runs only). Both nodes share this machine's cores, so on a
small machine the cluster can only add overhead; the figure says what that costs.

Run: ``.venv/bin/python benchmarks/bench_ray_cluster.py [--n 64] [--duration 10]
[--chunk 16]``. Where no such namespace can be made, it says why and exits 0.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from ray_two_nodes import namespace_problem, run_isolated

VARY = ("mass_scale=0.2", "payload=0:0.5", "disturbance_scale=0.3", "disturbance_phase=pi")
#: what a study prints: ``ran 64 runs in 1.2 s (532 simulated robot-seconds per ...``
RAN = re.compile(r"ran (\d+) runs in ([\d.]+) s \((\d+) simulated robot-seconds")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="thesis-circle")
    ap.add_argument("--n", type=int, default=64, help="runs of the study")
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument("--chunk", type=int, default=16, help="runs per batch (a Ray task)")
    ap.add_argument("--cpus-per-node", type=int, default=1)
    args = ap.parse_args()

    problem = namespace_problem()
    if problem:
        print(f"skipped: {problem}")
        return 0
    options = ["--scenario", args.scenario, "--n", str(args.n), "--chunk", str(args.chunk)]
    options += ["--duration", str(args.duration), "--cpus-per-node", str(args.cpus_per_node)]
    options += [f"--vary={v}" for v in VARY]
    with tempfile.TemporaryDirectory(prefix="bench-ray-") as tmp:
        report = run_isolated(Path(tmp), options, timeout=1800)
    print(
        f"{args.scenario}: {args.n} runs of {args.duration:g} s in chunks of {args.chunk}; "
        f"{os.cpu_count()} CPUs, two Ray nodes of {args.cpus_per_node} CPU each; "
        f"load average {os.getloadavg()[0]:.2f}"
    )
    robot_s = args.n * args.duration
    print(f"{'backend':<28} {'wall s':>7} {'robot-s/s':>10}   study's own figure")
    for name, label in (("ray", "ray, two local nodes"), ("local", "local (all cores)")):
        run = report[name]
        if run["returncode"] != 0:
            print(f"{label}: failed\n{run['stdout']}\n{run['stderr']}")
            return 1
        own = RAN.search(run["stdout"])
        figure = f"{own[3]} robot-s/s over {own[2]} s" if own else "-"
        wall = run["wall_s"]
        print(f"{label:<28} {wall:7.1f} {robot_s / wall:10.0f}   {figure}")
    placement = [x for x in report["ray"]["stdout"].splitlines() if x.startswith("ray: ")]
    print(*placement)
    return 0


if __name__ == "__main__":
    sys.exit(main())
