"""Flutter set-up glue: analyses against independent paths, batch Gamma values, LMI comparison."""

from pathlib import Path

import control
import numpy as np
import pytest
import yaml

from criteria.linear import max_modulus, max_real_part, min_damping
from models.flutter import INPUTS, STATES, WING_STATES, plant
from mops.core.cases import Case
from mops.runfile import ConfigError, load_run
from setups.flutter import (GAINS, alpha0_step, case_grid, case_plant, closed_loop, closed_loop_poles, gamma_values,
                            gain_vector)
from setups.flutter_lmi import regional_pole_placement

RUN_FILE = Path(__file__).resolve().parents[1] / "setups" / "flutter_damping.yaml"
CASES = case_grid(np.linspace(200.0, 330.0, 10), (0.85, 1.0, 1.15))


def test_state_feedback_sign_convention():
    """u = zeta_c + k x: a pitch gain alone drives the actuator's command by k_theta * theta."""
    k = dict.fromkeys(GAINS, 0.0) | {"k_theta": -2.0}
    case = Case("c", {"eas": 250.0, "mass_factor": 1.0})
    open_a, closed_a = plant(250.0).A, closed_loop(k, case).A
    b_cmd = plant(250.0).B[:, INPUTS.index("zeta_c")]
    np.testing.assert_allclose(closed_a[:, STATES.index("theta")] - open_a[:, STATES.index("theta")],
                               -2.0 * b_cmd, rtol=1e-12)
    assert list(gain_vector(k)) == [0.0, -2.0, 0.0, 0.0]


def test_gamma_values_match_criteria_library():
    rng = np.random.default_rng(5)
    gains = rng.uniform([-0.5, -15.0, -0.03, -1.0], [0.5, 5.0, 0.03, 1.0], size=(20, 4))
    g = gamma_values(closed_loop_poles(gains, [plant(**c.params) for c in CASES]))
    for i, row in enumerate(gains):
        for j, case in enumerate(CASES):
            sys = closed_loop(dict(zip(GAINS, row)), case)
            assert g["DAMP"][i, j] == pytest.approx(min_damping(sys), abs=1e-12)
            assert g["SIGMA"][i, j] == pytest.approx(max_real_part(sys), abs=1e-9)
            assert g["OMEGA"][i, j] == pytest.approx(max_modulus(sys, max_damping=0.5), abs=1e-9)


@pytest.mark.parametrize("gains", [[0.0, 0.0, 0.0, 0.0], [0.4, -13.0, 0.02, 0.2]])
def test_alpha0_step_matches_python_control(gains):
    tunables = dict(zip(GAINS, gains))
    case = Case("c", {"eas": 272.0, "mass_factor": 1.15})
    r = alpha0_step(tunables, case, amplitude_deg=1.0, t_end=3.0, dt=0.005)
    sys = closed_loop(tunables, case)
    ref = control.forced_response(sys[:, INPUTS.index("alpha0")], T=r.t, U=np.full(r.t.size, np.deg2rad(1.0)))
    for i, name in enumerate(sys.output_labels):
        np.testing.assert_allclose(r[name], ref.outputs[i], atol=1e-9 * np.abs(ref.outputs[i]).max())
    late = alpha0_step(tunables, case, amplitude_deg=1.0, t_end=3.5, dt=0.005, t_step=0.5)
    assert late.meta["t_cmd"] == pytest.approx(0.5)
    np.testing.assert_allclose(late["zeta_dot"][100:], r["zeta_dot"], atol=1e-12)
    assert not np.any(late["zeta_dot"][:100])


def test_lmi_designs_are_verified_or_reported_infeasible():
    systems = [plant(**c.params) for c in CASES]
    simplified = regional_pole_placement(systems, plant="simplified", sigma_max=-1.13, zeta_min=0.10)
    assert simplified.gains is not None and simplified.status == "optimal"
    wing = [STATES.index(n) for n in WING_STATES]
    for s in systems:  # the design model's closed loop lies in the region (with LMI margin)
        a = s.A[np.ix_(wing, wing)] + np.outer(s.A[wing, STATES.index("zeta")], simplified.gains)
        cl = control.ss(a, np.zeros((4, 1)), np.eye(4), 0)
        assert min_damping(cl) >= 0.10 - 1e-6 and max_real_part(cl) <= -1.13 + 1e-6
    # Expected for these 30 cases: the full-plant LMI is infeasible. Its common P = blkdiag(P_wing,
    # P_act) with the actuator states unfed is conservative; measured, it finds no gains for any case
    # set above the flutter speed, even for plain stability. CLARABEL reports the certificate either
    # way, so both statuses count; a solver error or a feasible answer means the formulation changed.
    full = regional_pole_placement(systems, plant="full", sigma_max=-1.13, zeta_min=0.10)
    assert full.gains is None and full.status in {"infeasible", "infeasible_inaccurate"}, full.status
    # the feasible branch: one open-loop stable case (200 m/s: zeta 0.0102, Re -0.182 rad/s) in a
    # region it already meets gives gains whose 7-state poles are verified in that region
    low = Case("c", {"eas": 200.0, "mass_factor": 1.0})
    easy = regional_pole_placement([case_plant(low)], plant="full", sigma_max=-0.05, zeta_min=0.01)
    assert easy.gains is not None and easy.status == "optimal", easy.status
    loop = closed_loop(dict(zip(GAINS, easy.gains)), low)
    assert min_damping(loop) >= 0.01 - 1e-6 and max_real_part(loop) <= -0.05 + 1e-6


def test_analyses_take_exactly_eas_and_mass_factor(tmp_path):
    """A case parameter typo is an error, at load time through the engine and at call time."""
    with pytest.raises(KeyError, match="mass_factor"):
        closed_loop(dict.fromkeys(GAINS, 0.0), Case("typo", {"eas": 250.0, "massfactor": 1.0}))
    case = Case("c", {"eas": 290.0, "mass_factor": 0.85})
    np.testing.assert_array_equal(case_plant(case, "robust_8hz").A, plant(290.0, 0.85, "robust_8hz").A)
    load_run(RUN_FILE)  # the run file's cases fit the declared case_parameters
    spec = yaml.safe_load(RUN_FILE.read_text())
    spec["cases"]["fuel"]["grid"]["mass_factr"] = spec["cases"]["fuel"]["grid"].pop("mass_factor")
    path = tmp_path / "typo.yaml"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(ConfigError, match="mass_factr"):
        load_run(path)
