"""Whole files or none: every file the package writes goes to ``<name>.part`` in the same
folder, is flushed to the disk and renamed; an interrupted write leaves the final name as
it was (docs/guarantees.md)."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

PART = ".part"  #: the suffix of the temporary a write goes to before it is renamed


@contextlib.contextmanager
def atomic_path(final: str | Path) -> Iterator[Path]:
    """Yield ``<final>.part``, renamed to ``final`` when the block ends; if it raises (an
    error, a full disk, Ctrl-C) the temporary is removed and ``final`` left as it was. A
    killed process leaves only ``<name>.part``, which the next write of ``final`` replaces.
    The file and the rename are flushed to the disk (``fsync``).
    """
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(final.name + PART)
    try:
        yield tmp
        with open(tmp, "rb+") as written:  # on the disk before the name points to it
            os.fsync(written.fileno())
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    fsync_dir(final.parent)


def fsync_dir(folder: Path) -> None:
    """Flush ``folder``'s entries (a rename in it) to the disk, where the system allows."""
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> Path:
    """``fig.savefig`` into ``path`` atomically; the format is ``path``'s suffix."""
    path = Path(path)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip(".").lower() or None, **kwargs)
    return path


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (``<path>.part``, then a rename)."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path
