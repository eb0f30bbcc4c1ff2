"""MuJoCo's engine as compiled code reaches it: :class:`Engine` and :func:`mj_step`.

The closed loop on the MuJoCo plant runs as one compiled kernel
(:func:`deltarobot.sim._stepping.stepping_loop`) that calls MuJoCo's C ``mj_step``
itself, with no Python between physics steps. The kernel takes the engine as plain
numbers and arrays: the addresses of ``mj_step``, of the ``mjModel`` and of the
``mjData`` (``MjModel._address``, ``MjData._address``), and NumPy views of the MjData and
MjModel arrays it reads and writes. The addresses are arguments, not constants compiled
into the kernel, so numba's on-disk cache stays valid from one process to the next.
"""

from __future__ import annotations

import ctypes
import glob
import os
from typing import Any, NamedTuple

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class Engine(NamedTuple):
    """A MuJoCo plant as the compiled loop takes it (one robot's chain).

    step, model, data : int, the addresses of ``mj_step``, the mjModel and the mjData;
    qpos, qvel, qfrc : views of ``MjData.qpos``, ``qvel``, ``qfrc_applied``;
    qadr, dadr : (3,) int64, the actuated hinges' position and velocity addresses;
    free : int, the platform's free joint's position address;
    body_mass, body_inertia : views of ``MjModel.body_mass`` (nbody,), ``body_inertia``
    (nbody, 3); platform : int, the platform's body; platform_mass, mass0 : float [kg],
    the robot's platform mass and the body's mass as built; inertia0 : (3,) the body's
    inertia as built [kg m²]; min_mass : float [kg], the smallest body mass allowed.
    """

    step: int
    model: int
    data: int
    qpos: FloatArray
    qvel: FloatArray
    qfrc: FloatArray
    qadr: IntArray
    dadr: IntArray
    free: int
    body_mass: FloatArray
    body_inertia: FloatArray
    platform: int
    platform_mass: float
    mass0: float
    inertia0: FloatArray
    min_mass: float


def mj_step_address(mujoco: Any) -> int:
    """The address of the C function ``mj_step`` of the MuJoCo library that the ``mujoco``
    package loaded (its shared library ships inside the package).

    Raises
    ------
    OSError
        No MuJoCo shared library in the package.
    """
    folder = os.path.dirname(mujoco.__file__)
    found = sorted(
        p
        for pattern in ("libmujoco.so*", "libmujoco*.dylib", "mujoco.dll")
        for p in glob.glob(os.path.join(folder, pattern))
    )
    if not found:
        raise OSError(f"no MuJoCo shared library in {folder}")
    library = ctypes.CDLL(found[0])
    return int(ctypes.cast(library.mj_step, ctypes.c_void_p).value or 0)


@intrinsic
def mj_step(typingctx: Any, step: Any, model: Any, data: Any) -> Any:
    """Call ``mj_step(model, data)`` through the function address ``step`` (all int64);
    ``void mj_step(const mjModel* m, mjData* d)`` in MuJoCo's C API."""
    sig = types.void(types.int64, types.int64, types.int64)

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> None:
        pointer = ir.IntType(8).as_pointer()
        fn_type = ir.FunctionType(ir.VoidType(), [pointer, pointer])
        fn = builder.inttoptr(args[0], fn_type.as_pointer())
        builder.call(fn, [builder.inttoptr(args[1], pointer), builder.inttoptr(args[2], pointer)])
        return context.get_dummy_value()

    return sig, codegen
