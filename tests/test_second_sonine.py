"""The second-Sonine theory: exact limits, reductions to first Sonine, closed forms against quadrature and
Monte Carlo from the collision rule, the normal solutions, and the comparison with the package's DSMC."""

import math

import numpy as np
import pytest

from deltagas.theory import (
    FirstSonine,
    SecondSonine,
    a2_hcs,
    a2_quasi_steady,
    steady_state,
)
from deltagas.theory.second_sonine import Homogeneous
from deltagas.theory.sonine_moments import laguerre, moment
from deltagas.verify.montecarlo import montecarlo_function
from deltagas.verify.quadrature import integrate_function

sp = pytest.importorskip("sympy")

POINTS = [(1.0, 0.0), (0.8, 0.15), (0.5, 0.6)]
MONOS = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (2, 0, 0), (1, 1, 0), (0, 2, 0)]


# ------------------------------------------------------------------ numpy integrands (written out here)
def _sonine(p, u, dim, shift=0):
    coef = laguerre(p, dim, shift)
    return sum(float(c) * u**i for i, c in enumerate(coef))


def _sq(v):
    return np.sum(v * v, axis=-1)


def homogeneous_parts(p, dim):
    """phi1 phi2 (c1'^(2p) - c1^(2p)) split into the monomials MONOS of (a2, a3)."""

    def fn(c1, c2, c1p, c2p):
        q1, q2, q1p = _sq(c1), _sq(c2), _sq(c1p)
        d = q1p**p - q1**p
        s = {k: (_sonine(k, q1, dim), _sonine(k, q2, dim)) for k in (2, 3)}
        parts = [d, d * (s[2][0] + s[2][1]), d * (s[3][0] + s[3][1]), d * s[2][0] * s[2][1],
                 d * (s[2][0] * s[3][1] + s[3][0] * s[2][1]), d * s[3][0] * s[3][1]]
        return np.stack(parts, axis=-1)

    return fn


def family_parts(family, j, k, dim):
    """-[phi1 chi(c2) + chi(c1) phi2] . dpsi(c1), psi = X u^j, chi = X u^k, split into 1, a2, a3."""

    def contract(a, b):
        ab = np.sum(a * b, axis=-1)
        if family == "S":
            return ab**2 - _sq(a) * _sq(b) / dim
        return ab if family == "V" else np.ones_like(ab)

    def fn(c1, c2, c1p, c2p):
        q1, q2, q1p = _sq(c1), _sq(c2), _sq(c1p)
        t1 = contract(c2, c1p) * q1p**j - contract(c2, c1) * q1**j
        t2 = contract(c1, c1p) * q1p**j - contract(c1, c1) * q1**j
        parts = [-(q2**k * t1 + q1**k * t2)]
        for kk in (2, 3):
            parts.append(-(_sonine(kk, q1, dim) * q2**k * t1 + _sonine(kk, q2, dim) * q1**k * t2))
        return np.stack(parts, axis=-1)

    return fn


# --------------------------------------------------------------------------- closed forms vs integrals
@pytest.mark.parametrize("p", [1, 2, 3])
def test_homogeneous_moments_equal_their_quadrature(dim, p):
    for alpha, x in POINTS:
        q, err = integrate_function(homogeneous_parts(p, dim), alpha, x, dim, order=24)
        closed = moment(f"H{p}", alpha, x, dim)
        for i, mono in enumerate(MONOS):
            assert closed.get(mono, 0.0) == pytest.approx(q[i], rel=1e-9, abs=1e-9 + 10 * err[i])


@pytest.mark.parametrize("family,j,k", [("S", 0, 0), ("S", 1, 1), ("S", 0, 3), ("V", 1, 1), ("V", 2, 2),
                                        ("V", 1, 4), ("T", 2, 2), ("T", 3, 3), ("T", 1, 2)])
def test_linearised_operator_elements_equal_their_quadrature(dim, family, j, k):
    for alpha, x in POINTS[1:]:
        q, err = integrate_function(family_parts(family, j, k, dim), alpha, x, dim, order=24)
        closed = moment(f"{family}_{j}_{k}", alpha, x, dim)
        scale = 1.0 / dim if family == "S" else 1.0  # the stored S elements are d D:D
        for i, mono in enumerate(MONOS[:3]):
            assert scale * closed.get(mono, 0.0) == pytest.approx(q[i], rel=1e-9, abs=1e-9 + 10 * err[i])


def test_closed_forms_agree_with_monte_carlo_from_the_collision_rule(dim):
    alpha, x = 0.7, 0.3
    mc, se = montecarlo_function(homogeneous_parts(3, dim), alpha, x, dim, samples=400_000, seed=3)
    closed = moment("H3", alpha, x, dim)
    for i, mono in enumerate(MONOS):
        assert abs(closed.get(mono, 0.0) - mc[i]) < 5 * se[i] + 1e-12
    mc, se = montecarlo_function(family_parts("V", 2, 2, dim), alpha, x, dim, samples=400_000, seed=4)
    closed = moment("V_2_2", alpha, x, dim)
    for i, mono in enumerate(MONOS[:3]):
        assert abs(closed.get(mono, 0.0) - mc[i]) < 5 * se[i] + 1e-12


