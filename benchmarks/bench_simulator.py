"""Cost of the thesis-circle closed loop per simulated second, beside python-control.

Prints (does not assert):

* the compiled loop, continuous and sampled control (best of 5, CPU time), and on
  ``thesis-circle-drive`` with the drive chain on beside the same scenario in torque mode;
* ``simulate()`` end to end (the pre-run reference and checks, the loop, the result)
  beside the loop alone, both wall time on the same warm process;
* the generic path with a controller written in plain Python;
* the closed loop on the MuJoCo plant at 0.25 ms and 1 ms physics steps;
* python-control's ``nlsys`` + ``input_output_response`` of the same closed loop
  (same plant, controller-model and control-law kernels called from its update
  function, reference interpolated from the same grid; solve_ivp RK45 at rtol 1e-6);
* the first run in a fresh process with an empty numba cache (compilation) and with
  the cache filled.

Run: ``.venv/bin/python benchmarks/bench_simulator.py``.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import deltarobot as dr
from deltarobot.scenarios import ControlMode
from deltarobot.sim import _compiled as C
from deltarobot.sim import spec as spec_module
from deltarobot.sim.records import has_drive, new_outputs
from deltarobot.sim.spec import build_spec, half_step_reference


def best(fn, repeat: int = 5, clock=time.process_time) -> float:
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return min(times)


def compiled(sc: dr.Scenario, clock=time.process_time) -> float:
    """The compiled loop alone [ms per simulated second]."""
    spec = build_spec(sc)
    out = new_outputs(spec.n_steps, spec.nz, drive=has_drive(spec))
    loop = C.loop_kernel(spec)
    loop(spec, out)
    return best(lambda: loop(spec, out), clock=clock) / sc.duration * 1e3


def end_to_end(sc: dr.Scenario) -> tuple[float, float, float]:
    """``simulate()`` of a path seen before (its reference kept), of a new path (the
    reference computed: the cache emptied first), and its loop alone, wall time [ms per
    simulated second]."""
    dr.simulate(sc)
    loop = compiled(sc, clock=time.perf_counter)
    again = best(lambda: dr.simulate(sc), repeat=9, clock=time.perf_counter)

    def fresh() -> None:
        spec_module._reference_on_grid.cache_clear()
        dr.simulate(sc)

    new = best(fresh, repeat=9, clock=time.perf_counter)
    return again / sc.duration * 1e3, new / sc.duration * 1e3, loop


class PythonANFTSMC:
    """The built-in controller seen through the plain-Python protocol (generic path)."""

    def __init__(self, inner):
        self.inner = inner
        self.n_states = inner.n_states

    def initial_state(self):
        return self.inner.initial_state()

    def output(self, *args):
        return self.inner.output(*args)

    def state_derivative(self, *args):
        return self.inner.state_derivative(*args)


def python_control(sc: dr.Scenario, duration: float) -> float | None:
    try:
        import control as ct
    except ImportError:
        return None
    from deltarobot.control import ReferenceSample

    sc = dataclasses.replace(sc, duration=duration)
    ref = half_step_reference(sc)
    x0 = build_spec(sc, ref).x0
    plant = dr.RigidModel(sc.robot)
    model = dr.LumpedModel(sc.robot)
    ctrl = sc.controller
    dist = sc.disturbance

    def updfcn(t, x, u, params):
        q, dq, z = x[0:3], x[3:6], x[6:]
        qd = np.array([np.interp(t, ref.t, ref.q[:, j]) for j in range(3)])
        dqd = np.array([np.interp(t, ref.t, ref.dq[:, j]) for j in range(3)])
        ddqd = np.array([np.interp(t, ref.t, ref.ddq[:, j]) for j in range(3)])
        terms = model.terms(q, dq)
        tau, zdot, _ = ctrl.evaluate(t, q, dq, ReferenceSample(qd, dqd, ddqd), z, terms)
        tau = np.clip(tau, -sc.effective_torque_limit, sc.effective_torque_limit)
        tau_d = dist.torque(np.array([t]))[0] if dist is not None else 0.0
        ddq = plant.forward_dynamics(q, dq, tau + tau_d)
        return np.concatenate([dq, ddq, zdot])

    sys_ = ct.nlsys(updfcn, None, states=len(x0), inputs=0, outputs=len(x0))
    t = np.arange(sc.n_steps + 1) * sc.dt
    t0 = time.process_time()
    ct.input_output_response(
        sys_,
        t,
        0,
        x0,
        solve_ivp_method="RK45",
        solve_ivp_kwargs={"rtol": 1e-6, "atol": 1e-9},
    )
    return (time.process_time() - t0) / duration * 1e3


def mujoco_loop(sc: dr.Scenario, timestep: float) -> float | None:
    """Closed loop on the MuJoCo plant: loop wall time per simulated second [ms], warm."""
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return None
    from deltarobot.scenarios import PlantKind

    mj = dataclasses.replace(sc, plant=PlantKind.MUJOCO, plant_timestep=timestep, duration=2.0)
    dr.simulate(mj)  # load the kernels and build the model once
    return min(dr.simulate(mj).info["loop_time_s"] for _ in range(3)) / mj.duration * 1e3


def first_run(cache_dir: str) -> float:
    code = (
        "import time; t=time.perf_counter(); import deltarobot as dr; "
        "dr.simulate(dr.load_scenario('thesis-circle')); print(time.perf_counter()-t)"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    sc = dr.load_scenario("thesis-circle")
    rows = [
        ("compiled, continuous control", compiled(sc)),
        ("compiled, sampled at 1 kHz", compiled(dataclasses.replace(sc, mode=ControlMode.SAMPLED))),
    ]
    drive = dr.load_scenario("thesis-circle-drive")
    rows += [
        ("thesis-circle-drive, drive chain on (maxon precision)", compiled(drive)),
        ("thesis-circle-drive in torque mode (drive ideal)", compiled(
            dataclasses.replace(drive, drive=dr.Drive())
        )),
    ]  # fmt: skip
    short = dataclasses.replace(sc, duration=1.0, controller=PythonANFTSMC(sc.controller))
    t0 = time.process_time()
    dr.simulate(short)
    rows.append(("generic path, Python controller", (time.process_time() - t0) * 1e3))
    pc = python_control(sc, duration=0.5)
    if pc is not None:
        rows.append(("python-control nlsys + input_output_response (RK45)", pc))
    for step in (2.5e-4, 1e-3):
        mj = mujoco_loop(sc, step)
        if mj is not None:
            rows.append((f"MuJoCo plant, {1e3 * step:g} ms physics step (wall time)", mj))
    print("thesis-circle closed loop, ms per simulated second (lower is better)")
    base = rows[0][1]
    for name, ms in rows:
        print(f"  {name:55s} {ms:10.2f} ms   ({ms / base:8.1f} x compiled)")
    again, new, loop = end_to_end(sc)
    print(
        f"  simulate() end to end, wall time: {again:6.2f} ms per simulated second for a path "
        f"seen before ({again / loop:.2f} x the loop), {new:6.2f} ms for a new path "
        f"({new / loop:.2f} x); the loop alone {loop:6.2f} ms"
    )
    with tempfile.TemporaryDirectory() as cache:
        cold = first_run(cache)
        warm = first_run(cache)
    print(f"  first `simulate` in a fresh process, empty numba cache: {cold:6.1f} s (compilation)")
    print(f"  first `simulate` in a fresh process, cache filled:     {warm:6.1f} s")


if __name__ == "__main__":
    main()
