"""Metrics against hand-computed values and against the saved time series."""

import json

import metrics_numpy
import numpy as np
import pytest

from deltarobot import metrics


def test_rms_convergence_and_chattering_by_hand():
    t = np.linspace(0.0, 4.0, 401)
    e = np.zeros((401, 3))
    e[t < 1.0] = 0.01  # large until t = 1 s, then exact
    e[t >= 2.0, 0] = 0.001 * np.sin(2 * np.pi * t[t >= 2.0])
    tau = np.zeros((401, 3))
    tau[::2, 1] = 1.0  # a square wave on joint 2: variation 1 N m per sample
    q_ref = np.zeros((401, 3))
    m = metrics.compute(t, e, q_ref, np.zeros((401, 3)), tau, np.zeros((401, 3)), q_ref)
    assert m.convergence_time_s == pytest.approx(1.0)
    assert m.rms_joint_error_rad[0] == pytest.approx(0.001 / np.sqrt(2), rel=2e-2)
    steady = t >= 2.0
    expected = np.sum(np.abs(np.diff(tau[steady, 1]))) / 2.0 / 3.0  # mean over 3 joints
    assert m.chattering_Nm_per_s == pytest.approx(expected)


def test_never_converging_run_reports_inf():
    t = np.linspace(0, 3, 31)
    e = np.full((31, 3), 0.1)
    z = np.zeros((31, 3))
    assert metrics.compute(t, e, z, z, z, z, z).convergence_time_s == np.inf


@pytest.mark.parametrize("seed", range(6))
def test_compiled_pass_agrees_with_numpy(seed):
    """The one compiled pass against the NumPy definitions, on random series: a noisy
    error that settles at a random time, spikes, a NaN-free torque with jumps."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(300, 3000))
    t = np.sort(rng.uniform(0.0, 6.0, n))
    t[0] = 0.0
    settle = rng.uniform(0.0, 7.0)
    q = rng.normal(0.0, 1e-3, (n, 3)) + np.where(t[:, None] < settle, 0.02, 0.0)
    q_ref, dq, tau, p, p_ref = (rng.normal(0.0, s, (n, 3)) for s in (0.5, 2.0, 3.0, 0.1, 0.1))
    t_steady, tol = rng.uniform(0.5, 4.0), 5e-3
    got = metrics.compute(t, q + q_ref, q_ref, dq, tau, p, p_ref, t_steady, tol).to_dict()
    want = metrics_numpy.compute(t, q + q_ref, q_ref, dq, tau, p, p_ref, t_steady, tol)
    for name, value in want.items():
        assert got[name] == pytest.approx(value, rel=1e-12, abs=0.0), name


def test_short_run_is_a_clear_error():
    t = np.linspace(0, 1, 11)
    z = np.zeros((11, 3))
    with pytest.raises(ValueError, match="before the steady-state window"):
        metrics.compute(t, z, z, z, z, z, z)


def test_cli_run_metrics_agree_with_timeseries(tmp_path):
    from deltarobot.cli import main

    out = tmp_path / "run"
    assert main(["run", "--duration", "3", "--out", str(out)]) == 0
    data = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
    saved = json.loads((out / "metrics.json").read_text())
    steady = data["t"] >= 2.0
    for j in range(3):
        e = data[f"q{j + 1}"][steady] - data[f"q{j + 1}_ref"][steady]
        assert saved["rms_joint_error_rad"][j] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-6)
    for j, axis in enumerate("xyz"):
        e = data[axis][steady] - data[f"{axis}_ref"][steady]
        assert saved["rms_xyz_error_m"][j] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-5)
    assert max(saved["peak_torque_Nm"]) == pytest.approx(
        max(np.abs(data[f"tau{j + 1}"]).max() for j in range(3)), rel=1e-6
    )
    for name in ("report.md", "scenario.toml", "robot.json", "joint_tracking.png", "paths.png"):
        assert (out / name).stat().st_size > 0


def _both(t, q, tau, t_steady=2.0, tol=5e-3):
    z = np.zeros_like(q)
    got = metrics.compute(t, q, z, z, tau, z, z, t_steady, tol).to_dict()
    want = metrics_numpy.compute(t, q, z, z, tau, z, z, t_steady, tol)
    return got, want


def test_compiled_pass_at_the_edges_of_the_definitions():
    """The cases random series do not reach: an error exactly at the tolerance (outside),
    a steady start just past a sample (inside by the 1e-12 slack), a run converged from
    its first sample at t[0] != 0, a steady window of two samples, NaN in q and in tau."""
    t = np.linspace(1.0, 3.0, 21)  # t[0] = 1 s
    q = np.zeros((21, 3))
    q[14, 1] = 5e-3  # exactly tol at t = 2.4 s: still outside, converged from t = 2.5 s
    got, want = _both(t, q, np.ones((21, 3)))
    assert got["convergence_time_s"] == want["convergence_time_s"] == pytest.approx(2.5)
    got, want = _both(t, np.zeros((21, 3)), np.ones((21, 3)))
    assert got["convergence_time_s"] == want["convergence_time_s"] == 1.0  # t[0], not 0
    spike = np.zeros((21, 3))
    spike[10] = 7.0  # only at t[10] = 2 s
    got, want = _both(t, q, spike, t_steady=t[10] + 5e-13)  # within the slack: it counts
    assert got["peak_steady_torque_Nm"] == want["peak_steady_torque_Nm"] == [7.0] * 3
    got, _ = _both(t, q, spike, t_steady=t[10] + 1e-9)  # past it: it does not
    assert got["peak_steady_torque_Nm"] == [0.0] * 3
    tau = np.arange(63.0).reshape(21, 3)
    got, want = _both(t, q, tau, t_steady=2.9)  # two samples: t = 2.9, 3.0
    assert got["chattering_Nm_per_s"] == want["chattering_Nm_per_s"] == pytest.approx(30.0)
    for name in ("q", "tau"):
        bad = {"q": q.copy(), "tau": tau.copy()}
        bad[name][17, 2] = np.nan
        got, want = _both(t, bad["q"], bad["tau"])
        key = "max_joint_error_rad" if name == "q" else "peak_torque_Nm"
        assert np.isnan(got[key][2]) and np.isnan(want[key][2])
