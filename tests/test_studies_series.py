"""A study keeps no time series unless asked; with --keep-series it keeps each run's."""

import dataclasses

import numpy as np
import pytest

import deltarobot as dr
from deltarobot.cli import main
from deltarobot.errors import ResourceError
from deltarobot.studies import MonteCarloPlan, load_series, parse_vary, run_montecarlo, sample
from deltarobot.studies.backends import LocalBackend
from deltarobot.studies.errors import StudyError
from deltarobot.studies.series import series_bytes

VARY = ["mass_scale=0.2", "payload=0:0.3"]


def test_keep_series_writes_what_simulate_gives(tmp_path, capsys):
    out = tmp_path / "mc"
    argv = ["montecarlo", "--n", "3", "--seed", "4", "--duration", "2.5", "--no-figures"]
    argv += [f"--vary={v}" for v in VARY]
    assert main([*argv, "--no-progress", "--keep-series", "--out", str(out)]) == 0
    assert sorted(p.name for p in (out / "series").iterdir()) == [
        f"run_00000{i}.npz" for i in range(3)
    ]
    base = dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)
    for i in (0, 2):
        kept = load_series(out, i)
        res = dr.simulate(sample(base, parse_vary(VARY), 4, i).scenario)
        np.testing.assert_allclose(kept["t"], res.t, rtol=0, atol=1e-12)
        np.testing.assert_allclose(kept["q"], res.q, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(kept["tau"], res.tau, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(kept["p_ref"], res.p_ref, rtol=0, atol=1e-12)
    size = (out / "series" / "run_000000.npz").stat().st_size  # the disk check's estimate
    assert series_bytes(base.timing.n_steps, False) == pytest.approx(size, rel=0.05)
    # without the flag: no series, and reading one says why
    plain = tmp_path / "plain"
    assert main([*argv, "--no-progress", "--out", str(plain)]) == 0
    assert not (plain / "series").exists()
    with pytest.raises(FileNotFoundError, match="--keep-series"):
        load_series(plain, 0)


@pytest.mark.filterwarnings("ignore::deltarobot.errors.ResultWarning")  # saturated: fine here
def test_keep_series_with_the_drive_keeps_its_current(tmp_path):
    base = dataclasses.replace(dr.load_scenario("thesis-circle-drive"), duration=2.2)
    plan_args = dict(vary=["mass_scale=0.1"], seed=0, n=2)
    backend = LocalBackend(series_dir=tmp_path / "mc" / "series")
    run_montecarlo(base, out=tmp_path / "mc", backend=backend, progress=False, figures=False,
                   **plan_args)  # fmt: skip
    kept = load_series(tmp_path / "mc", 1)
    res = dr.simulate(sample(base, parse_vary(["mass_scale=0.1"]), 0, 1).scenario)
    assert res.current is not None
    np.testing.assert_allclose(kept["current"], res.current, rtol=1e-9, atol=1e-9)
    assert kept["motor_angle"].shape == kept["q"].shape


def test_keep_series_is_refused_on_ray_and_on_a_full_disk(tmp_path, capsys, monkeypatch):
    argv = ["montecarlo", "--n", "2", "--duration", "2.5", "--keep-series", "--no-progress"]
    assert main([*argv, "--backend", "ray", "--out", str(tmp_path / "ray")]) == 2
    assert "--keep-series" in capsys.readouterr().err
    import shutil

    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(shutil, "disk_usage", lambda _: usage._replace(free=1000))
    base = dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)
    with pytest.raises(ResourceError, match=r"--keep-series: 2 runs' series need"):
        list(LocalBackend(tmp_path / "s").map(MonteCarloPlan(base, (), 0, 2), [[0, 1]]))


def test_tune_and_pareto_do_not_keep_series(tmp_path, capsys):
    """Their batches number runs from 0 again (evaluations, families): files would clash."""
    from deltarobot.studies import run_pareto, run_tune

    base = dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)
    keeping = LocalBackend(series_dir=tmp_path / "series")
    with pytest.raises(StudyError, match="tune does not keep series"):
        run_tune(base, out=tmp_path / "t", backend=keeping)
    with pytest.raises(StudyError, match="pareto does not keep series"):
        run_pareto(base, ["anftsmc", "csmc"], out=tmp_path / "p", backend=keeping)
    with pytest.raises(SystemExit) as exit_:  # not an option of tune
        main(["tune", "--keep-series", "--out", str(tmp_path / "cli")])
    assert exit_.value.code == 2
    assert "--keep-series" in capsys.readouterr().err


def test_kept_series_count_against_the_memory_budget(tmp_path, monkeypatch):
    """Kept, a chunk's series are all in memory until saved: its runs are counted, not the
    threads (without keeping them the same budget runs the chunk)."""
    from deltarobot import budget

    base = dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)
    plan = MonteCarloPlan(base, (), 0, 4)
    monkeypatch.setenv(budget.BUDGET_VARIABLE, str(budget.run_bytes(2500, 9, True) * 2))
    with pytest.raises(ResourceError, match="the series of 4 runs"):
        list(LocalBackend(tmp_path / "series").map(plan, [[0, 1, 2, 3]]))
    assert not list((tmp_path / "series").glob("*.npz"))
    rows = next(iter(LocalBackend().map(plan, [[0, 1, 2, 3]])))
    assert [r["status"] for r in rows] == ["ok"] * 4
