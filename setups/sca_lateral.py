"""The SCA set-ups (thesis Ch. 5, Table 5.1; Sec. 6.3): analyses on the level-flight scenario.

Analyses for the run files (``f(tunables, case, **args)``; tunables by the law's parameter names of
:data:`models.laws.sca.PARAMETERS`, case parameters by the scenario's names of
:class:`models.scenarios.level_flight.LevelFlight`):

* :func:`linear`: the closed loop linearised at the case's trim (:class:`criteria.types.LinearLoop`,
  breaks at ``dA_c``, ``dR_c``, ``p``, ``r``, ...);
* :func:`simulation`: one of the thesis's simulations (:data:`SIMULATIONS`) as a
  :class:`criteria.types.TimeResponse` (SI, rad), with the command sizes and step time in ``meta``.

Both take ``aircraft`` (a ``models`` plug-in name, default ``"rcam"``; a run file names it in the
analysis's ``args``), the aircraft the level flight flies (:func:`models.scenarios.level_flight.level_flight`),
and declare the SCA law's parameters of the aircraft the SCA run files fly as the tunables they take
(:data:`SCA_LAW`): a run tuning the whole autoland (setups/autoland.yaml) passes them only those.
The study helpers below work on the RCAM's tolerance table.

Study helpers: :func:`worst_corners` (the worst corners of the tolerances for a design, by the linear
criteria or by damping alone: how the run file's worst cases were chosen), :func:`refine_worst` (from a
worst corner into the continuous box), :func:`worst_damping` (both, by damping: the search for the
thesis's damping finding), :func:`fresh_corner_damping` (the assessment on a fresh grid) and the
benchmark :func:`bench`.
"""

from __future__ import annotations

import itertools
import statistics
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from criteria.linear import gain_margin_db, min_damping, phase_margin_deg
from criteria.types import LinearLoop, TimeResponse
from models.environment.turbulence import stationary_state
from models.environment.units import DEG
from models.laws import sca as sca_law
from models.montecarlo import sample_generator
from models.rcam import aircraft
from models.scenarios.level_flight import LevelFlight, level_flight
from mops.api import Case, Scaling, analysis, solve_minmax

__all__ = ["SCA_AIRCRAFT", "SCA_LAW", "LATERAL_TOLERANCES", "LATERAL_STATES", "SIMULATIONS", "LOG", "logged", "linear",
           "simulation", "LINEAR_CRITERIA", "linear_worst", "tolerance_corner", "worst_corners", "refine_worst",
           "worst_damping", "fresh_corner_damping", "bench", "LOOP_BREAKS"]

LATERAL_TOLERANCES = ("tol_CY_beta", "tol_CY_dR", "tol_Cl_beta", "tol_Cl_p", "tol_Cl_r", "tol_Cl_dA", "tol_Cl_dR",
                      "tol_Cn_beta", "tol_Cn_p", "tol_Cn_r", "tol_Cn_dR", "tol_Ixx", "tol_Izz", "tol_Ixz")
"""The 14 lateral uncertain parameters p_u (thesis eq. 5.16; the RCAM has no Cn_dA, so CY_dR stands in)."""

LATERAL_STATES = ("v", "p", "r", "phi", "psi", "dA", "dR", "int_p", "int_r", "beta_hat", "beta_int")
"""States whose modes count as lateral for the damping criterion (participation >= 0.1)."""

