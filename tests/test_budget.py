"""The memory budget refuses, before allocating, what would not fit (issue 10, case 1)."""

import dataclasses

import numba
import pytest

import deltarobot as dr
from deltarobot import budget
from deltarobot.errors import ResourceError, ScenarioError
from deltarobot.studies.batch import Job, run_jobs


def test_the_budget_reads_its_variable(monkeypatch):
    monkeypatch.setenv(budget.BUDGET_VARIABLE, "2G")
    assert budget.memory_budget() == 2 * 2**30
    monkeypatch.setenv(budget.BUDGET_VARIABLE, "1500000")
    assert budget.memory_budget() == 1_500_000
    for bad in ("lots", "-1G", "0", "3X", "inf"):
        monkeypatch.setenv(budget.BUDGET_VARIABLE, bad)
        with pytest.raises(ResourceError, match="not a memory size"):
            budget.memory_budget()
    monkeypatch.delenv(budget.BUDGET_VARIABLE)
    assert budget.memory_budget() == int(0.5 * budget.machine_memory())


def test_the_estimate_grows_with_the_run():
    small, large = budget.run_bytes(1000, 9), budget.run_bytes(2000, 9)
    assert large == pytest.approx(2 * small, rel=1e-3)
    assert budget.run_bytes(1000, 9, drive=True) > small


@pytest.mark.parametrize("changes", [{"duration": 1e6}, {"duration": 10.0, "dt": 1e-9}])
def test_a_run_that_would_not_fit_is_refused_at_once(changes):
    sc = dataclasses.replace(dr.load_scenario("thesis-circle"), **changes)
    with pytest.raises(ResourceError, match=r"needs about .* more than the budget .*DELTAROBOT"):
        dr.simulate(sc)  # before allocating: a MemoryError or the machine's swap otherwise


def test_a_batch_holds_one_run_per_thread(monkeypatch):
    """A batch keeps no series: its memory is one run's series per thread, whatever its
    size (the runs' metrics are computed in the kernel)."""
    sc = dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)
    threads = numba.get_num_threads()
    monkeypatch.setenv(budget.BUDGET_VARIABLE, str(budget.run_bytes(2500, 9) * threads))
    assert len(run_jobs([Job(i, sc) for i in range(4 * threads)])) == 4 * threads
    monkeypatch.setenv(budget.BUDGET_VARIABLE, str(budget.run_bytes(2500, 9) * threads - 1))
    with pytest.raises(ResourceError, match=rf"{threads} runs of 2500 steps at once"):
        run_jobs([Job(i, sc) for i in range(4 * threads)])


def test_simulate_takes_a_scenario():
    with pytest.raises(ScenarioError, match="takes a Scenario"):
        dr.simulate(None)


def test_simulate_checks_the_scenario_it_is_given(base):
    """A frozen dataclass can still be changed with object.__setattr__: simulate checks
    the scenario again rather than trust it."""
    broken = dataclasses.replace(base)
    object.__setattr__(broken, "duration", -1.0)
    with pytest.raises(ScenarioError, match="duration"):
        dr.simulate(broken)


@pytest.mark.parametrize(
    "argv",
    [
        ["sweep", "--grid", "k=1:2:10000000000"],  # one axis: its values alone
        ["sweep", "--grid", "k=1:2:100000", "--grid", "eta=1:2:100000"],  # the product
        ["workspace", "--resolution", "100000"],
        ["torques", "--samples", str(10**12)],
        ["cycle", "--dt", "1e-12"],  # plan.csv's rows, after planning, before writing
    ],
)
def test_grids_samples_and_tables_are_checked_before_allocating(
    argv, tmp_path, capsys, monkeypatch
):
    monkeypatch.setenv(budget.BUDGET_VARIABLE, "2G")
    from deltarobot.cli import main

    assert main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"deltarobot {argv[0]}: error: ") and "more than the budget" in err
    assert not (tmp_path / "out" / "plan.csv").exists()


def test_the_api_checks_a_workspace_and_a_grid(monkeypatch):
    from deltarobot.studies import parse_grid
    from deltarobot.workspace import analyse_workspace

    monkeypatch.setenv(budget.BUDGET_VARIABLE, "2G")
    with pytest.raises(ResourceError, match="resolution 2000"):
        analyse_workspace(dr.presets.thesis(), resolution=2000)
    with pytest.raises(ResourceError, match="100,000,000 points"):
        parse_grid(["k=1:2:10000", "eta=1:2:10000"])
    assert len(parse_grid(["k=1:2:100", "eta=1:2:100"])) == 2


@pytest.mark.parametrize(
    "argv",
    [
        ["montecarlo", "--n", str(10**12)],
        ["sweep", "--samples", str(10**11), "--grid", "k=100:200:2"],
        ["tune", "--samples", str(10**11)],
        ["pareto", "--samples", str(10**11)],
    ],
)
def test_a_study_whose_rows_would_not_fit_is_refused_before_it_runs(
    argv, tmp_path, capsys, monkeypatch
):
    # every row is kept for the summary: 1e11 samples took the machine's memory (OOM kill)
    monkeypatch.setenv(budget.BUDGET_VARIABLE, "2G")
    from deltarobot.cli import main

    out = tmp_path / "out"
    common = ["--duration", "2.5", "--no-progress", "--no-figures", "--out", str(out)]
    assert main([*argv, *common]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"deltarobot {argv[0]}: error: ") and "more than the budget" in err
    assert not (out / "results.csv").exists() and not (out / "evaluations.csv").exists()
