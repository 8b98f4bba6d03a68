"""The typical section against docs/models/flutter.md's checked numbers and an independent numpy reference."""

import numpy as np
import pytest
import scipy.linalg

from models.flutter import (PARAMETERS, STATES, WING_STATES, divergence_speed, flutter_speed,
                            linear_matrices, locked_aileron_matrix, plant, structural_matrices)

# independent reference: docs/models/flutter.md's table written out in numpy (not the model's code path)
RHO, B, A_EA, X_T, R2, MU = 1.225, 1.5, -0.45, 0.03, 0.25, 340.0
M0 = MU * np.pi * RHO * B**2
I0 = M0 * R2 * B**2
S0 = M0 * X_T * B
K_H, K_T = M0 * (2 * np.pi * 1.4) ** 2, I0 * (2 * np.pi * 3.0) ** 2


def reference_locked(u: float, mass_factor: float = 1.0, zeta: float = 0.02) -> np.ndarray:
    """Locked-aileron wing, x = [h, theta, h', theta'], quasi-steady lift at the quarter chord."""
    m = mass_factor * np.array([[M0, S0], [S0, I0]])
    damp = np.diag([2 * zeta * M0 * 2 * np.pi * 1.4, 2 * zeta * I0 * 2 * np.pi * 3.0])
    q = RHO * u * B * 2 * np.pi  # lift per (U * rad/s)
    # L = q (U theta + h' + (1/2 - a) b theta'); generalised force [-L, (1/2 + a) b L]
    arm = np.array([-1.0, (0.5 + A_EA) * B])
    k_aero = np.outer(arm, [0.0, q * u])
    c_aero = np.outer(arm, [q, q * (0.5 - A_EA) * B])
    minv = np.linalg.inv(m)
    return np.block([[np.zeros((2, 2)), np.eye(2)],
                     [-minv @ (np.diag([K_H, K_T]) - k_aero), -minv @ (damp - c_aero)]])


def test_natural_frequencies_at_zero_speed():
    m, _, k = (np.array(x) for x in structural_matrices()(PARAMETERS.vector()))
    w_model = np.sqrt(scipy.linalg.eigh(k, m, eigvals_only=True))
    w_ref = np.sqrt(scipy.linalg.eigh(np.diag([K_H, K_T]), np.array([[M0, S0], [S0, I0]]),
                                      eigvals_only=True))
    np.testing.assert_allclose(w_model, w_ref, rtol=1e-12)
    np.testing.assert_allclose(w_model, [8.79, 18.89], atol=0.006)  # docs/models/flutter.md, rad/s
    ev = np.linalg.eigvals(locked_aileron_matrix(0.0, structural_damping=0.0))
    np.testing.assert_allclose(np.sort(np.abs(ev.imag))[::2], w_ref, rtol=1e-10)
    np.testing.assert_allclose(ev.real, 0.0, atol=1e-9)


@pytest.mark.parametrize("u, mass_factor", [(0.0, 1.0), (150.0, 0.85), (272.0, 1.0), (330.0, 1.15)])
def test_locked_wing_matches_numpy_reference(u, mass_factor):
    np.testing.assert_allclose(locked_aileron_matrix(u, mass_factor), reference_locked(u, mass_factor),
                               rtol=1e-10, atol=1e-9)


def test_locked_flutter_and_divergence():
    f = flutter_speed(lambda u: locked_aileron_matrix(u), 0.0, 1000.0)
    ref = flutter_speed(reference_locked, 0.0, 1000.0, tol=0.001)
    assert abs(f.speed - ref.speed) <= 0.1
    assert abs(f.speed - 272.4) <= 0.2 and abs(f.frequency - 16.95) <= 0.05  # docs/models/flutter.md
    d = divergence_speed(lambda u: locked_aileron_matrix(u), 0.0, 1500.0)
    # divergence where k_theta = 2 pi rho b^2 (1/2 + a) U^2 (quasi-steady, closed form)
    assert abs(d.speed - np.sqrt(K_T / (2 * np.pi * RHO * B**2 * (0.5 + A_EA)))) <= 0.1


def test_seven_state_plant_structure_and_flutter():
    p = plant(250.0)
    assert p.nstates == 7 and list(p.input_labels) == ["zeta_c", "alpha0"]
    wing = [STATES.index(n) for n in WING_STATES]
    np.testing.assert_allclose(p.A[np.ix_(wing, wing)], reference_locked(250.0), rtol=1e-10, atol=1e-9)
    assert np.linalg.eigvals(p.A).real.max() < 0  # stable below the flutter speed
    f7 = flutter_speed(lambda u: plant(u).A, 0.0, 1000.0)
    assert abs(f7.speed - 272.0) <= 3.0  # docs/models/flutter.md: within a few m/s of the locked value
    # the actuator holds a unit command at steady state (G_c(0) = 1, no airspeed)
    dc = linear_matrices("robust", eas=0.0)
    x_ss = -np.linalg.solve(dc[0], dc[1][:, 0])
    assert abs(x_ss[STATES.index("zeta")] - 1.0) < 1e-12


