"""Cost of one forward-dynamics evaluation, compiled and through the NumPy API, and the
lumped-vs-rigid mass-matrix difference over the thesis workspace.

Run: ``.venv/bin/python benchmarks/bench_dynamics.py`` (numbers are printed, not checked).
"""

from __future__ import annotations

import time

import numpy as np

import deltarobot as dr
from deltarobot._jit import njit
from deltarobot.dynamics import Friction, LumpedModel, RigidModel
from deltarobot.dynamics import _kernels as K
from deltarobot.kinematics import DIRECT_SINGULARITY_TOL


@njit
def _forward_loop(geom, params, fparams, theta, dtheta, tau, out, sing_tol):
    work, p, jac, jdot, m, c, g, f, minv = K.dynamics_work()
    bad = 0
    for n in range(theta.shape[0]):
        bad += K.forward_dynamics(
            geom, params, fparams, theta[n], dtheta[n], tau[n],
            work, p, jac, jdot, m, c, g, f, minv, out[n], sing_tol,
        )  # fmt: skip
    return bad


@njit
def _terms_loop(geom, params, theta, dtheta, sing_tol):
    work, p, jac, jdot, m, c, g, _, _ = K.dynamics_work()
    bad = 0
    for n in range(theta.shape[0]):
        bad += K.model_terms(
            geom, params, theta[n], dtheta[n], work, p, jac, jdot, m, c, g, sing_tol
        )
    return bad


def _best_of(fn, repeat: int = 7) -> float:
    """Best CPU time of ``repeat`` runs [s]: process time, so that other jobs on a shared
    machine do not count (every path timed here runs on one thread)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def bench_forward(n: int = 100_000) -> None:
    robot = dr.presets.thesis()
    rng = np.random.default_rng(0)
    home = dr.inverse_kinematics(robot, robot.home_position())
    theta = home + rng.normal(0.0, 0.1, (n, 3))
    qd = rng.normal(0.0, 1.0, (n, 3))
    tau = rng.normal(0.0, 2.0, (n, 3))
    out = np.empty((n, 3))
    print(f"forward dynamics, thesis robot, {n} states around the home pose")
    print(f"{'model':<28}{'compiled':>14}{'NumPy 1 call':>16}{'NumPy batch':>16}")
    terms_note: list[str] = []
    for model in (
        LumpedModel(robot),
        RigidModel(robot),
        RigidModel(robot, Friction(viscous=0.01, coulomb=0.2, static=0.3)),
    ):
        args = (robot.geometry(), model.params, model.friction_params, theta, qd, tau, out)
        assert _forward_loop(*args, DIRECT_SINGULARITY_TOL) == 0  # compile and check
        t_compiled = _best_of(lambda a=args: _forward_loop(*a, DIRECT_SINGULARITY_TOL)) / n
        calls = 2000

        def single(m=model, calls=calls):
            for k in range(calls):
                m.forward_dynamics(theta[k], qd[k], tau[k])

        t_single = _best_of(single, 3) / calls
        t_batch = _best_of(lambda m=model: m.forward_dynamics(theta, qd, tau), 3) / n
        if model.friction is None:
            t_terms = _best_of(
                lambda m=model: _terms_loop(
                    robot.geometry(), m.params, theta, qd, DIRECT_SINGULARITY_TOL
                )
            )
            terms_note.append(f"{type(model).__name__} {t_terms / n * 1e9:.0f} ns")
        label = type(model).__name__ + (" + friction" if model.friction else "")
        print(
            f"{label:<28}{t_compiled * 1e9:>11.0f} ns{t_single * 1e6:>13.1f} µs"
            f"{t_batch * 1e9:>13.0f} ns"
        )
    print("of which the compiled model_terms (kinematics, M, C, G): " + ", ".join(terms_note))
    print("(CPU time per state, best of several runs)")


def mass_matrix_difference(step: float = 0.02) -> None:
    """Relative Frobenius norm ‖M_lumped - M_rigid‖ / ‖M_rigid‖ over the reachable grid."""
    robot = dr.presets.thesis()
    g = np.arange(-0.6, 0.6 + 1e-9, step)
    z = np.arange(-1.05, -0.15 + 1e-9, step)
    pts = np.stack(np.meshgrid(g, g, z, indexing="ij"), axis=-1).reshape(-1, 3)
    theta = np.empty_like(pts)
    status = np.empty(len(pts), dtype=np.int64)
    from deltarobot import _kinematics_kernels as KK

    KK.ik_batch(robot.geometry(), pts, theta, status)
    ok = (status == 0) & np.all((theta >= robot.theta_min) & (theta <= robot.theta_max), axis=1)
    theta = theta[ok]
    direct = dr.singularity_measures(robot, theta)["direct"]
    theta = theta[direct > 0.05]
    m_l = LumpedModel(robot).mass_matrix(theta)
    m_r = RigidModel(robot).mass_matrix(theta)
    rel = np.linalg.norm(m_l - m_r, axis=(1, 2)) / np.linalg.norm(m_r, axis=(1, 2))
    q = np.percentile(rel, [0, 5, 50, 95, 100])
    print(
        f"\n‖M_lumped - M_rigid‖_F / ‖M_rigid‖_F, thesis robot, {len(theta)} reachable points "
        f"({step * 1000:.0f} mm grid, joints within limits, direct measure > 0.05):"
    )
    print(
        f"  mean {rel.mean():.4f}  min {q[0]:.4f}  5% {q[1]:.4f}  median {q[2]:.4f}  "
        f"95% {q[3]:.4f}  max {q[4]:.4f}"
    )
    t = np.linspace(0.0, 2.0, 401)
    circle = np.stack([0.254 * np.cos(np.pi * t), 0.254 * np.sin(np.pi * t), -0.762 + 0 * t], -1)
    th = dr.inverse_kinematics(robot, circle)
    m_l = LumpedModel(robot).mass_matrix(th)
    m_r = RigidModel(robot).mass_matrix(th)
    rel = np.linalg.norm(m_l - m_r, axis=(1, 2)) / np.linalg.norm(m_r, axis=(1, 2))
    print(
        f"  on the thesis circle: min {rel.min():.4f}  mean {rel.mean():.4f}  max {rel.max():.4f}"
    )


if __name__ == "__main__":
    bench_forward()
    mass_matrix_difference()
