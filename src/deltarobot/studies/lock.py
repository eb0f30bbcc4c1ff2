"""One writer per study: an OS lock on the study folder, held for the whole study.

A study takes an exclusive ``fcntl.flock`` on ``<folder>/study.lock`` before it reads or
writes anything there and keeps it until it returns (or raises, or is interrupted). A
second process on the same folder, fresh or ``--resume``, fails at once with
:class:`StudyLockedError`, which names the process id written into the lock file.

The kernel releases a ``flock`` when its holder exits, however it exits (SIGKILL
included), so a lock file left behind by a killed study never blocks: the pid in it is
only a hint for the message, never what decides. The lock file itself stays in the
folder (removing it would let two processes lock two different files of one name).
Within one process the lock is re-entrant (a Pareto study holds its folder while each
family's sweep holds its own subfolder; nesting on one folder is counted).
"""

from __future__ import annotations

import errno
import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import StudyError

LOCK = "study.lock"

# folders this process holds: resolved path -> (fd, depth)
_held: dict[Path, tuple[int, int]] = {}


class StudyLockedError(StudyError):
    """Another process holds the study folder (the message names its pid)."""

    def __init__(self, folder: Path, pid: int | None) -> None:
        self.folder = folder
        self.pid = pid
        who = f"process {pid}" if pid is not None else "another process"
        super().__init__(
            f"{folder} is in use: {who} is running a study there (it holds "
            f"{folder / LOCK}); wait for it to finish or stop it, or choose another --out"
        )


def _holder(fd: int) -> int | None:
    try:
        text = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
        return int(text) if text.isdigit() else None
    except OSError:
        return None


def _open(folder: Path) -> int:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        return os.open(folder / LOCK, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    except OSError as exc:
        raise StudyError(
            f"cannot use {folder} as a study folder: {exc.strerror or exc} (choose another --out)"
        ) from exc


def acquire(folder: Path | str) -> Path:
    """Lock ``folder`` for this process (re-entrant); its resolved path.

    Raises
    ------
    StudyLockedError
        Another process holds it.
    StudyError
        The folder cannot be created or the lock file cannot be opened.
    """
    folder = Path(folder)
    key = folder.resolve()
    if key in _held:
        fd, depth = _held[key]
        _held[key] = (fd, depth + 1)
        return key
    fd = _open(folder)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        pid = _holder(fd)
        os.close(fd)
        if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
            raise StudyLockedError(folder, pid) from None
        raise StudyError(f"cannot lock {folder / LOCK}: {exc.strerror or exc}") from exc
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        os.fsync(fd)
    except OSError:
        pass  # the pid is only a hint for the message; the flock is the lock
    _held[key] = (fd, 1)
    return key


def release(folder: Path | str) -> None:
    """Undo one :func:`acquire` of ``folder``; the last one unlocks it."""
    key = Path(folder).resolve()
    if key not in _held:
        return
    fd, depth = _held.pop(key)
    if depth > 1:
        _held[key] = (fd, depth - 1)
        return
    try:
        os.ftruncate(fd, 0)  # no stale pid for the next reader
    except OSError:
        pass
    try:
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def holds(folder: Path | str) -> bool:
    """Whether this process holds the lock of ``folder``."""
    return Path(folder).resolve() in _held


@contextmanager
def study_lock(folder: Path | str) -> Iterator[Path]:
    """Hold the lock of ``folder`` for the ``with`` block (released on any exit)."""
    key = acquire(folder)
    try:
        yield key
    finally:
        release(key)
