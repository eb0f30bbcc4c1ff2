"""Gain sweeps, tuning and Pareto fronts."""

import dataclasses
import math
import tomllib

import numpy as np
import pytest

from deltarobot.cli import main
from deltarobot.scenarios import load_scenario
from deltarobot.sim import simulate
from deltarobot.studies import StudyError, pareto_mask, parse_grid, run_pareto, run_sweep, run_tune
from deltarobot.studies.cost import CostWeights, sample_cost
from deltarobot.studies.pareto import dominance, split_grids
from deltarobot.studies.runner import metric_values
from deltarobot.studies.store import read_results


def test_grid_grammar():
    (lin, log, lst) = parse_grid(["k=100:2000:3", "epsilon=1e-3:1e-1:3:log", "eta=1,pi"])
    assert lin.values == (100.0, 1050.0, 2000.0)
    np.testing.assert_allclose(log.values, [1e-3, 1e-2, 1e-1])
    assert lst.values == (1.0, math.pi)
    for bad, msg in [
        ("k", "expected KEY=A:B:N"),
        ("k=1:2", "expected A:B:N or A:B:N:log"),
        ("k=1:2:x", "N = 'x' is not a whole number"),
        ("k=2:1:3", "start A must be <= the end B"),
        ("k=0:1:3:log", "a log axis needs A > 0"),
        ("k=1:2:3:lin", "expected A:B:N or A:B:N:log"),
    ]:
        with pytest.raises(StudyError, match=msg):
            parse_grid([bad])
    with pytest.raises(StudyError, match=r"key\(s\) \['k'\] given more than once"):
        parse_grid(["k=1", "k=2"])


def test_sweep_records_diverged_points_and_goes_on(tmp_path):
    digital = dataclasses.replace(
        load_scenario("thesis-circle-digital"), duration=2.5, torque_limit=math.inf
    )
    res = run_sweep(
        digital, ["k=5000,1000", "eta=40,80"], controller="anftsmc", n_samples=2,
        vary=["mass_scale=0.1"], out=tmp_path, progress=False, chunk=3,
    )  # fmt: skip
    rows = read_results(tmp_path / "results.csv")
    assert len(rows) == 8 and [r["index"] for r in rows] == list(range(8))
    status = {(r["k"], r["eta"], r["sample"]): r["status"] for r in rows}
    assert all(status[(5000.0, e, j)] == "diverged" for e in (40.0, 80.0) for j in (0, 1))
    assert all(status[(1000.0, e, j)] == "ok" for e in (40.0, 80.0) for j in (0, 1))
    # every point saw the same samples
    by_sample = {}
    for r in rows:
        by_sample.setdefault(r["sample"], set()).add((r["seed"], r["mass_scale"]))
    assert all(len(v) == 1 for v in by_sample.values())
    pts = {(p["k"], p["eta"]): p for p in res.points}
    assert pts[(5000.0, 40.0)]["diverged"] == 1.0 and pts[(1000.0, 40.0)]["diverged"] == 0.0
    assert res.points[res.best]["k"] == 1000.0
    # best.toml is a scenario `run` accepts, with the best gains
    best = load_scenario(tmp_path / "best.toml")
    assert best.controller.gains.k == 1000.0
    assert best.controller.gains.eta == res.points[res.best]["eta"]
    for name in ("heatmap-rms_joint_error_rad.png", "heatmap-chattering_Nm_per_s.png"):
        assert (tmp_path / "figures" / name).is_file()


def test_invalid_gains_are_recorded_as_invalid(base, tmp_path):
    res = run_sweep(
        base, ["beta=1.5,2.5"], controller="anftsmc", out=tmp_path, progress=False,
        figures=False,
    )  # fmt: skip
    rows = read_results(tmp_path / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "invalid"]
    assert "beta" in rows[1]["reason"] and "(1, 2)" in rows[1]["reason"]
    assert res.points[1]["cost"] == 2 * CostWeights().diverged


def test_sweep_point_equals_simulate_with_those_gains(base, tmp_path):
    res = run_sweep(
        base, ["k_s=0.5,4"], controller="csmc", out=tmp_path, progress=False, figures=False
    )
    for row in res.rows:
        m = simulate(base.with_controller("csmc", k_s=row["k_s"])).metrics
        assert metric_values(m)["rms_joint_error_rad"] == pytest.approx(
            row["rms_joint_error_rad"], rel=1e-12
        )
    assert (tmp_path / "figures" / "sweep.png").exists() is False  # figures off


def test_cost_terms():
    w = CostWeights()
    ok = {"status": "ok", "rms_joint_error_rad": 2e-3, "chattering_Nm_per_s": 10.0,
          "peak_torque_Nm": 10.0, "peak_steady_torque_Nm": 9.5}  # fmt: skip
    assert sample_cost(ok, 2.5, math.inf, w) == pytest.approx(2.0 + 0.5)
    assert sample_cost(ok, 2.5, 10.0, w) == pytest.approx(2.0 + 0.5 + 0.5)
    early = {"status": "diverged", "stopped_at_s": 0.5}
    late = {"status": "diverged", "stopped_at_s": 2.0}
    assert sample_cost(early, 2.5, 10.0, w) > sample_cost(late, 2.5, 10.0, w) >= w.diverged


