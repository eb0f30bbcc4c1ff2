"""Iterative learning judged against issue 12's targets, and its robustness.

1. ``learn`` on ``thesis-circle-drive`` and ``thesis-circle-drive-compensated`` for each
   controller of ``--controllers``, on the rigid plant (and on MuJoCo with ``--mujoco``),
   on the controller's reading and on the link: joint RMS, X/Y RMS, chattering,
   convergence and RMS current after 2 s of the last trial, beside the targets.
2. Monte Carlo (``--samples``; 0 skips it): the robustness study's samples of
   ``thesis-circle-drive-compensated`` (masses ±20 %, payload 0–0.5 kg, delay 1–2 cycles,
   gear stiffness ±30 %; seed 1, the samples ``deltarobot montecarlo`` draws), each
   learning on itself on the rigid plant (``--mc-plant mujoco``: on MuJoCo); the 95th
   percentile and the worst XY RMS before and after (X and Y combined), and the wall
   time (``--processes`` worker processes).

Run: ``.venv/bin/python benchmarks/bench_learning.py [--iterations N] [--samples N]
[--signal measured|link] [--cutoff HZ] [--no-safeguard] [--gear-side-torque N_M]
[--mujoco] [--mc-plant rigid|mujoco]``. The numbers of docs/controllers.md came from
``--samples 300 --mujoco``, ``--samples 300 --signal link`` and, with the wide gear
compensation, ``--no-judge --samples 300 --gear-side-torque 3 --cutoff 18 --no-safeguard
--iterations 16 [--signal link] [--mc-plant mujoco]`` (the judged rows of the docs are the
median and range over trials 6–16 of ``learn`` with those settings, ``--mujoco``; this
prints trial 0 and the last one).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import multiprocessing
import time
import warnings

import numpy as np

import deltarobot as dr
from deltarobot.errors import ResultWarning
from deltarobot.learning import LearningSettings, Trial, learn
from deltarobot.scenarios.scenario import GEAR_SIDE_TORQUE
from deltarobot.studies import parse_vary, sample

SCENARIOS = ("thesis-circle-drive", "thesis-circle-drive-compensated")
VARY = ("mass_scale=0.2", "payload=0:0.5", "delay_cycles=1:2", "drive_stiffness=0.3")
#: issue 12: joint RMS [rad], X and Y RMS [m], chattering [N m/s], convergence [s]
TARGETS = {"joint": 1e-4, "xy": 5e-5, "chattering": 100.0, "converged": 0.5}


def _row(label: str, tr: Trial, rating: float) -> str:
    ok = (
        tr.joint_rms_rad <= TARGETS["joint"],
        max(tr.x_rms_m, tr.y_rms_m) <= TARGETS["xy"],
        tr.chattering_Nm_per_s <= TARGETS["chattering"],
        tr.convergence_time_s < TARGETS["converged"],
        tr.rms_current_A is not None and tr.rms_current_A <= rating,
    )
    marks = "".join("+" if o else "-" for o in ok)
    current = math.nan if tr.rms_current_A is None else tr.rms_current_A
    return (
        f"{label:70s} {1e3 * tr.joint_rms_rad:7.3f} {1e3 * tr.x_rms_m:6.3f} "
        f"{1e3 * tr.y_rms_m:6.3f} {tr.chattering_Nm_per_s:7.0f} {tr.convergence_time_s:6.3f} "
        f"{current:5.2f}  {marks}"
    )


def judge(
    controllers: list[str], plants: list[str], settings: LearningSettings, side: float
) -> None:
    """Print trial 0 and the last trial of each scenario, controller, plant and signal;
    ``side``: the gear compensation's side torque [N m] where the scenario has one."""
    print(
        f"{settings.iterations} iterations, Q at {settings.cutoff_hz:g} Hz, safeguard "
        f"{'on' if settings.safeguard else 'off'}, gear side torque {side:g} N m (where the "
        "gear is compensated)"
    )
    print(
        f"{'scenario / controller / plant / signal, trial':70s} {'joint':>7s} {'X':>6s} "
        f"{'Y':>6s} {'chat':>7s} {'conv':>6s} {'I_rms':>5s}  targets (joint, XY, chat, "
        "conv, current)"
    )
    print(f"{'':70s} {'mrad':>7s} {'mm':>6s} {'mm':>6s} {'N m/s':>7s} {'s':>6s} {'A':>5s}")
    for name in SCENARIOS:
        for controller in controllers:
            base = dr.load_scenario(name).with_controller(controller)
            if base.gear_compensation:
                base = dataclasses.replace(base, gear_side_torque=side)
            rating = base.drive.continuous_current
            for plant in plants:
                for signal in ("measured", "link"):
                    start = time.perf_counter()
                    s = dataclasses.replace(settings, signal=signal)
                    res = learn(base, s, plant=plant)
                    wall = time.perf_counter() - start
                    label = f"{name} / {controller} / {plant} / {signal}"
                    if signal == "measured":
                        print(_row(f"{label}, 0", res.trials[0], rating))
                    print(_row(f"{label}, {s.iterations} ({wall:.0f} s)", res.trials[-1], rating))


