"""Hostile inputs against the command line (replayed by tests/test_hostile_inputs.py).

Every case must end in exit status 2 and one line ``deltarobot CMD: error: ...`` that
names what was wrong. ``{tmp}`` is the case's own empty folder; output folders are always
under it, and the durations short, so a case that wrongly runs costs seconds, not minutes.
"""

from __future__ import annotations

import fcntl
import json
import os
from collections.abc import Callable
from pathlib import Path

from hostile_harness import Case, cli, works

from deltarobot.cli import main

OUT = ("--out", "{tmp}/out")
RUN = ("run", "--duration", "2.5", *OUT)
MC = ("montecarlo", "--n", "2", "--duration", "2.5", "--no-progress", "--no-figures", *OUT)
SWEEP = ("sweep", "--duration", "2.5", "--no-progress", "--no-figures", *OUT)
TUNE = ("tune", "--duration", "2.5", "--no-progress", "--no-figures", *OUT)
PARETO = ("pareto", "--duration", "2.5", "--no-progress", "--no-figures", *OUT)
LEARN = ("learn", "thesis-circle-drive-compensated", "--duration", "2.5", "--iterations", "1", *OUT)
NONFINITE = ("nan", "inf", "1e400")

# (label, argv before the option, option, bad values, argv after it)
NUMERIC: list[tuple[str, tuple[str, ...], str, tuple[str, ...], tuple[str, ...]]] = [
    ("run", RUN[:1] + OUT, "--duration", (*NONFINITE, "-1", "0", "1", "abc"), ()),
    ("compare", ("compare", *OUT), "--duration", ("nan", "1e400", "0"), ()),
    ("reproduce", ("reproduce", *OUT), "--duration", ("nan", "-5", "1.5"), ()),
    ("montecarlo", MC, "--n", ("0", "-1", "1.5", "abc"), ()),
    ("montecarlo", MC, "--seed", ("-1", "1.5", "abc", "0x10"), ()),
    ("montecarlo", MC, "--chunk", ("0", "-3"), ()),
    ("montecarlo", MC, "--n", (str(10**12),), ()),
    ("montecarlo", MC, "--worst", ("-1", "x"), ()),
    ("montecarlo", MC[:1] + OUT, "--duration", ("inf", "2"), ()),
    ("sweep", SWEEP, "--samples", ("0", "-2", str(10**11)), ("--grid", "k=100:200:2")),
    ("sweep", SWEEP, "--seed", ("nan",), ("--grid", "k=100:200:2")),
    ("tune", TUNE, "--budget", ("0", "-1", "ten"), ()),
    ("tune", TUNE, "--samples", ("0", str(10**11)), ()),
    ("pareto", PARETO, "--samples", ("0", str(10**11)), ()),
    ("workspace", ("workspace", *OUT), "--resolution", ("0", "-1", "1.5"), ()),
    ("workspace", ("workspace", *OUT), "--condition-max", ("nan", "0", "-1"), ()),
    ("workspace", ("workspace", *OUT), "--min-radius", ("-1", "inf"), ()),
    ("workspace", ("workspace", *OUT), "--height", ("nan", "-0.1"), ()),
    ("torques", ("torques", *OUT), "--samples", ("0", "-1", "1.0"), ()),
    ("validate-plant", ("validate-plant",), "--duration", ("nan", "0", "-1"), ()),
    ("validate-plant", ("validate-plant",), "--timestep", ("0", "inf"), ()),
    ("animate", ("animate", "{tmp}/run"), "--fps", ("0", "241", "nan", "1e9"), ()),
    ("animate", ("animate", "{tmp}/run"), "--dpi", ("2500", "10", "inf"), ()),
    ("animate", ("animate", "{tmp}/run"), "--speed", ("0", "1000", "-1"), ()),
    ("animate", ("animate", "{tmp}/run"), "--snapshot", ("nan", "1e400"), ()),
    ("cycle", ("cycle", *OUT), "--payload", ("-1", "nan"), ()),
    ("cycle", ("cycle", *OUT), "--height", ("0", "-0.1", "inf"), ()),
    ("cycle", ("cycle", *OUT), "--width", ("0", "nan"), ()),
    ("cycle", ("cycle", *OUT), "--heading", ("nan", "1e400"), ()),
    ("cycle", ("cycle", *OUT), "--blend", ("-1",), ()),
    ("cycle", ("cycle", *OUT), "--dwell", ("-1", "nan"), ()),
    ("cycle", ("cycle", *OUT), "--speed-limit", ("0", "-2"), ()),
    ("cycle", ("cycle", *OUT), "--grid", ("0", "-5", "1e3"), ()),
    ("cycle", ("cycle", *OUT), "--dt", ("0", "-1e-4", "nan"), ()),
    ("cycle", ("cycle", *OUT), "--torque-share", ("0", "1.5", "nan"), ()),
    ("cycle", ("cycle", *OUT), "--settle-dwell", ("-1",), ()),
    ("cycle", ("cycle", *OUT), "--cycles", ("0", "-1"), ()),
    ("learn", LEARN, "--iterations", ("0", "-1", "1.5", "abc"), ()),
    ("learn", LEARN, "--gain", ("0", "2.5", "-1", *NONFINITE), ()),
    ("learn", LEARN, "--cutoff", ("0", "-5", "nan", "inf"), ()),
    ("learn", LEARN, "--lead", ("-1", "2.5"), ()),
    ("learn", LEARN, "--start", ("-0.1", "nan"), ()),
]


