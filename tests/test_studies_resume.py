"""--resume checks what it reads: duplicates, damaged rows, a damaged study.json, the
study kind; the seed and list types of the API; outputs are whole files."""

import csv
import logging
import shutil

import pytest

from deltarobot.cli import main
from deltarobot.studies import StudyError, run_montecarlo, run_pareto, run_sweep, run_tune
from deltarobot.studies.store import atomic_output, read_results

VARY = ["mass_scale=0.2", "payload=0:0.5"]
N = 4


def _study(base, out, n=N, **kw):
    kw.setdefault("chunk", 2)
    return run_montecarlo(base, n, 9, VARY, out, progress=False, figures=False, **kw)


@pytest.fixture(scope="module")
def reference(base, tmp_path_factory):
    """An uninterrupted study and its results file."""
    res = _study(base, tmp_path_factory.mktemp("mc") / "full")
    return res.out, (res.out / "results.csv").read_bytes()


def _copy(reference, tmp_path):
    out = tmp_path / "copy"
    shutil.copytree(reference[0], out)
    return out


def _lines(out):
    return (out / "results.csv").read_text().splitlines(keepends=True)


def _rejected(out):
    with open(out / "results.rejected.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_exact_duplicates_are_dropped(base, reference, tmp_path, caplog):
    out = _copy(reference, tmp_path)
    lines = _lines(out)
    (out / "results.csv").write_text("".join([*lines, lines[2], lines[1]]))
    with caplog.at_level(logging.WARNING, "deltarobot.studies"):
        res = _study(base, out, resume=True)
    assert res.progress.ran == 0
    assert "dropped 2 exact duplicate row(s)" in res.progress.repairs
    assert any("dropped 2 exact duplicate" in r.getMessage() for r in caplog.records)
    assert (out / "results.csv").read_bytes() == reference[1]
    assert not (out / "results.rejected.csv").exists()


def test_conflicting_rows_are_set_aside_and_rerun(base, reference, tmp_path):
    out = _copy(reference, tmp_path)
    lines = _lines(out)
    cells = next(csv.reader([lines[3]]))
    cells[-1] = "123.0"  # another value for run 2
    other = ",".join(cells) + "\n"
    (out / "results.csv").write_text("".join([*lines, other]))
    res = _study(base, out, resume=True)
    assert res.progress.ran == 1 and res.progress.skipped == N - 1
    assert "set aside 2 damaged or conflicting row(s) into results.rejected.csv" in (
        res.progress.repairs
    )
    assert "run(s) 2 will run again" in res.progress.repairs
    assert (out / "results.csv").read_bytes() == reference[1]
    rejected = _rejected(out)
    assert [r["row"] + "\n" for r in rejected] == [lines[3], other]
    assert all("run 2 has 2 different rows" in r["reason"] for r in rejected)


def test_damaged_rows_are_set_aside_and_rerun(base, reference, tmp_path, capsys):
    out = _copy(reference, tmp_path)
    lines = _lines(out)
    bad_index = "x" + lines[1]  # a non-numeric index
    short = ",".join(next(csv.reader([lines[2]]))[:5]) + "\n"  # a short row
    cells = next(csv.reader([lines[3]]))
    cells[1] = "nan"  # a non-finite seed
    nan_seed = ",".join(cells) + "\n"
    cells = next(csv.reader([lines[4]]))
    cells[2] = "done"  # not a status
    bad_status = ",".join(cells) + "\n"
    (out / "results.csv").write_text(lines[0] + bad_index + short + nan_seed + bad_status)
    res = _study(base, out, resume=True)
    assert res.progress.ran == N
    assert (out / "results.csv").read_bytes() == reference[1]
    reasons = [r["reason"] for r in _rejected(out)]
    assert reasons[0].startswith("index 'x0': not a whole number")
    assert "cells, expected" in reasons[1]
    assert reasons[2].startswith("seed 'nan': not a whole number")
    assert reasons[3].startswith("status 'done': not one of")
    assert "run(s) 1, 2, 3 will run again" in res.progress.repairs
    # through the CLI: one line on stderr says what was done
    out2 = tmp_path / "cli"
    args = ["montecarlo", "--n", "2", "--duration", "2.5", "--out", str(out2), "--no-progress",
            "--no-figures", "--vary", "mass_scale=0.1", "--chunk", "2"]  # fmt: skip
    assert main(args) == 0
    lines = _lines(out2)
    (out2 / "results.csv").write_text("".join([lines[0], "junk\n", *lines[1:], lines[1]]))
    capsys.readouterr()
    assert main([*args, "--resume"]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "results.csv" in line]
    assert len(err) == 1
    assert "dropped 1 exact duplicate row(s); set aside 1 damaged" in err[0]


def test_a_damaged_study_json_is_an_error_naming_it(base, reference, tmp_path, capsys):
    out = _copy(reference, tmp_path)
    for text in ("{not json", "[]", '{"kind": "montecarlo"}', "\xff"):
        (out / "study.json").write_bytes(text.encode("latin-1"))
        with pytest.raises(StudyError, match=r"study\.json is damaged"):
            _study(base, out, resume=True)
    args = ["montecarlo", "--n", "2", "--duration", "2.5", "--out", str(out), "--resume",
            "--no-progress", "--no-figures"]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"{out / 'study.json'} is damaged" in err and "Traceback" not in err
    assert (out / "results.csv").read_bytes() == reference[1]  # nothing touched


def test_resume_of_another_kind_of_study_says_so(base, reference, tmp_path):
    out = _copy(reference, tmp_path)
    with pytest.raises(StudyError, match=r"holds a 'montecarlo' study, not a 'sweep' one"):
        run_sweep(base, ["eta=10,40"], out=out, resume=True, progress=False, figures=False)
    with pytest.raises(StudyError, match=r"holds a 'montecarlo' study, not a 'pareto' one"):
        run_pareto(base, ["csmc"], ["csmc.k_s=1"], n_samples=1, out=out, resume=True)
    with pytest.raises(StudyError, match=r"holds a 'montecarlo' study"):  # fresh: no overwrite
        run_pareto(base, ["csmc"], ["csmc.k_s=1"], n_samples=1, out=out)
    before = (out / "study.json").read_bytes()
    with pytest.raises(StudyError, match="already holds results"):
        _study(base, out)
    assert (out / "study.json").read_bytes() == before  # not rewritten by the refused run


def test_seeds_must_be_integers(base, tmp_path):
    for seed in (1.5, 2.0, True, -1, "3"):
        with pytest.raises(StudyError, match=r"the study seed \(--seed\) must be an integer"):
            run_montecarlo(base, 2, seed, out=tmp_path / "s")
    with pytest.raises(StudyError, match="must be an integer"):
        run_sweep(base, ["eta=10"], seed=1.5, out=tmp_path / "s")
    with pytest.raises(StudyError, match="must be an integer"):
        run_tune(base, seed=1.5, out=tmp_path / "s")
    with pytest.raises(StudyError, match="must be an integer"):
        run_pareto(base, ["csmc"], seed=1.5, out=tmp_path / "s")
    assert not (tmp_path / "s").exists()  # refused before anything was written


def test_a_string_where_a_list_is_needed(base, tmp_path):
    with pytest.raises(StudyError, match=r"vary must be a list of strings.*'mass_scale=0.1'"):
        run_montecarlo(base, 2, vary="mass_scale=0.1", out=tmp_path / "s")
    with pytest.raises(StudyError, match="grid must be a list"):
        run_sweep(base, "eta=10", out=tmp_path / "s")
    with pytest.raises(StudyError, match="vary must be a list"):
        run_sweep(base, ["eta=10"], vary="mass_scale=0.1", out=tmp_path / "s")
    with pytest.raises(StudyError, match="controllers must be a list"):
        run_pareto(base, "anftsmc,csmc", out=tmp_path / "s")
    with pytest.raises(StudyError, match="keys must be a list"):
        run_tune(base, keys="eta", out=tmp_path / "s")
    assert not (tmp_path / "s").exists()


def test_outputs_are_whole_or_absent(base, reference, tmp_path):
    out = tmp_path / "whole"
    with pytest.raises(RuntimeError), atomic_output(out / "figure.png") as tmp:
        tmp.write_bytes(b"half a figure")
        raise RuntimeError("killed while drawing")
    assert list(out.iterdir()) == []  # neither the final name nor the temporary one
    res = run_montecarlo(base, 2, 1, VARY, out, chunk=2, progress=False)
    names = sorted(p.name for p in out.rglob("*"))
    assert not [n for n in names if n.endswith(".part")], names
    assert {"study.json", "results.csv", "summary.csv", "report.md", "histograms.png"} <= set(names)
    assert len(read_results(out / "results.csv")) == len(res.rows) == 2
