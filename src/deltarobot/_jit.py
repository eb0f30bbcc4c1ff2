"""The one place that configures numba.

``njit`` compiles with an on-disk cache so that only the first run pays the
compilation; ``NUMBA_DISABLE_JIT=1`` turns every kernel back into plain Python for
debugging and coverage.

numba's cache checks only the source file of the function it compiled, not the
kernels that function calls from other modules, so an edited kernel could be
served stale from a caller's cache. The cache therefore lives in a directory named
after a hash of every kernel module's source: any edit starts a fresh cache.

numba unpickles the index files of its cache, so whoever can write into the cache
folder can run code as the next user of it. The folder is therefore private
(:func:`pick_cache_dir`): ``$NUMBA_CACHE_DIR``, else ``$XDG_CACHE_HOME/deltarobot/numba``
(an empty or relative ``XDG_CACHE_HOME`` counts as unset), else ``~/.cache/deltarobot/numba``; if
that one cannot be used, ``deltarobot-numba-<uid>`` in the temporary directory. Each
must be a real directory (not a symbolic link) that this user owns, with mode 0700,
inside folders that no other user can rename things in. With no such folder the
kernels are compiled in every process, with a one-line note on stderr.
"""

from __future__ import annotations

import hashlib
import os
import stat
import sys
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numba


def _cache_key() -> str:
    """``<numba version>-<hash of every kernel module's source>``."""
    package = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        text = source.read_bytes()
        if b"_jit import" in text or source.name == "_jit.py":
            digest.update(source.relative_to(package).as_posix().encode())
            digest.update(text)
    return f"{numba.__version__}-{digest.hexdigest()[:16]}"


def _private_dir_problem(path: str, uid: int) -> str | None:
    """Why ``path`` is not a private directory of user ``uid`` (None when it is).

    A directory of this user with group or other permission bits but no group or
    other write bit (as earlier versions made it, 0755) is tightened to 0700: nobody
    else could have written into it.
    """
    try:
        st = os.lstat(path)
    except OSError as exc:
        return f"{path}: {exc.strerror}"
    if stat.S_ISLNK(st.st_mode):
        return f"{path} is a symbolic link"
    if not stat.S_ISDIR(st.st_mode):
        return f"{path} is not a directory"
    if st.st_uid != uid:
        return f"{path} is owned by uid {st.st_uid}, not {uid}"
    mode = stat.S_IMODE(st.st_mode)
    if mode & 0o022:
        return f"{path} has mode {mode:04o}: others may write into it (must be 0700)"
    if mode & 0o077:
        try:
            os.chmod(path, mode & 0o700, follow_symlinks=False)
        except (OSError, NotImplementedError) as exc:
            return f"{path} has mode {mode:04o} and cannot be made 0700 ({exc})"
    return None


def _ancestors_problem(path: str, uid: int) -> str | None:
    """Why another user could swap ``path`` or a folder above it (None when no one can):
    every existing folder above it must belong to root or ``uid`` and be writable by
    no one else, unless it is sticky (as ``/tmp`` is)."""
    real = Path(os.path.realpath(os.path.dirname(os.path.abspath(path))))
    for folder in (real, *real.parents):
        try:
            st = os.stat(folder)
        except OSError:
            continue  # not made yet: it will be made private below
        if st.st_uid not in (0, uid):
            return f"{folder} (above the cache) is owned by uid {st.st_uid}"
        if st.st_mode & 0o022 and not st.st_mode & stat.S_ISVTX:
            return f"{folder} (above the cache) is writable by other users"
    return None


def _make_private(path: str, uid: int) -> str | None:
    """Make ``path`` (and missing folders above it) with mode 0700 and check it; the
    reason it cannot be used, or None."""
    problem = _ancestors_problem(path, uid)
    if problem:
        return problem
    missing = []
    folder = os.path.abspath(path)
    while not os.path.lexists(folder):
        missing.append(folder)
        folder = os.path.dirname(folder)
    try:
        for folder in reversed(missing):
            try:
                os.mkdir(folder, 0o700)
            except FileExistsError:
                pass  # made meanwhile: checked below like any other
    except OSError as exc:
        return f"cannot create {folder}: {exc.strerror}"
    return _private_dir_problem(path, uid)


