"""Monte Carlo studies: reproducible files, resume after an interruption, worst runs rerun."""

import dataclasses
import math
import re

import numpy as np
import pytest

from deltarobot.cli import main
from deltarobot.scenarios import load_scenario
from deltarobot.sim import simulate
from deltarobot.studies import LocalBackend, StudyError, run_montecarlo
from deltarobot.studies.runner import metric_values
from deltarobot.studies.store import read_results

VARY = ["mass_scale=0.2", "payload=0:0.5", "disturbance_phase=pi", "initial_error=0.005"]
N = 5


def _study(base, out, n=N, **kw):
    kw.setdefault("chunk", 2)
    return run_montecarlo(base, n, 9, VARY, out, progress=False, figures=False, **kw)


@pytest.fixture(scope="module")
def reference(base, tmp_path_factory):
    """An uninterrupted study."""
    out = tmp_path_factory.mktemp("mc") / "full"
    return _study(base, out, chunk=3)


def test_same_seed_gives_the_same_file_whatever_the_chunking(base, reference, tmp_path):
    again = _study(base, tmp_path / "again", chunk=2)
    text = (reference.out / "results.csv").read_bytes()
    assert (again.out / "results.csv").read_bytes() == text
    rows = read_results(reference.out / "results.csv")
    assert [r["index"] for r in rows] == list(range(N))
    assert len({r["seed"] for r in rows}) == N
    assert len({r["mass_scale"] for r in rows}) == N
    other = run_montecarlo(base, N, 10, VARY, tmp_path / "other", progress=False, figures=False)
    assert (other.out / "results.csv").read_bytes() != text


def test_resume_after_a_cut_last_line(base, reference, tmp_path):
    out = tmp_path / "cut"
    part = _study(base, out, n=3)
    assert part.counts["ok"] == 3
    csv_path = out / "results.csv"
    data = csv_path.read_bytes()
    csv_path.write_bytes(data[:-25])  # the process died while writing run 2's line
    assert len(read_results(csv_path)) == 2
    done = _study(base, out, resume=True)
    assert done.progress.skipped == 2 and done.progress.ran == 3
    assert done.progress.dropped_partial
    rows = read_results(csv_path)
    assert [r["index"] for r in rows] == list(range(N))
    assert csv_path.read_bytes() == (reference.out / "results.csv").read_bytes()
    # resuming a complete study runs nothing and changes nothing
    again = _study(base, out, resume=True)
    assert again.progress.ran == 0
    assert csv_path.read_bytes() == (reference.out / "results.csv").read_bytes()


class _Interrupting(LocalBackend):
    """Stops the study with Ctrl-C after the first chunk."""

    def map(self, plan, chunks):
        for i, rows in enumerate(super().map(plan, chunks)):
            if i == 1:
                raise KeyboardInterrupt
            yield rows


def test_interrupted_study_keeps_finished_chunks_and_resumes(base, reference, tmp_path):
    out = tmp_path / "ctrl-c"
    with pytest.raises(KeyboardInterrupt):
        _study(base, out, backend=_Interrupting())
    assert [r["index"] for r in read_results(out / "results.csv")] == [0, 1]
    _study(base, out, resume=True)
    assert (out / "results.csv").read_bytes() == (reference.out / "results.csv").read_bytes()


def test_existing_results_are_never_overwritten(base, reference, tmp_path):
    out = tmp_path / "s"
    _study(base, out, n=2)
    with pytest.raises(StudyError, match="already holds results; pass --resume"):
        _study(base, out, n=2)
    with pytest.raises(StudyError, match=r"'vary' differs"):
        run_montecarlo(base, 2, 9, ["mass_scale=0.1"], out, resume=True, progress=False)
    with pytest.raises(StudyError, match=r"'seed' differs"):
        run_montecarlo(base, 2, 1, VARY, out, resume=True, progress=False)


def test_summary_matches_the_results_file(reference):
    rows = read_results(reference.out / "results.csv")
    col = np.array([r["rms_joint_error_rad"] for r in rows])
    entry = next(e for e in reference.summary if e["metric"] == "rms_joint_error_rad")
    assert entry["p50"] == pytest.approx(np.median(col))
    assert entry["max"] == col.max() and entry["worst_index"] == int(np.argmax(col))
    report = (reference.out / "report.md").read_text()
    assert report.count("| rms_joint_error | mrad |") == 1  # the unit it is shown in, once
    assert "_rad | mrad" not in report and "_m_x | mm" not in report
    # the worst runs, worst first
    assert reference.worst[0].name == f"run-{int(np.argmax(col))}.toml"


def test_worst_run_file_reruns_to_the_same_metrics(base, tmp_path):
    res = run_montecarlo(
        base, 3, 4, ["mass_scale=0.2", "payload=0:0.5", "disturbance_scale=0.5"],
        tmp_path / "w", progress=False, figures=False, worst=1,
    )  # fmt: skip
    (path,) = res.worst
    index = int(path.stem.split("-")[1])
    row = next(r for r in res.rows if r["index"] == index)
    rerun = metric_values(simulate(load_scenario(path)).metrics)
    for key in ("rms_joint_error_rad", "chattering_Nm_per_s", "control_energy_J"):
        assert rerun[key] == pytest.approx(row[key], rel=1e-12)


def test_diverged_runs_are_recorded_not_dropped(tmp_path):
    bad = dataclasses.replace(
        load_scenario("thesis-circle-digital"), duration=2.5, torque_limit=math.inf
    ).with_controller("anftsmc", k=5000.0)
    res = run_montecarlo(bad, 3, 0, ["mass_scale=0.1"], tmp_path, progress=False, figures=False)
    assert res.counts == {"ok": 0, "diverged": 3, "invalid": 0}
    rows = read_results(tmp_path / "results.csv")
    assert all(r["status"] == "diverged" and "diverged at t = " in r["reason"] for r in rows)
    assert all(math.isnan(r["rms_joint_error_rad"]) for r in rows)
    assert "Runs that did not finish" in (tmp_path / "report.md").read_text()


def test_cli_montecarlo(tmp_path, capsys):
    out = tmp_path / "cli"
    args = ["montecarlo", "--n", "2", "--duration", "2.5", "--out", str(out), "--no-progress",
            "--vary", "mass_scale=0.1", "--chunk", "2"]  # fmt: skip
    assert main(args) == 0
    text = capsys.readouterr().out
    assert re.search(r"\nrms_joint_error +mrad ", text) and "2 finished, 0 diverged" in text
    for name in ("results.csv", "summary.csv", "report.md", "study.json",
                 "figures/histograms.png", "figures/boxplots.png"):  # fmt: skip
        assert (out / name).is_file(), name
    assert main([*args, "--resume"]) == 0
    assert "2 were already done" in capsys.readouterr().out
    assert main(["montecarlo", "--n", "2", "--vary", "mass=0.1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown key 'mass'; allowed keys: mass_scale" in err
