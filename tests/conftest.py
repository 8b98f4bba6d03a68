"""Shared test fixtures: the toy run file of the engine tests; the site's reference-page generator."""

from __future__ import annotations

import os

# The analyses multiply small matrices (an 8 x 8 expm per flutter step response): OpenBLAS's own threads
# made that 10.6 ms instead of 16 us on this 2-core host under load. The suite's parallel level is
# pytest-xdist's workers; set before numpy is first imported, inherited by the workers and subprocesses.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import textwrap  # noqa: E402
from pathlib import Path

import pytest

TOY_RUN = """\
run: toy
modules: [toy_setup]
tunables:
  a: {start: 1.5, lower: -2.0, upper: 2.0, unit: "-"}
  b: {start: 0.5, lower: -2.0, upper: 2.0, unit: "-"}
  c: {start: 0.5, lower: 0.1, upper: 10.0, scale: log, unit: s}
cases:
  nominal: {params: {k: 1.0}}
  heavy: {grid: {k: [2.0, 3.0]}}
analyses:
  pt: {function: "toy_setup:point"}
  other: {function: "toy_setup:other"}
setups:
  first:
    tunables: [a, b]
    criteria:
      left:  {analysis: pt, function: "toy_setup:sq_dist", args: {a0: 1.0}, unit: "-"}
      right: {analysis: pt, function: "toy_setup:sq_dist", args: {a0: -1.0}, unit: "-"}
  second:
    tunables: [c]
    criteria:
      near: {analysis: pt, function: "toy_setup:sq_dist", args: {c0: 2.0}, unit: "-", cases: [nominal]}
      bpos: {analysis: pt, function: "toy_setup:coord", args: {name: b}, unit: "-",
             good_low: 0.2, bad_low: 0.1, role: inequality}
      sum:  {analysis: other, function: "toy_setup:coord", args: {name: s}, unit: "-", role: passive}
steps:
  - {name: one, setups: [first], cases: [nominal], solver: {method: sqp}}
  - {name: two, setups: [first, second], roles: {"first.*": inequality}, demands: {"first.*": 5.0},
     solver: {method: sqp}}
"""


def reproducible(result: dict) -> list[dict]:
    """The steps of a ``result.json`` content without their ``timings`` (wall times: measured, never
    reproducible), for comparing runs."""
    return [{k: v for k, v in s.items() if k != "timings"} for s in result["steps"]]


def gen_reference():
    """``docs/gen_reference.py`` (it writes the site's generated reference pages; its MkDocs hook checks them), loaded
    as a module."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("gen_reference", Path(__file__).resolve().parents[1] / "docs"
                                                  / "gen_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def toy_run(tmp_path: Path):
    """Write the toy run file (optionally edited) and return its path."""

    def make(text: str = TOY_RUN, name: str = "toy.yaml") -> Path:
        p = tmp_path / name
        p.write_text(textwrap.dedent(text))
        return p

    return make


@pytest.fixture(scope="session")
def compiled_cache(tmp_path_factory) -> Path:
    """One folder for the compiled simulators of the whole session (never the user's cache), shared by
    the pytest-xdist workers: a library is written to a temporary name and renamed into place
    (``models.simulation``), so a worker sees a whole library or none and builds it then itself."""
    if "PYTEST_XDIST_WORKER" not in os.environ:
        return tmp_path_factory.mktemp("compiled")
    shared = tmp_path_factory.getbasetemp().parent / "compiled"
    shared.mkdir(exist_ok=True)
    return shared


@pytest.fixture(scope="session", autouse=True)
def _session_compiled_cache(compiled_cache: Path):
    """Every simulator a test builds without naming a folder goes to the session's, through
    ``$MOPS_CACHE_DIR`` (which the ``mops`` subprocesses inherit): the suite never writes the user's
    ``~/.cache/mops`` and its time never depends on what that holds."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("MOPS_CACHE_DIR", str(compiled_cache))
        yield


def pytest_configure(config: pytest.Config) -> None:
    """Hypothesis keeps its files (e.g. the cache of source constants it writes while collecting) in a
    temporary folder for the session, not in ``.hypothesis/`` of the repository."""
    import tempfile

    from hypothesis.configuration import set_hypothesis_home_dir

    config.hypothesis_home = tempfile.mkdtemp(prefix="mops-hypothesis-")
    set_hypothesis_home_dir(config.hypothesis_home)


def pytest_unconfigure(config: pytest.Config) -> None:
    """Remove the session's Hypothesis folder."""
    import shutil

    if home := getattr(config, "hypothesis_home", None):
        shutil.rmtree(home, ignore_errors=True)
