"""The controller protocol and the shared implementation of the built-in controllers.

A controller maps the measured state, one reference sample, its internal state ``z``
and the controller model's terms ``(M0, C0, G0)`` to joint torques, and declares the
derivative of ``z`` so that the simulator can integrate it, either together with the
plant at every RK4 stage (continuous, as Simulink's ode4 does) or at sample instants.

Built-in controllers carry ``kind`` and ``gain_vector`` for the compiled path
(:func:`deltarobot.control._law.control_law`); their Python methods call the same
kernel, so both paths give the same numbers. User controllers implement
:class:`Controller` in Python and run on the simulator's generic path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _kernels as K
from ._law import control_law

FloatArray = NDArray[np.float64]

#: ``(M0, C0, G0)``: inertia (3, 3) [kg m²], Coriolis matrix with damping (3, 3) so that
#: the bias torque is ``C0 @ dq`` [N m], gravity torque (3,) [N m], from the
#: controller's model (which may differ from the plant).
ModelTerms = tuple[FloatArray, FloatArray, FloatArray]


def _vec3(name: str, value: ArrayLike) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    return np.ascontiguousarray(arr)


@dataclass(frozen=True)
class ReferenceSample:
    """The joint reference at one instant.

    Parameters
    ----------
    q : (3,) desired joint angles [rad]
    dq : (3,) desired joint rates [rad/s]
    ddq : (3,) desired joint accelerations [rad/s²]

    Raises
    ------
    ValueError
        A field is not a finite 3-vector.
    """

    q: FloatArray
    dq: FloatArray
    ddq: FloatArray

    def __post_init__(self) -> None:
        for name in ("q", "dq", "ddq"):
            object.__setattr__(self, name, _vec3(f"ReferenceSample.{name}", getattr(self, name)))


def check_model_terms(model_terms: Any) -> ModelTerms:
    """Validate ``(M0, C0, G0)`` and return them as contiguous float64 arrays.

    Raises
    ------
    ValueError
        Not a triple of shapes (3, 3), (3, 3), (3,) with finite entries.
    """
    try:
        m0, c0, g0 = model_terms
    except (TypeError, ValueError):
        raise ValueError("model_terms must be the triple (M0 (3, 3), C0 (3, 3), G0 (3,))") from None
    out = []
    for name, value, shape in (("M0", m0, (3, 3)), ("C0", c0, (3, 3)), ("G0", g0, (3,))):
        arr = np.ascontiguousarray(value, dtype=np.float64)
        if arr.shape != shape:
            raise ValueError(f"model_terms {name} must have shape {shape}, got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"model_terms {name} must be finite")
        out.append(arr)
    return out[0], out[1], out[2]


#: What the simulator passes to a controller's ``output`` and ``state_derivative``, in
#: order: ``t`` [s], ``q`` (3,) [rad], ``dq`` (3,) [rad/s], ``ref``, ``z`` (n_states,),
#: ``model_terms``.
ControlInputs = tuple[float, FloatArray, FloatArray, ReferenceSample, FloatArray, ModelTerms]
#: :data:`ControlInputs` as :class:`CompiledController` takes them (arrays checked there).
CompiledInputs = tuple[float, ArrayLike, ArrayLike, ReferenceSample, ArrayLike, ModelTerms]


@runtime_checkable
class Controller(Protocol):
    """What the simulator needs from a controller (user ones run on the generic path).

    ``z`` has shape ``(n_states,)``; ``ref`` is a :class:`ReferenceSample`;
    ``model_terms`` is ``(M0, C0, G0)`` evaluated by the simulator at ``(q, dq)`` from
    the controller's model. ``output`` returns τ (3,) [N m]; ``state_derivative``
    returns ż (n_states,). Both must be pure functions of their arguments.
    """

    @property
    def n_states(self) -> int:
        """Number of internal states (a plain class attribute satisfies this too)."""
        ...

    def initial_state(self) -> FloatArray: ...

    def output(self, *inputs: *ControlInputs) -> FloatArray:
        """τ (3,) [N m]; implement as ``output(self, t, q, dq, ref, z, model_terms)``."""
        ...

    def state_derivative(self, *inputs: *ControlInputs) -> FloatArray:
        """ż (n_states,), with the arguments of :meth:`output`."""
        ...


class CompiledController:
    """Base class of the built-in controllers: one compiled kernel behind the protocol.

    Subclasses set ``kind`` (a ``_kernels.KIND_*`` code), ``name``, ``gains_type`` (the
    gains class they take) and ``default_gains``. Attributes used by the simulator's
    compiled path: ``kind`` (int), ``gain_vector`` (float64 array), ``n_states`` (int),
    ``initial_state()``.

    Parameters
    ----------
    gains : gains_type, optional
        Default ``default_gains``.

    Raises
    ------
    ValueError
        ``gains`` is not a ``gains_type``.
    """

    kind: int
    name: str = "controller"
    gains_type: ClassVar[type[Any]]
    default_gains: ClassVar[Any]
    #: a law that needs its control period (time-delay estimation) runs sampled only
    sampled_only: ClassVar[bool] = False

    def __init__(self, gains: Any = None) -> None:
        if gains is None:
            gains = self.default_gains
        if type(gains) is not self.gains_type:  # a subclass's fields would be ignored
            needs = self.gains_type.__name__
            raise ValueError(f"{type(self).__name__} needs {needs}, got {type(gains).__name__}")
        self.gains = gains
        self._gain_vector = np.ascontiguousarray(self.gains.vector(), dtype=np.float64)
        self._gain_vector.setflags(write=False)

    @property
    def n_states(self) -> int:
        """Number of internal states."""
        return K.N_STATES[self.kind]

    @property
    def gain_vector(self) -> FloatArray:
        """The kernel's float64 gain vector (read-only)."""
        return self._gain_vector

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the internal states, for logs and figures."""
        return ()

    def initial_state(self) -> FloatArray:
        """Internal state at t = 0, shape (n_states,)."""
        return np.zeros(self.n_states)

    def initial_state_at(self, q0: FloatArray, ref0: ReferenceSample) -> FloatArray:
        """Internal state at t = 0 for a run that starts at rest at ``q0`` (3,) [rad] on
        the reference sample ``ref0``; :meth:`initial_state` unless a law starts from the
        first measurement (an observer, the time-varying surface)."""
        return self.initial_state()

    def options(self) -> dict[str, Any]:
        """The constructor's keyword options besides ``gains`` (to rebuild it with others)."""
        return {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.gains!r})"

    def evaluate(
        self,
        t: float,
        q: ArrayLike,
        dq: ArrayLike,
        ref: ReferenceSample,
        z: ArrayLike,
        model_terms: ModelTerms,
        *,
        period: float = 0.0,
        torque_limit: float = np.inf,
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Torque, state derivative and sliding variable in one kernel call.

        Parameters
        ----------
        t : float
            Time [s].
        q, dq : (3,)
            Joint angles [rad] and rates [rad/s].
        ref : ReferenceSample
            Desired angles, rates and accelerations.
        z : (n_states,)
            Internal state.
        model_terms : (M0, C0, G0)
            Controller-model terms at ``(q, dq)``, see :data:`ModelTerms`.
        period : float, keyword
            Control period [s] of a sampled controller (0: continuous); a sampled
            controller's ``zdot`` is what forward Euler over ``period`` advances ``z`` by.
        torque_limit : float, keyword
            The actuator limit [N m] the torque is clipped to (default none).

        Returns
        -------
        tau : (3,) [N m]; zdot : (n_states,); s : (3,) sliding variable (the tracking
        error ``q - q_d`` [rad] for the baselines).

        Raises
        ------
        ValueError
            Wrong shapes or non-finite inputs, or no ``period`` for a sampled-only law.
        """
        if not isinstance(ref, ReferenceSample):
            raise ValueError(f"ref must be a ReferenceSample, got {type(ref).__name__}")
        q_ = _vec3("q", q)
        dq_ = _vec3("dq", dq)
        z_ = np.ascontiguousarray(z, dtype=np.float64)
        if z_.shape != (self.n_states,):
            raise ValueError(
                f"z must have shape ({self.n_states},) for {type(self).__name__}, got {z_.shape}"
            )
        m0, c0, g0 = check_model_terms(model_terms)
        tau = np.empty(3)
        zdot = np.empty(self.n_states)
        s = np.empty(3)
        if self.sampled_only and not period > 0.0:
            raise ValueError(f"{type(self).__name__} is a sampled controller: pass period > 0 [s]")
        status = control_law(
            self.kind,
            self._gain_vector,
            float(t),
            float(period),
            float(torque_limit),
            q_,
            dq_,
            ref.q,
            ref.dq,
            ref.ddq,
            z_,
            m0,
            c0,
            g0,
            tau,
            zdot,
            s,
        )
        if status != K.OK:  # pragma: no cover - kinds are fixed by the subclasses
            raise ValueError(f"unknown controller kind {self.kind}")
        return tau, zdot, s

    def output(self, *inputs: *CompiledInputs) -> FloatArray:
        """Joint torques τ (3,) [N m]; arguments as :meth:`evaluate`."""
        return self.evaluate(*inputs)[0]

    def state_derivative(self, *inputs: *CompiledInputs) -> FloatArray:
        """ż (n_states,); arguments as :meth:`evaluate`."""
        return self.evaluate(*inputs)[1]

    def sliding_variable(self, *inputs: *CompiledInputs) -> FloatArray:
        """Sliding variable s (3,) (tracking error for the baselines); as :meth:`evaluate`."""
        return self.evaluate(*inputs)[2]
