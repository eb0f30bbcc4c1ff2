"""The numba kernel cache is a private folder of the user, or there is none (issue 10).

numba unpickles its cache index files, so a folder others can write into, a symbolic
link or a folder owned by someone else would let them run code as this user.
:func:`deltarobot._jit.pick_cache_dir` is called here with the environment, the home
and the temporary folder under ``tmp_path``; another user's folder is simulated by
asking for a different uid than the owner's.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from deltarobot._jit import pick_cache_dir

pytestmark = pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX owners and modes")

KEY = "0.0-test"
UID = os.getuid() if hasattr(os, "getuid") else 0


def _pick(tmp_path: Path, environ: dict[str, str] | None = None, uid: int = UID):
    home = tmp_path / "home"
    tmp = tmp_path / "tmp"
    home.mkdir(mode=0o700, exist_ok=True)
    tmp.mkdir(exist_ok=True)
    tmp.chmod(0o1777)  # as /tmp: shared, sticky
    return pick_cache_dir(environ or {}, home=home, tmpdir=tmp, key=KEY, uid=uid)


def _mode(path: str | Path) -> int:
    return stat.S_IMODE(os.lstat(path).st_mode)


def test_the_home_cache_is_made_private(tmp_path):
    path, refused = _pick(tmp_path)
    assert path == str(tmp_path / "home" / ".cache" / "deltarobot" / "numba" / KEY)
    assert refused == []
    for folder in (path, os.path.dirname(path)):
        assert _mode(folder) == 0o700
        assert os.lstat(folder).st_uid == UID
    assert os.listdir(path) == []  # the write probe is gone


def test_an_empty_or_relative_xdg_cache_home_counts_as_unset(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for value in ("", ".", "cache"):
        path, _ = _pick(tmp_path, {"XDG_CACHE_HOME": value})
        assert path == str(tmp_path / "home" / ".cache" / "deltarobot" / "numba" / KEY)
    assert not (tmp_path / "deltarobot").exists()
    assert not (tmp_path / "cache").exists()


def test_xdg_cache_home_is_used_when_absolute(tmp_path):
    xdg = tmp_path / "xdg"
    path, _ = _pick(tmp_path, {"XDG_CACHE_HOME": str(xdg)})
    assert path == str(xdg / "deltarobot" / "numba" / KEY)


def test_an_earlier_0755_cache_of_this_user_is_tightened(tmp_path):
    root = tmp_path / "home" / ".cache" / "deltarobot" / "numba"
    (root / KEY).mkdir(parents=True)
    root.chmod(0o755)
    (root / KEY).chmod(0o755)
    path, refused = _pick(tmp_path)
    assert path == str(root / KEY) and refused == []
    assert _mode(root) == 0o700 and _mode(root / KEY) == 0o700


@pytest.mark.parametrize("where", ["root", "key"])
def test_a_folder_others_can_write_into_is_refused(tmp_path, where):
    root = tmp_path / "home" / ".cache" / "deltarobot" / "numba"
    (root / KEY).mkdir(parents=True, mode=0o700)
    (root if where == "root" else root / KEY).chmod(0o777)
    path, refused = _pick(tmp_path)
    # the private folder in the temporary directory instead
    assert path == str(tmp_path / "tmp" / f"deltarobot-numba-{UID}" / KEY)
    assert _mode(os.path.dirname(path)) == 0o700 and _mode(path) == 0o700
    assert len(refused) == 1 and "0777" in refused[0]
    assert _mode(root if where == "root" else root / KEY) == 0o777  # left as it was


def test_a_symbolic_link_is_refused(tmp_path):
    target = tmp_path / "elsewhere"
    target.mkdir(mode=0o700)
    parent = tmp_path / "home" / ".cache" / "deltarobot"
    parent.mkdir(parents=True)
    (parent / "numba").symlink_to(target)
    path, refused = _pick(tmp_path)
    assert path == str(tmp_path / "tmp" / f"deltarobot-numba-{UID}" / KEY)
    assert "symbolic link" in refused[0]
    assert list(target.iterdir()) == []


def test_a_symbolic_link_planted_in_the_temporary_folder_is_refused(tmp_path):
    planted = tmp_path / "planted"
    planted.mkdir(mode=0o700)
    (tmp_path / "home").mkdir(mode=0o700)
    (tmp_path / "home" / ".cache").write_text("not a folder")
    (tmp_path / "tmp").mkdir()
    (tmp_path / "tmp" / f"deltarobot-numba-{UID}").symlink_to(planted)
    path, refused = _pick(tmp_path)
    assert path is None
    assert len(refused) == 2 and "symbolic link" in refused[1]


def test_a_folder_of_another_user_is_refused(tmp_path):
    """Owned by ``UID``, asked for as another uid: that user's folder to this one."""
    (tmp_path / "tmp").mkdir()
    other = UID + 1
    planted = tmp_path / "tmp" / f"deltarobot-numba-{other}"
    planted.mkdir(mode=0o700)
    (tmp_path / "home").mkdir(mode=0o700)
    (tmp_path / "home" / ".cache").mkdir(mode=0o700)
    path, refused = _pick(tmp_path, uid=other)
    assert path is None
    assert all(f"not {other}" in r or "owned by uid" in r for r in refused), refused


def test_a_cache_below_a_folder_others_can_write_into_is_refused(tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)  # not sticky: anyone may rename what is in it
    path, refused = _pick(tmp_path, {"NUMBA_CACHE_DIR": str(shared / "mine")})
    assert path == str(tmp_path / "tmp" / f"deltarobot-numba-{UID}" / KEY)
    assert "writable by other users" in refused[0]
    assert not (shared / "mine").exists()


def test_a_relative_numba_cache_dir_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path, refused = _pick(tmp_path, {"NUMBA_CACHE_DIR": "cache"})
    assert path == str(tmp_path / "tmp" / f"deltarobot-numba-{UID}" / KEY)
    assert "not an absolute path" in refused[0]


def test_numba_cache_dir_is_used_when_private(tmp_path):
    path, refused = _pick(tmp_path, {"NUMBA_CACHE_DIR": str(tmp_path / "mine")})
    assert path == str(tmp_path / "mine" / KEY) and refused == []


def test_with_no_private_folder_the_kernels_are_not_cached(tmp_path):
    """The import notes it in one line and the kernels compile without a disk cache."""
    xdg = tmp_path / "xdg"
    (xdg / "deltarobot" / "numba").mkdir(parents=True)
    (xdg / "deltarobot" / "numba").chmod(0o777)
    tmp = tmp_path / "tmp"
    (tmp / f"deltarobot-numba-{UID}").mkdir(parents=True)
    (tmp / f"deltarobot-numba-{UID}").chmod(0o777)
    env = {**os.environ, "XDG_CACHE_HOME": str(xdg), "TMPDIR": str(tmp)}
    env.pop("NUMBA_CACHE_DIR", None)
    code = (
        "import deltarobot._jit as j, deltarobot._kinematics_kernels as k\n"
        "print(j.CACHE_DIR, type(k.ik_batch._cache).__name__)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["None", "NullCache"]
    notes = out.stderr.strip().splitlines()
    assert len(notes) == 1 and notes[0].startswith("deltarobot: note: compiled kernels are not")
    assert list((xdg / "deltarobot" / "numba").iterdir()) == []