def _numeric() -> list[Case]:
    cases = []
    for label, before, option, values, after in NUMERIC:
        for value in values:
            argv = (*before, f"{option}={value}", *after)
            cases.append(cli(f"{label} {option}={value}", argv, option))
    return cases


def _positional() -> list[Case]:
    return [
        cli("ik nan", ("ik", "nan", "0", "-0.76"), "nan"),
        cli("ik 1e400", ("ik", "0", "0", "1e400"), "1e400"),
        cli("ik word", ("ik", "0", "x", "-0.76"), "'x'"),
        cli("ik unreachable", ("ik", "0.1", "0.1", "-5"), "workspace", "-5"),
        cli("ik above the base", ("ik", "0", "0", "0.5"), "workspace", "0.5"),
        cli("ik two numbers", ("ik", "0", "0"), "z"),
        cli("fk nan", ("fk", "nan", "0", "0"), "nan"),
        cli("fk inf deg", ("fk", "inf", "0", "0", "--deg"), "inf"),
        cli("fk two numbers", ("fk", "0", "0"), "t3"),
        cli("fk word", ("fk", "0", "zero", "0"), "'zero'"),
        cli("cycle --center nan", ("cycle", *OUT, "--center", "nan", "0", "-0.8"), "--center"),
        cli("cycle --center out of reach", ("cycle", *OUT, "--center", "5", "5", "5"), "reach"),
        cli("cycle --payloads words", ("cycle", *OUT, "--maps", "--payloads", "a,b"), "--payloads"),
        cli("cycle --closed-loop unknown", ("cycle", *OUT, "--closed-loop", "nosuch"), "nosuch"),
        cli("workspace --resolution huge", ("workspace", *OUT, "--resolution", "100000"), "memory"),
        cli("torques --samples huge", ("torques", *OUT, "--samples", str(10**12)), "memory"),
        cli("cycle --grid huge", ("cycle", *OUT, "--grid", str(10**9)), "--grid"),
        cli("cycle --dt tiny", ("cycle", *OUT, "--dt", "1e-12"), "memory", "--dt"),
        cli("scenarios --show unknown", ("scenarios", "--show", "nosuch"), "nosuch"),
        cli("unknown controller", (*RUN, "--controller", "nosuch"), "--controller"),
        cli("unknown command", ("frobnicate",), "frobnicate"),
        cli("unknown option", (*RUN, "--frobnicate"), "--frobnicate"),
        cli(
            "compare --controllers unknown",
            ("compare", *OUT, "--controllers", "csmc,nosuch"),
            "nosuch",
        ),
        cli(
            "compare --controllers empty", ("compare", *OUT, "--controllers", ","), "--controllers"
        ),
        cli("compare --runs missing", ("compare", *OUT, "--runs", "{tmp}/a", "{tmp}/b"), "a"),
        cli("learn --cutoff above Nyquist", (*LEARN, "--cutoff", "500"), "cutoff", "500"),
        cli("learn --start after the end", (*LEARN, "--start", "2.5"), "start", "2.5"),
        cli("learn --signal unknown", (*LEARN, "--signal", "laser"), "--signal", "laser"),
    ]