SCA_AIRCRAFT = ("rcam", "b737")
"""The aircraft the SCA run files fly (``setups/sca_*.yaml``): ``models`` plug-in names."""
SCA_LAW = tuple({q.name: q for ac in SCA_AIRCRAFT for q in sca_law.parameters(ac)}.values())
"""The SCA law's parameters (:func:`models.laws.sca.parameters`) of the aircraft of :data:`SCA_AIRCRAFT`, each name
once (the tables share the gains and differ in the inverse model's tolerances): the analyses' tunables."""
TURBULENCE_START_STREAM = 3  # stream of the turbulence start state (as the landing's)
LOOP_BREAKS = {"ada": "dA_c", "adr": "dR_c", "asp": "p", "asr": "r"}  # thesis names -> loop breaks (signals)
SIMULATIONS: dict[str, dict] = {
    # thesis Table 5.1: steps at t_s = 1 s; sim 1 phi_ref 10 deg with the coordinated-turn yaw rate,
    # sim 2 psi_ref 5 deg with phi_ref 0, sim 3 a crosswind step of 16 m/s at t = 0
    "roll": {"duration": 20.0, "scenario": {"cmd_phi": 10 * DEG}},
    "heading": {"duration": 20.0, "scenario": {"cmd_psi": 5 * DEG}},
    # sim 3 at 6 m/s, not the thesis's 16 m/s (ATTAS): with the heading held, 16 m/s across 71 m/s is
    # 12.7 deg of sideslip, whose dihedral moment (Cl_beta -1.4/rad) exceeds the full-aileron moment
    # (0.6 x 25 deg) of the RCAM already at 10.6 deg nominal and at 5.7 deg in the worst corners
    # (Cl_beta x 1.3, Cl_dA x 0.7): phwe then measured the aileron's authority, not the law (a tuning
    # with 16 m/s ended at min-max 3.4, phwe 17 deg). 6 m/s is 4.8 deg of sideslip, within it.
    "crosswind": {"duration": 10.0, "scenario": {"wind_step_y": 6.0, "wind_step_t": 0.0}},
    # longitudinal (thesis Sec. 6.3, Table 6.1 as reconstructed): a 2 deg pitch attitude step, and 30 s
    # of Dryden turbulence of W20 = 15 kt ("light", MIL-F-8785C; 3 x the 5 kt floor), seed 1
    "pitch": {"duration": 10.0, "scenario": {"cmd_theta": 2 * DEG}},
    "turbulence": {"duration": 30.0, "scenario": {"turbulence_gain": 3.0}, "seed": 1},
}
LOG = ("t", "phi", "theta", "psi", "psi_dot", "beta", "dA", "dT", "dR", "dA_c", "dT_c", "dR_c", "Vcas", "phi_ref",
       "psi_ref", "psi_dot_ref", "theta_ref", "q", "nz")
"""Signals of every simulation (SI, rad), by the RCAM's names; for another aircraft, its roll, pitch and yaw
surfaces and their commands by its own names (:func:`logged`)."""
_RCAM_SURFACES = ("dA", "dT", "dR")  # the roll, pitch and yaw surfaces as LOG names them


def _scenario(aircraft: str) -> LevelFlight:
    return level_flight(aircraft=aircraft)


def logged(aircraft: str = "rcam") -> tuple[str, ...]:
    """:data:`LOG` with the surfaces ``dA, dT, dR`` and their commands ``dA_c, dT_c, dR_c`` renamed to
    ``aircraft``'s ``SURFACES`` and the inputs whose ``TRIM_POSITIONS`` they are."""
    ac = _scenario(aircraft).aircraft
    command = {state: name for name, state in ac.TRIM_POSITIONS.items()}
    names = {**dict(zip(_RCAM_SURFACES, ac.SURFACES)),
             **{f"{k}_c": command[s] for k, s in zip(_RCAM_SURFACES, ac.SURFACES)}}
    return tuple(names.get(n, n) for n in LOG)


@analysis(cost="cheap", tunables=SCA_LAW)
def linear(tunables: Mapping[str, float], case: Case, pade_order: int = 1, aircraft: str = "rcam") -> LinearLoop:
    """Analysis: the closed loop of the level-flight scenario of ``aircraft`` linearised at the case's trim."""
    return LinearLoop(*_scenario(aircraft).linear_loop(dict(case.params), dict(tunables), pade_order=pade_order))