def test_cooling_rate_coefficients_follow_the_laguerre_projection(dim):
    # <g^q>/<g^q>_M = 1 + q(q-2)/16 a2 - q(q-2)(q-4)/384 a3 (q = 3: 3/16, 1/64; q = 1: -1/16, -1/64), derived
    # from E[S_p(c1^2) | g] = 2^-p S_p(g^2/2) independently of the symbolic engine
    h = Homogeneous(0.6, dim, "full")
    for x in (0.0, 0.4):
        z = h.zeta(x)
        zm = FirstSonine().zeta0_bar(0.6, x, {"a2": 0.0}, dim)
        k = 2.0**1.5 * math.pi ** ((dim - 1) / 2) / (math.gamma(dim / 2) * dim)
        inel, drive = k * 0.5 * (1 - 0.36), k * x * x
        assert z[(0, 0, 0)] == pytest.approx(zm, rel=1e-13)
        assert z[(1, 0, 0)] == pytest.approx(3 / 16 * inel + drive / 16, rel=1e-12, abs=1e-14)
        assert z[(0, 1, 0)] == pytest.approx(inel / 64 + drive / 64, rel=1e-12, abs=1e-14)


# ------------------------------------------------------------------------------ exact elastic limits
def _exact_elastic_ratio(family, dim):
    """nu_00 (nu^-1)_00 of the two-polynomial system at alpha = 1, Delta* = 0, a = 0, exactly."""
    from deltagas.theory._sonine_data import MOMENTS
    from deltagas.theory.second_sonine import _basis

    d = sp.Integer(dim)

    def element(j, k):
        tot = 0
        for (q2, q3, q4, pD, pa, spi, s2), expr in MOMENTS[f"{family}_{j}_{k}"].items():
            if (q2, q3, q4, pD) == (0, 0, 0, 0):
                tot += sp.sympify(expr).subs("d", d) * sp.sqrt(sp.pi) ** spi * sp.sqrt(2) ** s2
        return tot

    basis = _basis(family, dim, 2)
    nu = sp.Matrix(2, 2, lambda p, q: sum(sp.Rational(cj.numerator, cj.denominator) *
                                          sp.Rational(ck.numerator, ck.denominator) * element(j, k)
                                          for j, cj in enumerate(basis[p]) for k, ck in enumerate(basis[q])
                                          if cj and ck and not (family == "V" and j == 0)))
    return sp.nsimplify(sp.simplify(nu[0, 0] * nu.inv()[0, 0]))


def test_second_chapman_cowling_approximation_of_hard_spheres_is_exact():
    assert _exact_elastic_ratio("S", 3) == 1 + sp.Rational(3, 202)
    assert _exact_elastic_ratio("V", 3) == 1 + sp.Rational(1, 44)
    # hard disks: the same derivation at d = 2
    assert _exact_elastic_ratio("S", 2) == sp.Rational(51, 50)
    assert _exact_elastic_ratio("V", 2) == sp.Rational(39, 38)


def test_elastic_gas_has_the_second_approximation_coefficients(dim):
    st = steady_state(1.0, dim, theory=SecondSonine())
    eta2 = {2: 51 / 50, 3: 1 + 3 / 202}[dim]
    kap2 = {2: 39 / 38, 3: 1 + 1 / 44}[dim]
    assert st.delta_star == 0.0 and st.a2 == 0.0 and st.a3 == 0.0 and st.mu == 0.0 and st.zeta1 == 0.0
    assert st.eta == pytest.approx(eta2, rel=1e-13) and st.kappa == pytest.approx(kap2, rel=1e-13)
    one = steady_state(1.0, dim, theory=SecondSonine(transport="one"))
    assert one.eta == pytest.approx(1.0, rel=1e-13) and one.kappa == pytest.approx(1.0, rel=1e-13)


# ------------------------------------------------------------------------ reductions to first Sonine
def test_one_polynomial_transport_at_a3_zero_is_the_seed_theory(dim):
    fs, ss = FirstSonine(), SecondSonine("linear", "one")
    for alpha in (0.6, 0.9):
        st = fs.steady_state(alpha, dim, "normal")
        x, a2, s2 = st.delta_star, st.a2, st.a2_slope * st.delta_star
        ref = fs.steady_coefficients(alpha, dim, x, {"a2": a2}, {"a2": s2})
        got = ss.steady_coefficients(alpha, dim, x, {"a2": a2, "a3": 0.0}, {"a2": s2, "a3": 0.0})
        for key in ("nu_eta", "nu_kappa", "eta", "kappa", "mu", "zeta1", "b2"):
            assert got[key] == pytest.approx(ref[key], rel=1e-11, abs=1e-15), key


