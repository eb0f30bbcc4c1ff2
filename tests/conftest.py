"""Test-suite configuration: reproducible property tests.

Hypothesis runs the ``deterministic`` profile by default (and under ``CI``): examples
derived from each test's source rather than drawn at random, and no example database,
so a fresh clone runs the same examples every time and a failure found once is not
replayed from ``.hypothesis/`` on every later run. ``HYPOTHESIS_PROFILE=explore`` brings
back random search with the database, to look for new counterexamples locally (a
counterexample found that way belongs in the test as an ``@example``).
"""

from __future__ import annotations

import dataclasses
import os

import pytest
from hypothesis import settings

import deltarobot as dr

settings.register_profile("deterministic", derandomize=True, database=None, print_blob=True)
settings.register_profile("ci", parent=settings.get_profile("deterministic"))
settings.register_profile("explore", derandomize=False)

settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "deterministic")
)


@pytest.fixture(scope="module")
def base():
    """thesis-circle shortened to 2.5 s, the shortest run the metrics' window allows."""
    return dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.5)


@pytest.fixture(scope="module")
def result():
    """A 2.2 s run of thesis-circle (the metrics, written by ``save``, need t > 2 s)."""
    return dr.simulate(dataclasses.replace(dr.load_scenario("thesis-circle"), duration=2.2))


@pytest.fixture(scope="module")
def saved(result, tmp_path_factory):
    """``result``'s run folder."""
    return result.save(tmp_path_factory.mktemp("run") / "circle")
