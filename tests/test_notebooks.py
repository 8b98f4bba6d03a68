"""The notebooks run top to bottom on a freshly recorded run."""

import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from mops.runner import run

NOTEBOOKS = Path(__file__).parent.parent / "notebooks"


def test_explore_run_notebook_executes(toy_run, tmp_path, monkeypatch):
    out = tmp_path / "run"
    result = run(toy_run(), out, report=False, progress=None)
    monkeypatch.setenv("MOPS_RUN_DIR", str(out))
    monkeypatch.setenv("PYTHONPATH", str(Path(__file__).parent) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    nb = nbformat.read(NOTEBOOKS / "explore_run.ipynb", as_version=4)
    NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    # what the notebook shows is what the run returned: one history row per evaluation, the step figures
    n_evals = sum(s["nfev"] for s in result["steps"])
    assert f"run toy: 2 steps, {n_evals} recorded evaluations" in text
    for s in result["steps"]:
        assert f"min-max {s['minmax']:.4g}  feasible {s['feasible']}  {s['nfev']} evaluations" in text, s["name"]
        assert ", ".join(f"{k} = {v:.5g}" for k, v in s["tunables"].items()) in text, s["name"]
    table = [o["data"]["text/markdown"] for o in outputs if "text/markdown" in o.get("data", {})]
    last = result["steps"][-1]
    assert len(table) == 1 and f"## Step {last['name']} ({last['solver']}, {last['nfev']} evaluations)" in table[0]
    # both matplotlib figures (convergence, trade-off) were drawn
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 2