def _syntax() -> list[Case]:
    pwned = ("PWNED",)
    inject = "__import__('os').system('touch {tmp}/PWNED')"
    return [
        cli("--set without =", (*RUN, "--set", "simulation.duration"), "simulation.duration"),
        cli("--set empty key", (*RUN, "--set", "=3"), "--set"),
        cli("--set empty value", (*RUN, "--set", "simulation.duration="), "simulation.duration"),
        cli("--set bare word", (*RUN, "--set", "simulation.duration=abc"), "simulation.duration"),
        cli("--set a..b", (*RUN, "--set", "simulation..duration=3"), "simulation..duration"),
        cli("--set unknown table", (*RUN, "--set", "nosuch.key=1"), "nosuch"),
        cli("--set unknown key", (*RUN, "--set", "simulation.nosuch=1"), "nosuch"),
        cli(
            "--set below a number",
            (*RUN, "--set", "simulation.duration.x=1"),
            "simulation.duration",
        ),
        cli("--set table to number", (*RUN, "--set", "simulation=1"), "simulation"),
        cli("--set dunder", (*RUN, "--set", "__class__=1"), "__class__"),
        cli(
            "--set injection",
            (*RUN, "--set", f"controller.gains.k={inject}"),
            "controller.gains.k",
            forbid=pwned,
        ),
        cli(
            "--set list for number",
            (*RUN, "--set", "simulation.duration=[1, 2]"),
            "simulation.duration",
        ),
        cli("--set table for string", (*RUN, "--set", "name={a = 1}"), "name"),
        cli("--vary without =", (*MC, "--vary", "mass_scale"), "mass_scale"),
        cli("--vary empty key", (*MC, "--vary", "=0.2"), "--vary"),
        cli("--vary unknown key", (*MC, "--vary", "nosuch=0.2"), "nosuch"),
        cli("--vary word", (*MC, "--vary", "mass_scale=abc"), "abc"),
        cli("--vary nan", (*MC, "--vary", "mass_scale=nan"), "nan"),
        cli("--vary negative spread", (*MC, "--vary", "mass_scale=-0.2"), "mass_scale"),
        cli("--vary reversed range", (*MC, "--vary", "payload=0.5:0"), "payload"),
        cli("--vary three parts", (*MC, "--vary", "payload=0:0.5:1"), "payload"),
        cli("--vary twice", (*MC, "--vary", "payload=0.1", "--vary", "payload=0.2"), "payload"),
        cli(
            "--vary injection", (*MC, "--vary", f"mass_scale={inject}"), "mass_scale", forbid=pwned
        ),
        cli("--vary ; chain", (*MC, "--vary", "mass_scale=0.2;payload=1"), "mass_scale"),
        cli("--grid without =", (*SWEEP, "--grid", "k"), "k"),
        cli("--grid two parts", (*SWEEP, "--grid", "k=1:2"), "k=1:2"),
        cli("--grid zero points", (*SWEEP, "--grid", "k=1:2:0"), "k"),
        cli("--grid words", (*SWEEP, "--grid", "k=a:b:3"), "k"),
        cli("--grid unknown scale", (*SWEEP, "--grid", "k=1:2:3:cube"), "cube"),
        cli("--grid log of negative", (*SWEEP, "--grid", "k=-1:10:3:log"), "k"),
        cli("--grid unknown gain", (*SWEEP, "--grid", "nosuch=1:2:3"), "nosuch"),
        cli("--grid nan", (*SWEEP, "--grid", "k=nan:2:3"), "k"),
        cli(
            "--grid huge", (*SWEEP, "--grid", "k=1:2:100000", "--grid", "eta=1:2:100000"), "memory"
        ),
        cli("--grid injection", (*SWEEP, "--grid", f"k={inject}"), "k", forbid=pwned),
        cli("--grid none", SWEEP, "--grid"),
        cli("--weights word", (*TUNE, "--weights", "rms=abc"), "abc"),
        cli("--weights unknown", (*TUNE, "--weights", "nosuch=1"), "nosuch"),
        cli("--weights negative", (*TUNE, "--weights", "rms=-1"), "rms"),
        cli("--bounds reversed", (*TUNE, "--bounds", "k=200:100"), "k"),
        cli("--bounds unknown gain", (*TUNE, "--bounds", "nosuch=1:2"), "nosuch"),
        cli("--bounds words", (*TUNE, "--bounds", "k=a:b"), "k"),
        cli("--gains unknown", (*TUNE, "--gains", "nosuch"), "nosuch"),
        cli("--rank-by unknown", (*MC, "--rank-by", "nosuch"), "nosuch"),
        cli("pareto --grid unknown family", (*PARETO, "--grid", "nosuch.k=1:2:2"), "nosuch"),
        cli("pareto --controllers unknown", (*PARETO, "--controllers", "nosuch"), "nosuch"),
    ]


