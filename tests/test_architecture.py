"""The package's shape: no import cycles, small modules, a debuggable pure-Python mode."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import deltarobot

PACKAGE = Path(deltarobot.__file__).resolve().parent
MAX_LINES = 400


def _module_name(path: Path) -> str:
    parts = ["deltarobot", *path.relative_to(PACKAGE).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def import_graph() -> dict[str, set[str]]:
    """Module -> the package modules it imports, anywhere in the file (inside functions
    too); ``from a import b`` counts ``a`` and, where it is a module, ``a.b``."""
    modules = _modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        edges: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                edges.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                    source = f"{base}.{node.module}" if node.module else base
                else:
                    source = node.module or ""
                subs = {f"{source}.{a.name}" for a in node.names} & modules.keys()
                edges.update(subs)
                if not subs or node.module:
                    edges.add(source)
        graph[name] = {e for e in edges if e in modules and e != name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a list of modules, or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_the_import_graph_sees_imports_inside_functions():
    graph = import_graph()
    assert "deltarobot.plants.mujoco" in graph["deltarobot.sim.simulator"]  # lazy import
    assert "deltarobot.sim._compiled" in graph["deltarobot.sim.simulator"]


def test_the_package_has_no_import_cycle():
    assert find_cycle(import_graph()) is None


def test_no_module_is_longer_than_the_limit():
    long = {
        name: n
        for name, path in _modules().items()
        if (n := len(path.read_text().splitlines())) > MAX_LINES
    }
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_numba_disable_jit_runs_the_loop_as_plain_python():
    """NUMBA_DISABLE_JIT=1 (for debuggers and coverage) runs the same kernels as plain
    Python and gives the compiled path's metrics."""
    code = (
        "import dataclasses, json, deltarobot as dr\n"
        "sc = dataclasses.replace(dr.load_scenario('thesis-circle-digital'), duration=2.05)\n"
        "m = dr.simulate(sc).metrics\n"
        "print(json.dumps([*m.rms_joint_error_rad, *m.rms_torque_Nm, m.chattering_Nm_per_s]))\n"
    )
    runs = []
    for disable in ("0", "1"):
        env = {**os.environ, "NUMBA_DISABLE_JIT": disable}
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600
        )
        assert out.returncode == 0, out.stderr[-2000:]
        runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
    compiled, plain = runs
    assert plain == pytest.approx(compiled, rel=1e-9, abs=1e-12)


def test_no_module_takes_a_notebooks_matplotlib_backend():
    """Importing every module leaves matplotlib's backend as the user set it and pyplot
    unloaded: the figures are drawn on Agg canvases of their own."""
    code = (
        "import importlib, pkgutil, sys, matplotlib\n"
        "matplotlib.use('svg')\n"
        "import deltarobot\n"
        "for m in pkgutil.walk_packages(deltarobot.__path__, 'deltarobot.'):\n"
        "    importlib.import_module(m.name)\n"
        "assert matplotlib.get_backend() == 'svg', matplotlib.get_backend()\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=300)


def test_the_cli_parser_does_not_import_the_heavy_libraries():
    """Every command pays what building the parser imports: scipy.signal alone costs about
    a second (it came in with `learn` once)."""
    code = (
        "import sys, deltarobot.cli as cli; cli.build_parser(); "
        "print(sorted(m for m in ('scipy.signal', 'plotly', 'mujoco', 'ray', 'toppra') "
        "if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
