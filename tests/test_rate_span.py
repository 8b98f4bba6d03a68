"""The command rate averaged over a span (criteria.time.max_rate_after, ``span``): a quantisation step of a
frame-rate command no longer reads as the rate of a response."""

from __future__ import annotations

import numpy as np
import pytest

from criteria.time import max_rate_after
from criteria.types import TimeResponse

FRAME = 0.02  # [s], the FCC's frame
QUANTUM = 0.0067  # [rad], one step of the aileron command


def _staircase(rate: float) -> TimeResponse:
    t = np.arange(0.0, 10.0 + FRAME / 2, FRAME)
    return TimeResponse(t, {"dA_c": QUANTUM * np.round(rate * t / QUANTUM)})


@pytest.mark.parametrize("rate", [0.02, 0.1, 0.25])
def test_a_quantised_ramp_reads_its_rate_over_a_span(rate: float) -> None:
    resp = _staircase(rate)
    raw = max_rate_after(resp, "dA_c", after=1.2)
    assert raw == pytest.approx(max(QUANTUM / FRAME, rate), rel=0.5)  # a step per frame: q / frame at least
    assert raw >= QUANTUM / FRAME - 1e-9
    spanned = max_rate_after(resp, "dA_c", after=1.2, span=0.1)
    assert abs(spanned - rate) <= QUANTUM / 0.1 + 1e-12  # within one step over the span


def test_one_step_reads_step_over_span() -> None:
    t = np.arange(0.0, 5.0 + FRAME / 2, FRAME)
    resp = TimeResponse(t, {"dA_c": np.where(t >= 3.0, QUANTUM, 0.0)})
    assert max_rate_after(resp, "dA_c", after=1.2) == pytest.approx(QUANTUM / FRAME)
    assert max_rate_after(resp, "dA_c", after=1.2, span=0.1) == pytest.approx(QUANTUM / 0.1)
    with pytest.raises(ValueError, match="span"):
        max_rate_after(resp, "dA_c", after=1.2, span=10.0)