@analysis(cost="cheap", tunables=SCA_LAW)
def simulation(tunables: Mapping[str, float], case: Case, sim: str, aircraft: str = "rcam",
               scenario: Mapping[str, float] | None = None) -> TimeResponse:
    """Analysis: simulation ``sim`` of :data:`SIMULATIONS` (nonlinear, 50 Hz FCC, limits on, noise-free
    quantised sensors) of ``aircraft`` from the case's trim; with a ``seed``, Dryden turbulence from its
    streams (start in the stationary state). ``scenario``: settings of the level flight's scenario
    parameters that replace the simulation's (e.g. another aircraft's crosswind step ``wind_step_y``
    [m/s]). Meta: ``t_cmd`` [s] and ``command_phi``, ``command_psi``, ``command_psi_dot``,
    ``command_theta`` [rad, rad/s] where the simulation commands them."""
    spec = SIMULATIONS[sim]
    scen = {**spec["scenario"], **(scenario or {})}
    lf = _scenario(aircraft)
    params = dict(case.params)
    trim = lf.trim(params)
    p = lf.parameter_vector(params, dict(tunables), scen)
    n = int(round(spec["duration"] / lf.dt))
    seed = spec.get("seed")
    turbulence = None if seed is None else stationary_state(sample_generator(seed, 0, TURBULENCE_START_STREAM))
    x0 = lf.initial_state(trim, p, turbulence)
    res = lf.simulator(logged(aircraft), n).run(x0[:, None], p[:, None], lf.disturbances(n, seed))
    if res.failed[0]:
        raise ValueError(f"simulation {sim!r} diverged")
    signals = {k: v[0] for k, v in res.logs.items()}
    meta = {"t_cmd": 1.0}
    if scen.get("cmd_phi"):
        meta["command_phi"] = scen["cmd_phi"]
        meta["command_psi_dot"] = lf.aircraft.GRAVITY * np.tan(scen["cmd_phi"]) / trim.point.values()["Vtas"]
    if scen.get("cmd_psi"):
        meta["command_psi"] = scen["cmd_psi"]
    if scen.get("cmd_theta"):
        meta["command_theta"] = scen["cmd_theta"]
    if "wind_step_t" in scen:
        meta["t_cmd"] = scen["wind_step_t"]
    return TimeResponse(signals["t"], signals, meta)


LINEAR_CRITERIA: dict[str, tuple] = {
    # name: (criterion function, break point or None, Scaling): the linear part of Table 5.1 with the
    # scalings of setups/sca_lateral.yaml (for the corner study; the run file is what the run uses)
    **{f"gm{k}": (gain_margin_db, b, Scaling(good_low=6.0, bad_low=4.0)) for k, b in LOOP_BREAKS.items()},
    **{f"pm{k}": (phase_margin_deg, b, Scaling(good_low=60.0, bad_low=45.0)) for k, b in LOOP_BREAKS.items()},
    "damp": (min_damping, None, Scaling(good_low=0.5, bad_low=0.4)),
}


def linear_worst(tunables: Mapping[str, float], params: Mapping[str, float],
                 criteria: Sequence[str] = tuple(LINEAR_CRITERIA)) -> tuple[float, str, float]:
    """The largest scaled value c^ [-] among the named :data:`LINEAR_CRITERIA` (default all) at model
    parameters ``params`` (by name), its criterion's name and raw value (the criterion's unit)."""
    loop = linear(tunables, Case("corner", dict(params)))
    worst = (-np.inf, "", np.nan)
    for name in criteria:
        fn, brk, scaling = LINEAR_CRITERIA[name]
        value = float(fn(loop, break_at=brk) if brk else fn(loop, states=list(LATERAL_STATES)))
        worst = max(worst, (float(scaling(value)), name, value), key=lambda w: w[:2])
    return worst


