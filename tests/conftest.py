"""Test-suite configuration: reproducible property tests.

Hypothesis runs the ``deterministic`` profile by default (and under ``CI``): examples
derived from each test's source rather than drawn at random, and no example database,
so a fresh clone runs the same examples every time and a failure found once is not
replayed from ``.hypothesis/`` on every later run. ``HYPOTHESIS_PROFILE=explore`` brings
back random search with the database, to look for new counterexamples locally (a
counterexample found that way belongs in the test as an ``@example``).
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("deterministic", derandomize=True, database=None, print_blob=True)
settings.register_profile("ci", parent=settings.get_profile("deterministic"))
settings.register_profile("explore", derandomize=False)

settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "deterministic")
)
