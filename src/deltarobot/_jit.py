"""The one place that configures numba.

``njit`` compiles with an on-disk cache so that only the first run pays the
compilation; ``NUMBA_DISABLE_JIT=1`` turns every kernel back into plain Python
for debugging and coverage.
"""

from __future__ import annotations

import numba

njit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
prange = numba.prange
njit_parallel = numba.njit(
    cache=True, nogil=True, fastmath=False, parallel=True, error_model="numpy"
)
