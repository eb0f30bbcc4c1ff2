"""Whole files or none for the studies: :mod:`deltarobot._atomic`'s writes
(``<name>.part``, fsync, rename), under the names the study modules use.

A reader (or a study resumed after a kill) sees a study's ``study.json``, summaries,
reports, scenario files and figures either complete or absent, never a truncated file
under its final name.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .._atomic import atomic_path as atomic_output
from .._atomic import fsync_dir
from .._atomic import write_text as atomic_write_text

__all__ = ["atomic_figure", "atomic_output", "atomic_write_text", "fsync_dir", "umask"]


def umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_figure(draw: Callable[[], Any], path: Path | str) -> Path:
    """The figure ``draw()`` returns (``report.study_figures``), written to ``path``
    atomically (``study_figures.save``); returns ``path``."""
    from ..report.study_figures import save

    return save(draw(), Path(path))
