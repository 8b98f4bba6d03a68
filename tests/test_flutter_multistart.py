"""Multi-start SQP on flutter step 1: the same min-max value whatever the order of the tunables.

The passive criteria (DZmax, H2bend) and the analysis only they need are left out: they cost four
fifths of an evaluation and the optimiser never sees them. ``mops bench flutter`` takes the full step
over all 24 orders (``order_spread``).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from mops.commands.runner import run

RUN_FILE = Path(__file__).resolve().parents[1] / "setups" / "flutter_damping.yaml"
ORDERS = [(0, 1, 2, 3), (3, 2, 1, 0), (1, 3, 0, 2)]


def _step_one(tmp_path: Path, order: tuple[int, ...], starts: int) -> dict:
    spec = yaml.safe_load(RUN_FILE.read_text())
    setup = spec["setups"]["flutter"]
    setup["tunables"] = [setup["tunables"][i] for i in order]
    setup["criteria"] = {k: c for k, c in setup["criteria"].items() if c.get("role") != "passive"}
    used = {c["analysis"] for c in setup["criteria"].values()}
    spec["analyses"] = {k: a for k, a in spec["analyses"].items() if k in used}
    spec["steps"] = spec["steps"][:1]
    spec["steps"][0]["solver"] = {"method": "sqp", "max_evals": 300, "options": {"starts": starts}}
    spec["report"] = {"figures": []}
    path = tmp_path / f"order{''.join(map(str, order))}_{starts}.yaml"
    path.write_text(yaml.safe_dump(spec))
    return run(path, tmp_path / path.stem, report=False, progress=None)["steps"][0]


def test_four_starts_agree_over_tunable_orders(tmp_path):
    multi = [_step_one(tmp_path, o, 4) for o in ORDERS]
    firsts = [s["starts"][0]["minmax"] for s in multi]  # start 0: from x0
    values = [s["minmax"] for s in multi]
    assert max(values) - min(values) <= 0.01, values
    assert max(values) <= min(firsts) + 1e-9, (values, firsts)
    for step in multi:
        assert len(step["starts"]) == 4 and all(s["nfev"] <= 300 for s in step["starts"])
        assert step["minmax"] == min(s["minmax"] for s in step["starts"] if s["feasible"])
        assert sorted(step["starts"][1]["tunables"]) == ["k_h", "k_hdot", "k_theta", "k_thetadot"]
        best = min((s for s in step["starts"] if s["feasible"]), key=lambda s: s["minmax"])
        assert step["tunables"] == best["tunables"]  # physical values of the start that gave the result
