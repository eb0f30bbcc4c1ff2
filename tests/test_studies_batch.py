"""The batch engine gives what ``simulate`` gives, run by run, for the sampled parameters."""

import _thread
import dataclasses
import math
import threading
import time
import tomllib

import numba
import numpy as np
import pytest

import deltarobot as dr
from deltarobot.scenarios import load_scenario
from deltarobot.sim import simulate
from deltarobot.sim.records import MetricGrid, new_summaries
from deltarobot.sim.spec import disturbance_table, half_step_reference
from deltarobot.studies import Job, StudyError, parse_vary, run_jobs, sample
from deltarobot.studies import batch as B
from deltarobot.studies.batch import batch_specs
from deltarobot.studies.runner import METRIC_COLUMNS, metric_values


def _assert_same_metrics(batch, single):
    a, b = metric_values(batch), metric_values(single)
    for key in METRIC_COLUMNS:
        assert a[key] == pytest.approx(b[key], rel=1e-9, abs=1e-12), key


@pytest.mark.parametrize(
    ("scenario", "vary"),
    [
        ("thesis-circle", ["mass_scale=0.2", "inertia_scale=0.2", "damping_scale=0.5",
                           "payload=0:0.5", "disturbance_scale=0.5"]),
        ("thesis-circle-digital", ["mass_scale=0.3", "noise_q=1e-4", "noise_dq=1e-3",
                                   "disturbance_scale=0:2"]),
    ],
)  # fmt: skip
def test_batch_equals_simulate_for_the_same_samples(scenario, vary):
    base = dataclasses.replace(load_scenario(scenario), duration=2.5)
    samples = [sample(base, parse_vary(vary), 11, i) for i in range(3)]
    outcomes = run_jobs([Job(s.index, s.scenario) for s in samples])
    assert [o.index for o in outcomes] == [0, 1, 2]
    for s, o in zip(samples, outcomes, strict=True):
        assert o.ok, o.reason
        _assert_same_metrics(o.metrics, simulate(s.scenario).metrics)
    # the samples really differ, so the runs are not all the same run
    rms = [o.metrics.rms_joint_error_rad[0] for o in outcomes]
    assert len(set(rms)) == 3


def test_initial_error_and_phase_offsets_enter_the_loop_inputs():
    base = dataclasses.replace(load_scenario("thesis-circle"), duration=2.5)
    specs = parse_vary(["initial_error=0.01", "disturbance_phase=pi"])
    samples = [sample(base, specs, 3, i) for i in range(2)]
    jobs = [Job(s.index, s.scenario) for s in samples]
    loop_specs = batch_specs(jobs)
    q0 = half_step_reference(base).q[0]
    table = disturbance_table(base)
    for spec, s in zip(loop_specs, samples, strict=True):
        np.testing.assert_array_equal(spec.x0[:3], q0 + np.array(s.scenario.initial_error))
        np.testing.assert_array_equal(spec.x0[3:6], 0.0)
        offset = np.array(s.scenario.disturbance_phase)
        np.testing.assert_array_equal(spec.dist[:, :, 2], table[:, :, 2] + offset)
        np.testing.assert_array_equal(spec.dist[:, :, :2], table[:, :, :2])
    # an initial error shows in the run: starting 0.02 rad off (> the 5e-3 rad tolerance),
    # it cannot have converged at t = 0
    off_path = dataclasses.replace(base, initial_error=(0.02, -0.02, 0.02))
    nominal, off = run_jobs([Job(0, base), Job(1, off_path)])
    assert off.metrics.convergence_time_s >= base.dt
    assert (
        metric_values(off.metrics)["rms_torque_Nm_1"]
        != metric_values(nominal.metrics)["rms_torque_Nm_1"]
    )
    # and the sampled scenario, saved and reloaded, is the same run
    saved = dr.scenarios.scenario_from_dict(tomllib.loads(samples[1].scenario.to_toml()), "file")
    _assert_same_metrics(simulate(saved).metrics, run_jobs([jobs[1]])[0].metrics)


def test_runs_with_disturbance_tables_of_different_size_share_a_batch():
    base = dataclasses.replace(load_scenario("thesis-circle"), duration=2.5)
    quiet = dataclasses.replace(base, disturbance=None)  # K = 1 table of zeros
    a, b = run_jobs([Job(0, base), Job(1, quiet)])
    _assert_same_metrics(a.metrics, simulate(base).metrics)
    _assert_same_metrics(b.metrics, simulate(quiet).metrics)


def test_a_diverging_run_is_reported_and_the_others_finish():
    base = dataclasses.replace(
        load_scenario("thesis-circle-digital"), duration=2.5, torque_limit=math.inf
    )
    bad = base.with_controller("anftsmc", k=5000.0)  # k dt >> 2 at 1 kHz sampling
    good = base.with_controller("anftsmc")
    out = run_jobs([Job(0, good), Job(1, bad), Job(2, good)])
    assert [o.ok for o in out] == [True, False, True]
    assert out[1].metrics is None and "diverged at t = " in out[1].reason
    assert 0 <= out[1].stopped_at_s < base.duration
    _assert_same_metrics(out[0].metrics, out[2].metrics)


