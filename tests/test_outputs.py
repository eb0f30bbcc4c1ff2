"""Outputs that are whole or absent, run folders that are not silently replaced, names
that cannot escape, bounded animation options (issue 10; docs/guarantees.md)."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import deltarobot as dr
from deltarobot import run_folder
from deltarobot.cli import cmd_run, main
from deltarobot.cli._scenario import SLUG_LENGTH, default_out, safe_slug
from deltarobot.errors import ScenarioError
from deltarobot.report import animation, outputs

SRC = Path(dr.__file__).resolve().parents[1]


@pytest.fixture
def no_simulation(monkeypatch):
    """Make simulate fail the test if a command reaches it."""

    def fail(*args, **kwargs):
        raise AssertionError("simulate was called before the output folder was checked")

    monkeypatch.setattr(cmd_run, "simulate", fail)


# --- names that cannot escape -------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "slug"),
    [
        ("x/../../../ESCAPED", "x-ESCAPED"),
        ("thesis-circle", "thesis-circle"),
        ("..", "unnamed"),
        (".hidden/..", "hidden"),
        ("a\x00b\\c d", "a-b-c-d"),
        ("/etc/passwd", "etc-passwd"),
        ("v1.2_final", "v1.2_final"),
    ],
)
def test_safe_slug(name, slug):
    assert safe_slug(name) == slug
    assert len(safe_slug("a" * 1000)) == SLUG_LENGTH


def test_a_hostile_scenario_name_stays_under_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sc = dataclasses.replace(dr.load_scenario("thesis-circle"), name="x/../../../ESCAPED")
    out = default_out(sc.name, "../../tag")
    assert out.parent == Path("runs") and "/" not in out.name and ".." not in out.name
    assert out.resolve().is_relative_to((tmp_path / "runs").resolve())


# --- whole or absent ----------------------------------------------------------------------


class _Fig:
    """A figure whose savefig writes part of a file, then fails (a kill, a full disk)."""

    def __init__(self, exc):
        self.exc, self.paths = exc, []

    def savefig(self, path, format=None, **kwargs):
        self.paths.append((Path(path), format))
        Path(path).write_bytes(b"\x89PNG half")
        raise self.exc


@pytest.mark.parametrize("exc", [KeyboardInterrupt(), OSError(28, "No space left on device")])
def test_a_failed_figure_write_leaves_the_final_name_alone(tmp_path, exc):
    final = tmp_path / "joint_tracking.png"
    final.write_bytes(b"the earlier, whole figure")
    fig = _Fig(exc)
    with pytest.raises(type(exc)):
        run_folder.save_figure(fig, final, dpi=50)
    assert fig.paths == [(tmp_path / "joint_tracking.png.part", "png")]  # not the final name
    assert final.read_bytes() == b"the earlier, whole figure"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["joint_tracking.png"]


def test_run_figures_are_written_atomically(result, tmp_path, monkeypatch):
    seen = []
    real = run_folder.atomic_path

    def spy(final):
        seen.append(Path(final).name)
        return real(final)

    from deltarobot import _atomic
    from deltarobot.report.run_report import save_run

    monkeypatch.setattr(_atomic, "atomic_path", spy)  # figures and text
    monkeypatch.setattr(run_folder, "atomic_path", spy)  # tables

    out = save_run(result, dr.load_scenario("thesis-circle"), tmp_path / "r")
    written = sorted(p.name for p in out.iterdir())
    assert sorted(seen) == written  # every file, figures included, went through a rename
    assert not [n for n in written if n.endswith(run_folder.PART)]
    assert set(written) <= set(outputs.RUN_FILES)  # --overwrite knows every name a run writes


def _animate(run_dir, out, *extra):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    # 2.2 s at 240 frames per second of video and a hundredth of real speed: ~52,800 frames
    args = ["animate", str(run_dir), "--out", str(out), "--fps", "240", "--speed", "0.01"]
    return subprocess.Popen(
        [sys.executable, "-m", "deltarobot", *args, "--dpi", "30", "--no-progress", *extra],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def _wait_for_part(proc, part, timeout=120.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if part.exists() and part.stat().st_size > 0:
            return
        if proc.poll() is not None:
            pytest.fail(f"animate ended early: {proc.stderr.read().decode()}")
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    pytest.fail("animate wrote nothing in time")


@pytest.mark.parametrize("fmt", ["gif", "mp4"])
def test_a_killed_animate_leaves_no_video_under_the_final_name(saved, tmp_path, fmt):
    if fmt == "mp4":
        pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / f"a.{fmt}"
    part = tmp_path / f"a.{fmt}.part"
    proc = _animate(saved, out)
    try:
        _wait_for_part(proc, part)
    finally:
        os.kill(proc.pid, signal.SIGKILL)  # only the process this test started
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists()  # only the temporary is left, never a shorter "whole" video
    # the next render of that file replaces the leftover and ends under the final name
    path = animation.animate_run(saved, out, views=1, fps=2, dpi=30, progress=False)
    assert path == out and out.stat().st_size > 0
    if fmt == "gif":  # an orphaned ffmpeg may still be finishing the old temporary
        assert not part.exists()


def test_sigterm_during_animate_cleans_up(saved, tmp_path):
    out, part = tmp_path / "a.gif", tmp_path / "a.gif.part"
    proc = _animate(saved, out)
    try:
        _wait_for_part(proc, part)
        os.kill(proc.pid, signal.SIGTERM)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, proc.stderr.read().decode()
    assert not out.exists() and not part.exists()


def test_sigterm_ends_the_block_in_exit_143_through_a_library_that_mangles_it():
    """Once SIGTERM came, the block ends in SystemExit(143) even where code it ran through
    turned the exit into an error of its own; without one, errors pass unchanged."""
    before = signal.getsignal(signal.SIGTERM)

    def library_call():
        try:
            os.kill(os.getpid(), signal.SIGTERM)  # this process only
            time.sleep(5)  # the handler raises at the next bytecode
        except SystemExit as exc:
            raise RuntimeError("the library's own error") from exc

    with pytest.raises(SystemExit) as info, outputs.sigterm_as_exit():
        library_call()
    assert info.value.code == 128 + signal.SIGTERM
    assert isinstance(info.value.__cause__, RuntimeError)
    with pytest.raises(ValueError, match="plain"), outputs.sigterm_as_exit():
        raise ValueError("plain")
    assert signal.getsignal(signal.SIGTERM) is before


# --- the output folder: checked first, never silently replaced ----------------------------


def test_run_refuses_a_folder_with_a_run_unless_overwrite(tmp_path, capsys, no_simulation):
    out = tmp_path / "r"
    out.mkdir()
    (out / "metrics.json").write_text("{}")
    assert main(["run", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "already holds a run (metrics.json)" in err and "--overwrite" in err


def test_overwrite_removes_what_the_earlier_run_wrote(tmp_path, capsys):
    out = tmp_path / "r"
    out.mkdir()
    earlier = ["timeseries.csv", "metrics.json", "adaptive_estimates.png", "paths.png.part"]
    for name in [*earlier, "notes.txt", "my.png"]:
        (out / name).write_text("earlier")
    args = ["run", "--out", str(out), "--controller", "csmc", "--duration", "2.2"]
    assert main([*args, "--overwrite"]) == 0  # CSMC has no adaptive estimates to plot
    names = {p.name for p in out.iterdir()}
    assert "adaptive_estimates.png" not in names  # the earlier ANFTSMC run's figure is gone
    assert "paths.png.part" not in names
    assert {"notes.txt", "my.png"} <= names  # files a run does not write stay
    assert (out / "metrics.json").read_text() != "earlier"
    capsys.readouterr()


def test_compare_refuses_an_earlier_comparison(tmp_path, capsys, no_simulation):
    out = tmp_path / "c"
    (out / "csmc").mkdir(parents=True)
    (out / "csmc" / "timeseries.csv").write_text("t\n0\n")
    assert main(["compare", "--out", str(out)]) == 2
    assert "already holds a run (csmc/timeseries.csv)" in capsys.readouterr().err
    (out / "other").mkdir()
    outputs.clear_run(out, ["csmc", "other"])
    assert sorted(p.name for p in out.iterdir()) == ["other"]  # not a run's folder: kept


@pytest.mark.parametrize("where", ["file", "below a file"])
def test_the_folder_is_checked_before_the_simulation(tmp_path, capsys, no_simulation, where):
    blocker = tmp_path / "blocker"
    blocker.write_text("a regular file")
    out = blocker if where == "file" else blocker / "sub"
    assert main(["run", "--out", str(out)]) == 2
    assert "is a file" in capsys.readouterr().err


def test_a_failed_write_says_what_was_kept(result, tmp_path, monkeypatch, capsys):
    from deltarobot.report import run_report

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device", "joint_tracking.png")

    monkeypatch.setattr(cmd_run, "simulate", lambda sc: result)
    monkeypatch.setattr(run_report.figures, "run_figures", full_disk)
    out = tmp_path / "r"
    assert main(["run", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and "kept, each file whole:" in err
    assert "timeseries.csv" in err and "joint_tracking.png" not in err.split("kept")[1]


# --- bounds -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("option", "value", "message"),
    [
        ("--fps", "1e9", "in [1, 240]"),
        ("--fps", "nan", "not a finite number"),
        ("--dpi", "2500", "in [30, 600]"),
        ("--speed", "0", "in [0.01, 100]"),
    ],
)
def test_animate_options_are_bounded(saved, capsys, option, value, message):
    with pytest.raises(SystemExit) as exc:
        main(["animate", str(saved), option, value])
    assert exc.value.code == 2
    assert f"argument {option}: " in (err := capsys.readouterr().err) and message in err


def test_the_api_bounds_the_same(saved, tmp_path):
    with pytest.raises(ScenarioError, match=r"fps must be a finite number in \[1, 240\]"):
        animation.animate_run(saved, tmp_path / "a.gif", fps=1e9)
    with pytest.raises(ScenarioError, match=r"dpi must be a finite number in \[30, 600\]"):
        animation.snapshot(saved, 1.0, tmp_path / "s.png", dpi=2500)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("value", ["nan", "inf", "1e400"])
def test_a_non_finite_duration_is_named(capsys, value):
    with pytest.raises(SystemExit):
        main(["run", "--duration", value])
    err = capsys.readouterr().err
    assert "not a finite number" in err and "longer than" not in err
