"""Known answers for the mu bounds of criteria.mu: an interval polynomial (Kharitonov), a mass-spring-damper
with uncertain stiffness and damping, and a parameter that appears twice (a repeated block)."""

import casadi as ca
import numpy as np
import pytest

from criteria.mu import (BoundaryLine, UncertainLoop, certify_line, damping_of, dg_certifies, guaranteed_damping,
                         mu_upper_ab13md, mu_upper_dg, sector_mu, stability_margin, worst_max_real_part)
from models.lft.graph import lft_of


def loop_of(matrix, nominal, half_width) -> UncertainLoop:
    """The UncertainLoop of a CasADi matrix function of the physical parameters p = nominal + half_width delta."""
    p = ca.SX.sym("p", len(nominal))
    lft = lft_of(ca.Function("A", [p], [matrix(p)]), np.asarray(nominal), np.asarray(half_width))
    order = np.argsort(lft.channels, kind="stable")
    sizes = tuple(lft.block_sizes(len(nominal)))
    return UncertainLoop(lft.D, lft.C[:, order], lft.B[order], lft.A[np.ix_(order, order)], sizes,
                         tuple(f"p{k}" for k in range(len(nominal))))


@pytest.mark.filterwarnings("error::UserWarning")  # near the bound CLARABEL is inaccurate: no warning for it
def test_ab13md_and_the_dg_lmi_agree_on_scalar_real_blocks():
    rng = np.random.default_rng(3)
    for _ in range(2):
        M = rng.normal(size=(4, 4)) + 1j * rng.normal(size=(4, 4))
        a, b = mu_upper_ab13md(M, [1, 1, 1, 1]), mu_upper_dg(M, [1, 1, 1, 1], rtol=1e-4)
        assert b == pytest.approx(a, rel=2e-3)
        assert a <= np.linalg.norm(M, 2) * (1 + 1e-9)
        # the bisection (one LMI solved again at each beta) ends where an LMI built anew certifies, 2 rtol below not
        assert dg_certifies(M, [1, 1, 1, 1], b) and not dg_certifies(M, [1, 1, 1, 1], b * (1 - 2e-4))


# interval polynomial s^4 + a3 s^3 + a2 s^2 + a1 s + a0, nominal (s + 1)^4, radii per coefficient
A_NOM = np.array([1.0, 4.0, 6.0, 4.0])  # a0 .. a3
RADII = np.array([0.5, 1.0, 2.0, 1.0])


def kharitonov_margin() -> float:
    """Largest k keeping every polynomial with a_i in a_i0 +- k r_i stable: by Kharitonov's theorem the
    least k at which one of the four Kharitonov polynomials' lines a0 + k v crosses the imaginary axis."""
    patterns = [(-1, -1, 1, 1), (1, 1, -1, -1), (1, -1, -1, 1), (-1, 1, 1, -1)]
    best = np.inf
    for sign in patterns:
        v = np.array(sign) * RADII
        p0 = np.polynomial.Polynomial([*A_NOM, 1.0])
        pv = np.polynomial.Polynomial([*v, 0.0])
        # p(jw) = P_re(w) + j P_im(w); crossing where p0(jw) + k pv(jw) = 0 for real k > 0
        def parts(p):
            re = np.polynomial.Polynomial([c * (1j ** i).real for i, c in enumerate(p.coef)])
            im = np.polynomial.Polynomial([c * (1j ** i).imag for i, c in enumerate(p.coef)])
            return re, im
        r0, i0 = parts(p0)
        rv, iv = parts(pv)
        for w in (r0 * iv - i0 * rv).roots():
            if abs(w.imag) < 1e-9 and w.real >= 0:
                w = w.real
                den = rv(w) if abs(rv(w)) > abs(iv(w)) else iv(w)
                num = r0(w) if abs(rv(w)) > abs(iv(w)) else i0(w)
                k = -num / den
                if k > 0 and abs(p0(1j * w) + k * pv(1j * w)) < 1e-8 * (1 + abs(p0(1j * w))):
                    best = min(best, k)
    return best


def companion(p):
    a = [A_NOM[i] + 0 * p[i] + p[i] for i in range(4)]  # p are the coefficient offsets
    return ca.vertcat(ca.horzcat(0, 1, 0, 0), ca.horzcat(0, 0, 1, 0), ca.horzcat(0, 0, 0, 1),
                      ca.horzcat(-a[0], -a[1], -a[2], -a[3]))


def test_interval_polynomial_stability_margin_matches_kharitonov():
    exact = kharitonov_margin()
    assert 0.5 < exact < 5.0
    loop = loop_of(companion, np.zeros(4), RADII)
    assert loop.sizes == (1, 1, 1, 1)
    k, cert = stability_margin(loop, tol=5e-3, highest=5.0, points=20)
    assert cert.certified
    assert 0.98 * exact <= k <= exact * (1 + 1e-6)
    # lower end: the search finds an unstable member just beyond the exact margin, none just inside
    assert worst_max_real_part(loop.scaled(exact * 1.002), starts=16)[0] > 0.0
    assert worst_max_real_part(loop.scaled(exact * 0.998), starts=16)[0] < 0.0


