"""Sampling the uncertain parameters of a Monte Carlo study.

The keys and the ``--vary`` grammar are :mod:`.vary`'s (and importable from here).

Reproducibility: run ``i`` of a study with seed ``S`` draws each key from its own
stream ``SeedSequence(S, spawn_key=(i, KEY_ID[key]))``; so a run's parameters depend
only on ``(S, i, key)``, not on the order of the options, on the other keys, on the
chunking or on how many runs came before (studies can be resumed and extended).
Its ``seed`` column is the 63-bit value :func:`run_seed` derives from ``(S, i)``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._validate import integer
from ..disturbances import ThesisDisturbance
from ..dynamics.friction import Friction
from ..scenarios import ControlMode, Scenario
from ..sim.simulator import disturbance_table
from .errors import StudyError
from .vary import (
    DRIVE_KEYS,
    KEYS,
    VARY_KEYS,
    Form,
    VaryKey,
    VarySpec,
    describe,
    parse_number,
    parse_vary,
    spec_texts,
    vary_help,
)

__all__ = [
    "DRIVE_KEYS",
    "KEYS",
    "VARY_KEYS",
    "Form",
    "Sample",
    "VaryKey",
    "VarySpec",
    "check_specs",
    "describe",
    "n_disturbance_terms",
    "needs_sensor_seed",
    "parameter_columns",
    "parse_number",
    "parse_vary",
    "run_seed",
    "sample",
    "spec_texts",
    "vary_help",
]

FloatArray = NDArray[np.float64]
_SENSOR_STREAM = 100  # stream of the per-run sensor-noise seed


# --- seeds ------------------------------------------------------------------------------


def run_seed(study_seed: int, index: int) -> int:
    """The 63-bit seed of run ``index``: from ``SeedSequence(study_seed, spawn_key=(index,))``.

    Raises
    ------
    StudyError
        ``study_seed`` or ``index`` is not a whole number >= 0.
    """
    seed = integer(study_seed, "the study seed", low=0, error=StudyError)
    ss = np.random.SeedSequence(
        seed, spawn_key=(integer(index, "the run index", low=0, error=StudyError),)
    )
    a, b = (int(v) for v in ss.generate_state(2, np.uint32))
    return ((a << 32) | b) >> 1


def _stream(study_seed: int, index: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(study_seed, spawn_key=(index, stream)))


# --- samples ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Sample:
    """One run's sampled parameters and the scenario they make.

    ``values`` are the results' parameter columns (whole numbers for the integer keys);
    ``scenario`` carries all of them (masses, payload, friction, disturbance amplitude and
    phase offsets, initial error, sensor noise and its seed, delay, drive), so a run's
    scenario file reproduces it.
    """

    index: int
    seed: int
    values: dict[str, float | int]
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
        Sensor noise or delay on a continuous controller, a drive key on a scenario
        without a drive (``[drive] preset = "ideal"``), or a relative disturbance spread
        on a scenario without disturbance.
    """
    keys = {s.key: s for s in specs}
    drive = [k for k in DRIVE_KEYS if k in keys]
    if drive and base.drive.ideal:
        raise StudyError(
            f"--vary {drive[0]}: scenario {base.name!r} has no drive (its [drive] preset is "
            "'ideal', torque mode), so there is no drive parameter to vary; use a scenario "
            "with a [drive] section such as thesis-circle-drive, or set drive.preset"
        )
    sampled = [k for k in ("noise_q", "noise_dq", "delay_cycles") if k in keys]
    if sampled and base.mode is not ControlMode.SAMPLED:
        what = "measurement delay" if sampled[0] == "delay_cycles" else "sensor noise"
        raise StudyError(
            f"--vary {sampled[0]}: {what} acts on a sampled controller, but scenario "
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
    if KEYS[spec.key].integer:
        return _draw_whole(spec, rng)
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


def _draw_whole(spec: VarySpec, rng: np.random.Generator) -> int:
    """A whole number: U{A, …, B}, U{0, …, X} (zero-to) or exactly X (fixed)."""
    if spec.form is Form.UNIFORM:
        return int(rng.integers(round(spec.low), round(spec.high), endpoint=True))
    if spec.form is Form.ZERO_TO:
        return int(rng.integers(0, round(spec.spread), endpoint=True))
    if spec.form is Form.FIXED:
        return round(spec.spread)
    raise StudyError(f"--vary {spec.key}: {spec.form.value!r} cannot draw whole numbers")


#: relative drive keys: the field of ``Drive`` each scales
_DRIVE_FACTORS = {"drive_stiffness": "stiffness", "current_bandwidth": "current_bandwidth"}


def _drive_change(base: Scenario, drive: Any, spec: VarySpec, rng: np.random.Generator) -> Any:
    """``drive`` (the run's drive so far) with ``spec``'s key drawn, and the drawn value."""
    key = spec.key
    if key in _DRIVE_FACTORS:
        field = _DRIVE_FACTORS[key]
        factor = float(_draw(spec, 1.0, rng, None))
        return drive.replace(**{field: getattr(base.drive, field) * factor}), factor
    if key == "drive_backlash":
        v = float(_draw(spec, base.drive.backlash, rng, None))
        return drive.replace(backlash=v), v
    counts = int(_draw(spec, base.drive.encoder_counts, rng, None))  # encoder_counts
    return drive.replace(encoder_counts=counts), counts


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
    values: dict[str, float | int] = {}
    # the fields of ``base`` that this run changes
    changes: dict[str, Any] = {"name": f"{base.name}-run{index}"}

    def current(field: str) -> Any:
        return changes.get(field, getattr(base, field))

    for spec in specs:
        rng = _stream(int(study_seed), int(index), KEYS[spec.key].key_id)
        key = spec.key
        if key in ("mass_scale", "inertia_scale", "damping_scale", "payload"):
            mismatch = current("mismatch")
            v = float(_draw(spec, getattr(mismatch, key), rng, None))
            changes["mismatch"] = dataclasses.replace(mismatch, **{key: v})
            values[key] = v
        elif key == "disturbance_scale":
            nominal = base.disturbance.scale if base.disturbance is not None else 0.0
            v = float(_draw(spec, nominal, rng, None))
            changes["disturbance"] = ThesisDisturbance(v)
            values[key] = v
        elif key == "disturbance_phase":
            k = n_disturbance_terms(base)
            phase = np.asarray(_draw(spec, 0.0, rng, 3 * k), dtype=float).reshape(3, k)
            for j in range(3):
                for i in range(k):
                    values[f"disturbance_phase_j{j + 1}_f{i + 1}"] = float(phase[j, i])
            changes["disturbance_phase"] = tuple(tuple(float(v) for v in row) for row in phase)
        elif key == "initial_error":
            offset = np.asarray(_draw(spec, 0.0, rng, 3), dtype=float)
            for j in range(3):
                values[f"initial_error_{j + 1}"] = float(offset[j])
            changes["initial_error"] = tuple(
                e + float(o) for e, o in zip(base.initial_error, offset, strict=True)
            )
        elif key in DRIVE_KEYS:
            changes["drive"], values[key] = _drive_change(base, current("drive"), spec, rng)
        elif key == "delay_cycles":
            cycles = int(_draw(spec, 0.0, rng, None))
            changes["sensor"] = dataclasses.replace(
                current("sensor"), delay=cycles * base.control_period
            )
            values[key] = cycles
        elif key == "coulomb_friction":
            base_friction = base.friction or Friction()
            v = float(_draw(spec, base_friction.coulomb, rng, None))
            changes["friction"] = dataclasses.replace(base_friction, coulomb=v)
            values[key] = v
        else:  # noise_q, noise_dq
            sensor = current("sensor")
            v = float(_draw(spec, getattr(sensor, key), rng, None))
            changes["sensor"] = dataclasses.replace(sensor, **{key: v})
            values[key] = v
    if needs_sensor_seed(base, specs):
        sensor_seed = int(_stream(int(study_seed), int(index), _SENSOR_STREAM).integers(2**31))
        changes["sensor"] = dataclasses.replace(current("sensor"), seed=sensor_seed)
        values["sensor_seed"] = sensor_seed
    scenario = dataclasses.replace(base, **changes)
    return Sample(index, seed, values, scenario)