def test_flutter_search_accuracy_on_known_crossing():
    """A(U) with eigenvalues (U - 123.456)/50 +- 10j crosses at exactly 123.456 m/s."""
    def system(u):
        s = (u - 123.456) / 50.0
        return np.array([[s, -10.0], [10.0, s]])
    f = flutter_speed(system, 0.0, 500.0, step=7.0, tol=0.1)
    assert abs(f.speed - 123.456) <= 0.1 and abs(f.frequency - 10.0) < 1e-3
    assert flutter_speed(system, 0.0, 100.0) is None


def test_unstable_at_the_lower_bound_is_reported_not_missed():
    """A search starting above the flutter (divergence) speed returns the lower bound, flagged."""
    f = flutter_speed(lambda u: plant(u).A, 280.0, 1000.0)
    assert f is not None and f.unstable_at_lower and f.speed == 280.0
    assert np.linalg.eigvals(plant(280.0).A).real.max() > 0  # the reason: already fluttering
    assert abs(f.frequency - 16.9) <= 0.3  # the torsion-bending flutter mode (docs/models/flutter.md: 16.95 rad/s)
    below = flutter_speed(lambda u: plant(u).A, 0.0, 1000.0)
    assert not below.unstable_at_lower and below.speed < 280.0
    d = divergence_speed(lambda u: locked_aileron_matrix(u), 900.0, 1500.0)
    assert d is not None and d.unstable_at_lower and d.speed == 900.0
    assert not divergence_speed(lambda u: locked_aileron_matrix(u), 0.0, 1500.0).unstable_at_lower


def test_divergence_search_on_known_real_crossings():
    """A stable oscillatory pair and a real pole (U - 100)/50 that crosses zero at 100 m/s."""
    def system(u):
        return np.array([[-1.0, -5.0, 0.0], [5.0, -1.0, 0.0], [0.0, 0.0, (u - 100.0) / 50.0]])
    d = divergence_speed(system, 0.0, 300.0, step=7.0, tol=0.1)
    assert abs(d.speed - 100.0) <= 0.1 and not d.unstable_at_lower
    late = divergence_speed(system, 150.0, 300.0)
    assert late.unstable_at_lower and late.speed == 150.0
    assert divergence_speed(system, 0.0, 90.0) is None
    assert flutter_speed(system, 0.0, 300.0) is None  # the oscillatory pair stays stable


def test_feasible_gain_of_flutter_md_on_the_simplified_plant():
    """docs/models/flutter.md's check: no hinge-moment load, no aileron inertia, 12 Hz actuator, nominal mass."""
    k = np.array([-0.024, -2.98, 0.00075, 0.59])  # (h, theta, h', theta'), docs/models/flutter.md
    wing = [STATES.index(n) for n in WING_STATES]
    damp, sigma, omega = [], [], []
    for u in np.linspace(200.0, 330.0, 100):
        p = plant(u, actuator_compliance=0.0, aileron_inertia=0.0)
        ev = np.linalg.eigvals(p.A + np.outer(p.B[:, 0], k @ p.C[:4]))
        zeta = -ev.real / np.abs(ev)
        damp.append(zeta.min())
        sigma.append(ev.real.max())
        omega.append(np.abs(ev[(np.abs(ev.imag) > 0) & (zeta < 0.5)]).max(initial=0.0))
    assert p.C[:4, wing].tolist() == np.eye(4).tolist()
    assert min(damp) >= 0.114 - 5e-4 and max(sigma) <= -1.35 and abs(max(omega) - 18.9) <= 0.1


@pytest.mark.parametrize("kind, actuator", [("robust", "robust_12hz"), ("conventional", "conventional_3hz")])
def test_symbolic_model_is_linear_and_matches_its_jacobians(kind, actuator):
    """The simulation and linearisation come from one CasADi source: f(x, u) = A x + B u exactly."""
    from models.flutter import ACTUATORS, symbolic_model
    params = {**ACTUATORS[actuator].overrides(), "eas": 290.0, "mass_factor": 0.85}
    a, b, c, d = linear_matrices(kind, **params)
    rng = np.random.default_rng(1)
    for _ in range(3):
        x, u = rng.normal(size=7), rng.normal(size=2)
        xdot, y = symbolic_model(kind)(x, u, PARAMETERS.vector(params))
        np.testing.assert_allclose(np.array(xdot).ravel(), a @ x + b @ u, rtol=1e-10, atol=1e-8)
        np.testing.assert_allclose(np.array(y).ravel(), c @ x + d @ u, rtol=1e-12, atol=1e-12)