def _regular_file(tmp: Path) -> None:
    (tmp / "file").write_text("not a folder\n")


def _old_run(tmp: Path) -> None:
    (tmp / "out").mkdir()
    (tmp / "out" / "metrics.json").write_text("{}\n")


def _study(files: dict[str, bytes]) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        (tmp / "out").mkdir()
        for name, data in files.items():
            (tmp / "out" / name).write_bytes(data)

    return setup


def _folders() -> list[Case]:
    f = "{tmp}/file"
    other = json.dumps({"kind": "sweep", "seed": 1}).encode()
    return [
        cli(
            "run --out a regular file",
            ("run", "--duration", "2.5", "--out", f),
            "file",
            setup=_regular_file,
        ),
        cli(
            "run --out below a file",
            ("run", "--duration", "2.5", "--out", f + "/x"),
            "file",
            setup=_regular_file,
            forbid=("file.part",),
        ),
        cli("run into a run folder", RUN, "--overwrite", setup=_old_run),
        cli(
            "compare into a run folder",
            ("compare", "--duration", "2.5", *OUT),
            "--overwrite",
            setup=_old_run,
        ),
        cli(
            "compare --out below a file",
            ("compare", "--duration", "2.5", "--out", f + "/x"),
            "file",
            setup=_regular_file,
        ),
        cli(
            "reproduce --out a file",
            ("reproduce", "--duration", "2.5", "--out", f),
            "file",
            setup=_regular_file,
        ),
        cli("montecarlo --out a file", (*MC[:-2], "--out", f), "file", setup=_regular_file),
        cli(
            "montecarlo --out below a file",
            (*MC[:-2], "--out", f + "/x"),
            "file",
            setup=_regular_file,
        ),
        cli(
            "sweep --out below a file",
            (*SWEEP[:-2], "--out", f + "/x", "--grid", "k=100:200:2"),
            "file",
            setup=_regular_file,
        ),
        cli("workspace --out a file", ("workspace", "--out", f), "file", setup=_regular_file),
        cli(
            "torques --out below a file",
            ("torques", "--out", f + "/x"),
            "file",
            setup=_regular_file,
        ),
        cli("cycle --out a file", ("cycle", "--out", f), "file", setup=_regular_file),
        cli("animate a missing run", ("animate", "{tmp}/nosuch"), "nosuch"),
        cli("animate a file", ("animate", f), "is a file", setup=_regular_file),
        cli("animate an empty folder", ("animate", "{tmp}"), "timeseries.csv"),
        cli(
            "animate a damaged run",
            ("animate", "{tmp}/out"),
            "timeseries.csv",
            setup=_study({"timeseries.csv": b"t,q1\n0,x\n", "robot.json": b"{}"}),
        ),
        cli(
            "--resume damaged study.json",
            (*MC, "--resume"),
            "study.json",
            setup=_study({"study.json": b"{not json"}),
        ),
        cli(
            "--resume another study",
            (*MC, "--resume"),
            "study.json",
            setup=_study({"study.json": other}),
        ),
        cli(
            "montecarlo into a study",
            MC,
            "--resume",
            setup=_study({"study.json": other, "results.csv": b"index,status\n0,ok\n"}),
        ),
        cli(
            "--resume binary study.json",
            (*MC, "--resume"),
            "study.json",
            setup=_study({"study.json": b"\xff\xfe{"}),
        ),
    ]


