"""Hostile scenarios: every key of a scenario given a bad value (``run --set``), and bad
scenario files (``run FILE`` and ``dr.load_scenario(FILE)``), replayed by
tests/test_hostile_inputs.py.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from hostile_harness import Case, api, cli

import deltarobot as dr

TC, TD, DR, DC = (
    "thesis-circle",
    "thesis-circle-digital",
    "thesis-circle-drive",
    "thesis-circle-drive-compensated",
)
OUT = ("--out", "{tmp}/out")

# (scenario, extra options, key, bad TOML values, words the error must name besides the key)
SET: list[tuple[str, tuple[str, ...], str, tuple[str, ...], tuple[str, ...]]] = [
    (TC, (), "simulation.duration", ("nan", "inf", "-1", "0", '"10"', "true"), ()),
    (TC, (), "simulation.duration", ("1e6",), ("memory", "DELTAROBOT_MAX_MEMORY")),
    (TC, (), "simulation.dt", ("nan", "0", "-0.001", "[0.001]"), ()),
    (TC, (), "simulation.dt", ("1e-9",), ("memory",)),
    (TC, (), "simulation.torque_limit", ("nan", "-1", '"lots"'), ()),
    (TC, (), "simulation.initial_error", ("[1, 2]", "[nan, 0, 0]", '"x"', "[[0, 0, 0]]"), ()),
    (TC, (), "simulation.nosuch", ("1",), ()),
    (TD, (), "controller.period", ("0", "-1", "nan", "0.0015", "1e400"), ()),
    (TD, (), "sensor.delay", ("-1", "nan", "0.0005"), ()),
    (TD, (), "sensor.seed", ("4294967296", "1.5", "-1", "true", '"0"', str(2**64)), ()),
    (TD, (), "sensor.counts_per_rev", ("-1", "1.5", "nan", '"x"'), ()),
    (TD, (), "sensor.noise_q", ("-1", "nan"), ()),
    (TD, (), "sensor.noise_dq", ("inf",), ()),
    (TC, (), "controller.gains.beta", ("2.5", "1.0", "2.0"), ()),
    (TC, (), "controller.gains.alpha", ("1.5", "1.8"), ("beta",)),
    (TC, (), "controller.gains.k", ("nan", "-1", "{ a = 1 }"), ()),
    (TC, (), "controller.gains.eta", ('"x"',), ()),
    (TC, (), "controller.gains.lambda0", ("-1",), ()),
    (TC, (), "controller.gains.b_hat0", ("[1, 2]",), ()),
    (TC, (), "controller.gains.k1", ("inf",), ()),
    (TC, (), "controller.gains.nosuch", ("1",), ()),
    (TC, (), "controller.gains.switching.kind", ('"nosuch"',), ()),
    (TC, (), "controller.gains.switching.parameter", ("0",), ("kind",)),
    (TC, (), "controller.gains.switching", ('{ kind = "tanh", parameter = 0 }',), ("parameter",)),
    (TC, (), "controller.gains.switching", ('{ kind = "tanh", parameter = nan }',), ("nan",)),
    (TC, ("--controller", "csmc"), "controller.gains.lam", ("[1, 2]", "-1", "[1, 2, nan]"), ()),
    (TC, ("--controller", "csmc"), "controller.gains.k_pd", ("nan",), ()),
    (TC, ("--controller", "super-twisting"), "controller.gains.k1", ("1",), ("levant",)),
    (TC, ("--controller", "super-twisting"), "controller.gains.k2", ("10",), ("levant",)),
    (TC, ("--controller", "super-twisting"), "controller.gains.disturbance_rate", ("-1",), ()),
    (DC, (), "controller.gains.observer_bandwidth", ("0", "-1", "nan"), ()),
    (TC, ("--controller", "tv-nftsmc"), "controller.gains.tv_time", ("0", "-1"), ()),
    (TD, ("--controller", "tde-nftsmc"), "controller.gains.m_bar", ("-1", "[1, 2]"), ()),
    (TD, ("--controller", "tde-nftsmc"), "controller.gains.filter_hz", ("-1", "nan"), ()),
    (TC, ("--controller", "tde-nftsmc"), "controller.gains.k", ("400",), ("sampled",)),
    (DR, (), "drive.ratio", ("0", "-1", "nan"), ()),
    (DR, (), "drive.efficiency", ("1.5", "0"), ()),
    (DR, (), "drive.backlash", ("-1",), ()),
    (DR, (), "drive.encoder_counts", ("1.5", "-1"), ()),
    (DR, (), "drive.stiffness", ("0",), ()),
    (DR, (), "drive.voltage", ("nan",), ()),
    (DR, (), "drive.notch_frequency", ("600", "-1"), ()),
    (DC, (), "drive.notch_damping", ("-1",), ()),
    (DR, (), "drive.preset", ('"nosuch"', "3"), ()),
    (DR, (), "drive.nosuch", ("1",), ()),
    (TC, (), "drive.backlash", ("0.001",), ("ideal",)),
    (TC, (), "drive.preset", ('"maxon-re40-precision"',), ("sampled",)),
    (TC, (), "payload.duty", ("0.5",), ("mass", "period")),
    (TC, (), "payload", ("{ mass = -1, period = 1.0 }",), ("mass",)),
    (TC, (), "payload", ("{ mass = 0.5, period = 1.0, duty = 1.5 }",), ("duty",)),
    (TC, (), "payload", ("{ mass = 0.5, period = 0 }",), ("period",)),
    (TC, (), "mismatch.mass_scale", ("nan", "-1"), ()),
    (TC, (), "mismatch.payload", ("-1",), ()),
    (TC, (), "friction.viscous", ("-1",), ()),
    (TC, (), "friction.coulomb", ("nan",), ()),
    (TC, (), "friction.nosuch", ("1",), ()),
    (TC, (), "shaping.kind", ('"zz"',), ("frequency",)),
    (TC, (), "shaping", ('{ kind = "zz", frequency = 10.0 }',), ("kind", "zz")),
    (TC, (), "shaping.frequency", ("0", "nan"), ()),
    (TC, (), "shaping", ("{ frequency = 10.0, damping = 1 }",), ("damping",)),
    (TC, (), "shaping", ("{ frequency = 10.0, damping = -0.1 }",), ("damping",)),
    (TC, (), "plant.model", ('"nosuch"',), ()),
    (TC, (), "plant", ('"rigid"',), ()),
    (TC, (), "trajectory.name", ('"nosuch"',), ()),
    (TC, (), "trajectory.radius", ("-1",), ()),
    (TC, (), "trajectory.radius", ("5",), ("workspace",)),
    (TC, (), "trajectory.frequency", ("nan",), ()),
    (TC, (), "trajectory.center", ("[0, 0]",), ()),
    (TC, (), "trajectory.center", ("[0, 0, 0.5]",), ("joint range",)),
    (TC, (), "robot.preset", ('"nosuch"',), ()),
    (TC, (), "robot.rf", ("0",), ()),
    (TC, (), "robot.m_platform", ("-1",), ()),
    (TC, (), "robot.nosuch", ("1",), ()),
    (TC, (), "robot.theta_min", ("2",), ()),
    (TC, (), "disturbance.thesis_scale", ("nan",), ()),
    (TC, (), "disturbance.phase_offset", ("[[0, 0]]",), ()),
    (TC, (), "controller.name", ('"nosuch"', "5"), ()),
    (TC, (), "controller.mode", ('"nosuch"',), ()),
    (TC, (), "controller.model", ('"nosuch"',), ()),
    (TD, (), "controller.delay_compensation", ('"x"',), ()),
    (DR, (), "controller.gear_compensation", ('"yes"',), ()),
    (DC, (), "controller.gear_side_torque", ("0", "-1", "nan", "inf", '"wide"'), ()),
    (DR, (), "controller.gear_side_torque", ("3",), ("gear_compensation",)),
    (TC, (), "name", ("{ a = 1 }", "5"), ()),
    (TC, (), "description", ("[1]",), ()),
]


def _set_cases() -> list[Case]:
    cases = []
    for scenario, extra, key, values, words in SET:
        duration = () if key == "simulation.duration" else ("--duration", "2.5")
        for value in values:
            argv = ("run", scenario, *duration, *OUT, *extra, "--set", f"{key}={value}")
            named = words or (key.rsplit(".", 1)[-1],)
            cases.append(cli(f"--set {key}={value} ({scenario})", argv, *named))
    return cases


def _writer(data: bytes | str) -> Callable[[Path], None]:
    def setup(tmp: Path) -> None:
        raw = data.encode() if isinstance(data, str) else data
        (tmp / "s.toml").write_bytes(raw)

    return setup


def _fifo(tmp: Path) -> None:
    os.mkfifo(tmp / "s.toml")


def _folder(tmp: Path) -> None:
    (tmp / "s.toml").mkdir()


NESTED = "x = " + "[" * 100 + "]" * 100 + "\n"
# (label, contents (None: made by a setup), words the error must name, setup)
FILES: list[tuple[str, bytes | str | None, tuple[str, ...]]] = [
    ("malformed TOML", 'name = "x\n[simulation\n', ("toml",)),
    ("duplicate key", "[simulation]\ndt = 0.001\ndt = 0.002\n", ("line 3",)),
    ("non-UTF-8", b'name = "caf\xe9"\n', ("utf-8",)),
    ("a NUL byte", b'name = "a\x00b"\n', ("s.toml",)),
    ("2 MiB", "# " + "x" * (2 * 2**20) + "\n", ("1048576",)),
    ("nested 100 deep", NESTED, ("nest",)),
    ("unknown table", "[nosuch]\na = 1\n", ("nosuch",)),
    ("unknown top-level key", "nosuch = 1\n", ("nosuch",)),
    ("a table as simulation", "simulation = 5\n", ("s.toml", "[simulation] must be a table")),
    ("an array of tables", "[[simulation]]\ndt = 0.001\n", ("s.toml", "[simulation] must be")),
    ("a bare value", "3\n", ("s.toml",)),
]


def _file_cases() -> list[Case]:
    cases = []
    for label, data, words in FILES:
        setup = _writer(data)  # type: ignore[arg-type]
        argv = ("run", "{tmp}/s.toml", "--duration", "2.5", *OUT)
        cases.append(cli(f"scenario file: {label}", argv, *words, setup=setup))
        load = lambda tmp: dr.load_scenario(tmp / "s.toml")  # noqa: E731
        cases.append(api(f"load_scenario: {label}", load, *words, setup=setup))
    run_file = ("run", "{tmp}/s.toml", "--duration", "2.5", *OUT)
    cases += [
        cli("scenario file: a FIFO", run_file, "regular file", setup=_fifo),
        cli("scenario file: a folder", run_file, "s.toml", setup=_folder),
        cli("scenario file: missing", run_file, "s.toml"),
        cli(
            "scenario file: /dev/zero", ("run", "/dev/zero", "--duration", "2.5", *OUT), "/dev/zero"
        ),
        cli("scenario: unknown name", ("run", "nosuch", "--duration", "2.5", *OUT), "nosuch"),
        api("load_scenario: /dev/zero", lambda tmp: dr.load_scenario("/dev/zero"), "/dev/zero"),
        api(
            "load_scenario: a FIFO",
            lambda tmp: dr.load_scenario(tmp / "s.toml"),
            "regular file",
            setup=_fifo,
        ),
        api(
            "load_scenario: a folder",
            lambda tmp: dr.load_scenario(tmp / "s.toml"),
            "s.toml",
            setup=_folder,
        ),
        api("load_scenario: unknown name", lambda tmp: dr.load_scenario("nosuch"), "nosuch"),
        api("load_scenario: None", lambda tmp: dr.load_scenario(None), "None"),  # type: ignore[arg-type]
        api("load_scenario: a number", lambda tmp: dr.load_scenario(5), "5"),  # type: ignore[arg-type]
    ]
    return cases


CASES: list[Case] = [*_set_cases(), *_file_cases()]
