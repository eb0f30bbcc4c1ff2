"""The documentation's examples run: the README's Python and CLI blocks, the scenario file."""

import dataclasses
import re
import shlex
import tomllib
import warnings
from pathlib import Path

import pytest

from deltarobot.cli import main
from deltarobot.errors import ResultWarning
from deltarobot.scenarios import scenario_from_dict
from deltarobot.sim import simulate

ROOT = Path(__file__).resolve().parents[1]


def blocks(path: Path, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", path.read_text(), re.S)


def test_scenario_reference_example_loads_and_runs():
    (block,) = blocks(ROOT / "docs" / "scenarios.md", "toml")
    sc = scenario_from_dict(tomllib.loads(block), "docs/scenarios.md")
    assert sc.payload is not None and sc.sensor.counts_per_rev == 2**20
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResultWarning)  # never at the torque limit after 2 s
        res = simulate(dataclasses.replace(sc, duration=3.0))
    assert max(res.metrics.rms_joint_error_rad) < 5e-4  # it runs well: precise and smooth
    assert res.metrics.chattering_Nm_per_s < 50


DOCS_WITH_CODE = sorted(
    p.relative_to(ROOT).as_posix()
    for p in [ROOT / "README.md", *(ROOT / "docs").glob("*.md")]
    if blocks(p, "python")
)


@pytest.mark.parametrize("doc", DOCS_WITH_CODE)
def test_python_examples_in_the_docs_run(doc, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}  # a page's examples build on each other
    for source in blocks(ROOT / doc, "python"):
        exec(compile(source, doc, "exec"), namespace)


def test_readme_has_a_python_example():
    assert "README.md" in DOCS_WITH_CODE


def readme_commands() -> list[str]:
    cmds = []
    for block in blocks(ROOT / "README.md", "console"):
        cmds += [line[2:] for line in block.splitlines() if line.startswith("$ deltarobot")]
    return cmds


@pytest.mark.parametrize("command", readme_commands())
def test_readme_commands_run(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = shlex.split(command)[1:]
    assert main(argv) == 0
