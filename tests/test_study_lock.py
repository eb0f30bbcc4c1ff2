"""One writer per study: an OS lock on the study folder, refused at once, never stale."""

import fcntl
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from deltarobot.cli import main
from deltarobot.studies import StudyError, run_montecarlo
from deltarobot.studies import lock as study_lock
from deltarobot.studies.lock import LOCK, StudyLockedError

SRC = str(Path(__file__).resolve().parents[1] / "src")
ARGS = ["--duration", "2.5", "--vary", "mass_scale=0.1", "--chunk", "2", "--no-progress",
        "--no-figures"]  # fmt: skip


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _cli(*args, timeout=120):
    """``python -m deltarobot ARGS`` in a new process; its completed process."""
    return subprocess.run(
        [sys.executable, "-m", "deltarobot", *args],
        env=_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _wait_for_pid(path, pid, proc, timeout=90.0):
    """Wait until ``path`` holds ``pid`` (the process took the lock)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        assert proc.poll() is None, proc.communicate()
        if path.exists() and path.read_text().strip() == str(pid):
            return
        time.sleep(0.1)
    raise AssertionError(f"{path} never held pid {pid}")


def _stop(proc, sig=signal.SIGKILL):
    """Stop exactly the process this test started, by its pid."""
    if proc.poll() is None:
        os.kill(proc.pid, sig)
    proc.wait(timeout=30)


def _free(folder):
    """Whether a new open file description can take the folder's flock now."""
    fd = os.open(folder / LOCK, os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    finally:
        os.close(fd)  # closing drops the flock it took
    return True


def test_second_process_is_refused_while_the_first_runs_and_a_killed_one_does_not_block(
    tmp_path, capsys
):
    out = tmp_path / "mc"
    cmd = [sys.executable, "-m", "deltarobot", "montecarlo", "--n", "100000", "--out", str(out)]
    first = subprocess.Popen(
        [*cmd, *ARGS],
        env=_env(),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        _wait_for_pid(out / LOCK, first.pid, first)
        # a second process, resuming or fresh, refuses at once and names the holder
        for extra in (["--resume"], []):
            t0 = time.monotonic()
            second = _cli("montecarlo", "--n", "2", "--out", str(out), *ARGS, *extra)
            assert second.returncode == 2, second.stderr
            assert f"process {first.pid} is running a study there" in second.stderr
            assert "Traceback" not in second.stderr
            assert time.monotonic() - t0 < 60
        # so does this process, through the API and the CLI
        from deltarobot.scenarios import load_scenario

        with pytest.raises(StudyLockedError, match=f"process {first.pid}") as info:
            run_montecarlo(load_scenario("thesis-circle"), 2, out=out, resume=True)
        assert info.value.pid == first.pid
        assert main(["montecarlo", "--n", "2", "--out", str(out), "--resume", *ARGS]) == 2
        assert f"process {first.pid}" in capsys.readouterr().err
        assert first.poll() is None  # the first study was left alone
    finally:
        _stop(first)  # SIGKILL: no cleanup runs in it
    # the kernel dropped its flock; the stale pid in the file does not block
    assert (out / LOCK).read_text().strip() == str(first.pid)
    assert _free(out)
    assert main(["montecarlo", "--n", "2", "--out", str(out), "--resume", *ARGS]) == 0
    assert (out / LOCK).read_text() == ""  # released, no pid left behind
    assert _free(out)


def test_lock_released_on_an_exception(tmp_path):
    from deltarobot.scenarios import load_scenario
    from deltarobot.studies import LocalBackend

    class Failing(LocalBackend):
        def map(self, plan, chunks):
            assert study_lock.holds(tmp_path / "f")  # held while the study runs
            assert not _free(tmp_path / "f")
            raise RuntimeError("boom")
            yield  # pragma: no cover

    base = load_scenario("thesis-circle")
    with pytest.raises(RuntimeError, match="boom"):
        run_montecarlo(base, 2, out=tmp_path / "f", backend=Failing(), progress=False)
    assert not study_lock.holds(tmp_path / "f")
    assert _free(tmp_path / "f")


def test_lock_is_reentrant_in_one_process_and_a_pid_alone_never_blocks(tmp_path):
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / LOCK).write_text("1\n")  # a stale pid (init's, alive): no flock behind it
    study_lock.acquire(folder)
    study_lock.acquire(folder)
    assert (folder / LOCK).read_text() == f"{os.getpid()}\n"
    study_lock.release(folder)
    assert study_lock.holds(folder) and not _free(folder)
    study_lock.release(folder)
    assert not study_lock.holds(folder) and _free(folder)


def test_lock_in_a_folder_that_cannot_be_made(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(StudyError, match=r"cannot use .* as a study folder") as info:
        study_lock.acquire(blocker / "study")
    assert "Traceback" not in str(info.value)
