"""The --vary grammar, its errors, and reproducible per-run seeds and samples."""

import math

import numpy as np
import pytest

from deltarobot.scenarios import load_scenario
from deltarobot.studies import StudyError, parse_vary, run_seed, sample
from deltarobot.studies.sampling import VARY_KEYS, Form, parameter_columns, parse_number


def test_grammar_forms_and_pi():
    specs = parse_vary(
        ["payload=0:0.5", "mass_scale=0.2", "disturbance_phase=pi/2", "initial_error=0.01"]
    )
    by = {s.key: s for s in specs}
    # canonical order, not the order given
    assert [s.key for s in specs] == [k for k in VARY_KEYS if k in by]
    assert by["payload"].form is Form.UNIFORM and (by["payload"].low, by["payload"].high) == (
        0,
        0.5,
    )
    assert by["mass_scale"].form is Form.RELATIVE and by["mass_scale"].spread == 0.2
    assert by["disturbance_phase"].spread == pytest.approx(math.pi / 2)
    assert by["initial_error"].form is Form.NORMAL
    assert parse_number("-0.5*pi") == pytest.approx(-0.5 * math.pi)
    # a spec prints back to text that parses to itself
    assert parse_vary([s.text for s in specs]) == specs


@pytest.mark.parametrize(
    ("option", "message"),
    [
        ("masses=0.2", r"unknown key 'masses'; allowed keys: mass_scale, inertia_scale"),
        ("mass_scale", r"expected KEY=SPREAD .* KEY one of mass_scale"),
        ("mass_scale=1.2", r"mass_scale=1.2: the relative spread X must be < 1"),
        ("disturbance_scale=1.5", r"disturbance_scale=1.5: the relative spread X must be <= 1"),
        ("payload=0.5:0", r"payload=0.5:0: the range A:B needs A <= B"),
        ("payload=-1:0", r"values of payload must be >= 0 kg"),
        ("mass_scale=0:2", r"values of mass_scale must be > 0"),
        ("noise_q=-1e-4", r"noise_q=-1e-4: the spread X must be >= 0"),
        ("disturbance_phase=2pi", r"disturbance_phase: '2pi' is not a finite number"),
        ("initial_error=0:1:2", r"initial_error='0:1:2': expected X or A:B"),
        ("payload=__import__('os')", r"is not a finite number"),
    ],
)
def test_vary_errors_name_key_and_allowed(option, message):
    with pytest.raises(StudyError, match=message):
        parse_vary([option])


def test_repeated_key_is_an_error():
    with pytest.raises(StudyError, match="'payload' is given twice"):
        parse_vary(["payload=0.1", "payload=0:0.2"])


def test_noise_needs_a_sampled_controller(base):
    with pytest.raises(StudyError, match=r"noise_q: sensor noise acts on a sampled controller"):
        sample(base, parse_vary(["noise_q=1e-4"]), 0, 0)


def test_seeds_distinct_and_reproducible():
    seeds = [run_seed(42, i) for i in range(2000)]
    assert len(set(seeds)) == len(seeds)
    assert seeds == [run_seed(42, i) for i in range(2000)]
    assert all(0 <= s < 2**63 for s in seeds)
    # an independent derivation from SeedSequence spawn
    child = np.random.SeedSequence(42).spawn(3)[2]
    a, b = (int(v) for v in child.generate_state(2, np.uint32))
    assert seeds[2] == ((a << 32) | b) >> 1
    assert run_seed(43, 0) != run_seed(42, 0)


def test_samples_depend_on_seed_index_and_key_only(base):
    one = parse_vary(["mass_scale=0.2", "payload=0:0.5"])
    two = parse_vary(["payload=0:0.5", "disturbance_scale=0.5", "mass_scale=0.2"])
    for i in range(5):
        a, b = sample(base, one, 7, i), sample(base, two, 7, i)
        assert a.values["mass_scale"] == b.values["mass_scale"]
        assert a.values["payload"] == b.values["payload"]
        assert a.seed == b.seed == run_seed(7, i)
    assert sample(base, one, 7, 3).values != sample(base, one, 8, 3).values


def test_sample_ranges_and_scenario(base):
    specs = parse_vary(
        ["mass_scale=0.2", "payload=0:0.5", "disturbance_scale=0.5", "disturbance_phase=pi",
         "initial_error=0.01"]
    )  # fmt: skip
    draws = [sample(base, specs, 1, i) for i in range(300)]
    mass = np.array([d.values["mass_scale"] for d in draws])
    assert 0.8 <= mass.min() and mass.max() <= 1.2 and mass.std() > 0.08
    pay = np.array([d.scenario.mismatch.payload for d in draws])
    assert 0 <= pay.min() and pay.max() <= 0.5
    scale = np.array([d.scenario.disturbance.scale for d in draws])
    assert 0.5 <= scale.min() and scale.max() <= 1.5
    phase = np.concatenate([np.ravel(d.scenario.disturbance_phase) for d in draws])
    assert -math.pi <= phase.min() and phase.max() <= math.pi
    err = np.concatenate([d.scenario.initial_error for d in draws])
    assert 0.008 < err.std() < 0.012  # N(0, 0.01²)
    d = draws[0]
    assert d.scenario.mismatch.mass_scale == d.values["mass_scale"]
    cols = parameter_columns(base, specs)
    assert list(d.values) == cols
    assert "disturbance_phase_j3_f2" in cols and "initial_error_3" in cols


def test_coulomb_friction_key_reaches_the_plant():
    from deltarobot.studies.sampling import parse_vary, sample

    base = load_scenario("thesis-circle")
    (spec,) = parse_vary(["coulomb_friction=0.4"])
    drawn = [sample(base, [spec], 3, i) for i in range(20)]
    values = [d.values["coulomb_friction"] for d in drawn]
    assert all(0.0 <= v <= 0.4 for v in values) and len(set(values)) == 20
    assert all(d.scenario.friction.coulomb == d.values["coulomb_friction"] for d in drawn)
