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


def test_subset_estimates_on_the_cluster_give_the_numbers_in_turn(tmp_path, cluster):
    """``mops assess --method subset --backend dask``: the quantities' estimates on the cluster's workers,
    which load the run folder and write its records; every number as in turn (one job)."""
    import shutil

    import yaml

    from mops.commands.assess import subset
    from mops.runfile import load_run

    root = Path(__file__).resolve().parents[1]
    run_file = yaml.safe_load(load_run(root / "setups/autoland.yaml").resolved)
    run_file["assessment"]["args"] = {"duration": 20.0, "x_start": -700.0}
    out = {}
    for backend, scheduler in (("loky", None), ("dask", cluster.scheduler_address)):
        folder = tmp_path / backend
        folder.mkdir()
        (folder / "run.yaml").write_text(yaml.safe_dump(run_file, sort_keys=False))
        shutil.copy(root / "setups/results/autoland.result.json", folder / "result.json")
        with pytest.MonkeyPatch.context() as m:
            m.setattr(subset, "SUBSET_PROBE_N", 100)
            out[backend] = subset.assess_subset(folder, target_cov=0.9, max_landings=400, normal=False, stream=None,
                                                quantities=["xtd_high_m", "vztd_ms"], backend=backend,
                                                scheduler=scheduler, jobs=2 if backend == "dask" else 1)
    assert out["loky"].landings_total == out["dask"].landings_total > 0
    for one, two in zip(out["loky"].rows, out["dask"].rows, strict=True):
        assert [one[k] for k in ("p", "cov", "p95", "landings", "levels")] == \
               [two[k] for k in ("p", "cov", "p95", "landings", "levels")]
    assert sorted(p.name for p in (tmp_path / "dask" / "assess" / "subset" / "seed2").iterdir()) == \
           ["level0_n100", "vztd_ms_n100", "xtd_high_m_n100"]


def test_a_subset_estimate_larger_than_a_dask_worker_is_refused(tmp_path, cluster, monkeypatch):
    """``--backend dask``: an estimate that would pass a worker's memory limit (the nanny would restart the
    worker, and the cluster retry it, hours in) is refused with the limit before anything is flown."""
    import shutil

    import yaml

    from mops.commands.assess import memory, subset
    from mops.runfile import load_run

    root = Path(__file__).resolve().parents[1]
    run_file = yaml.safe_load(load_run(root / "setups/autoland.yaml").resolved)
    run_file["assessment"]["args"] = {"duration": 20.0, "x_start": -700.0}
    (tmp_path / "run.yaml").write_text(yaml.safe_dump(run_file, sort_keys=False))
    shutil.copy(root / "setups/results/autoland.result.json", tmp_path / "result.json")
    with distributed.Client(cluster) as client:
        limit = memory.dask_worker_bytes(client)
    assert limit is not None  # a local cluster's workers share the machine's memory
    monkeypatch.setattr(subset, "SUBSET_PROBE_N", 100)
    monkeypatch.setattr(memory, "estimate_bytes", lambda n, dimension: 2.0 * limit)
    monkeypatch.setattr(memory, "available_bytes", lambda: 4.0 * limit)  # this machine's would hold it
    with pytest.raises(subset.AssessError, match=f"limit of a Dask worker \\({limit / 1e9:.1f} GB\\): xtd_high_m"):
        subset.assess_subset(tmp_path, target_cov=0.9, max_landings=400, normal=False, stream=None,
                             quantities=["xtd_high_m", "vztd_ms"], backend="dask",
                             scheduler=cluster.scheduler_address, jobs=2)
    assert not list(tmp_path.rglob("*.np[yz]"))
