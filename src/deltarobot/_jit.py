"""The one place that configures numba.

``njit`` compiles with an on-disk cache so that only the first run pays the
compilation; ``NUMBA_DISABLE_JIT=1`` turns every kernel back into plain Python for
debugging and coverage.

numba's cache checks only the source file of the function it compiled, not the
kernels that function calls from other modules, so an edited kernel could be
served stale from a caller's cache. The cache therefore lives in a directory named
after a hash of every kernel module's source: any edit starts a fresh cache.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba


def _cache_dir() -> str:
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        text = source.read_bytes()
        if b"_jit import" in text or source.name == "_jit.py":
            digest.update(source.relative_to(package).as_posix().encode())
            digest.update(text)
    root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.join(Path.home(), ".cache")), "deltarobot", "numba"
    )
    path = os.path.join(root, f"{numba.__version__}-{digest.hexdigest()[:16]}")
    try:
        os.makedirs(path, exist_ok=True)
        probe = os.path.join(path, f".write-test-{os.getpid()}")
        with open(probe, "w"):
            pass
        os.remove(probe)
    except OSError:  # an unwritable home: cache in the temporary folder instead
        path = os.path.join(tempfile.gettempdir(), "deltarobot-numba", os.path.basename(path))
    return path


numba.config.CACHE_DIR = _cache_dir()

njit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
#: for kernels that never allocate: without numba's runtime (NRT) their array arguments
#: are not reference counted at each call, which measured 6-7 ns per array per call,
#: about 0.8 µs of a 1.5 µs RK4 stage before this. ``_nrt`` is numba's own flag for
#: this mode; a kernel compiled with it fails to compile if it allocates.
njit_kernel = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy", _nrt=False)
prange = numba.prange
njit_parallel = numba.njit(
    cache=True, nogil=True, fastmath=False, parallel=True, error_model="numpy"
)