def _writable(path: str) -> str | None:
    probe = os.path.join(path, f".write-test-{os.getpid()}")
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        os.remove(probe)
    except OSError as exc:
        return f"cannot write in {path}: {exc.strerror}"
    return None


def pick_cache_dir(
    environ: Mapping[str, str],
    *,
    home: str | os.PathLike[str],
    tmpdir: str | os.PathLike[str],
    key: str,
    uid: int,
) -> tuple[str | None, list[str]]:
    """The private folder for numba's cache, or None, and why each candidate was refused.

    The candidates, in order: ``$NUMBA_CACHE_DIR/<key>``, else
    ``$XDG_CACHE_HOME/deltarobot/numba/<key>`` (an empty ``XDG_CACHE_HOME`` is unset)
    or ``<home>/.cache/deltarobot/numba/<key>``; then
    ``<tmpdir>/deltarobot-numba-<uid>/<key>``. The first that is (or can be made) a
    private, writable folder of ``uid`` (see :func:`_private_dir_problem`), and its
    parent too, wins.
    """
    explicit = environ.get("NUMBA_CACHE_DIR")
    xdg = environ.get("XDG_CACHE_HOME", "")
    if not os.path.isabs(xdg):  # unset, empty or relative (the XDG spec ignores those)
        xdg = os.path.join(home, ".cache")
    roots = [explicit or os.path.join(xdg, "deltarobot", "numba")]
    roots.append(os.path.join(tmpdir, f"deltarobot-numba-{uid}"))
    refused: list[str] = []
    for root in roots:
        path = os.path.join(root, key)
        problem = (
            (None if os.path.isabs(root) else f"{root} is not an absolute path")
            or _make_private(root, uid)
            or _make_private(path, uid)
            or _private_dir_problem(root, uid)  # the root again: not swapped meanwhile
            or _writable(path)
        )
        if problem is None:
            return path, refused
        refused.append(problem)
    return None, refused


def _choose() -> str | None:
    if not hasattr(os, "getuid"):  # Windows: no POSIX owners or modes to check
        root = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
            os.environ.get("LOCALAPPDATA") or os.path.join(Path.home(), ".cache"),
            "deltarobot",
            "numba",
        )
        return os.path.join(root, _cache_key())
    path, refused = pick_cache_dir(
        os.environ,
        home=Path.home(),
        tmpdir=tempfile.gettempdir(),
        key=_cache_key(),
        uid=os.getuid(),
    )
    if path is None:
        print(
            "deltarobot: note: compiled kernels are not cached on disk (no private cache "
            f"folder: {'; '.join(refused)})",
            file=sys.stderr,
        )
    elif refused and os.environ.get("NUMBA_CACHE_DIR"):
        print(f"deltarobot: note: NUMBA_CACHE_DIR not used ({refused[0]})", file=sys.stderr)
    return path


#: the folder of the on-disk kernel cache, None when there is none (no private folder)
CACHE_DIR = _choose()
if CACHE_DIR is not None:
    numba.config.CACHE_DIR = CACHE_DIR
_CACHE = CACHE_DIR is not None

njit = numba.njit(cache=_CACHE, nogil=True, fastmath=False, error_model="numpy")
#: for kernels that never allocate: without numba's runtime (NRT) their array arguments
#: are not reference counted at each call, which measured 6-7 ns per array per call,
#: about 0.8 µs of a 1.5 µs RK4 stage before this. ``_nrt`` is numba's own flag for
#: this mode; a kernel compiled with it fails to compile if it allocates.
njit_kernel = numba.njit(cache=_CACHE, nogil=True, fastmath=False, error_model="numpy", _nrt=False)
prange = numba.prange
njit_parallel = numba.njit(
    cache=_CACHE, nogil=True, fastmath=False, parallel=True, error_model="numpy"
)
