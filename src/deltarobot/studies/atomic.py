"""Whole files or none: write to a temporary name in the same folder, fsync, rename.

A reader (or a study resumed after a kill) sees a study's ``study.json``, summaries,
reports, scenario files and figures either complete or absent, never a truncated file
under its final name; an interrupted write leaves no temporary file behind either.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


def fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextmanager
def atomic_output(path: Path | str) -> Iterator[Path]:
    """A temporary path beside ``path`` (same folder, same suffix) to write; renamed to
    ``path`` when the block ends without an exception, removed otherwise.

    The block must close what it wrote; the file is fsync-ed before the rename.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644 & ~umask())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fsync_dir(path.parent)


def umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through a temporary file and a rename."""
    path = Path(path)
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path


def atomic_figure(draw: Callable[[Path], Any], path: Path | str) -> Path:
    """``draw(tmp)`` saves a figure to a temporary path beside ``path`` (same suffix, so
    the same format), which is then renamed to ``path``; ``path``."""
    path = Path(path)
    with atomic_output(path) as tmp:
        draw(tmp)
    return path
