"""``mops bench batch``: the engine at simulation scale, on the landing set-up (:mod:`setups.landing_standin`).

In one run, side by side: the preparation of the Monte Carlo samples (draws, trimmed starts,
disturbances), the bare compiled simulator on those landings (all cores, no engine), one design's
analysis through the engine (warm), one batch of ``--points`` designs x ``--samples`` landings through
the engine's evaluator in-process and the same batch with two worker processes (``--jobs 2``, warm
workers). Each timing is the median of ``--repeats`` runs, the in-process and the parallel batches
interleaved so that both see the same load. Figures (the ``--json`` line holds exactly these keys):

``points``, ``samples``; ``prep_s`` [s]; ``sim_per_landing_ms`` [ms]; ``single_s``, ``batch_s``,
``batch_jobs2_s`` [s]; ``overhead`` = batch_s / (points samples sim_per_landing) - 1; ``cores_effective``
= CPU seconds of the process / wall seconds during the in-process batch; ``peak_mem_mb`` (this
process's peak resident memory, MB); ``identical``: the criteria of every design of the batch, in-process
and parallel, equal those of its single call bit for bit; ``pass``: overhead <= 0.10,
cores_effective >= 1.7, batch_jobs2_s <= 1.05 batch_s, peak memory < 2 GiB and identical.
Progress and the table go to stderr (with the load average measured under).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from models.bench_sim import peak_resident_mb
from models.scenarios.landing import landing_model
from mops.api import Evaluator, analysis_threads, build_step, load_run
from setups.landing_standin import drawn_samples

__all__ = ["main"]

RUN_FILE = Path(__file__).with_name("landing_standin.yaml")
LIMITS = {"overhead": 0.10, "cores_effective": 1.7, "jobs2_ratio": 1.05, "peak_mem_mb": 2048.0}


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="mops bench batch", description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=16, help="designs in the batch (default 16)")
    ap.add_argument("--samples", type=int, default=400, help="Monte Carlo landings per design (default 400)")
    ap.add_argument("--duration", type=float, default=None, help="simulated time per landing [s] (run file's)")
    ap.add_argument("--x-start", type=float, default=None, help="runway x of the start [m] (run file's)")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per figure (median; default 3)")
    return ap


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main(argv: list[str]) -> dict:
    """Run the benchmark; returns the figures named in the module docstring."""
    a = _parser().parse_args(argv)
    loaded = load_run(RUN_FILE)
    start = {n: t.start for n, t in loaded.config.tunables.items()}
    problem = build_step(loaded, len(loaded.config.steps) - 1, start)  # the 400-landing step
    spec = problem.analyses["mc"]
    args = {**spec.args, "n": a.samples}
    args.update({k: v for k, v in (("duration", a.duration), ("x_start", a.x_start)) if v is not None})
    problem.analyses["mc"] = replace(spec, args=args)
    rng = np.random.default_rng(0)
    points = [problem.space.values(z) for z in rng.uniform(0.0, 1.0, (a.points, len(problem.space.free)))]
    case = problem.cases[next(iter(problem.cases))]

    model = landing_model()
    t0 = time.perf_counter()
    samples = drawn_samples(a.samples, args["seed"], tuple(sorted(case.params.items())))
    prepared = model.prepare_designs(samples, [points[0]], args["duration"], seed=args["seed"], x_start=args["x_start"])
    prep_s = time.perf_counter() - t0
    sim = model.simulator((), prepared.n_frames)
    threads = analysis_threads()
    _log(f"{a.points} designs x {a.samples} landings of {args['duration']:g} s; preparation {prep_s:.2f} s, "
         f"compile/load {sim.compile_s:.2f} s; {threads} threads in-process")
    sim_s = _median_time(lambda: sim.run(prepared.x0, prepared.params, prepared.disturbances, prepared.sample,
                                         n_threads=threads), a.repeats)
    per_landing = sim_s / a.samples

    singles, single_times = [], []
    for p in points:  # warm (compiled, prepared): one design's analysis through the engine
        t0 = time.perf_counter()
        singles.append(Evaluator(problem).evaluate_many([p])[0].values)
        single_times.append(time.perf_counter() - t0)
    single_s = float(np.median(single_times))

    Evaluator(problem, jobs=2).evaluate_many(points[:2])  # warm workers: compiled model and preparation
    batch_times, jobs2_times, cores = [], [], []
    for _ in range(a.repeats):
        cpu0, t0 = time.process_time(), time.perf_counter()
        in_process = Evaluator(problem).evaluate_many(points)
        batch_times.append(time.perf_counter() - t0)
        cores.append((time.process_time() - cpu0) / batch_times[-1])
        t0 = time.perf_counter()
        parallel = Evaluator(problem, jobs=2).evaluate_many(points)
        jobs2_times.append(time.perf_counter() - t0)
    batch_s, jobs2_s = float(np.median(batch_times)), float(np.median(jobs2_times))
    identical = all(np.array_equal(s, e.values, equal_nan=True) and np.array_equal(s, q.values, equal_nan=True)
                    for s, e, q in zip(singles, in_process, parallel, strict=True))
    result = {
        "points": a.points, "samples": a.samples, "prep_s": prep_s, "sim_per_landing_ms": 1e3 * per_landing,
        "single_s": single_s, "batch_s": batch_s, "batch_jobs2_s": jobs2_s,
        "overhead": batch_s / (a.points * a.samples * per_landing) - 1.0,
        "cores_effective": float(np.median(cores)),
        "peak_mem_mb": peak_resident_mb(),
        "identical": bool(identical),
    }
    result["pass"] = bool(result["overhead"] <= LIMITS["overhead"]
                          and result["cores_effective"] >= LIMITS["cores_effective"]
                          and jobs2_s <= LIMITS["jobs2_ratio"] * batch_s
                          and result["peak_mem_mb"] < LIMITS["peak_mem_mb"] and identical)
    _log(f"bare simulator {1e3 * per_landing:.2f} ms/landing; single design through the engine {single_s:.2f} s")
    _log(f"batch in-process {batch_s:.2f} s (overhead {100 * result['overhead']:+.1f} %, limit "
         f"{100 * LIMITS['overhead']:g} %; cores effective {result['cores_effective']:.2f}, limit "
         f"{LIMITS['cores_effective']:g}); --jobs 2 {jobs2_s:.2f} s ({jobs2_s / batch_s:.2f} x, limit "
         f"{LIMITS['jobs2_ratio']:g})")
    _log(f"peak memory {result['peak_mem_mb']:.0f} MB; batch = single calls bit for bit: {identical}; "
         f"load average {os.getloadavg()[0]:.2f} (1 min) on {os.cpu_count()} cores")
    _log("PASS" if result["pass"] else "FAIL")
    return result


if __name__ == "__main__":  # also reachable as `mops bench batch` through the mops.benchmarks entry point
    print(json.dumps(main(sys.argv[1:]), separators=(",", ":")))
