"""The Dask backend on a local cluster: the in-process result, also after a worker dies mid-batch."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from mops.commands.runner import run
from test_solvers import toy

distributed = pytest.importorskip("distributed")



@pytest.fixture(scope="module")
def cluster():
    here = str(Path(__file__).parent)
    env = {"PYTHONPATH": os.pathsep.join([here, *filter(None, [os.environ.get("PYTHONPATH")])])}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  env=env) as c:
        yield c


def _run(tmp_path: Path, name: str, marker: str, **kwargs) -> dict:
    path = tmp_path / f"{name}.yaml"
    analysis = f'"dying_setup:point_or_die", args: {{marker: "{marker}"}}, cost: expensive'
    path.write_text(toy("{method: sqp, max_evals: 60}", analysis, "dying_setup, "))
    return run(path, tmp_path / name, report=False, progress=None, **kwargs)["steps"][0]


def _same(a: dict, b: dict) -> None:
    for key in ("minmax", "tunables", "nfev", "status"):
        assert a[key] == b[key], key


def test_dask_cluster_gives_the_in_process_result(tmp_path, cluster):
    local = _run(tmp_path, "local", "")
    remote = _run(tmp_path, "remote", "", jobs=2, backend="dask", scheduler=cluster.scheduler_address)
    _same(local, remote)
    assert not any(c["failed"] for c in remote["criteria"])


def test_a_worker_that_dies_loses_no_evaluation(tmp_path, cluster):
    local = _run(tmp_path, "local", "")
    marker = tmp_path / "died"
    remote = _run(tmp_path, "dying", str(marker), jobs=2, backend="dask", scheduler=cluster.scheduler_address)
    assert marker.exists()  # a worker did die
    _same(local, remote)
    assert not any(c["failed"] for c in remote["criteria"])
