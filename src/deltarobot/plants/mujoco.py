"""MuJoCo multibody plant of a Delta robot, generated from its :class:`DeltaRobot`.

The model (:func:`build_mjcf`) is the idealisation of
:class:`~deltarobot.dynamics.RigidModel` in multibody form:

* three upper arms on hinges about the base-triangle sides, each a uniform rod
  (``m_arm rf²/3`` about its joint) with the elbow point mass ``m_elbow``; the
  motor inertia is the hinge ``armature`` and the viscous damping the hinge damping;
* six forearm rods, two per leg ``rod_spacing`` apart along the hinge axis, on ball
  joints at the elbow; each a uniform slender rod (``m_rod re²/12`` about its centre
  across, a tiny axial inertia);
* the platform a free body, a point-like mass ``m_platform`` with a small inertia,
  joined to the six rod ends by ``connect`` equality constraints between sites.

The hinge axis is the base-triangle side oriented so that a positive angle turns the
arm downward (the package's θ convention) and each hinge's ``ref`` is the build pose,
so ``qpos`` of a hinge is θ itself. MuJoCo is imported only when a model is built;
without it :class:`~deltarobot.errors.MissingExtraError` names the extra to install.
Solver settings and their measured accuracy are in ``docs/mujoco.md``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import SimulationDivergedError
from ..kinematics import as_vectors, inverse_kinematics, kinematic_state
from ..robot import DeltaRobot
from ._engine import Engine, mj_step_address
from ._mjcf import (
    _MIN_MASS,
    DEFAULT_INTEGRATOR,
    DEFAULT_SOLIMP,
    DEFAULT_TIMESTEP,
    Integrator,
    _import_mujoco,
    _Layout,
    _quat_from_rod_axis,
    _quat_to_mat,
    build_mjcf,
)

FloatArray = NDArray[np.float64]

__all__ = [
    "DEFAULT_INTEGRATOR",
    "DEFAULT_SOLIMP",
    "DEFAULT_TIMESTEP",
    "Integrator",
    "MujocoPlant",
    "build_mjcf",
]


# --- the plant -----------------------------------------------------------------------


class MujocoPlant:
    """MuJoCo simulation of ``robot`` behind the Plant protocol (``reset``, ``step``).

    Parameters
    ----------
    robot : DeltaRobot
    timestep : float
        Physics step [s], default 0.25 ms; :meth:`step` advances a whole number of them.
    integrator : Integrator or str
        MuJoCo integrator, default Euler (fast; within 1e-3 rad of the rigid model over
        1 s at 0.25 ms); RK4 for accuracy (see ``docs/mujoco.md`` for both).
    solref, solimp
        Connect-constraint parameters, see :func:`build_mjcf`.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The compiled model and its state, for inspection and rendering.
    xml : str
        The generated MJCF.

    Raises
    ------
    MissingExtraError
        The ``mujoco`` package is not installed.
    ValueError
        Bad ``timestep`` or ``integrator``.

    Notes
    -----
    The plant starts at the home pose at rest; :meth:`reset` places it anywhere.
    """

    def __init__(
        self,
        robot: DeltaRobot,
        timestep: float = DEFAULT_TIMESTEP,
        integrator: Integrator | str = DEFAULT_INTEGRATOR,
        solref: tuple[float, float] | None = None,
        solimp: tuple[float, float, float, float, float] = DEFAULT_SOLIMP,
    ) -> None:
        mujoco = _import_mujoco()
        self.robot = robot
        self.integrator = Integrator.parse(integrator)
        self.xml = build_mjcf(robot, timestep, self.integrator, solref, solimp)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.timestep = float(self.model.opt.timestep)
        self._mujoco = mujoco
        self._mj_step = mujoco.mj_step
        self._layout = _Layout(robot, inverse_kinematics(robot, robot.home_position()))
        m = self.model

        def jid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name))

        hinges = [jid(f"theta{i + 1}") for i in range(3)]
        self._qadr = np.array([m.jnt_qposadr[j] for j in hinges], dtype=np.intp)
        self._dadr = np.array([m.jnt_dofadr[j] for j in hinges], dtype=np.intp)
        balls = [jid(f"ball{i + 1}{t}") for i in range(3) for t in "ab"]
        self._ball_qadr = [int(m.jnt_qposadr[j]) for j in balls]
        self._ball_dadr = [int(m.jnt_dofadr[j]) for j in balls]
        free = jid("platform")
        self._free_qadr = int(m.jnt_qposadr[free])
        self._free_dadr = int(m.jnt_dofadr[free])
        self._platform_body = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "platform"))
        self._platform_mass0 = float(m.body_mass[self._platform_body])
        self._platform_inertia0 = m.body_inertia[self._platform_body].copy()

        def sid(name: str) -> int:
            return int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name))

        self._site1 = np.array([sid(f"rod{i + 1}{t}_end") for i in range(3) for t in "ab"])
        self._site2 = np.array([sid(f"platform{i + 1}{t}") for i in range(3) for t in "ab"])
        # views into MjData: writing through them needs no attribute look-ups per step
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._qfrc = self.data.qfrc_applied
        # the warnings MuJoCo counts when it resets a blown-up state (4.x flags a bad
        # position where 3.x flagged the acceleration or velocity)
        self._blow_up_warnings = [
            self.data.warning[getattr(mujoco.mjtWarning, name)]
            for name in ("mjWARN_BADQACC", "mjWARN_BADQVEL", "mjWARN_BADQPOS")
        ]
        self._nsub: dict[float, int] = {}
        self._mj_step_address: int | None = None
        self.payload = 0.0
        self.reset(self._layout.theta_build, np.zeros(3))

    def __repr__(self) -> str:
        return (
            f"MujocoPlant({self.robot.name!r}, timestep={self.timestep:g}, "
            f"integrator={self.integrator.value!r})"
        )

    # -- protocol ---------------------------------------------------------------------

    def reset(self, theta: ArrayLike, theta_dot: ArrayLike) -> None:
        """Place the whole chain at joint angles ``theta`` with rates ``theta_dot``.

        The platform goes to the forward kinematics of ``theta`` with velocity
        ``J θ̇`` and no rotation; each rod's ball joint is turned so the rod points
        from its elbow at its platform attachment, with the angular velocity (no spin
        about the rod) that matches its end velocities. Time restarts at 0 and the
        applied torques are cleared.

        Parameters
        ----------
        theta : array_like, shape (3,)
            Joint angles [rad].
        theta_dot : array_like, shape (3,)
            Joint rates [rad/s].

        Raises
        ------
        ValueError
            Wrong shapes or non-finite values.
        UnreachableError, SingularityError
            The forearms cannot close the loops at ``theta``, or ``theta`` is a
            direct singularity.
        """
        th = as_vectors(theta, "theta", "rad")
        td = as_vectors(theta_dot, "theta_dot", "rad/s")
        if th.shape != (3,) or td.shape != (3,):
            raise ValueError(
                f"theta and theta_dot must have shape (3,), got {th.shape} and {td.shape}"
            )
        p, jac, _ = kinematic_state(self.robot, th, td)
        p_dot = jac @ td
        lay = self._layout
        mujoco = self._mujoco
        mujoco.mj_resetData(self.model, self.data)
        qpos, qvel = self._qpos, self._qvel
        qpos[self._qadr] = th
        qvel[self._dadr] = td
        f = self._free_qadr
        qpos[f : f + 3] = p
        qpos[f + 3 : f + 7] = (1.0, 0.0, 0.0, 0.0)
        d = self._free_dadr
        qvel[d : d + 3] = p_dot
        qvel[d + 3 : d + 6] = 0.0
        u_rf = np.array([0.0, -self.robot.rf, 0.0])
        for i in range(3):
            r_arm = lay.arm_rot(i, float(th[i]))
            w_arm = lay.axis[i] * td[i]
            v_elbow = np.cross(w_arm, r_arm @ u_rf)
            d_rod = lay.rod_direction(i, th, p)
            # rod angular velocity without spin: v_end - v_elbow = w x (re d)
            w_rod = np.cross(d_rod, p_dot - v_elbow) / self.robot.re
            r_parent = r_arm @ lay.rod_rot0[i]  # rod frame at a zero ball rotation
            q_ball = _quat_from_rod_axis(r_parent.T @ d_rod)
            r_rod = r_parent @ _quat_to_mat(q_ball)
            for side in range(2):
                k = 2 * i + side
                a = self._ball_qadr[k]
                qpos[a : a + 4] = q_ball
                b = self._ball_dadr[k]
                qvel[b : b + 3] = r_rod.T @ (w_rod - w_arm)  # ball qvel is in the child frame
        mujoco.mj_forward(self.model, self.data)

    def step(self, tau: ArrayLike, dt: float) -> tuple[FloatArray, FloatArray]:
        """Hold the joint torques ``tau`` for ``dt`` and return the new joint state.

        Parameters
        ----------
        tau : array_like, shape (3,)
            Joint torques [N m], positive turning the arm down.
        dt : float
            Duration [s], a whole number (>= 1) of physics steps.

        Returns
        -------
        theta, theta_dot : ndarray, shape (3,)
            Copies of the joint angles [rad] and rates [rad/s] at the end.

        Raises
        ------
        ValueError
            ``dt`` is not a positive whole multiple of the timestep, or ``tau`` does
            not hold three torques.
        SimulationDivergedError
            MuJoCo found a non-finite or huge state and reset itself.
        """
        n = self._nsub.get(dt)
        if n is None:
            n = self._substeps(dt)
        try:
            if len(tau) != 3:  # type: ignore[arg-type]
                raise TypeError
            self._qfrc[self._dadr] = tau
        except (TypeError, ValueError):
            raise ValueError(f"tau must hold 3 joint torques [N m], got {tau!r}") from None
        self._mj_step(self.model, self.data, n)
        # MuJoCo resets the data and counts a warning when the state blows up
        if self.diverged():
            raise SimulationDivergedError(
                f"MuJoCo found an unstable simulation of {self.robot.name!r} (non-finite or "
                "huge positions, accelerations or velocities) with tau = "
                f"{np.asarray(tau).tolist()} N m and reset its state; reduce the timestep or the "
                "torques, then call reset()"
            )
        return self._qpos[self._qadr], self._qvel[self._dadr]

    def _substeps(self, dt: float) -> int:
        ts = self.timestep
        if not (isinstance(dt, int | float) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a finite duration > 0 s, got {dt!r}")
        n = round(dt / ts)
        if n < 1 or abs(n * ts - dt) > 1e-9 * max(dt, ts):
            raise ValueError(
                f"dt = {dt!r} s is not a whole multiple of the plant timestep {ts!r} s; "
                "choose dt = k * timestep with an integer k >= 1"
            )
        self._nsub[dt] = n
        return n

    def engine(self) -> Engine:
        """This plant as the compiled closed loop takes it (:class:`~._engine.Engine`):
        the engine's addresses and views of its arrays, valid while the plant lives."""
        if self._mj_step_address is None:
            self._mj_step_address = mj_step_address(self._mujoco)
        return Engine(
            self._mj_step_address, self.model._address, self.data._address,
            self._qpos, self._qvel, self._qfrc,
            self._qadr.astype(np.int64), self._dadr.astype(np.int64), self._free_qadr,
            self.model.body_mass, self.model.body_inertia, self._platform_body,
            float(self.robot.m_platform), self._platform_mass0, self._platform_inertia0,
            _MIN_MASS,
        )  # fmt: skip

    def diverged(self) -> bool:
        """Whether MuJoCo has met a non-finite or huge position, acceleration or
        velocity since the last :meth:`reset` (it then resets its state itself)."""
        return any(warning.number for warning in self._blow_up_warnings)

    # -- inspection -------------------------------------------------------------------

    def state(self) -> tuple[FloatArray, FloatArray]:
        """Copies of the joint angles [rad] and rates [rad/s], each shape (3,)."""
        return self._qpos[self._qadr], self._qvel[self._dadr]

    @property
    def time(self) -> float:
        """Simulated time since the last :meth:`reset` [s]."""
        return float(self.data.time)

    def platform_position(self) -> FloatArray:
        """Platform centre [m], shape (3,) (the free body's position, a copy)."""
        f = self._free_qadr
        return self._qpos[f : f + 3].copy()

    def constraint_error(self) -> float:
        """Largest distance between two points a connect constraint joins [m]."""
        self._mujoco.mj_kinematics(self.model, self.data)
        xpos = self.data.site_xpos
        gap = xpos[self._site1] - xpos[self._site2]
        return float(np.sqrt((gap * gap).sum(axis=1)).max())

    def set_payload(self, mass: float) -> None:
        """Carry a payload ``mass`` [kg] on the platform (added to ``robot.m_platform``).

        The platform inertia is scaled with its mass. Takes effect at the next step.

        Raises
        ------
        ValueError
            ``mass`` is negative or not finite.
        """
        if not (isinstance(mass, int | float) and math.isfinite(mass) and mass >= 0):
            raise ValueError(f"payload mass must be finite and >= 0 kg, got {mass!r}")
        total = max(self.robot.m_platform + mass, _MIN_MASS)
        b = self._platform_body
        self.model.body_mass[b] = total
        self.model.body_inertia[b] = self._platform_inertia0 * (total / self._platform_mass0)
        self.payload = float(mass)
