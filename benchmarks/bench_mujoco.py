"""Cost of the MuJoCo plant per physics step and per simulated second.

For each integrator (RK4, Euler) and timestep (0.25 ms, 1 ms) it measures, in the same
run and on the same model:

* ``mj_step(m, d, N)``: N steps inside C, the floor;
* ``mj_step`` called once per step from a Python loop;
* ``MujocoPlant.step(tau, timestep)`` from a Python loop (torques written, state
  read back through index arrays);
* the same with a PD law in plain Python floats computing ``tau`` each step, a
  stand-in for a cheap controller;
* the closed loop of ``simulate()`` on the MuJoCo plant (``thesis-circle-digital``:
  ANFTSMC sampled at 1 kHz over 0.25 ms physics; and ``thesis-circle-drive-compensated``,
  DOB-CSMC with the drive chain), one compiled kernel that calls ``mj_step`` itself, beside
  ``mj_step(m, d, N)`` of the same number of physics steps on the same model.

Each row is the best of several samples taken in turns over all rows, which keeps a
busy moment of a shared machine from spoiling one row. Run:
``.venv/bin/python benchmarks/bench_mujoco.py [--preset NAME] [--seconds S] [--repeats N]``.
Numbers are wall-clock and depend on the machine; compare rows of one run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from deltarobot import RigidModel, inverse_kinematics, presets
from deltarobot.plants.mujoco import Integrator, MujocoPlant


def bench(robot_name: str, seconds: float, repeats: int) -> list[tuple[str, float, str, float]]:
    """Per-step wall time of every (integrator, timestep, loop), the best of ``repeats``
    rounds; the rounds go over all rows in turn, so a busy moment of the machine spoils
    one sample of each row rather than every sample of one."""
    import mujoco

    robot = presets.get(robot_name)
    theta0 = inverse_kinematics(robot, robot.home_position())
    hold = RigidModel(robot).gravity(theta0)
    cases = []
    for integrator in (Integrator.RK4, Integrator.EULER):
        for ts in (2.5e-4, 1e-3):
            plant = MujocoPlant(robot, timestep=ts, integrator=integrator)
            m, d = plant.model, plant.data

            def raw_c(k, m=m, d=d):
                mujoco.mj_step(m, d, k)

            def raw_loop(k, m=m, d=d):
                step = mujoco.mj_step
                for _ in range(k):
                    step(m, d)

            def plant_loop(k, plant=plant, ts=ts):
                step = plant.step
                for _ in range(k):
                    step(hold, ts)

            def plant_pd(k, plant=plant, ts=ts):
                step = plant.step
                g0, g1, g2 = (float(x) for x in hold)
                r0, r1, r2 = (float(x) for x in theta0)
                kp, kd = 50.0, 5.0
                q, dq = plant.state()
                for _ in range(k):
                    q0, q1, q2 = q
                    v0, v1, v2 = dq
                    tau = (
                        g0 + kp * (r0 - q0) - kd * v0,
                        g1 + kp * (r1 - q1) - kd * v1,
                        g2 + kp * (r2 - q2) - kd * v2,
                    )
                    q, dq = step(tau, ts)

            for label, fn in (
                ("mj_step(m, d, N) in C", raw_c),
                ("mj_step, Python loop", raw_loop),
                ("MujocoPlant.step loop", plant_loop),
                ("step + PD in Python", plant_pd),
            ):
                cases.append((integrator.value, ts, label, fn, plant))
    best = [float("inf")] * len(cases)
    for _ in range(repeats):
        for j, (_, ts, _, fn, plant) in enumerate(cases):
            n = max(10, round(seconds / ts))
            plant.reset(theta0, np.zeros(3))
            t0 = time.perf_counter()
            fn(n)
            best[j] = min(best[j], (time.perf_counter() - t0) / n)
    return [(c[0], c[1], c[2], b) for c, b in zip(cases, best, strict=True)]


def closed_loop(repeats: int) -> list[tuple[str, int, float, float]]:
    """Per scenario: the physics steps, the best loop time of ``simulate()`` [s] and the
    best ``mj_step(m, d, N)`` of as many steps on the same model holding the start pose
    against gravity [s], taken in turns."""
    import dataclasses

    import mujoco

    from deltarobot import load_scenario, simulate
    from deltarobot.scenarios import PlantKind

    rows = []
    for name in ("thesis-circle-digital", "thesis-circle-drive-compensated"):
        sc = dataclasses.replace(load_scenario(name), plant=PlantKind.MUJOCO, duration=2.0)
        simulate(sc)  # compiled (or loaded from the cache) before timing
        n = round(sc.duration / sc.plant_timestep)
        plant = MujocoPlant(sc.mismatch.apply(sc.robot), timestep=sc.plant_timestep)
        q0 = simulate(dataclasses.replace(sc, duration=0.01)).q[0]
        hold = RigidModel(plant.robot).gravity(q0)  # the raw steps hold the start pose
        loop = raw = float("inf")
        for _ in range(repeats):
            loop = min(loop, simulate(sc).info["loop_time_s"])
            plant.reset(q0, np.zeros(3))
            plant.data.qfrc_applied[plant._dadr] = hold
            t0 = time.perf_counter()
            mujoco.mj_step(plant.model, plant.data, n)
            raw = min(raw, time.perf_counter() - t0)
        rows.append((name, n, loop, raw))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="thesis", choices=presets.NAMES)
    parser.add_argument("--seconds", type=float, default=0.1, help="simulated seconds per sample")
    parser.add_argument("--repeats", type=int, default=9, help="samples per row")
    args = parser.parse_args()
    rows = bench(args.preset, args.seconds, args.repeats)
    print(
        f"MuJoCo plant, {args.preset}: best of {args.repeats} samples of "
        f"{args.seconds:g} simulated s"
    )
    print(f"{'integrator':10s} {'step':>7s}  {'what':24s} {'us/step':>9s} {'ms/sim s':>9s}")
    base: dict[tuple[str, float], float] = {}
    for integ, ts, label, per in rows:
        key = (integ, ts)
        base.setdefault(key, per)
        ratio = per / base[key]
        print(
            f"{integ:10s} {ts * 1e3:5.2f}ms  {label:24s} {per * 1e6:9.1f} {per / ts * 1e3:9.1f}"
            f"   x{ratio:.2f} of C"
        )
    print("\nclosed loop of simulate() on the MuJoCo plant (controller at 1 kHz, physics 0.25 ms)")
    for name, n, loop, raw in closed_loop(max(3, args.repeats // 3)):
        print(
            f"{name:32s} {n} steps: loop {loop * 1e3:7.1f} ms   mj_step(m, d, {n}) "
            f"{raw * 1e3:7.1f} ms   x{loop / raw:.2f} of C"
        )


if __name__ == "__main__":
    main()
