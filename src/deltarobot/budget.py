"""The memory budget: what a run or a batch will allocate, checked before it does.

A run's memory grows with its number of steps (time series of ``(N + 1)`` rows, the
reference on ``2N + 1`` half steps); a batch's with its runs. Before allocating, the
simulator estimates the bytes and refuses an estimate over the budget with a message that
gives both and the knob: the environment variable ``DELTAROBOT_MAX_MEMORY`` (bytes, or a
number with ``K``, ``M``, ``G``, e.g. ``8G``), by default half of this machine's memory.
"""

from __future__ import annotations

import os

from .errors import ResourceError

#: the environment variable that sets the budget
BUDGET_VARIABLE = "DELTAROBOT_MAX_MEMORY"
#: the share of the machine's memory that is the default budget
DEFAULT_SHARE = 0.5
_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}

#: float64 columns of one run's records per step: the time series (q, dq, z, τ, s, p, the
#: result's copies) and the half-step reference (q, dq, ddq, p, v, a, t: 2 rows a step)
_COLUMNS_PER_STEP = 6 + 3 * 6 + 2 * (3 * 6 + 1)
_DRIVE_COLUMNS_PER_STEP = 9


def machine_memory() -> int:
    """This machine's physical memory [bytes]."""
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def memory_budget() -> int:
    """The budget [bytes]: ``DELTAROBOT_MAX_MEMORY`` if set, else half the machine's memory.

    Raises
    ------
    ResourceError
        ``DELTAROBOT_MAX_MEMORY`` is not a positive size.
    """
    text = os.environ.get(BUDGET_VARIABLE, "").strip()
    if not text:
        return int(DEFAULT_SHARE * machine_memory())
    number, unit = (text[:-1], text[-1].upper()) if text[-1].isalpha() else (text, "")
    try:
        value = float(number) * _UNITS[unit]
    except (KeyError, ValueError):
        value = -1.0
    if not value > 0 or value == float("inf"):
        raise ResourceError(
            f"{BUDGET_VARIABLE}={text!r} is not a memory size; give bytes or a number with "
            "K, M, G or T, e.g. 8G"
        )
    return int(value)


def size_text(n: float) -> str:
    """``n`` bytes as a short text (``1.5 GiB``)."""
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{int(n)} B"


def run_bytes(n_steps: int, nz: int, drive: bool = False) -> int:
    """About what one run of ``n_steps`` steps with ``nz`` controller states allocates."""
    columns = _COLUMNS_PER_STEP + nz + (_DRIVE_COLUMNS_PER_STEP if drive else 0)
    return 8 * (n_steps + 1) * columns


def check_memory(estimate: int, what: str, hint: str) -> None:
    """Refuse ``what`` when its ``estimate`` [bytes] is over the budget.

    Raises
    ------
    ResourceError
        The estimate is over the budget; the message gives both, ``hint`` (how to need
        less) and the variable that changes the budget.
    """
    budget = memory_budget()
    if estimate > budget:
        raise ResourceError(
            f"{what} needs about {size_text(estimate)} of memory, more than the budget of "
            f"{size_text(budget)} ({BUDGET_VARIABLE}, by default half of this machine's "
            f"{size_text(machine_memory())}); {hint}"
        )