M_KG, K0, C0, WK, WC = 2.0, 50.0, 4.0, 0.3, 0.4  # mass [kg], stiffness [N/m], damping [N s/m], relative ranges


def spring(p):
    return ca.vertcat(ca.horzcat(0, 1), ca.horzcat(-p[0] / M_KG, -p[1] / M_KG))


def test_spring_mass_damper_worst_damping():
    exact = C0 * (1 - WC) / (2 * np.sqrt(K0 * (1 + WK) * M_KG))  # lowest damping: soft damper, stiff spring
    loop = loop_of(spring, [K0, C0], [WK * K0, WC * C0])
    bound = guaranteed_damping(loop, tol=1e-4, starts=8)
    assert bound.found == pytest.approx(exact, abs=1e-6)
    assert 0.98 * exact <= bound.guaranteed <= exact
    assert bound.delta == pytest.approx([1.0, -1.0], abs=1e-6)
    assert bound.certificate.certified


SIGMA, OMEGA, W, V = 0.5, 2.0, 0.5, 0.4


def rotor(p):
    """Poles -sigma +- j omega sqrt((1 + w d)(1 - v d)): d enters two entries (repeated)."""
    return ca.vertcat(ca.horzcat(-SIGMA, OMEGA * (1 + W * p[0])), ca.horzcat(-OMEGA * (1 - V * p[0]), -SIGMA))


def test_repeated_parameter_keeps_its_repetition():
    d_star = (W - V) / (2 * W * V)  # interior maximum of (1 + w d)(1 - v d)
    exact = SIGMA / np.sqrt(SIGMA**2 + OMEGA**2 * (1 + W * d_star) * (1 - V * d_star))
    loop = loop_of(rotor, [0.0], [1.0])
    assert loop.sizes == (2,)
    kept = guaranteed_damping(loop, tol=1e-3, method="hybrid", starts=8)
    assert kept.found == pytest.approx(exact, abs=1e-6)
    assert kept.delta == pytest.approx([d_star], abs=1e-4)
    assert 0.98 * exact <= kept.guaranteed <= exact
    # independent copies (AB13MD alone) allow d1 != d2: the bound is valid but conservative
    copies = guaranteed_damping(loop, tol=1e-3, method="ab13md", starts=8)
    independent = SIGMA / np.sqrt(SIGMA**2 + OMEGA**2 * (1 + W) * (1 + V))
    assert copies.guaranteed <= independent + 1e-3
    assert copies.guaranteed < 0.9 * kept.guaranteed


def test_interval_certificate_sees_a_peak_between_grid_points():
    # a lightly damped pole pair at 10 rad/s, uncertain damping: the grid of 3 points cannot see its
    # narrow peak, the interval certificate must still refuse a line the box crosses
    zeta, wn = 0.05, 10.0
    loop = loop_of(lambda p: ca.vertcat(ca.horzcat(0, 1), ca.horzcat(-wn**2, -2 * (zeta + 0 * p[0] + p[0]) * wn)),
                   [0.0], [0.03])
    assert not certify_line(loop, BoundaryLine.damping(0.03), points=3).certified
    assert certify_line(loop, BoundaryLine.damping(0.015), points=3).certified
    assert damping_of(loop.matrix([-1.0])) == pytest.approx(0.02)


def test_dg_certifies_is_a_proof_not_a_guess():
    M = np.array([[0.0, 2.0], [0.6, 0.0]])  # real, repeated: mu = sqrt(1.2) for delta I_2
    assert not dg_certifies(M, [2], beta=1.0)
    assert dg_certifies(M, [2], beta=1.2)


def test_refined_grid_finds_the_spring_mass_damper_bracket():
    """The cheap check between grid points (a local search from each grid maximum) gives the same
    bracket as the interval proof on the spring-mass-damper's closed form."""
    m, k0, c0 = 2.0, 50.0, 4.0
    loop = loop_of(lambda p: ca.vertcat(ca.horzcat(0, 1), ca.horzcat(-p[0] / m, -p[1] / m)), [k0, c0], [15.0, 1.6])
    exact = (c0 - 1.6) / (2.0 * np.sqrt((k0 + 15.0) * m))
    bound = guaranteed_damping(loop, between="refine", points=12, starts=8)
    assert bound.certificate.certified
    assert 0.98 * exact <= bound.guaranteed <= exact * (1 + 1e-6)
    assert bound.found == pytest.approx(exact, abs=1e-6)


def test_sector_mu_criterion_is_below_one_exactly_inside_the_guarantee():
    m, k0, c0 = 2.0, 50.0, 4.0
    loop = loop_of(lambda p: ca.vertcat(ca.horzcat(0, 1), ca.horzcat(-p[0] / m, -p[1] / m)), [k0, c0], [15.0, 1.6])
    exact = (c0 - 1.6) / (2.0 * np.sqrt((k0 + 15.0) * m))
    assert sector_mu(loop, 0.97 * exact, points=12) < 1.0
    assert sector_mu(loop, 1.03 * exact, points=12) >= 1.0
    nominal = c0 / (2.0 * np.sqrt(k0 * m))
    assert sector_mu(loop, nominal + 0.1, points=12) == pytest.approx(1.1, abs=1e-9)