def test_runs_of_one_batch_must_share_the_shared_settings():
    base = dataclasses.replace(load_scenario("thesis-circle"), duration=2.5)
    with pytest.raises(StudyError, match=r"run 1: dt differs from run 0's"):
        run_jobs([Job(0, base), Job(1, dataclasses.replace(base, dt=5e-4))])
    with pytest.raises(StudyError, match=r"differs in kind"):
        run_jobs([Job(0, base), Job(1, base.with_controller("csmc"))])
    for short in (1.0, 2.0):  # 2.0 s: one sample at t >= 2 s, as simulate() refuses it
        with pytest.raises(StudyError, match=r"fewer than two samples in the metrics' steady"):
            run_jobs([Job(0, dataclasses.replace(base, duration=short))])
    assert run_jobs([Job(0, dataclasses.replace(base, duration=2.001))])[0].ok


def test_a_batch_on_threads_equals_the_same_batch_on_one_thread(monkeypatch):
    """Runs on two threads (noise drawn from each thread's generator, seeded per run)
    give bit for bit what the same runs give one after another (two batch threads even
    on a one-core machine: the count is what numba reports)."""
    base = dataclasses.replace(load_scenario("thesis-circle-digital"), duration=2.5)
    vary = parse_vary(["mass_scale=0.3", "noise_q=1e-4", "noise_dq=1e-3"])
    jobs = [Job(i, sample(base, vary, 5, i).scenario) for i in range(6)]
    monkeypatch.setattr(numba, "get_num_threads", lambda: 1)
    alone = run_jobs(jobs)
    monkeypatch.setattr(numba, "get_num_threads", lambda: 2)
    side_by_side = run_jobs(jobs)
    for a, b in zip(alone, side_by_side, strict=True):
        assert metric_values(a.metrics) == metric_values(b.metrics)


def test_runs_with_and_without_a_drive_share_a_batch():
    """Each run takes its own loop, as simulate() does: one with the drive chain and one in
    torque mode give in one batch what each gives alone."""
    drive = dataclasses.replace(load_scenario("thesis-circle-drive"), duration=2.5)
    torque = dataclasses.replace(drive, drive=dr.Drive())
    assert not drive.drive.ideal and torque.drive.ideal
    outcomes = run_jobs([Job(0, drive), Job(1, torque)], keep_series=True)
    for scenario, outcome in zip((drive, torque), outcomes, strict=True):
        assert outcome.ok, outcome.reason
        _assert_same_metrics(outcome.metrics, simulate(scenario).metrics)
    assert "current" in outcomes[0].series
    assert "current" not in outcomes[1].series


def _stand_in_batch(monkeypatch, kernel, n=40):
    """``_run_all`` over ``n`` runs with ``kernel`` in place of the compiled loop."""
    base = dataclasses.replace(load_scenario("thesis-circle"), duration=2.5)
    specs = B.batch_specs([Job(i, base) for i in range(n)])
    monkeypatch.setattr(B.C, "loop_kernel", lambda spec: kernel)
    sums = new_summaries(n, specs[0].nz)
    grid = MetricGrid(np.zeros(2), np.zeros((2, 3)), 2.0, 5e-3)
    B._run_all(specs, grid, sums, None)
    return sums


def test_an_interrupted_batch_drops_its_queued_runs_and_raises(monkeypatch):
    """Ctrl-C while a batch runs reaches the caller; the runs still queued never start."""
    started = []

    def kernel(spec, out):  # a stand-in loop of 50 ms a run; Ctrl-C during the second
        started.append(spec)
        if len(started) == 2:
            _thread.interrupt_main()
        time.sleep(0.05)
        return 1, 0  # a kinematics status: summarise keeps no metrics

    monkeypatch.setattr(numba, "get_num_threads", lambda: 2)
    with pytest.raises(KeyboardInterrupt):
        _stand_in_batch(monkeypatch, kernel)
    assert len(started) < 20  # 40 runs of 50 ms on 2 threads take 1 s


def test_without_compiled_kernels_a_batch_runs_one_run_after_another(monkeypatch):
    """Under NUMBA_DISABLE_JIT the loops are Python, drawing noise from NumPy's one
    generator: the runs must not interleave, so they run in the calling thread."""
    threads = []

    def kernel(spec, out):
        threads.append(threading.current_thread())
        return 1, 0

    monkeypatch.setattr(B.C, "run_one", lambda spec, out: None)  # a plain function
    sums = _stand_in_batch(monkeypatch, kernel, n=6)
    assert threads == [threading.current_thread()] * 6
    assert list(sums.status) == [1] * 6
