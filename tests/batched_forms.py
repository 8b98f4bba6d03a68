"""Batched forms of the example's and the flutter application's one-pair analyses (for the tests that
run them with ``batched: true``; ``tests/`` is on ``sys.path``)."""

from mops.core.batching import per_pair
from setups import example, flutter

linear_loop = per_pair(example.linear_loop)
step_response = per_pair(example.step_response)
closed_loop = per_pair(flutter.closed_loop)
alpha0_step = per_pair(flutter.alpha0_step)
