"""A re-evaluated design hands back every analysis result, however large, and the evaluator keeps none."""

from __future__ import annotations

import numpy as np

from mops.record.reader import evaluate_design

NOMINAL_BYTES = 2**31  # 2 GiB as numpy counts it: above the evaluator's former 1 GiB result bound


def big(tunables, case):
    """A result whose array reports 2 GiB (a broadcast view of one float: 8 bytes of memory)."""
    return {"a": tunables["a"], "trace": np.broadcast_to(np.full(1, tunables["a"]), (NOMINAL_BYTES // 8,))}


def first_value(result):
    """The first sample of the result's trace (unit: -)."""
    return float(result["trace"][0])


RUN = f"""\
run: big
modules: [{__name__}]
tunables:
  a: {{start: 0.5, lower: -2.0, upper: 2.0, unit: "-"}}
cases:
  nominal: {{params: {{}}}}
analyses:
  big: {{function: "{__name__}:big"}}
setups:
  s:
    tunables: [a]
    criteria:
      first: {{analysis: big, function: "{__name__}:first_value", unit: "-"}}
steps:
  - {{name: one, setups: [s], solver: {{method: sqp}}}}
"""


def test_a_result_over_a_gibibyte_comes_back_from_a_reevaluation(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text(RUN)
    again = evaluate_design(path, {"a": 0.75})
    trace = again.results[("big", "nominal")]["trace"]
    assert trace.nbytes == NOMINAL_BYTES and trace[-1] == 0.75
    assert [c.value for c in again.criteria] == [0.75]
