"""examples/thesis.ipynb runs from top to bottom (nbclient), and is kept without outputs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import deltarobot

nbformat = pytest.importorskip("nbformat", reason="the test extra (nbformat) is not installed")
nbclient = pytest.importorskip("nbclient", reason="the test extra (nbclient) is not installed")

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "thesis.ipynb"


def test_the_notebook_is_stored_without_outputs():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "the notebook has no code"
    stale = [i for i, c in enumerate(code) if c.outputs or c.execution_count is not None]
    assert not stale, f"code cells {stale} hold outputs: strip them before committing"


def test_the_notebook_runs(tmp_path, monkeypatch):
    # the kernel imports this checkout's deltarobot, whatever the working directory
    src = str(Path(deltarobot.__file__).resolve().parents[1])
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([src, os.environ.get("PYTHONPATH", "")]))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 5, "the figures did not render"
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert text.count(" holds ") == 3  # the three claims, checked on the thesis's gains
    assert text.count("does not hold") == 3  # and on the weaker η
    assert list(tmp_path.iterdir()) == []  # it wrote nothing into its working directory
