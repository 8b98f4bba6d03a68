"""``mops bench sim``: the compiled batch of Monte Carlo landings against a per-sample solve_ivp path.

The production landing model (:mod:`models.scenarios.landing`: RCAM with actuators, engines with backlash,
ground effect; sensors with delay, noise, bias and quantisation; Dryden turbulence, wind and shear;
ILS and radio altimeter) with the autoland laws (``--laws autoland``, the default:
:mod:`models.laws.autoland`, SCA + TECS + glide slope + flare) or the stand-in autopilot
(``--laws standin``), N landings of the autoland Monte Carlo set, each with its own parameters and disturbances, 100 Hz RK4 plant integration and 50 Hz control.
In the same run the first ``--n-ref`` landings go through the per-sample path that integrates the
same plant right-hand side with SciPy's RK45 (rtol 1e-6) between the 20 ms controller samples.
Peak memory is the resident high-water mark (VmHWM) of a fresh subprocess that runs the batch once, as it
reports it itself.
Progress and the table go to stderr; :func:`main` returns the figures.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from models.scenarios.landing import AUTOLAND_MONTE_CARLO, landing_model
from models.laws.autoland import autoland_landing_model
from models.montecarlo import draw
from models.simulation import default_cache_dir, simulate_reference

__all__ = ["main", "peak_resident_mb"]

LOG = ("h", "x", "true_Vcas", "theta", "cmd_dT_c")  # signals compared with the reference path
LIMITS = {"batch_s": 4.0, "ratio": 100.0, "peak_mem_mb": 1024.0}  # pass: batch below, ratio above, memory below
PEAK_LINE = "vmhwm_kb="  # the child's report of its own peak memory on stdout
_MODELS = {"standin": landing_model, "autoland": autoland_landing_model}  # --laws: the landing model's builder


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="mops bench sim", description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=400, help="landings in the batch (default 400)")
    ap.add_argument("--duration", type=float, default=80.0, help="simulated time per landing [s] (default 80)")
    ap.add_argument("--n-ref", type=int, default=5, help="landings on the solve_ivp path (default 5)")
    ap.add_argument("--repeats", type=int, default=3, help="batch runs timed (median; default 3)")
    ap.add_argument("--seed", type=int, default=1, help="Monte Carlo seed (default 1)")
    ap.add_argument("--cache-dir", type=Path, default=None, help="compiled-simulator cache (default ~/.cache/mops)")
    ap.add_argument("--laws", choices=sorted(_MODELS), default="autoland",
                    help="controller of the landing model (default autoland)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)  # the memory-measuring subprocess
    return ap


def peak_resident_mb() -> float:
    """Peak resident memory of this process's own address space [MB]: VmHWM of ``/proc/self/status``.

    Not ``ru_maxrss``: on Linux a child started by fork and exec inherits its parent's high-water mark in
    ``ru_maxrss`` (a benchmark started from a 1 GB test process reported 1 GB for itself), while VmHWM
    belongs to the address space that exec created. Compilers it starts are not counted either.
    Elsewhere than Linux, ``ru_maxrss`` (kB assumed) stands in."""
    try:
        with open("/proc/self/status") as f:
            kb = next(line.split()[1] for line in f if line.startswith("VmHWM:"))
    except (OSError, StopIteration):
        kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return float(kb) / 1024.0


def _peak_memory_mb(args: argparse.Namespace) -> float:
    """Peak resident memory [MB] of a fresh interpreter that prepares and runs the batch once
    (:func:`peak_resident_mb` of it), read from its ``PEAK_LINE`` on stdout."""
    cmd = [sys.executable, "-m", "models.bench_sim", "--child", "--n", str(args.n), "--duration",
           str(args.duration), "--seed", str(args.seed), "--laws", args.laws]
    if args.cache_dir:
        cmd += ["--cache-dir", str(args.cache_dir)]
    out = subprocess.run(cmd, check=True, env=dict(os.environ), stdout=subprocess.PIPE, text=True).stdout
    kb = [line.removeprefix(PEAK_LINE) for line in out.splitlines() if line.startswith(PEAK_LINE)]
    if len(kb) != 1:
        raise RuntimeError(f"the memory-measuring subprocess printed no single {PEAK_LINE!r} line: {out!r}")
    return float(kb[0]) / 1024.0


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def main(argv: list[str]) -> dict:
    """Run the benchmark; returns laws (the ``--laws`` choice), batch_s, compile_s, ref_per_landing_s, ratio,
    ref_deviation, peak_mem_mb, n and pass (see the module docstring), plus the detail figures named in the table."""
    args = _parser().parse_args(argv)
    model = _MODELS[args.laws]()
    cache_dir = args.cache_dir or default_cache_dir()
    t0 = time.perf_counter()
    samples = draw(AUTOLAND_MONTE_CARLO, args.n, args.seed, parameters=model.parameters)
    b = model.prepare(samples, args.duration, seed=args.seed)
    setup_s = time.perf_counter() - t0
    sim = model.simulator(LOG, b.n_frames, cache_dir)
    if args.child:
        sim.run(b.x0, b.params, b.disturbances)
        print(f"{PEAK_LINE}{peak_resident_mb() * 1024.0:.0f}", flush=True)
        return {}
    _log(f"{args.n} landings of {args.duration:g} s: trim and disturbances {setup_s:.2f} s, "
         f"compile/load {sim.compile_s:.2f} s")
    times = []
    for k in range(args.repeats):
        t0 = time.perf_counter()
        raw = sim.run(b.x0, b.params, b.disturbances)
        times.append(time.perf_counter() - t0)
        _log(f"  batch run {k + 1}: {times[-1]:.2f} s")
    batch_s = float(np.median(times))
    batch = model.result(raw, b.trim_failed)

    m = min(args.n_ref, args.n)
    t0 = time.perf_counter()
    ref_raw = simulate_reference(model.frame_model, LOG, b.n_frames, b.x0[:, :m], b.params[:, :m],
                                 b.disturbances[:m], integrator="solve_ivp")
    ref_per_landing_s = (time.perf_counter() - t0) / m
    ref = model.result(ref_raw, b.trim_failed[:m])
    by_signal = {s: float(np.max(np.abs(raw.logs[s][:m] - ref_raw.logs[s])) / (np.max(np.abs(ref_raw.logs[s])) + 1e-12))
                 for s in LOG}  # max deviation relative to the signal's largest magnitude
    deviation = max(by_signal.values())
    dx_td = float(np.nanmax(np.abs(batch.touchdown["x_td"][:m] - ref.touchdown["x_td"])))
    dvz_td = float(np.nanmax(np.abs(batch.touchdown["vz_td"][:m] - ref.touchdown["vz_td"])))
    peak_mb = _peak_memory_mb(args)

    per_landing = batch_s / args.n
    ratio = ref_per_landing_s / per_landing
    result = {"laws": args.laws, "batch_s": batch_s, "compile_s": sim.compile_s, "ref_per_landing_s": ref_per_landing_s,
              "ratio": ratio, "ref_deviation": deviation, "peak_mem_mb": peak_mb, "n": args.n,
              "batch_per_landing_s": per_landing, "setup_s": setup_s, "batch_runs_s": times,
              "ref_n": m, "ref_dev_by_signal": by_signal, "ref_dev_x_td_m": dx_td, "ref_dev_vz_td_mps": dvz_td,
              "failed": int(batch.failed.sum()), "load_avg_1min": os.getloadavg()[0]}
    result["pass"] = bool(batch_s < LIMITS["batch_s"] and ratio >= LIMITS["ratio"]
                          and peak_mb < LIMITS["peak_mem_mb"])
    _log(f"batch (median of {args.repeats}) {batch_s:.2f} s = {1e3 * per_landing:.2f} ms/landing "
         f"(limit {LIMITS['batch_s']:g} s); compile/load {sim.compile_s:.2f} s")
    _log(f"solve_ivp RK45 path: {ref_per_landing_s:.2f} s/landing over {m}; ratio {ratio:.0f}x "
         f"(limit {LIMITS['ratio']:g}x)")
    _log(f"deviation from the solve_ivp path: logged signals {deviation:.2e} relative "
         f"({', '.join(f'{s} {v:.1e}' for s, v in by_signal.items())}), touchdown x {dx_td:.3f} m, "
         f"sink rate {dvz_td:.4f} m/s")
    _log(f"peak memory of a fresh batch process {peak_mb:.0f} MB (limit {LIMITS['peak_mem_mb']:g} MB); "
         f"failed landings {result['failed']}; load average {result['load_avg_1min']:.1f}")
    _log("PASS" if result["pass"] else "FAIL")
    return result


if __name__ == "__main__":
    main(sys.argv[1:])
