"""Uncertain parameters of a Monte Carlo study: the ``--vary`` grammar and the sampling.

Grammar
-------
Each ``--vary`` option is ``KEY=SPREAD`` with ``SPREAD`` one of

* ``X`` — the key's default spread of size ``X`` (below);
* ``A:B`` — uniform on ``[A, B]``, in the key's own units.

Numbers may be written with ``pi``: ``pi``, ``pi/2``, ``0.5*pi``, ``-pi``.

=====================  =======  ====================================================
key                    unit     ``X`` means
=====================  =======  ====================================================
``mass_scale``         factor   plant masses × U(m(1 - X), m(1 + X)), m the nominal
                                factor of the scenario's ``[mismatch]`` (X < 1)
``inertia_scale``      factor   the same on the motor inertia (X < 1)
``damping_scale``      factor   the same on the joint viscous damping (X <= 1)
``payload``            kg       extra platform mass U(0, X) that the controller does
                                not know (``[mismatch] payload``)
``disturbance_scale``  factor   §5.8 disturbance amplitude × U(d(1 - X), d(1 + X)),
                                d the scenario's ``thesis_scale`` (X <= 1)
``disturbance_phase``  rad      a phase offset U(-X, X) on every sinusoid of every
                                joint, drawn independently
``initial_error``      rad      initial joint error N(0, X²), each joint on its own
                                (the robot starts at rest off the reference)
``noise_q``            rad      sensor noise std X on the angles, a fresh noise
                                realisation per run (sampled controllers only)
``noise_dq``           rad/s    the same on the rates
``coulomb_friction``   N m      the plant's Coulomb friction U(0, X) at every joint,
                                unknown to the controller (``[friction] coulomb``)
=====================  =======  ====================================================

Reproducibility: run ``i`` of a study with seed ``S`` draws each key from its own
stream ``SeedSequence(S, spawn_key=(i, KEY_ID[key]))``; so a run's parameters depend
only on ``(S, i, key)``, not on the order of the options, on the other keys, on the
chunking or on how many runs came before (studies can be resumed and extended).
Its ``seed`` column is the 63-bit value :func:`run_seed` derives from ``(S, i)``.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import operator
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..disturbances import ThesisDisturbance
from ..dynamics.friction import Friction
from ..scenarios import ControlMode, Scenario
from ..sim.simulator import disturbance_table
from .errors import StudyError

FloatArray = NDArray[np.float64]


class Form(Enum):
    """How a key's value is drawn."""

    RELATIVE = "relative"  # X: nominal × U(1 - X, 1 + X)
    ZERO_TO = "zero-to"  # X: U(0, X)
    SYMMETRIC = "symmetric"  # X: U(-X, X)
    NORMAL = "normal"  # X: N(0, X²)
    FIXED = "fixed"  # X: exactly X
    UNIFORM = "uniform"  # A:B: U(A, B)


@dataclass(frozen=True)
class VaryKey:
    """What one ``--vary`` key changes, its unit and the meaning of a bare ``X``."""

    name: str
    key_id: int  # stream number: never renumber (it would change every study's samples)
    unit: str
    form: Form
    lower: str  # what a range A:B allows: "positive", "nonnegative" or "any"
    spread_below_one: bool = False  # a relative X must be < 1 (else <= 1)


#: The keys ``--vary`` accepts, in the order of the results' columns.
KEYS: dict[str, VaryKey] = {
    k.name: k
    for k in (
        VaryKey("mass_scale", 0, "factor", Form.RELATIVE, "positive", True),
        VaryKey("inertia_scale", 1, "factor", Form.RELATIVE, "positive", True),
        VaryKey("damping_scale", 2, "factor", Form.RELATIVE, "nonnegative"),
        VaryKey("payload", 3, "kg", Form.ZERO_TO, "nonnegative"),
        VaryKey("disturbance_scale", 4, "factor", Form.RELATIVE, "nonnegative"),
        VaryKey("disturbance_phase", 5, "rad", Form.SYMMETRIC, "any"),
        VaryKey("initial_error", 6, "rad", Form.NORMAL, "any"),
        VaryKey("noise_q", 7, "rad", Form.FIXED, "nonnegative"),
        VaryKey("noise_dq", 8, "rad/s", Form.FIXED, "nonnegative"),
        VaryKey("coulomb_friction", 9, "N m", Form.ZERO_TO, "nonnegative"),
    )
}
_SENSOR_STREAM = 100  # stream of the per-run sensor-noise seed

