"""The first call of a compiled kernel: a notice while numba compiles, and its time.

A kernel's first call in a process either loads it from the on-disk cache (under a
second) or compiles it (about 27 s for the loop on the 2-core development machine, once
per machine and version; docs/guarantees.md).
:func:`first_call` wraps such a call: when it lasts longer than :data:`NOTICE_AFTER_S`,
one line on stderr says that the kernels are being compiled, and ends with the time it
took. :func:`compile_seconds` is the total time of the calls that compiled, so that
throughput figures can leave it out.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Iterator
from typing import Any

#: seconds a first call may take before the notice is printed (loading from the cache
#: takes less)
NOTICE_AFTER_S = 1.0
#: the notice; " done in <s> s" ends the line
NOTICE = "deltarobot: compiling the simulation kernels (first use; cached for later runs) ..."

_spent = [0.0]  # seconds spent in first calls that compiled, this process
_lock = threading.Lock()


def is_first_call(kernel: Any) -> bool:
    """True when ``kernel`` (a numba dispatcher) has no compiled signature in this process
    yet; False for a plain function (``NUMBA_DISABLE_JIT=1``)."""
    return hasattr(kernel, "signatures") and not kernel.signatures


@contextlib.contextmanager
def first_call(*kernels: Any) -> Iterator[None]:
    """Run the block (which calls ``kernels``); if this is the first call of any of them
    and it lasts more than :data:`NOTICE_AFTER_S`, print :data:`NOTICE` on stderr, and the
    time when it ends, and add that time to :func:`compile_seconds`."""
    if not any(is_first_call(kernel) for kernel in kernels):
        yield
        return
    shown = threading.Event()

    def notice() -> None:
        with _lock:
            print(NOTICE, end="", file=sys.stderr, flush=True)
            shown.set()

    timer = threading.Timer(NOTICE_AFTER_S, notice)
    timer.daemon = True
    start = time.perf_counter()
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        elapsed = time.perf_counter() - start
        with _lock:
            if shown.is_set():
                print(f" done in {elapsed:.1f} s", file=sys.stderr, flush=True)
                _spent[0] += elapsed


def compile_seconds() -> float:
    """Total seconds of the first calls that compiled (those that printed the notice)."""
    return _spent[0]