def test_linear_a2_equation_at_a3_zero_is_ap1_14(dim):
    # the p = 2 row of (SS.1), linear truncation, a3 = 0, derivative dropped: the seed's (4.5); at Delta* = 0
    # the van Noije-Ernst value
    for alpha, x in ((0.5, 0.0), (0.7, 0.2), (0.9, 0.05)):
        row = Homogeneous(alpha, dim, "linear").rows(x)[0]
        a2 = -row[(0, 0, 0)] / row[(1, 0, 0)]
        assert a2 == pytest.approx(float(a2_quasi_steady(alpha, x, dim)), rel=1e-12)
    row = Homogeneous(0.5, dim, "linear").rows(0.0)[0]
    assert -row[(0, 0, 0)] / row[(1, 0, 0)] == pytest.approx(a2_hcs(0.5, dim), rel=1e-12)


# ------------------------------------------------------------------------------ the steady state
@pytest.mark.parametrize("truncation", ["linear", "quadratic", "full"])
def test_steady_state_is_a_fixed_point_of_the_moment_equations(dim, truncation):
    th = SecondSonine(truncation)
    st = th.steady_state(0.7, dim)
    h = Homogeneous(0.7, dim, truncation)
    a = {"a2": st.a2, "a3": st.a3, "a4": 0.0}
    from deltagas.theory.sonine_moments import combine

    assert abs(st.zeta0) < 1e-12
    for row in h.rows(st.delta_star):
        assert abs(combine(row, a)) < 1e-12
    assert st.a3 < 0 and st.a2 < 0  # both more negative: the heating state depopulates the tail


def test_odes_at_zero_cooling_rate_reproduce_the_closed_forms(dim):
    th = SecondSonine()
    st = th.steady_state(0.8, dim, "normal")
    c = th.coefficients(0.8, st.delta_star, dim)
    for key in ("eta", "kappa", "mu", "zeta1"):
        assert getattr(c, key) == pytest.approx(getattr(st, key), rel=1e-9, abs=1e-13), key
    closed = th.steady_state(0.8, dim, "closed")
    assert closed.delta_star == pytest.approx(st.delta_star, rel=1e-5)  # exact at zeta0_bar = 0 up to (SS.1)'s eps
    assert closed.eta == pytest.approx(st.eta, rel=1e-5)


def test_cooling_branch_starts_at_the_homogeneous_cooling_state(dim):
    th = SecondSonine()
    ns = th.normal_solutions(0.8, dim)
    qs = th.quasi_steady_moments(0.8, 0.0, dim)
    assert ns.a2(0.0) == pytest.approx(float(qs["a2"]), rel=1e-10)
    assert ns.a3(0.0) == pytest.approx(float(qs["a3"]), rel=1e-10)
    assert ns.a2.uncertainty(0.5 * ns.delta_star_st) < 1e-8


# --------------------------------------------------------------------------------- against DSMC
# steady states of docs/dsmc.md (python scripts/dsmc_validate.py): (Delta*_st, a2, a3) +- errors
DSMC_STEADY = {
    (2, 0.5): (0.367492, -0.11575, 1e-4, -0.06892, 9e-5), (2, 0.7): (0.226519, -0.09398, 1e-4, -0.04961, 9e-5),
    (2, 0.9): (0.078086, -0.04400, 1e-4, -0.01679, 8e-5), (3, 0.5): (0.370429, -0.06911, 2e-4, -0.02985, 8e-5),
    (3, 0.7): (0.228116, -0.05332, 1e-4, -0.02024, 1e-4), (3, 0.9): (0.078394, -0.02307, 7e-5, -0.00653, 5e-5),
}


def test_second_sonine_meets_the_dsmc_targets_where_first_sonine_does_not(dim):
    for (d, alpha), (x, a2, ea2, a3, ea3) in DSMC_STEADY.items():
        if d != dim:
            continue
        ss, fs = steady_state(alpha, dim, theory=SecondSonine()), steady_state(alpha, dim)
        assert abs(ss.a2 / a2 - 1) < 0.03 < abs(fs.a2 / a2 - 1)
        assert abs(ss.a3 - a3) < max(3 * ea3, 0.2 * abs(a3))
        assert abs(ss.delta_star / x - 1) < abs(fs.delta_star / x - 1)


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="truncation"):
        SecondSonine(truncation="cubic")
    with pytest.raises(ValueError, match="transport"):
        SecondSonine(transport="four")
    with pytest.raises(ValueError, match="formulas"):
        SecondSonine(formulas="seed")
    assert SecondSonine() == SecondSonine("linear", "two") != SecondSonine("quadratic")
