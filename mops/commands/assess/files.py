"""``RUN_DIR/assess/``: the assessment's tables (markdown and JSON), the failed and closest landings and the
figures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from mops.commands.assess.figure import FIGURE_DPI, exceedance_figure
from mops.commands.assess.normal import Assessment
from mops.commands.assess.subset import SubsetAssessment
from mops.commands.assess.tables import closest_table, limits_table, subset_table
from mops.commands.explore import view_for

__all__ = ["write", "write_subset"]


def write(a: Assessment, run_dir: str | Path) -> list[Path]:
    """Write ``assess/`` (module doc) and return the files written."""
    import matplotlib.pyplot as plt

    out = Path(run_dir) / "assess"
    out.mkdir(exist_ok=True)
    files = []

    def put(name: str, text: str) -> None:
        (out / name).write_text(text)
        files.append(out / name)

    def save(name: str, fig: Any) -> None:
        fig.savefig(out / name, dpi=FIGURE_DPI)
        plt.close(fig)
        files.append(out / name)

    put("limits.md", limits_table(a))
    put("limits.json", json.dumps({"run": a.run, "step": a.step, "case": a.case, "design": a.design,
                                   "summary": a.summary, "quantities": a.rows, "probabilities": a.probabilities,
                                   "seconds": a.seconds}, indent=1) + "\n")
    put("failed.json", json.dumps(a.failed) + "\n")
    put("closest.md", closest_table(a))
    put("closest.json", json.dumps(a.closest, indent=1) + "\n")
    save("exceedance.png", exceedance_figure(a))
    save("touchdowns.png", view_for(a.result, a.function)(a.result))
    for name, hist in a.histories.items():
        fig = view_for(hist)(hist)
        fig.suptitle(f"{name}: the {len(a.closest[name])} landings closest to its limit (seed {a.seed})", fontsize=10)
        save(f"closest_{name}.png", fig)
    return files



def write_subset(a: SubsetAssessment, run_dir: str | Path) -> list[Path]:
    """Write ``subset.md`` and ``subset.json`` into ``RUN_DIR/assess/`` and, with the normal-model assessment beside,
    its files with the exceedance panels carrying the subset estimates."""
    out = Path(run_dir) / "assess"
    out.mkdir(exist_ok=True)
    files = []
    if a.normal is not None:
        a.normal.subset = {r["quantity"]: r for r in a.rows}
        files += write(a.normal, run_dir)
    (out / "subset.md").write_text(subset_table(a))
    (out / "subset.json").write_text(json.dumps({"run": a.run, "step": a.step, "case": a.case, "seed": a.seed,
                                                 "target_cov": a.target_cov, "max_landings": a.max_landings,
                                                 "summary": a.summary, "quantities": a.rows,
                                                 "seconds": a.seconds}, indent=1) + "\n")
    return [out / "subset.md", out / "subset.json", *files]
