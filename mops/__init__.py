"""mops: multi-objective min-max tuning of control laws over model cases.

The public entry points: :func:`solve_minmax` (a generic min-max solver), :func:`run` (a YAML run
file end to end), and the ``mops`` command line.
"""

from mops.solvers.minmax import MinmaxResult, solve_minmax
from mops.commands.runner import run

__all__ = ["solve_minmax", "MinmaxResult", "run"]
