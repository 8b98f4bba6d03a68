"""The example and the flutter application give the same result.json with batching on as off.

"Off" is the same run file with its analyses marked ``cost: expensive`` and one job: the block size
NOMAD gets is a property of the run file (n + 1 points when an analysis is batched or expensive, 1
otherwise), so this pair differs in how the analyses are called and nothing else.
"""

import json
from pathlib import Path

import pytest

from conftest import reproducible
from mops.commands.runner import run

SETUPS = Path(__file__).parents[1] / "setups"
FORMS = {
    "example.yaml": ("setups.example", ["linear_loop", "step_response"]),
    "flutter_damping.yaml": ("setups.flutter", ["closed_loop", "alpha0_step"]),
}
BUDGETS = {  # shorter steps for the test (both solvers, several NOMAD blocks and SQP starts stay)
    "flutter_damping.yaml": {"max_evals: 300, options: {starts: 4}": "max_evals: 80, options: {starts: 2}",
                             "max_evals: 500": "max_evals: 80"},
}


def _variant(name: str, batched: bool) -> str:
    module, functions = FORMS[name]
    text = (SETUPS / name).read_text()
    for fn in functions:
        old = f'function: "{module}:{fn}"'
        assert text.count(old) == 1, old
        text = text.replace(old, f'function: "batched_forms:{fn}", batched: true' if batched
                            else f'{old}, cost: expensive')
    for old, short in BUDGETS.get(name, {}).items():
        assert text.count(old) == 1, old
        text = text.replace(old, short)
    old = "modules: ["
    assert text.count(old) == 1
    return text.replace(old, "modules: [batched_forms, ")


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(FORMS))
def test_result_json_is_the_same_batched_and_not(name, tmp_path):
    results = {}
    for batched in (False, True):
        path = tmp_path / f"{batched}.yaml"
        path.write_text(_variant(name, batched))
        run(path, tmp_path / f"out{batched}", report=False, progress=None)
        results[batched] = json.loads((tmp_path / f"out{batched}" / "result.json").read_text())
    off, on = results[False], results[True]
    assert off.pop("sha256") != on.pop("sha256")  # the run files differ in the analyses' form only
    assert on.pop("machine").keys() == off.pop("machine").keys()  # measured: load averages differ
    assert reproducible(on) == reproducible(off) and on.keys() == off.keys()  # bit for bit: every number of every step
    assert any(s["solver"] == "pattern" for s in on["steps"])