def tolerance_corner(names: Sequence[str], upper: Sequence[bool],
                     base: Mapping[str, float] | None = None) -> dict[str, float]:
    """Model parameters by name: ``base``, with each tolerance of ``names`` at its upper bound (True) or
    its lower bound (False) of the RCAM's parameter table."""
    return {**(base or {}), **{n: aircraft.PARAMETERS[n].upper if u else aircraft.PARAMETERS[n].lower
                               for n, u in zip(names, upper, strict=True)}}


def worst_corners(tunables: Mapping[str, float], n_influential: int = 9, n_cases: int = 3,
                  base: Mapping[str, float] | None = None, criteria: Sequence[str] = tuple(LINEAR_CRITERIA),
                  tolerances: Sequence[str] = LATERAL_TOLERANCES) -> dict:
    """The thesis's worst-case search (Sec. 5.4): rank the ``tolerances`` (default the 14
    :data:`LATERAL_TOLERANCES`) by how far moving one to either bound raises the worst scaled value of
    the named linear ``criteria`` (:func:`linear_worst`; ``("damp",)``: by damping alone), grid the
    corners of the ``n_influential`` most influential ones (the others nominal) and return the
    ``n_cases`` worst corners as (scaled value, criterion, raw value, corner), with the ranking and the
    number of corners. ``base``: other model parameters by name."""
    base = dict(base or {})
    nominal = linear_worst(tunables, base, criteria)[0]
    influence = {}
    for n in tolerances:
        q = aircraft.PARAMETERS[n]
        influence[n] = max(linear_worst(tunables, {**base, n: v}, criteria)[0] for v in (q.lower, q.upper)) - nominal
    chosen = sorted(tolerances, key=lambda n: -influence[n])[:n_influential]
    corners = []
    lf = _scenario("rcam")
    for upper in itertools.product((False, True), repeat=len(chosen)):
        corner = tolerance_corner(chosen, upper, base)
        corners.append((*linear_worst(tunables, corner, criteria), corner))
        lf.forget(corner)  # one trim and plant per corner: do not keep hundreds
    corners.sort(key=lambda c: -c[0])
    return {"influence": influence, "chosen": chosen, "n_corners": len(corners), "worst": corners[:n_cases]}


def refine_worst(tunables: Mapping[str, float], start: Mapping[str, float], criteria: Sequence[str] = ("damp",),
                 tolerances: Sequence[str] = LATERAL_TOLERANCES, budget: int = 300, seed: int = 0,
                 starts: int = 1) -> dict:
    """Refine a worst point inside the box of the ``tolerances`` (continuous, each within its bounds of
    the RCAM's table): NOMAD (:func:`mops.solvers.minmax.solve_minmax`, pattern search, ``seed``) maximises the
    worst scaled value of the named linear ``criteria`` from ``start`` (model parameters by name, e.g.
    a worst corner of :func:`worst_corners`) with ``budget`` linear analyses per start (``starts`` > 1:
    also from ``starts - 1`` Sobol points of the box, seeded). Returns ``scaled``,
    ``criterion``, ``value`` (raw) and ``params`` of the worst point, and ``evaluations``."""
    lf = _scenario("rcam")

    def params_at(x: np.ndarray) -> dict[str, float]:
        return {**start, **dict(zip(tolerances, map(float, x), strict=True))}

    def negated(x: np.ndarray) -> list[float]:
        params = params_at(x)
        scaled = linear_worst(tunables, params, criteria)[0]
        lf.forget(params)
        return [-scaled]

    bounds = [(aircraft.PARAMETERS[n].lower, aircraft.PARAMETERS[n].upper) for n in tolerances]
    x0 = [start.get(n, aircraft.PARAMETERS[n].nominal) for n in tolerances]
    res = solve_minmax(negated, x0, bounds=bounds, method="pattern",
                       options={"max_evals": budget, "seed": seed, "starts": starts})
    params = params_at(res.x)
    scaled, name, value = linear_worst(tunables, params, criteria)
    lf.forget(params)
    return {"scaled": scaled, "criterion": name, "value": value, "params": params, "evaluations": res.nfev}