VARY_KEYS: tuple[str, ...] = tuple(KEYS)


@dataclass(frozen=True)
class VarySpec:
    """One parsed ``--vary KEY=SPREAD``: ``form`` with ``low``/``high`` (or ``spread``)."""

    key: str
    form: Form
    spread: float = 0.0  # X of the bare form
    low: float = 0.0  # A of A:B
    high: float = 0.0  # B of A:B

    @property
    def text(self) -> str:
        """The option as a user would write it."""
        if self.form is Form.UNIFORM:
            return f"{self.key}={self.low!r}:{self.high!r}"
        return f"{self.key}={self.spread!r}"


_OPS = {ast.Mult: operator.mul, ast.Div: operator.truediv}


def parse_number(text: str, what: str = "value") -> float:
    """A finite number, possibly written with ``pi`` (``pi/2``, ``0.5*pi``, ``-pi``).

    Raises
    ------
    StudyError
        ``text`` is not such a number; the message names ``what``.
    """

    def ev(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            if isinstance(node.value, bool):
                raise ValueError
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
            return float(_OPS[type(node.op)](ev(node.left), ev(node.right)))
        raise ValueError

    try:
        value = ev(ast.parse(text.strip(), mode="eval").body)
    except (SyntaxError, ValueError, ZeroDivisionError, RecursionError):
        value = math.nan
    if not math.isfinite(value):
        raise StudyError(
            f"{what}: {text!r} is not a finite number (write e.g. 0.2, 1e-4, pi/2, 0.5*pi)"
        )
    return value


def parse_vary(items: Iterable[str]) -> tuple[VarySpec, ...]:
    """Parse ``--vary`` options (``KEY=X`` or ``KEY=A:B``, see the module docstring).

    Returns
    -------
    tuple of VarySpec, in the canonical order of :data:`VARY_KEYS`.

    Raises
    ------
    StudyError
        Bad syntax, an unknown or repeated key, or a spread outside the key's range;
        the message names the key and what is allowed.
    """
    specs: dict[str, VarySpec] = {}
    for item in items:
        if "=" not in item:
            raise StudyError(
                f"--vary {item!r}: expected KEY=SPREAD (KEY=X or KEY=A:B), "
                f"KEY one of {', '.join(VARY_KEYS)}"
            )
        key, _, value = (s.strip() for s in item.partition("="))
        if key not in KEYS:
            raise StudyError(f"--vary: unknown key {key!r}; allowed keys: {', '.join(VARY_KEYS)}")
        if key in specs:
            raise StudyError(f"--vary: key {key!r} is given twice")
        specs[key] = _parse_one(KEYS[key], value)
    return tuple(specs[k] for k in VARY_KEYS if k in specs)


def _parse_one(info: VaryKey, value: str) -> VarySpec:
    key = info.name
    parts = value.split(":")
    if len(parts) == 2:
        low = parse_number(parts[0], f"--vary {key} lower bound")
        high = parse_number(parts[1], f"--vary {key} upper bound")
        if not low <= high:
            raise StudyError(f"--vary {key}={value}: the range A:B needs A <= B")
        if (info.lower == "positive" and not low > 0) or (
            info.lower == "nonnegative" and not low >= 0
        ):
            need = "> 0" if info.lower == "positive" else ">= 0"
            raise StudyError(f"--vary {key}={value}: values of {key} must be {need} {info.unit}")
        return VarySpec(key, Form.UNIFORM, low=low, high=high)
    if len(parts) != 1 or not value:
        raise StudyError(f"--vary {key}={value!r}: expected X or A:B ({info.unit})")
    x = parse_number(value, f"--vary {key}")
    if x < 0:
        raise StudyError(f"--vary {key}={value}: the spread X must be >= 0, got {x:g}")
    if info.form is Form.RELATIVE and (x >= 1.0 if info.spread_below_one else x > 1.0):
        bound, keep = ("< 1", "> 0") if info.spread_below_one else ("<= 1", ">= 0")
        raise StudyError(
            f"--vary {key}={value}: the relative spread X must be {bound} (the factor "
            f"1 ± X must stay {keep}); use a range A:B for other values"
        )
    return VarySpec(key, info.form, spread=x)


# --- seeds ------------------------------------------------------------------------------


def _check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise StudyError(f"the study seed must be a whole number >= 0, got {seed!r}")
    return int(seed)


def run_seed(study_seed: int, index: int) -> int:
    """The 63-bit seed of run ``index``: from ``SeedSequence(study_seed, spawn_key=(index,))``.

    Raises
    ------
    StudyError
        ``study_seed`` or ``index`` is not a whole number >= 0.
    """
    ss = np.random.SeedSequence(_check_seed(study_seed), spawn_key=(_check_seed(index),))
    a, b = (int(v) for v in ss.generate_state(2, np.uint32))
    return ((a << 32) | b) >> 1


def _stream(study_seed: int, index: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(study_seed, spawn_key=(index, stream)))


# --- samples ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Sample:
    """One run's sampled parameters and the scenario they make.

    ``values`` are the results' parameter columns; ``scenario`` carries all of them
    (masses, payload, friction, disturbance amplitude and phase offsets, initial error,
    sensor noise and its seed), so a run's scenario file reproduces it.
    """

    index: int
    seed: int
    values: dict[str, float]
    scenario: Scenario


def n_disturbance_terms(base: Scenario) -> int:
    """Number of sinusoids K per joint of the scenario's disturbance table."""
    return int(disturbance_table(_with_disturbance(base)).shape[1])


def _with_disturbance(base: Scenario) -> Scenario:
    return (
        base
        if base.disturbance is not None
        else dataclasses.replace(base, disturbance=ThesisDisturbance(1.0))
    )


def parameter_columns(base: Scenario, specs: Sequence[VarySpec]) -> list[str]:
    """Names of the results' columns for the sampled parameters of ``specs``."""
    cols: list[str] = []
    for spec in specs:
        if spec.key == "disturbance_phase":
            k = n_disturbance_terms(base)
            cols += [f"disturbance_phase_j{j + 1}_f{i + 1}" for j in range(3) for i in range(k)]
        elif spec.key == "initial_error":
            cols += [f"initial_error_{j + 1}" for j in range(3)]
        else:
            cols.append(spec.key)
    if needs_sensor_seed(base, specs):
        cols.append("sensor_seed")
    return cols


def needs_sensor_seed(base: Scenario, specs: Sequence[VarySpec]) -> bool:
    """Whether runs get their own sensor-noise seed (noise is on or varied)."""
    keys = {s.key for s in specs}
    return bool(base.sensor.noise_q or base.sensor.noise_dq or keys & {"noise_q", "noise_dq"})


def check_specs(base: Scenario, specs: Sequence[VarySpec]) -> None:
    """Check that ``specs`` make sense for ``base``.

    Raises
    ------
    StudyError
        Sensor noise on a continuous controller, or a relative disturbance spread on a
        scenario without disturbance.
    """
    keys = {s.key: s for s in specs}
    noise = [k for k in ("noise_q", "noise_dq") if k in keys]
    if noise and base.mode is not ControlMode.SAMPLED:
        raise StudyError(
            f"--vary {noise[0]}: sensor noise acts on a sampled controller, but scenario "
            f"{base.name!r} runs its controller in {base.mode.value!r} mode; use a sampled "
            "scenario such as thesis-circle-digital (controller.mode = 'sampled')"
        )
    spec = keys.get("disturbance_scale")
    if spec is not None and spec.form is Form.RELATIVE and base.disturbance is None:
        raise StudyError(
            f"--vary disturbance_scale={spec.spread:g} is relative to the scenario's "
            f"thesis_scale, which is 0 in {base.name!r}; give a range such as "
            "disturbance_scale=0:1"
        )


def _draw(spec: VarySpec, nominal: float, rng: np.random.Generator, size: int | None) -> Any:
    if spec.form is Form.UNIFORM:
        return rng.uniform(spec.low, spec.high, size)
    x = spec.spread
    if spec.form is Form.RELATIVE:
        return nominal * rng.uniform(1.0 - x, 1.0 + x, size)
    if spec.form is Form.ZERO_TO:
        return rng.uniform(0.0, x, size)
    if spec.form is Form.SYMMETRIC:
        return rng.uniform(-x, x, size)
    if spec.form is Form.NORMAL:
        return rng.normal(0.0, x, size)
    return np.full(size, x) if size is not None else x


def sample(base: Scenario, specs: Sequence[VarySpec], study_seed: int, index: int) -> Sample:
    """Run ``index`` of a study on ``base``: its seed, parameters and scenario.

    Raises
    ------
    StudyError
        A bad seed or index, or ``specs`` that do not fit ``base`` (see :func:`check_specs`).
    ScenarioError
        The sampled scenario is invalid.
    """
    seed = run_seed(study_seed, index)
    check_specs(base, specs)
    values: dict[str, float] = {}
    mismatch = base.mismatch
    disturbance = base.disturbance
    sensor = base.sensor
    friction = base.friction
    initial_error = None
    phase_offset = None
    for spec in specs:
        rng = _stream(int(study_seed), int(index), KEYS[spec.key].key_id)
        key = spec.key
        if key in ("mass_scale", "inertia_scale", "damping_scale"):
            v = float(_draw(spec, getattr(mismatch, key), rng, None))
            mismatch = dataclasses.replace(mismatch, **{key: v})
            values[key] = v
        elif key == "payload":
            v = float(_draw(spec, mismatch.payload, rng, None))
            mismatch = dataclasses.replace(mismatch, payload=v)
            values[key] = v
        elif key == "disturbance_scale":
            nominal = base.disturbance.scale if base.disturbance is not None else 0.0
            v = float(_draw(spec, nominal, rng, None))
            disturbance = ThesisDisturbance(v)
            values[key] = v
        elif key == "disturbance_phase":
            k = n_disturbance_terms(base)
            phase_offset = np.asarray(_draw(spec, 0.0, rng, 3 * k), dtype=float).reshape(3, k)
            for j in range(3):
                for i in range(k):
                    values[f"disturbance_phase_j{j + 1}_f{i + 1}"] = float(phase_offset[j, i])
        elif key == "initial_error":
            initial_error = np.asarray(_draw(spec, 0.0, rng, 3), dtype=float)
            for j in range(3):
                values[f"initial_error_{j + 1}"] = float(initial_error[j])
        elif key == "coulomb_friction":
            base_friction = base.friction or Friction()
            v = float(_draw(spec, base_friction.coulomb, rng, None))
            friction = dataclasses.replace(base_friction, coulomb=v)
            values[key] = v
        else:  # noise_q, noise_dq
            v = float(_draw(spec, getattr(sensor, key), rng, None))
            sensor = dataclasses.replace(sensor, **{key: v})  # type: ignore[arg-type]
            values[key] = v
    if needs_sensor_seed(base, specs):
        sensor_seed = int(_stream(int(study_seed), int(index), _SENSOR_STREAM).integers(2**31))
        sensor = dataclasses.replace(sensor, seed=sensor_seed)
        values["sensor_seed"] = sensor_seed
    error = base.initial_error
    if initial_error is not None:
        error = (
            error[0] + float(initial_error[0]),
            error[1] + float(initial_error[1]),
            error[2] + float(initial_error[2]),
        )
    phase = base.disturbance_phase
    if phase_offset is not None:
        phase = tuple(tuple(float(v) for v in row) for row in phase_offset)
    scenario = dataclasses.replace(
        base,
        name=f"{base.name}-run{index}",
        mismatch=mismatch,
        disturbance=disturbance,
        sensor=sensor,
        friction=friction,
        initial_error=error,
        disturbance_phase=phase,
    )
    return Sample(index, seed, values, scenario)


def describe(specs: Sequence[VarySpec]) -> list[dict[str, Any]]:
    """``specs`` as JSON-ready dictionaries (for ``study.json``)."""
    return [{"key": s.key, "text": s.text, "form": s.form.value} for s in specs]


def spec_texts(specs: Sequence[VarySpec]) -> list[str]:
    """The options that :func:`parse_vary` turns back into ``specs``."""
    return [s.text for s in specs]


def vary_help() -> str:
    """One-line summary of the keys for the CLI's help."""
    return ", ".join(f"{k} [{v.unit}]" for k, v in KEYS.items())
