"""Hostile inputs against the Python API (replayed by tests/test_hostile_inputs.py).

Each call must raise one of the package's errors (or a ``ValueError`` / ``TypeError``)
whose message names the bad argument or value; none may run a long simulation.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from pathlib import Path
from typing import Any

import numpy as np
from hostile_harness import Case, api

import deltarobot as dr
from deltarobot import control, shaping, studies, trajectories
from deltarobot.budget import BUDGET_VARIABLE
from deltarobot.workspace import analyse_workspace

NAN, INF = float("nan"), float("inf")


@functools.cache
def robot() -> dr.DeltaRobot:
    return dr.presets.thesis()


@functools.cache
def scenario() -> Any:
    return dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)


def _ik(p: Any) -> Any:
    return lambda tmp: dr.inverse_kinematics(robot(), p)


def _fk(theta: Any) -> Any:
    return lambda tmp: dr.forward_kinematics(robot(), theta)


def _jac(theta: Any) -> Any:
    return lambda tmp: dr.jacobian(robot(), theta)


def _replace(**changes: Any) -> Any:
    return lambda tmp: dr.simulate(dataclasses.replace(scenario(), **changes))


def _mutated(**changes: Any) -> Any:
    def call(tmp: Path) -> Any:
        s = dataclasses.replace(scenario())
        for k, v in changes.items():
            object.__setattr__(s, k, v)
        return dr.simulate(s)

    return call


def _with(name: Any, **gains: Any) -> Any:
    return lambda tmp: scenario().with_controller(name, **gains)


def _gains(cls: Any, **kw: Any) -> Any:
    return lambda tmp: cls(**kw)


def _drive(**changes: Any) -> Any:
    return lambda tmp: dr.drive_preset("maxon-re40-precision").replace(**changes)


def _mc(**kw: Any) -> Any:
    args = {"n": 2, "out": None, "progress": False, "figures": False, **kw}

    def call(tmp: Path) -> Any:
        out = tmp / "mc" if args["out"] is None else args["out"]
        return studies.run_montecarlo(scenario(), **{**args, "out": out})

    return call


class FiveTorques:
    """A Python controller whose output has the wrong length."""

    n_states = 0

    def initial_state(self) -> np.ndarray:
        return np.zeros(0)

    def output(self, *inputs: Any) -> np.ndarray:
        return np.zeros(5)

    def state_derivative(self, *inputs: Any) -> np.ndarray:
        return np.zeros(0)


def _budget(text: str) -> Any:
    def call(tmp: Path) -> Any:
        before = os.environ.get(BUDGET_VARIABLE)
        os.environ[BUDGET_VARIABLE] = text
        try:
            return dr.simulate(scenario())
        finally:
            if before is None:
                del os.environ[BUDGET_VARIABLE]
            else:
                os.environ[BUDGET_VARIABLE] = before

    return call


def _sensor(**changes: Any) -> Any:
    return lambda tmp: dataclasses.replace(scenario().sensor, **changes)


def _broken_run(tmp: Path, files: dict[str, str]) -> Path:
    (tmp / "run").mkdir()
    for name, text in files.items():
        (tmp / "run" / name).write_text(text)
    return tmp / "run"


def _kinematics() -> list[Case]:
    return [
        api("ik NaN", _ik([NAN, 0.0, -0.76]), "nan"),
        api("ik inf", _ik([0.0, INF, -0.76]), "inf"),
        api("ik complex", _ik([0.1 + 1j, 0.0, -0.76]), "complex"),
        api("ik strings", _ik(["a", "b", "c"]), "p"),
        api("ik None", _ik(None), "p"),
        api("ik shape (2,)", _ik([0.1, 0.2]), "3"),
        api("ik shape (2, 4)", _ik(np.zeros((2, 4))), "3"),
        api("ik empty", _ik([]), "3"),
        api("ik unreachable", _ik([0.0, 0.0, -5.0]), "workspace"),
        api("ik above the base", _ik([0.0, 0.0, 0.2]), "workspace"),
        api("ik one of many unreachable", _ik([[0, 0, -0.76], [0, 0, -9.0]]), "workspace", "1"),
        api("ik a dict", _ik({"x": 1}), "p"),
        api("fk NaN", _fk([NAN, 0.0, 0.0]), "nan"),
        api("fk complex", _fk([1j, 0.0, 0.0]), "complex"),
        api("fk shape (4,)", _fk([0.0, 0.0, 0.0, 0.0]), "3"),
        api("fk strings", _fk("abc"), "theta"),
        api("fk inf", _fk([INF, 0.0, 0.0]), "inf"),
        api("jacobian NaN", _jac([NAN, 0.0, 0.0]), "nan"),
        api("jacobian shape (2,)", _jac([0.1, 0.2]), "3"),
        api("jacobian complex", _jac(np.array([0.1j, 0.0, 0.0])), "complex"),
        api("jacobian a robot of None", lambda tmp: dr.jacobian(None, [0.0, 0.0, 0.0]), "robot"),
        api("DeltaRobot rf = 0", lambda tmp: robot().replace(rf=0.0), "rf"),
        api("DeltaRobot f = NaN", lambda tmp: robot().replace(f=NAN), "f"),
        api(
            "DeltaRobot m_platform = -1", lambda tmp: robot().replace(m_platform=-1.0), "m_platform"
        ),
        api(
            "DeltaRobot theta_min > theta_max", lambda tmp: robot().replace(theta_min=2.0), "theta"
        ),
        api("presets.get unknown", lambda tmp: dr.presets.get("nosuch"), "nosuch"),
        api(
            "workspace resolution 0",
            lambda tmp: analyse_workspace(robot(), resolution=0),
            "resolution",
        ),
        api(
            "workspace resolution 1e9",
            lambda tmp: analyse_workspace(robot(), resolution=10**9),
            "memory",
        ),
    ]


def _simulate() -> list[Case]:
    return [
        api("simulate None", lambda tmp: dr.simulate(None), "scenario"),
        api("simulate a name", lambda tmp: dr.simulate("thesis-circle"), "scenario"),
        api("simulate a dict", lambda tmp: dr.simulate({"name": "x"}), "scenario"),
        api("simulate duration -1 (replace)", _replace(duration=-1.0), "duration"),
        api("simulate duration NaN (replace)", _replace(duration=NAN), "duration"),
        api("simulate dt 0 (replace)", _replace(dt=0.0), "dt"),
        api("simulate duration 1e6 (replace)", _replace(duration=1e6), "memory"),
        api("simulate plant unknown", _replace(plant="nosuch"), "plant", "nosuch"),
        api("simulate robot None", _replace(robot=None), "robot"),
        api("simulate mutated duration -1", _mutated(duration=-1.0), "duration"),
        api("simulate mutated dt NaN", _mutated(dt=NAN), "dt"),
        api("simulate mutated controller None", _mutated(controller=None), "controller"),
        api("simulate five torques", _replace(controller=FiveTorques(), duration=2.5), "3 finite"),
        api("simulate budget a word", _budget("lots"), BUDGET_VARIABLE, "lots"),
        api("simulate budget negative", _budget("-1G"), BUDGET_VARIABLE, "-1G"),
        api(
            "simulate initial_error complex",
            _replace(initial_error=(1j, 0.0, 0.0)),
            "initial_error",
        ),
        api("Sensor seed 2**32", _sensor(seed=2**32), "sensor.seed", "4294967296"),
        api("Sensor seed 1.5", _sensor(seed=1.5), "sensor.seed"),
        api("Sensor seed numpy float", _sensor(seed=np.float64(3.0)), "sensor.seed"),
        api("Circle radius complex", lambda tmp: trajectories.get("circle", radius=0.1j), "radius"),
        api(
            "Circle center (2,)",
            lambda tmp: trajectories.get("circle", center=[0.0, 0.0]),
            "center",
        ),
        api("trajectory unknown", lambda tmp: trajectories.get("nosuch"), "nosuch"),
        api("simulate initial_error of 2", _replace(initial_error=(0.1, 0.2)), "initial_error"),
        api("with_controller unknown", _with("nosuch"), "nosuch"),
        api("with_controller a number", _with(5), "5"),
        api("with_controller unknown gain", _with("csmc", nosuch=1.0), "nosuch"),
        api("with_controller lam -1", _with("csmc", lam=-1.0), "lam"),
        api("with_controller beta 2.5", _with("anftsmc", beta=2.5), "beta"),
        api("with_controller alpha <= beta", _with("anftsmc", alpha=1.5, beta=1.8), "alpha"),
        api("with_controller Levant", _with("super-twisting", k1=1.0, k2=1.0), "levant"),
        api(
            "with_controller observer 0",
            _with("dob-csmc", observer_bandwidth=0.0),
            "observer_bandwidth",
        ),
        api("with_controller tv_time NaN", _with("tv-nftsmc", tv_time=NAN), "tv_time"),
        api("with_controller m_bar -1", _with("tde-nftsmc", m_bar=-1.0), "m_bar"),
        api("with_controller k a string", _with("anftsmc", k="400"), "k"),
    ]


def _gain_classes() -> list[Case]:
    return [
        api("CSMCGains lam (2,)", _gains(control.CSMCGains, lam=[1.0, 2.0]), "lam"),
        api("CSMCGains lam a string", _gains(control.CSMCGains, lam="abc"), "lam"),
        api("CSMCGains k_s NaN", _gains(control.CSMCGains, k_s=NAN), "k_s"),
        api("ANFTSMCGains beta 1", _gains(control.ANFTSMCGains, beta=1.0), "beta"),
        api("ANFTSMCGains beta 2", _gains(control.ANFTSMCGains, beta=2.0, alpha=2.5), "beta"),
        api("ANFTSMCGains alpha = beta", _gains(control.ANFTSMCGains, alpha=1.8), "alpha"),
        api("ANFTSMCGains k inf", _gains(control.ANFTSMCGains, k=INF), "k"),
        api("ANFTSMCGains b_hat0 (2,)", _gains(control.ANFTSMCGains, b_hat0=(1.0, 2.0)), "b_hat0"),
        api("ANFTSMCGains k True", _gains(control.ANFTSMCGains, k=True), "k"),
        api("RNFTSMCGains b0 -1", _gains(control.RNFTSMCGains, b0=-1.0), "b0"),
        api("PDGains kp -1", _gains(control.PDGains, kp=-1.0, kd=1.0), "kp"),
        api("SuperTwistingGains k2 < L", _gains(control.SuperTwistingGains, k2=10.0), "levant"),
        api(
            "SuperTwistingGains L NaN",
            _gains(control.SuperTwistingGains, disturbance_rate=NAN),
            "disturbance_rate",
        ),
        api(
            "DOBCSMCGains observer -1",
            _gains(control.DOBCSMCGains, observer_bandwidth=-1.0),
            "observer_bandwidth",
        ),
        api("TVNFTSMCGains tv_time 0", _gains(control.TVNFTSMCGains, tv_time=0.0), "tv_time"),
        api("TDENFTSMCGains m_bar (2,)", _gains(control.TDENFTSMCGains, m_bar=[1.0, 2.0]), "m_bar"),
        api(
            "TDENFTSMCGains filter_hz -1",
            _gains(control.TDENFTSMCGains, filter_hz=-1.0),
            "filter_hz",
        ),
        api("Switching tanh 0", lambda tmp: control.Switching.tanh(0.0), "0"),
        api("Switching arctan NaN", lambda tmp: control.Switching.arctan(NAN), "nan"),
        api("Friction viscous -1", lambda tmp: dr.Friction(viscous=-1.0), "viscous"),
        api(
            "PayloadSquareWave duty 1.5",
            lambda tmp: dr.PayloadSquareWave(mass=0.1, period=1.0, duty=1.5),
            "duty",
        ),
        api("ModelMismatch NaN", lambda tmp: dr.ModelMismatch(mass_scale=NAN), "mass_scale"),
        api("ThesisDisturbance NaN", lambda tmp: dr.ThesisDisturbance(NAN), "scale"),
    ]


def _drives() -> list[Case]:
    return [
        api("drive_preset unknown", lambda tmp: dr.drive_preset("nosuch"), "nosuch"),
        api("Drive replace ratio 0", _drive(ratio=0.0), "ratio"),
        api("Drive replace unknown field", _drive(nosuch=1.0), "nosuch"),
        api("Drive replace backlash -1", _drive(backlash=-1.0), "backlash"),
        api("Drive replace encoder 1.5", _drive(encoder_counts=1.5), "encoder_counts"),
        api("Drive replace efficiency 1.5", _drive(efficiency=1.5), "efficiency"),
        api("Drive replace notch NaN", _drive(notch_frequency=NAN), "notch_frequency"),
        api("Drive replace voltage a string", _drive(voltage="48"), "voltage"),
        api("Drive ratio -1", lambda tmp: dr.Drive(ratio=-1.0), "ratio"),
        api("InputShaper kind", lambda tmp: shaping.InputShaper("zz", 10.0), "kind"),
        api("InputShaper frequency 0", lambda tmp: shaping.InputShaper("zv", 0.0), "frequency"),
        api("InputShaper frequency NaN", lambda tmp: shaping.InputShaper("zv", NAN), "frequency"),
        api("InputShaper damping 1", lambda tmp: shaping.InputShaper("zv", 10.0, 1.0), "damping"),
        api(
            "InputShaper damping -0.1",
            lambda tmp: shaping.InputShaper("zvd", 10.0, -0.1),
            "damping",
        ),
    ]


def _studies_and_runs() -> list[Case]:
    return [
        api("run_montecarlo seed 1.5", _mc(seed=1.5), "seed"),
        api("run_montecarlo seed -1", _mc(seed=-1), "seed"),
        api("run_montecarlo vary a string", _mc(vary="mass_scale=0.1"), "vary"),
        api("run_montecarlo n 0", _mc(n=0), "n"),
        api("run_montecarlo n 2.0", _mc(n=2.0), "n"),
        api("run_montecarlo chunk 0", _mc(chunk=0), "chunk"),
        api("run_montecarlo unknown vary", _mc(vary=["nosuch=0.1"]), "nosuch"),
        api("run_montecarlo rank_by", _mc(rank_by="nosuch"), "nosuch"),
        api("parse_vary no =", lambda tmp: studies.parse_vary(["mass_scale"]), "mass_scale"),
        api("parse_grid empty", lambda tmp: studies.parse_grid([]), "grid"),
        api(
            "parse_grid huge axis", lambda tmp: studies.parse_grid(["k=1:2:10000000000"]), "memory"
        ),
        api(
            "run_sweep unknown gain",
            lambda tmp: studies.run_sweep(
                scenario(), ["nosuch=1:2:2"], out=tmp / "s", progress=False
            ),
            "nosuch",
        ),
        api(
            "run_tune budget 0",
            lambda tmp: studies.run_tune(scenario(), budget=0, out=tmp / "t", progress=False),
            "budget",
        ),
        api(
            "run_tune method",
            lambda tmp: studies.run_tune(
                scenario(), method="nosuch", out=tmp / "t", progress=False
            ),
            "nosuch",
        ),
        api(
            "run_pareto unknown family",
            lambda tmp: studies.run_pareto(scenario(), ["nosuch"], out=tmp / "p", progress=False),
            "nosuch",
        ),
        api("CostWeights negative", lambda tmp: studies.CostWeights(rms=-1.0), "rms"),
        api("load_run missing", lambda tmp: dr.load_run(tmp / "nosuch"), "nosuch"),
        api("load_run a file", lambda tmp: dr.load_run(Path(__file__)), "hostile_cases_api"),
        api("load_run empty folder", lambda tmp: dr.load_run(tmp), "timeseries.csv"),
        api(
            "load_run metrics.json only",
            lambda tmp: dr.load_run(_broken_run(tmp, {"metrics.json": "{"})),
            "timeseries.csv",
        ),
        api(
            "load_run damaged table",
            lambda tmp: dr.load_run(_broken_run(tmp, {"timeseries.csv": "t,q1\n0,x\n"})),
            "timeseries.csv",
        ),
    ]


CASES: list[Case] = [
    *_kinematics(),
    *_simulate(),
    *_gain_classes(),
    *_drives(),
    *_studies_and_runs(),
]