def _escaped(tmp: Path) -> str | None:
    """What a scenario name with `..` and `/` left outside `runs/`, if anything."""
    outside = [p.name for p in tmp.parent.iterdir() if "ESCAPED" in p.name]
    inside = [p.name for p in (tmp / "runs").iterdir()] if (tmp / "runs").is_dir() else []
    if outside or len(inside) != 1 or "x-ESCAPED" not in inside[0]:
        return f"outside runs/: {outside}, inside: {inside}"
    return None


def _finished_study(damage: bytes) -> Callable[[Path], None]:
    """A finished two-run study in {tmp}/out, then its last row again with the index
    ``damage``."""

    def setup(tmp: Path) -> None:
        assert main([*MC[:-1], str(tmp / "out")]) == 0
        results = tmp / "out" / "results.csv"
        last = results.read_bytes().splitlines()[-1]
        with open(results, "ab") as f:  # the last row again, its index damaged
            f.write(damage + last[last.index(b",") :] + b"\n")

    return setup


def _resumed(tmp: Path) -> str | None:
    rows = (tmp / "out" / "results.csv").read_text().splitlines()[1:]
    if len(rows) != 2 or sorted(r.split(",")[0] for r in rows) != ["0", "1"]:
        return f"results.csv has {len(rows)} rows after --resume: {[r[:20] for r in rows]}"
    if not (tmp / "out" / "results.rejected.csv").exists():
        return "the damaged row was not moved to results.rejected.csv"
    return None


def _locked(tmp: Path) -> Callable[[], None]:
    """{tmp}/out/study.lock held by this process through its own descriptor, as another
    process would hold it (a flock belongs to the open file, not to the process)."""
    (tmp / "out").mkdir()
    fd = os.open(tmp / "out" / "study.lock", os.O_RDWR | os.O_CREAT)
    os.write(fd, b"4242\n")
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    return lambda: os.close(fd)


def _faults() -> list[Case]:
    escape = ("run", "--duration", "2.5", "--set", 'name="x/../../../ESCAPED"')
    return [
        works("scenario name escaping runs/", escape, _escaped),
        works(
            "--resume, a non-numeric index",
            (*MC, "--resume"),
            _resumed,
            setup=_finished_study(b"x"),
        ),
        cli("montecarlo on a locked study", MC, "process 4242", setup=_locked),
        cli("--resume on a locked study", (*MC, "--resume"), "process 4242", setup=_locked),
        cli("sweep on a locked study", (*SWEEP, "--grid", "k=100:200:2"), "4242", setup=_locked),
        cli("--set a lone surrogate", (*RUN, "--set", "name=\udcff"), "name"),
        cli("reproduce --set unknown", ("reproduce", *OUT, "--set", "nosuch=1"), "nosuch"),
        cli(
            "compare --runs a file",
            ("compare", *OUT, "--runs", "{tmp}/file"),
            "is a file",
            setup=_regular_file,
        ),
        cli(
            "compare --runs a damaged run",
            ("compare", *OUT, "--runs", "{tmp}/out"),
            "timeseries.csv",
            setup=_study({"metrics.json": b"{"}),
        ),
    ]


CASES: list[Case] = [*_numeric(), *_positional(), *_syntax(), *_folders(), *_faults()]
