"""``mops bench sim --aircraft jsbsim:737``: calm landings of the compiled batch flown again by JSBSim itself.

A few short landings (from 1100 m before the threshold) through the same comparison as the benchmark
(:func:`models.bench_sim.against_jsbsim`), the same comparison with a perturbed replay (it must fail),
the mass balance the two sides share and the pieces of the comparison on constructed values.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from models.bench_sim import JSBSIM_MAX_DEV, _parser, against_jsbsim, jsbsim_deviation, main
from models.jsbsim.b737_landing import JSBSIM_DT, POSITIONS, _tanks, calm_batch, fly_on_jsbsim, mass_properties
from models.jsbsim.definition import aircraft_file
from models.jsbsim.reference import JSBSimReference, reference_root
from models.scenarios.landing import autoland_landing_model
from mops.api import Case
from setups.autoland_landing import _WINDOW_LOG, monte_carlo

N, SEED, DURATION, X_START = 4, 3, 32.0, -1100.0  # short landings: about 17 s to touchdown
SLUG, INCH, SLUG_FT2 = 14.593903, 0.0254, 14.593903 * 0.3048**2


LOG = tuple(dict.fromkeys((*_WINDOW_LOG, *POSITIONS)))  # the Monte Carlo analysis's log with the positions:
# one compiled simulator for every test here


@pytest.fixture(scope="module")
def landings(compiled_cache):
    model = autoland_landing_model(aircraft="b737")
    b, draws = calm_batch(model, N, SEED, DURATION, x_start=X_START)
    return model, b, draws, model.simulator(LOG, b.n_frames, compiled_cache / "sim")


@pytest.mark.slow
def test_calm_landings_on_jsbsim_agree_within_5_percent_of_their_spread(landings, tmp_path):
    model, b, draws, sim = landings
    r = against_jsbsim(model, b, draws, sim, repeats=1, folder=tmp_path)
    assert r["jsbsim_failed"] == 0 and not np.any(np.isnan(r["batch_touchdown"]["x_td"]))
    spreads = {k: np.ptp(v) for k, v in r["batch_touchdown"].items()}
    assert min(spreads.values()) > 0, spreads  # every quantity differs between the landings
    assert r["jsbsim_max_dev"] <= JSBSIM_MAX_DEV, r["jsbsim_dev_by_quantity"]
    assert r["jsbsim_ratio"] == pytest.approx(r["jsbsim_s"] / r["batch_1core_s"], rel=1e-12)
    assert r["jsbsim_frames"] > N * 12.0 / JSBSIM_DT  # each flew at least 12 s on JSBSim


@pytest.mark.slow
def test_a_replay_off_by_a_hundredth_of_a_degree_of_elevator_fails_the_bound(landings, tmp_path):
    """The comparison can tell: the elevator replayed 1.7e-4 rad nose-down of the batch's."""
    model, b, draws, sim = landings
    raw = sim.run(b.x0, b.params, b.disturbances, b.sample)
    batch = model.result(raw, b.trim_failed).touchdown
    logs = {**raw.logs, "elevator": raw.logs["elevator"] + np.radians(0.01)}
    js = fly_on_jsbsim(model, b, logs, draws, tmp_path)
    assert max(jsbsim_deviation(batch, js.result.touchdown).values()) > JSBSIM_MAX_DEV


@pytest.mark.slow
def test_the_autoland_monte_carlo_lands_the_737_from_the_usual_start(landings):
    """The analysis with ``aircraft: b737``, flaps full and gear down, at a sea-level ISA airport (the 737's
    trim fails elsewhere: docs/b737.md), in the drawn wind and turbulence, from 3500 m before the threshold."""
    case = Case("b737", {"flaps": 1.0, "gear": 1.0, "airport_elevation": 0.0, "isa_dT": 0.0})
    got = monte_carlo([{}], [case], n=3, seed=1, aircraft="b737", log=POSITIONS)[0]
    assert not np.any(got.failed)
    assert np.all((got.samples["x_td"] > 100.0) & (got.samples["x_td"] < 900.0)), got.samples["x_td"]
    assert got.histories["elevator"].shape == (3, 4000)  # the 737's own signals, 80 s at 50 Hz


def test_jsbsim_carries_the_fuel_load_as_the_import_computes_it(tmp_path):
    """Mass, CG and inertia of JSBSim's mass balance with 40 % of the file's fuel, against
    :func:`models.jsbsim.b737_landing.mass_properties`."""
    ref = JSBSimReference("737", reference_root("737", tmp_path), JSBSIM_DT)
    for prop in _tanks(ref.fdm):
        ref.fdm[prop] = 0.4 * ref.fdm[prop]
    ref.trim(72.0, np.radians(-3.0), 300.0, 1.0, 1.0)
    f, mine = ref.fdm, mass_properties(0.4)
    assert mine["mass"] < mass_properties(1.0)["mass"] - 4000.0  # 60 % of 24 000 lb of fuel
    jsb = {"mass": f["inertia/mass-slugs"] * SLUG, "cg_x": f["inertia/cg-x-in"] * INCH,
           "cg_z": f["inertia/cg-z-in"] * INCH, "Jxx": f["inertia/ixx-slugs_ft2"] * SLUG_FT2,
           "Jyy": f["inertia/iyy-slugs_ft2"] * SLUG_FT2, "Jzz": f["inertia/izz-slugs_ft2"] * SLUG_FT2}
    for k, v in jsb.items():
        assert mine[k] == pytest.approx(v, rel=1e-6), k


def test_the_copy_without_ground_reactions_zeroes_only_the_gear_coefficients(tmp_path):
    copy = (reference_root("737", tmp_path, ground_reactions=False) / "aircraft" / "737" / "737.xml").read_text()
    with_gear = (reference_root("737", tmp_path / "gear") / "aircraft" / "737" / "737.xml").read_text()
    pattern = re.compile(r"(<(spring_coeff|damping_coeff|damping_coeff_rebound)\b[^>]*>)[^<]*(</\2>)")
    assert len(pattern.findall(copy)) == 9  # three contacts, three coefficients each
    assert all(re.search(r">0<", m.group(0)) for m in pattern.finditer(copy))
    assert pattern.sub(r"\g<1>0\g<3>", with_gear) == copy
    assert aircraft_file("737").read_text().count("<spring_coeff") == 3


def test_deviation_is_a_fraction_of_the_spread_and_a_one_sided_failure_is_infinite():
    batch = {"x_td": np.array([500.0, 600.0, 700.0]), "vz_td": np.array([1.0, np.nan, 2.0])}
    same = jsbsim_deviation(batch, {"x_td": np.array([505.0, 600.0, 690.0]), "vz_td": np.array([1.0, np.nan, 2.1])})
    assert same == pytest.approx({"x_td": 10.0 / 200.0, "vz_td": 0.1 / 1.0})
    one_sided = jsbsim_deviation(batch, {"x_td": batch["x_td"], "vz_td": np.array([1.0, 1.5, 2.0])})
    assert one_sided["vz_td"] == np.inf and one_sided["x_td"] == 0.0


def test_the_parser_takes_the_aircraft_and_the_737_needs_the_autoland_laws():
    assert _parser().parse_args(["--aircraft", "jsbsim:737"]).aircraft == "jsbsim:737"
    assert _parser().parse_args([]).aircraft == "rcam" and _parser().parse_args([]).n is None
    with pytest.raises(SystemExit, match="autoland"):
        main(["--aircraft", "jsbsim:737", "--laws", "standin"])