def worst_damping(tunables: Mapping[str, float], base: Mapping[str, float] | None = None, n_influential: int = 9,
                  budget: int = 300) -> dict:
    """The search for a design's lowest lateral damping over the tolerance box (the thesis's method,
    Sec. 5.4-5.5, by the damp criterion alone): :func:`worst_corners` ranked by damping (``corner``:
    the worst of the 2^``n_influential`` corners, its damping [-] ``corner_damping``, ``chosen``, the
    ``influence`` ranking), then :func:`refine_worst` from it over all 14 :data:`LATERAL_TOLERANCES`
    (``damping`` [-] and ``params`` of the worst point found). ``analyses``: linear analyses in all."""
    grid = worst_corners(tunables, n_influential, 1, base, ("damp",))
    _, _, corner_damping, corner = grid["worst"][0]
    refined = refine_worst(tunables, corner, ("damp",), budget=budget)
    return {"corner_damping": corner_damping, "corner": corner, "chosen": grid["chosen"],
            "influence": grid["influence"], "damping": refined["value"], "params": refined["params"],
            "analyses": 1 + 2 * len(LATERAL_TOLERANCES) + grid["n_corners"] + refined["evaluations"] + 1}


def fresh_corner_damping(tunables: Mapping[str, float], n: int = 64, seed: int = 2026,
                         base: Mapping[str, float] | None = None) -> tuple[float, dict[str, float]]:
    """Worst lateral damping [-] and its corner over ``n`` random corners of all 14
    :data:`LATERAL_TOLERANCES` (each at its lower or upper bound, seeded), a grid not used in tuning
    (the thesis's assessment after synthesis, Sec. 5.5)."""
    rng = np.random.default_rng(seed)
    lf = _scenario("rcam")
    worst: tuple[float, dict[str, float]] = (np.inf, {})
    for upper in rng.integers(0, 2, size=(n, len(LATERAL_TOLERANCES))):
        corner = tolerance_corner(LATERAL_TOLERANCES, upper.astype(bool), base)
        damping = linear_worst(tunables, corner, ("damp",))[2]
        lf.forget(corner)
        worst = min(worst, (damping, corner), key=lambda w: w[0])
    return worst


def bench(argv: Sequence[str]) -> dict:
    """``mops bench sca [--repeat N]``: median seconds [s] over N runs (default 5) of one evaluation of the
    lateral set-up's last step (4 cases x (linear set + 3 simulations) and their criteria: ``eval_s``),
    of one SQP gradient batch (one perturbed design per free tunable, 15: ``grad_s``), of one linear set
    (``linear_s``) and of one simulation (``sim_s``); building and compiling once per process is not timed."""
    from mops.api import Evaluator, build_step, load_run, tunable_objects  # noqa: PLC0415 - benchmark-only imports

    repeat = int(argv[list(argv).index("--repeat") + 1]) if "--repeat" in argv else 5
    run = load_run(Path(__file__).with_name("sca_lateral.yaml"))
    start = {n: t.start for n, t in tunable_objects(run).items()}
    problem = build_step(run, len(run.config.steps) - 1, start)
    z0 = problem.space.z0(start)
    Evaluator(problem).at(z0)  # build and compile (not timed)
    shift = itertools.count(1)

    def timed(fn) -> float:
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn(next(shift))
            times.append(time.perf_counter() - t0)
        return statistics.median(times)

    def gradient(k: int) -> None:
        h = 1e-6 * k
        Evaluator(problem).batch_objectives([z0 + h * e for e in np.eye(len(z0))])

    case = next(iter(problem.cases.values()))
    tun = problem.space.values(z0)
    return {"eval_s": timed(lambda k: Evaluator(problem).at(z0 + 1e-7 * k)), "grad_s": timed(gradient),
            "linear_s": timed(lambda k: linear(tun, case)), "sim_s": timed(lambda k: simulation(tun, case, "roll")),
            "designs_per_gradient": len(z0), "cases": len(problem.cases)}
