"""Throughput of the vectorised inverse and forward kinematics, against baselines.

Four ways, all on one thread, best CPU time of several runs after a warm-up:

* ``deltarobot`` public API (input validation, error reporting, the compiled kernels);
* the compiled batch kernels alone;
* a plain-NumPy vectorised implementation written here (whole-array formulas);
* the thesis's appendix A/B style: a per-point Python loop (on a smaller N).

The NumPy and loop baselines are checked against the package before being timed.
Also timed: :func:`deltarobot.workspace.analyse_workspace` at its default resolution.

Run: ``.venv/bin/python benchmarks/bench_kinematics.py [N]`` (numbers are printed, not
checked; the target is >= 5 million points per second for IK and FK).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable

import numpy as np

import deltarobot as dr
from deltarobot import _kinematics_kernels as K
from deltarobot.workspace import analyse_workspace

PHI = np.radians([0.0, 120.0, -120.0])
COS, SIN = np.cos(PHI), np.sin(PHI)


def _best_of(fn: Callable[[], object], repeat: int = 5) -> float:
    """Best CPU time of ``repeat`` runs [s] (process time: other jobs do not count)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


# --- plain NumPy baseline -----------------------------------------------------------------


def numpy_ik(geom: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Elbow-out IK of points (N, 3) with whole-array NumPy (NaN where unreachable)."""
    big_r, r, rf, re = geom
    x, y, z = p[:, 0, None], p[:, 1, None], p[:, 2, None]
    xl = COS * x + SIN * y  # (N, 3): the point in each leg's frame
    yl = -SIN * x + COS * y
    dy = yl - r + big_r
    rho2 = re * re - xl * xl
    d2 = dy * dy + z * z
    with np.errstate(invalid="ignore", divide="ignore"):
        c = -(rf * rf + d2 - rho2) / (2.0 * rf * np.sqrt(d2))
        theta = np.arctan2(z, dy) + np.arccos(c)
    return np.where(theta > np.pi, theta - 2 * np.pi, theta)


def numpy_fk(geom: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Lower intersection of the three spheres, whole-array NumPy, (N, 3)."""
    big_r, r, rf, re = geom
    yl = -(big_r - r) - rf * np.cos(theta)  # (N, 3)
    c = np.stack([-SIN * yl, COS * yl, -rf * np.sin(theta)], axis=-1)  # (N, leg, xyz)
    a = c[:, 0] - c[:, 2]
    b = c[:, 1] - c[:, 2]
    n = np.cross(a, b)
    n2 = np.einsum("ij,ij->i", n, n)
    a2 = np.einsum("ij,ij->i", a, a)
    b2 = np.einsum("ij,ij->i", b, b)
    o = np.cross(a2[:, None] * b - b2[:, None] * a, n) / (2.0 * n2[:, None])
    h = np.sqrt(np.maximum(re * re - np.einsum("ij,ij->i", o, o), 0.0) / n2)
    s = np.where(n[:, 2] > 0, -h, h)
    return c[:, 2] + o + s[:, None] * n


# --- per-point loop, the appendices' way -------------------------------------------------


def loop_ik(geom: np.ndarray, p: np.ndarray) -> np.ndarray:
    big_r, r, rf, re = (float(v) for v in geom)
    out = np.empty_like(p)
    for n in range(p.shape[0]):
        x0, y0, z0 = p[n]
        for i in range(3):
            x = COS[i] * x0 + SIN[i] * y0
            y = -SIN[i] * x0 + COS[i] * y0
            dy = y - r + big_r
            d2 = dy * dy + z0 * z0
            c = -(rf * rf + d2 - (re * re - x * x)) / (2.0 * rf * math.sqrt(d2))
            t = math.atan2(z0, dy) + math.acos(c)
            out[n, i] = t - 2 * math.pi if t > math.pi else t
    return out


def loop_fk(geom: np.ndarray, theta: np.ndarray) -> np.ndarray:
    big_r, r, rf, re = (float(v) for v in geom)
    out = np.empty_like(theta)
    for n in range(theta.shape[0]):
        c = []
        for i in range(3):
            yl = -(big_r - r) - rf * math.cos(theta[n, i])
            c.append((-SIN[i] * yl, COS[i] * yl, -rf * math.sin(theta[n, i])))
        ax, ay, az = (c[0][k] - c[2][k] for k in range(3))
        bx, by, bz = (c[1][k] - c[2][k] for k in range(3))
        nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        n2 = nx * nx + ny * ny + nz * nz
        a2, b2 = ax * ax + ay * ay + az * az, bx * bx + by * by + bz * bz
        vx, vy, vz = a2 * bx - b2 * ax, a2 * by - b2 * ay, a2 * bz - b2 * az
        ox = (vy * nz - vz * ny) / (2 * n2)
        oy = (vz * nx - vx * nz) / (2 * n2)
        oz = (vx * ny - vy * nx) / (2 * n2)
        s = math.sqrt((re * re - ox * ox - oy * oy - oz * oz) / n2)
        s = -s if nz > 0 else s
        out[n] = (c[2][0] + ox + s * nx, c[2][1] + oy + s * ny, c[2][2] + oz + s * nz)
    return out


def main(n: int = 1_000_000) -> None:
    robot = dr.presets.thesis()
    geom = robot.geometry()
    rng = np.random.default_rng(0)
    home = robot.home_position()
    p = home + rng.uniform(-1.0, 1.0, size=(n, 3)) * np.array([0.2, 0.2, 0.1]) * robot.re
    theta = dr.inverse_kinematics(robot, p)  # also the warm-up (compilation or cache load)
    dr.forward_kinematics(robot, theta)

    # the baselines compute the same thing
    small = slice(0, 2000)
    np.testing.assert_allclose(numpy_ik(geom, p[small]), theta[small], atol=1e-12)
    np.testing.assert_allclose(numpy_fk(geom, theta[small]), p[small], atol=1e-12)
    np.testing.assert_allclose(loop_ik(geom, p[:50]), theta[:50], atol=1e-12)
    np.testing.assert_allclose(loop_fk(geom, theta[:50]), p[:50], atol=1e-12)

    th_out = np.empty_like(p)
    p_out = np.empty_like(p)
    status = np.empty(n, dtype=np.int64)
    n_loop = 20_000
    rows: list[tuple[str, float, float, int]] = [
        (
            "deltarobot API",
            _best_of(lambda: dr.inverse_kinematics(robot, p)),
            _best_of(lambda: dr.forward_kinematics(robot, theta)),
            n,
        ),
        (
            "compiled kernels",
            _best_of(lambda: K.ik_batch(geom, p, th_out, status)),
            _best_of(lambda: K.fk_batch(geom, theta, p_out, status)),
            n,
        ),
        (
            "plain NumPy (vectorised)",
            _best_of(lambda: numpy_ik(geom, p), repeat=3),
            _best_of(lambda: numpy_fk(geom, theta), repeat=3),
            n,
        ),
        (
            "Python loop (appendix style)",
            _best_of(lambda: loop_ik(geom, p[:n_loop]), repeat=1),
            _best_of(lambda: loop_fk(geom, theta[:n_loop]), repeat=1),
            n_loop,
        ),
    ]
    print(f"kinematics throughput, thesis robot, one thread (best CPU time), N = {n:,}")
    print(f"{'':30s} {'IK [points/s]':>15s} {'FK [points/s]':>15s}   N")
    for name, t_ik, t_fk, count in rows:
        print(f"{name:30s} {count / t_ik:15.3e} {count / t_fk:15.3e}   {count:,}")
    api_ik, api_fk = n / rows[0][1], n / rows[0][2]
    np_ik, np_fk = n / rows[2][1], n / rows[2][2]
    print(f"API speed-up over plain NumPy: IK x{api_ik / np_ik:.1f}, FK x{api_fk / np_fk:.1f}")
    target = 5e6
    print(
        f"target >= {target:.0e} points/s: IK {'met' if api_ik >= target else 'NOT met'}, "
        f"FK {'met' if api_fk >= target else 'NOT met'}"
    )

    analyse_workspace(robot, resolution=8, joint_samples=4, layers=4, slice_resolution=5)
    for preset in dr.presets.NAMES:
        rob = dr.presets.get(preset)
        t0 = time.perf_counter()
        c0 = time.process_time()
        ws = analyse_workspace(rob)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        cyl = ws.cylinder
        print(
            f"analyse_workspace({preset}) default resolution: {wall:.3f} s wall, {cpu:.3f} s CPU; "
            f"cylinder r = {cyl.radius:.4f} m, h = {cyl.height:.4f} m"
        )


if __name__ == "__main__":
    main(int(float(sys.argv[1])) if len(sys.argv) > 1 else 1_000_000)