def test_tune_improves_on_its_start(tmp_path):
    base = dataclasses.replace(load_scenario("thesis-circle"), duration=2.5)
    start = base.with_controller("csmc", k_s=0.25, switching={"kind": "arctan", "parameter": 10.0})
    res = run_tune(
        start, keys=["k_s", "epsilon"], n_samples=2, vary=["mass_scale=0.1"], budget=6,
        out=tmp_path, progress=False,
    )  # fmt: skip
    assert res.start_gains == pytest.approx({"k_s": 0.25, "epsilon": 10.0})
    assert len(res.evaluations) <= 6
    assert res.best_cost < res.start_cost
    rows = read_results(tmp_path / "evaluations.csv")
    assert rows[0]["cost"] == res.start_cost and min(r["cost"] for r in rows) == res.best_cost
    tuned = load_scenario(tmp_path / "tuned.toml")
    assert tuned.controller.gains.k_s == pytest.approx((res.best_gains["k_s"],) * 3)
    assert tuned.controller.gains.switching.parameter == pytest.approx(res.best_gains["epsilon"])
    fragment = tomllib.loads((tmp_path / "gains.toml").read_text())
    assert fragment["controller"]["name"] == "csmc"
    assert fragment["controller"]["gains"]["k_s"] == list(tuned.controller.gains.k_s)


def test_tune_with_differential_evolution_stays_in_budget(base, tmp_path):
    res = run_tune(
        base, controller="csmc", keys=["k_s"], bounds=["k_s=0.5:8"], budget=9, n_samples=1,
        method="differential-evolution", out=tmp_path, progress=False, figures=False,
    )  # fmt: skip
    assert 2 <= len(res.evaluations) <= 9
    assert 0.5 <= res.best_gains["k_s"] <= 8
    assert res.best_cost <= res.start_cost


def test_tune_errors(base, tmp_path):
    with pytest.raises(StudyError, match="unknown gain key"):
        run_tune(base, keys=["nope"], out=tmp_path / "a", progress=False)
    with pytest.raises(StudyError, match="outside --bounds"):
        run_tune(base, keys=["k"], bounds=["k=1:10"], out=tmp_path / "b", progress=False)
    with pytest.raises(StudyError, match="--method"):
        run_tune(base, method="bfgs", out=tmp_path / "c", progress=False)


def test_pareto_mask_against_brute_force():
    rng = np.random.default_rng(0)
    r, c = rng.random(60), rng.random(60)
    mask = pareto_mask(r, c)
    for i in range(60):
        dominated = any(
            r[j] <= r[i] and c[j] <= c[i] and (r[j] < r[i] or c[j] < c[i]) for j in range(60)
        )
        assert mask[i] == (not dominated)


def test_dominance_ranges():
    # family a is more precise; b chatters less where both reach
    fronts = {"a": (np.array([1.0, 2.0, 4.0]), np.array([10.0, 5.0, 4.0])),
              "b": (np.array([2.0, 4.0]), np.array([2.5, 1.0]))}  # fmt: skip
    dom = dominance(fronts)
    assert dom[0].winner == "a" and math.isinf(dom[0].ratio_min) and dom[0].rms_low == 1.0
    assert dom[-1].winner == "b" and dom[-1].rms_high == 4.0
    assert len(dom) == 2 and dom[0].rms_high < 2.0 <= dom[1].rms_low
    assert dom[1].runner_up == "a"
    # a's least chattering over b's: 5 / 2.5 from RMS 2 on, 4 / 1 at RMS 4
    assert dom[1].ratio_min == pytest.approx(2.0) and dom[1].ratio_max == pytest.approx(4.0)


def test_pareto_study_and_report(base, tmp_path, capsys):
    grids = ["anftsmc.eta=10,40", "csmc.k_s=0.5,4"]
    res = run_pareto(base, ["anftsmc", "csmc"], grids, n_samples=1, out=tmp_path, progress=False)
    assert set(res.fronts) == {"anftsmc", "csmc"}
    for fam, front in res.fronts.items():
        assert 1 <= len(front) <= 2
        pts = res.sweeps[fam].points
        mask = pareto_mask(
            [p["rms_joint_error_rad"] for p in pts], [p["chattering_Nm_per_s"] for p in pts]
        )
        assert len(front) == int(mask.sum())
    text = (tmp_path / "pareto.md").read_text()
    assert "## Who dominates where" in text and ("`anftsmc`" in text and "`csmc`" in text)
    assert (tmp_path / "pareto.png").is_file() and (tmp_path / "fronts.csv").is_file()
    assert main(["pareto", "--duration", "2.5", "--samples", "1", "--out", str(tmp_path / "c"),
                 "--no-progress", "--no-figures", "--grid", "anftsmc.eta=40",
                 "--grid", "csmc.k_s=1"]) == 0  # fmt: skip
    assert "Who dominates where" in capsys.readouterr().out
    with pytest.raises(StudyError, match=r"FAMILY\.KEY=SPEC"):
        split_grids(["csmc"], ["k_s=1:2:2"])


def test_a_refused_tune_leaves_no_study_behind(tmp_path, capsys):
    """tune has no --resume: a study refused for its path must not leave a study.json
    that makes the next run refuse with 'already holds results'."""
    out = tmp_path / "tune"
    args = ["tune", "thesis-circle", "--controller", "csmc", "--budget", "2", "--samples", "1"]
    bad = [*args, "--set", "trajectory.radius=0.6", "--out", str(out), "--no-progress"]
    assert main(bad) == 2
    assert "leaves the workspace" in capsys.readouterr().err
    assert not out.exists()
