"""Throughput of the batch engine against the single-run path, in the same process.

Measures simulated robot-seconds per wall-second on ``thesis-circle`` (10 s, ANFTSMC,
continuous control) for

* the single-run path: ``deltarobot.simulate`` once per sampled scenario (reference,
  loop and result; metrics computed), one run at a time;
* one run per batch: :func:`deltarobot.studies.run_jobs` on one job at a time (the
  reference computed once and shared, one core);
* the batch engine: :func:`deltarobot.studies.run_chunk` over a Monte Carlo plan in
  chunks of ``--chunk`` runs (sampling, a run per thread on all cores, metrics per run);
* the whole study: :func:`deltarobot.studies.run_montecarlo` into a temporary folder
  (CSV appended and fsync-ed per chunk, summary; no figures).

Wall time, not CPU time: the batch path is parallel. The machine is shared, so each
number is the best of ``--repeat`` measurements. Compilation is paid before timing.

Run: ``.venv/bin/python benchmarks/bench_batch.py [--n 64] [--chunk 32] [--repeat 2]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time

import numba

import deltarobot as dr
from deltarobot.studies import (
    MonteCarloPlan,
    parse_vary,
    run_chunk,
    run_jobs,
    run_montecarlo,
    sample,
)
from deltarobot.studies.runner import chunks

VARY = ("mass_scale=0.2", "payload=0:0.5", "disturbance_scale=0.3", "disturbance_phase=pi")


def best_wall(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="thesis-circle")
    ap.add_argument("--n", type=int, default=64, help="runs of the batch measurement")
    ap.add_argument("--single", type=int, default=6, help="runs of the single-run measurement")
    ap.add_argument("--chunk", type=int, default=32)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()

    base = dr.load_scenario(args.scenario)
    specs = parse_vary(VARY)
    plan = MonteCarloPlan(base, specs, 0, args.n)
    print(
        f"{args.scenario}: {base.controller_name}, {base.mode.value}, {base.duration:g} s at "
        f"dt = {base.dt:g} s; numba threads {numba.get_num_threads()}, "
        f"{os.cpu_count()} CPUs; load average {os.getloadavg()[0]:.2f}"
    )

    # compile both paths before timing
    t0 = time.perf_counter()
    warm = dataclasses.replace(base, duration=2.5)
    dr.simulate(warm)
    run_chunk(MonteCarloPlan(warm, specs, 0, 2), [0, 1])
    print(f"warm-up (compilation or cache load): {time.perf_counter() - t0:.1f} s")

    scenarios = [sample(base, specs, 0, i).scenario for i in range(args.single)]

    def single() -> None:
        for sc in scenarios:
            dr.simulate(sc).metrics  # noqa: B018 - the metrics are part of the work

    jobs = [plan.prepare(i).job for i in range(args.single)]

    def one_by_one() -> None:
        for job in jobs:
            run_jobs([job])

    def batch() -> None:
        for c in chunks(list(range(args.n)), args.chunk):
            run_chunk(plan, c)

    def study() -> None:
        with tempfile.TemporaryDirectory() as tmp:
            run_montecarlo(
                base, args.n, 0, VARY, tmp, chunk=args.chunk, progress=False, figures=False
            )

    t_single = best_wall(single, args.repeat)
    t_one = best_wall(one_by_one, args.repeat)
    t_batch = best_wall(batch, args.repeat)
    t_study = best_wall(study, args.repeat)
    rs_single = args.single * base.duration / t_single
    rs_one = args.single * base.duration / t_one
    rs_batch = args.n * base.duration / t_batch
    rs_study = args.n * base.duration / t_study
    print(f"{'path':34s} {'runs':>5s} {'wall [s]':>9s} {'robot-s/s':>10s}")
    print(
        f"{'single-run simulate() (baseline)':34s} {args.single:5d} {t_single:9.2f} "
        f"{rs_single:10.0f}"
    )
    print(f"{'one run per batch (ref. shared)':34s} {args.single:5d} {t_one:9.2f} {rs_one:10.0f}")
    print(f"{'batch engine (run_chunk)':34s} {args.n:5d} {t_batch:9.2f} {rs_batch:10.0f}")
    print(f"{'Monte Carlo study (CSV, summary)':34s} {args.n:5d} {t_study:9.2f} {rs_study:10.0f}")
    print(f"batch / single: {rs_batch / rs_single:.2f}x; load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
