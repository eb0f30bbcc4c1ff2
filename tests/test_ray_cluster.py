"""Ray as users run it: ``ray start --head`` and ``ray start --address`` on 127.0.0.1, a
study with ``--backend ray --ray-address`` and the local backend's results byte for byte;
the cluster example of docs/studies.md is a valid Ray cluster config.

The two nodes live in a loopback-only network namespace (tests/ray_two_nodes.py says
why); where one cannot be made, the test says so and skips.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from ray_two_nodes import namespace_problem, run_isolated

ROOT = Path(__file__).resolve().parents[1]
N = 8  # runs of one chunk each: both single-CPU nodes get some

#: the line of report.md that says how long this session's runs took (a timing)
TIMING = re.compile(rb"^- this session ran .*\n", re.M)


def _files(folder: Path) -> dict[str, bytes]:
    """Every file of a study folder by its relative path, the timing line of report.md
    left out (the only content that differs between two runs of the same study)."""
    found = {}
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        data = path.read_bytes()
        found[path.relative_to(folder).as_posix()] = (
            TIMING.sub(b"", data) if path.name == "report.md" else data
        )
    return found


@pytest.mark.slow
def test_a_study_on_two_ray_nodes_gives_the_local_backends_files(tmp_path):
    pytest.importorskip("ray", reason="the ray extra is not installed")
    problem = namespace_problem()
    if problem:
        pytest.skip(problem)
    report = run_isolated(tmp_path, ["--n", str(N), "--chunk", "1"], timeout=300)
    logs = "\n".join(report["logs"].values())

    assert report["interfaces"] == ["lo"]  # nothing of the cluster reachable from outside
    nodes = report["nodes"]
    assert len(nodes) == 2, f"the second node did not join:\n{logs}"
    assert report["nodes_after"] == nodes  # both alive to the end

    for backend in ("ray", "local"):
        run = report[backend]
        assert run["returncode"] == 0, f"{backend}: {run['stdout']}\n{run['stderr']}\n{logs}"
    assert "--ray-address" in report["ray"]["cmd"]

    # the chunks ran on both nodes, none elsewhere
    (line,) = [x for x in report["ray"]["stdout"].splitlines() if x.startswith("ray: ")]
    placed = re.fullmatch(rf"ray: {N} chunks ran on 2 nodes \((\w+): (\d+), (\w+): (\d+)\)", line)
    assert placed, line
    ids, counts = placed.groups()[::2], [int(c) for c in placed.groups()[1::2]]
    assert sorted(ids) == sorted(node[:8] for node in nodes) and min(counts) >= 1

    ray_files, local_files = _files(tmp_path / "ray"), _files(tmp_path / "local")
    assert {"results.csv", "summary.csv", "study.json", "report.md"} <= set(ray_files)
    assert ray_files.keys() == local_files.keys()
    differ = [name for name in ray_files if ray_files[name] != local_files[name]]
    assert not differ, f"the ray backend's files differ from the local one's: {differ}"

    # every process of the namespace was in the two process groups, and none is left
    groups = set(report["groups"].values())
    strays = [p for p in report["processes"] if p["pgid"] not in groups]
    assert not strays, f"processes outside the nodes' process groups: {strays}"
    assert report["left"] == [], f"left running after the stop: {report['left']}"


def test_the_cluster_example_is_a_valid_ray_cluster_config():
    yaml = pytest.importorskip("yaml", reason="no PyYAML (it comes with the ray extra)")
    util = pytest.importorskip("ray.autoscaler._private.util", reason="no Ray autoscaler")
    config = yaml.safe_load((ROOT / "examples" / "ray-cluster.yaml").read_text())
    util.validate_config(util.prepare_config(config))  # Ray's own schema and defaults
    assert set(config["available_node_types"]) == {config["head_node_type"], "worker"}
    assert any("deltarobot[ray]" in cmd for cmd in config["setup_commands"])
    assert "ray start --head --port=6379" in " ".join(config["head_start_ray_commands"])
    assert "ray start --address=$RAY_HEAD_IP:6379" in " ".join(config["worker_start_ray_commands"])
    bad = {**config, "head_node_type": "nowhere"}
    with pytest.raises(ValueError, match="head_node_type"):  # the check can fail
        util.validate_config(util.prepare_config(bad))
