"""The notebooks run top to bottom on a freshly recorded run and on a half-finished one."""

import os
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from mops.commands.runner import run
from test_explore import half_finished

NOTEBOOKS = Path(__file__).parent.parent / "notebooks"


@pytest.mark.parametrize("finished", [True, False])
def test_explore_run_notebook_executes(toy_run, tmp_path, monkeypatch, finished):
    out = tmp_path / "run"
    if finished:
        run(toy_run(), out, report=False, progress=None)
    else:
        half_finished(toy_run, out, monkeypatch)
    monkeypatch.setenv("MOPS_RUN_DIR", str(out))
    monkeypatch.setenv("PYTHONPATH", str(Path(__file__).parent) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    nb = nbformat.read(NOTEBOOKS / "explore_run.ipynb", as_version=4)
    NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert f"run toy: {2 if finished else 1} steps completed ({'finished' if finished else 'half-finished'})" in text
    assert "replay reproduces the recorded raw criteria bit for bit: True" in text
    # the brush set from code selects what the ranges say (mops.commands.explore.select, tested in test_explore)
    assert "recorded evaluations with first.left c^ in [0, 1]" in text
