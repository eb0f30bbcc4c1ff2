"""The hostile-input audit (issue 10): bad inputs and faults against the CLI and the API.

The cases are tables (tests/hostile_cases_cli.py, tests/hostile_cases_scenario.py,
tests/hostile_cases_api.py), replayed and graded by tests/hostile_harness.py: each must
end in a clean error that names what was wrong (good); an error with a traceback or a
vague message is weak, no error or a file left behind is bad. The audit holds while no
case is bad and at most three are weak; ``pytest -s`` prints the counts and every case
that is not good.
"""

from __future__ import annotations

import os
import time

import hostile_cases_api
import hostile_cases_cli
import hostile_cases_scenario
import pytest
from hostile_harness import replay, summary

CASES = [*hostile_cases_cli.CASES, *hostile_cases_scenario.CASES, *hostile_cases_api.CASES]
MAX_WEAK = 3


def test_the_cases_are_many_and_distinct():
    names = [(c.kind, c.name) for c in CASES]
    assert len(names) == len(set(names)), "two cases share a name"
    keys = [(c.argv, c.call, c.setup) for c in CASES]  # a file case: its setup writes it
    assert len(keys) == len(set(keys)), "two cases are the same input"
    assert len(CASES) >= 150
    assert {c.kind for c in CASES} == {"cli", "api"}


def test_hostile_inputs_fail_cleanly(tmp_path, capsys, monkeypatch):
    # a budget that a blow-up would pass at once: the estimate is refused, not allocated
    monkeypatch.setenv("DELTAROBOT_MAX_MEMORY", "2G")
    verdicts = []
    for i, case in enumerate(CASES):
        start = time.perf_counter()
        verdicts.append(replay(case, tmp_path / f"case{i:03}", capsys))
        if os.environ.get("HOSTILE_TRACE"):  # one line a case, as it goes
            with capsys.disabled():
                took = time.perf_counter() - start
                print(f"{i:3} {took:5.2f} s {verdicts[-1].grade:4} {case.name}: {verdicts[-1].why}")
    report = summary(verdicts)
    with capsys.disabled():
        print(report)
    bad = [v for v in verdicts if v.grade == "bad"]
    weak = [v for v in verdicts if v.grade == "weak"]
    assert not bad, report
    assert len(weak) <= MAX_WEAK, report


@pytest.mark.parametrize("grade", ["good", "weak", "bad"])
def test_the_grades_are_what_they_say(grade, tmp_path, capsys):
    """The harness itself: an exit status 0 is bad, a traceback weak, a named error good."""
    from hostile_harness import api, cli

    case = {
        "good": cli("good", ("ik", "nan", "0", "0"), "nan"),
        "weak": api("weak", lambda tmp: [][1], "x"),
        "bad": cli("bad", ("ik", "0.1", "0.05", "-0.76"), "x"),
    }[grade]
    assert replay(case, tmp_path, capsys).grade == grade