def _one(job: tuple[int, LearningSettings, float, str]) -> tuple[int, float, float, float]:
    """Learn on Monte Carlo sample ``index`` (gear side torque ``side`` [N m]) on ``plant``:
    its index, the XY RMS [m] (of X and Y combined, ``hypot``, as ``deltarobot
    montecarlo`` reports it) before and after, and the joint RMS [rad] after."""
    index, settings, side, plant = job
    base = dr.load_scenario("thesis-circle-drive-compensated")
    base = dataclasses.replace(base, gear_side_torque=side)
    scenario = sample(base, parse_vary(VARY), 1, index).scenario
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResultWarning)
        res = learn(scenario, settings, plant=plant)
    first, last = res.trials[0], res.trials[-1]
    return (
        index,
        math.hypot(first.x_rms_m, first.y_rms_m),
        math.hypot(last.x_rms_m, last.y_rms_m),
        last.joint_rms_rad,
    )


def montecarlo(n: int, settings: LearningSettings, side: float, plant: str, processes: int) -> None:
    """Print the percentiles of the XY RMS before and after learning over ``n`` samples."""
    start = time.perf_counter()
    jobs = [(i, settings, side, plant) for i in range(n)]
    with multiprocessing.get_context("spawn").Pool(processes) as pool:
        rows = sorted(pool.map(_one, jobs))
    wall = time.perf_counter() - start
    before, after, joint = (np.array([r[k] for r in rows]) for k in (1, 2, 3))
    print(
        f"\nMonte Carlo, {n} samples of thesis-circle-drive-compensated ({', '.join(VARY)}; "
        f"seed 1), {settings.iterations} iterations each on the {settings.signal} signal "
        f"(Q at {settings.cutoff_hz:g} Hz, safeguard {'on' if settings.safeguard else 'off'}, "
        f"gear side torque {side:g} N m), {plant} plant: {wall:.0f} s wall on {processes} "
        "processes"
    )
    print(f"{'XY RMS [mm]':24s} {'median':>8s} {'p95':>8s} {'worst':>8s}")
    for label, v in (("before learning", before), ("after learning", after)):
        print(
            f"{label:24s} {1e3 * np.median(v):8.3f} {1e3 * np.percentile(v, 95):8.3f} "
            f"{1e3 * v.max():8.3f}"
        )
    print(
        f"{'joint RMS after [mrad]':24s} {1e3 * np.median(joint):8.3f} "
        f"{1e3 * np.percentile(joint, 95):8.3f} {1e3 * joint.max():8.3f}"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--iterations", type=int, default=LearningSettings().iterations)
    p.add_argument("--controllers", default="dob-csmc,csmc,anftsmc")
    p.add_argument("--samples", type=int, default=20, help="Monte Carlo samples (0: none)")
    p.add_argument("--signal", choices=("measured", "link"), default="measured")
    p.add_argument("--cutoff", type=float, default=LearningSettings().cutoff_hz, help="Q [Hz]")
    p.add_argument("--no-safeguard", action="store_true", help="learn from every trial")
    p.add_argument(
        "--gear-side-torque",
        type=float,
        default=GEAR_SIDE_TORQUE,
        help="the compensated set-up's controller.gear_side_torque [N m]",
    )
    p.add_argument("--processes", type=int, default=2)
    p.add_argument("--mujoco", action="store_true", help="judge on the MuJoCo plant too")
    p.add_argument(
        "--mc-plant", choices=("rigid", "mujoco"), default="rigid", help="the Monte Carlo's plant"
    )
    p.add_argument("--no-judge", action="store_true", help="the Monte Carlo study only")
    args = p.parse_args()
    settings = LearningSettings(
        iterations=args.iterations,
        signal=args.signal,
        cutoff_hz=args.cutoff,
        safeguard=not args.no_safeguard,
    )
    side = args.gear_side_torque
    if not args.no_judge:
        plants = ["rigid", "mujoco"] if args.mujoco else ["rigid"]
        with warnings.catch_warnings():  # the saturated runs say so in their figures
            warnings.simplefilter("ignore", ResultWarning)
            judge(args.controllers.split(","), plants, settings, side)
    if args.samples:
        montecarlo(args.samples, settings, side, args.mc_plant, args.processes)


if __name__ == "__main__":
    main()
