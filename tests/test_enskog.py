"""The Enskog theory of the Delta-model (deltagas.theory.enskog): limits, structure, collision integrals."""

import math

import numpy as np
import pytest
from naive import enskog_elastic, garzo_dufty_enskog_hcs

from deltagas.theory import Enskog, FirstSonine, coefficients, gas, make_theory, normal_solutions, steady_state
from deltagas.theory.enskog import contact_value, register_contact_value
from deltagas.verify.dense import DENSE, closed_parts, montecarlo_dense, quadrature_dense

DILUTE_FIELDS_OF_DENSE = {"phi": 0.0, "chi": 1.0, "z": 1.0, "eta_bulk": 0.0}


def _strip(d):
    d = dict(d)
    d.pop("theory")
    return d


# ------------------------------------------------------------------------------ the dilute limit
@pytest.mark.parametrize("alpha", [0.7, 1.0])
def test_phi_zero_is_the_first_sonine_theory_bit_for_bit(dim, alpha):
    for formulas in ("verified", "seed"):
        fs, en = FirstSonine(formulas), Enskog(0.0, formulas=formulas)
        for method in ("closed", "normal"):
            a = steady_state(alpha, dim, method, theory=fs).as_dict()
            b = steady_state(alpha, dim, method, theory=en).as_dict()
            assert _strip(a) == _strip(b)
        for x in (0.0, 0.03, 0.2, 0.6):
            a = coefficients(alpha, x, dim, theory=fs).as_dict()
            b = coefficients(alpha, x, dim, theory=en).as_dict()
            assert _strip(a) == _strip(b)
            assert {k: b[k] for k in DILUTE_FIELDS_OF_DENSE} == DILUTE_FIELDS_OF_DENSE


def test_the_dense_corrections_vanish_linearly_in_phi(dim):
    base = steady_state(0.8, dim, "normal")
    for phi in (1e-4, 1e-3):
        st = steady_state(0.8, dim, "normal", theory=Enskog(phi))
        for k in ("eta", "kappa", "mu", "zeta1"):
            dev = abs(getattr(st, k) - getattr(base, k))
            assert dev < 60 * phi * max(1.0, abs(getattr(base, k))), (k, phi, dev)
            assert dev > 0 or k == "zeta1"


# ------------------------------------------------------------------------------ the homogeneous part
def test_enskog_predicts_no_density_dependence_of_the_steady_state_and_a2(dim):
    ref = steady_state(0.8, dim, "normal")
    for phi in (0.1, 0.3):
        th = Enskog(phi)
        st = steady_state(0.8, dim, "normal", theory=th)
        assert st.delta_star == pytest.approx(ref.delta_star, rel=1e-13) and st.a2 == pytest.approx(ref.a2, rel=1e-13)
        chi = float(gas.chi_eos(phi, dim))
        assert st.chi == pytest.approx(chi, rel=1e-15)
        x, mom = 0.2, {"a2": -0.05}
        assert th.zeta0_bar(0.8, x, mom, dim) == pytest.approx(chi * FirstSonine().zeta0_bar(0.8, x, mom, dim), rel=1e-15)
        # Z with the Delta term is the equation of state of gas.py
        assert st.z == pytest.approx(float(gas.enskog_z(phi, dim, chi, 0.8, st.delta_star, st.a2)), rel=1e-14)


def test_equation_of_state_derivatives_against_finite_differences(dim):
    th, alpha = Enskog(0.25), 0.8
    sols = normal_solutions(alpha, dim, theory=th)
    x = 0.9 * sols.delta_star_st
    v = sols.local(x)

    def p(n, T):  # p/(n0 T0) at phi = 0.25 n, Delta* = x (T)^(-1/2)
        xx = x / math.sqrt(T)
        return n * T * float(sols.local(xx, phi=0.25 * n)["z"])

    h = 1e-6
    assert v["p_n"] == pytest.approx((p(1 + h, 1.0) - p(1 - h, 1.0)) / (2 * h), rel=1e-7)
    assert v["p_T"] == pytest.approx((p(1.0, 1 + h) - p(1.0, 1 - h)) / (2 * h), rel=1e-7)
    chi = lambda ph: float(contact_value(None, dim)(ph))  # noqa: E731
    assert v["zeta0_n"] == pytest.approx(1 + 0.25 * (math.log(chi(0.25 + h)) - math.log(chi(0.25 - h))) / (2 * h),
                                         rel=1e-7)


# ------------------------------------------------------------------------------ the elastic limit
@pytest.mark.parametrize("phi", [0.05, 0.2, 0.4])
def test_elastic_limit_is_the_standard_enskog_theory(dim, phi):
    st = steady_state(1.0, dim, theory=Enskog(phi))
    chi = float(gas.chi_eos(phi, dim))
    ref = enskog_elastic(dim, phi, chi)
    assert st.eta == pytest.approx(ref["eta"], rel=1e-13)
    assert st.eta == pytest.approx(float(gas.enskog_viscosity_ratio(phi, dim)), rel=1e-13)
    assert st.kappa == pytest.approx(ref["kappa"], rel=1e-13)
    assert st.eta_bulk == pytest.approx(ref["eta_bulk"], rel=1e-13)
    assert st.z == pytest.approx(ref["z"], rel=1e-14) and st.z == pytest.approx(float(gas.z_eos(phi, dim)), rel=1e-13)
    assert st.mu == 0.0 and st.zeta1 == 0.0 and st.delta_star == 0.0


def test_elastic_closed_forms_of_the_textbooks():
    # Chapman-Cowling (spheres): eta/eta0 = 1/chi + 0.8 b n + 0.7712 (b n)^2 chi, b n = 4 phi (first Sonine)
    phi = 0.2
    chi = float(gas.chi_eos(phi, 3))
    st = steady_state(1.0, 3, theory=Enskog(phi))
    assert st.eta == pytest.approx(1 / chi + 0.8 * 4 * phi + (4 / 25 + 48 / (25 * math.pi)) * 16 * phi**2 * chi, rel=1e-13)
    # Gass (disks): eta/eta0 = 1/chi + 2 phi + (1 + 8/pi) phi^2 chi, kappa/kappa0 = 1/chi + 3 phi + (9/4 + 4/pi) phi^2 chi
    chi2 = float(gas.chi_eos(phi, 2))
    st2 = steady_state(1.0, 2, theory=Enskog(phi))
    assert st2.eta == pytest.approx(1 / chi2 + 2 * phi + (1 + 8 / math.pi) * phi**2 * chi2, rel=1e-13)
    assert st2.kappa == pytest.approx(1 / chi2 + 3 * phi + (9 / 4 + 4 / math.pi) * phi**2 * chi2, rel=1e-13)


# ------------------------------------------------------------------------------ Delta = 0: inelastic hard spheres
@pytest.mark.parametrize("alpha", [0.5, 0.8, 0.95])
@pytest.mark.parametrize("phi", [0.1, 0.3])
def test_delta_zero_is_the_enskog_theory_of_inelastic_hard_spheres(dim, alpha, phi):
    c = coefficients(alpha, 0.0, dim, theory=Enskog(phi))
    ref = garzo_dufty_enskog_hcs(alpha, dim, phi, float(gas.chi_eos(phi, dim)))
    assert c.a2 == pytest.approx(ref["a2"], rel=1e-10)
    for k in ("eta", "eta_bulk", "kappa", "z"):
        assert getattr(c, k) == pytest.approx(ref[k], rel=1e-9), k
    # the part of zeta_U from the gradients of f^(0) (the rest is carried by b2)
    sols = normal_solutions(alpha, dim, theory=Enskog(phi))
    b2_part = c.zeta1 - ref["zeta_u0"]
    from deltagas.theory.frequencies import zeta1_bar
    assert b2_part == pytest.approx(zeta1_bar(alpha, 0.0, c.a2, dim) * float(gas.chi_eos(phi, dim)) * sols.b2(0.0),
                                    rel=1e-9)


# ------------------------------------------------------------------------------ normal solutions
def test_normal_solutions_meet_the_steady_closed_forms(dim):
    th = Enskog(0.3)
    st = steady_state(0.8, dim, "normal", theory=th)
    c = coefficients(0.8, st.delta_star, dim, theory=th)
    for k in ("eta", "kappa", "mu", "zeta1", "b2", "eta_bulk", "z"):
        assert getattr(c, k) == pytest.approx(getattr(st, k), rel=2e-8, abs=1e-12), k


def test_local_values_at_another_packing_fraction(dim):
    s1 = normal_solutions(0.9, dim, theory=Enskog(0.1))
    s3 = normal_solutions(0.9, dim, theory=Enskog(0.3))
    x = np.array([0.02, 0.08, 0.3])
    a, b = s1.local(x, phi=0.3), s3.local(x)
    for k in ("eta", "kappa", "mu", "zeta1", "eta_bulk", "zeta0", "zeta0_s", "z", "p_n", "p_T", "zeta0_n"):
        assert np.allclose(a[k], b[k], rtol=1e-14, atol=1e-15), k
    phis = np.array([0.1, 0.2, 0.3])
    c = s1.local(x, phi=phis)
    for i, ph in enumerate(phis):
        s = normal_solutions(0.9, dim, theory=Enskog(float(ph)))
        assert c["eta"][i] == pytest.approx(float(s.eta(x[i])), rel=1e-14)


def test_the_dense_basis_is_shared_by_every_packing_fraction():
    from deltagas.theory.enskog import dense_basis

    dense_basis.cache_clear()
    normal_solutions(0.7, 2, theory=Enskog(0.11))
    normal_solutions(0.7, 2, theory=Enskog(0.12))
    assert dense_basis.cache_info().misses == 1


# ------------------------------------------------------------------------------ the objects
def test_enskog_is_a_value_and_validates_its_options():
    assert Enskog(0.2) == Enskog(0.2, "eos") == make_theory("enskog", phi=0.2) != Enskog(0.2, "seed" and None, formulas="seed")
    assert Enskog(0.2).describe() == {"name": "enskog", "phi": 0.2, "chi": "eos", "formulas": "verified"}
    assert Enskog(0.2, base=FirstSonine("seed")).formulas == "seed"
    for bad in (-0.1, 1.0, float("nan"), "0.2", True):
        with pytest.raises(ValueError, match="phi"):
            Enskog(bad)
    for bad in ("hard", 0.5, float("inf")):
        with pytest.raises(ValueError, match="chi"):
            Enskog(0.2, bad)
    with pytest.raises(ValueError, match="base"):
        Enskog(0.2, base=object())
    with pytest.raises(ValueError, match="formulas"):
        Enskog(0.2, base=FirstSonine("seed"), formulas="verified")


def test_other_contact_values():
    phi = 0.2
    const = steady_state(0.9, 2, theory=Enskog(phi, 1.5))
    assert const.chi == 1.5 and const.z == pytest.approx(float(gas.enskog_z(phi, 2, 1.5, 0.9, const.delta_star,
                                                                            const.a2)), rel=1e-14)
    register_contact_value("test-linear", lambda p: 1 + 2 * np.asarray(p), lambda p: 2 * np.asarray(p) / (1 + 2 * np.asarray(p)))
    st = steady_state(0.9, 2, theory=Enskog(phi, "test-linear"))
    assert st.chi == pytest.approx(1.4) and st.theory["chi"] == "test-linear"
    # the CS value in d = 2 when asked for by name
    assert steady_state(0.9, 2, theory=Enskog(phi, "carnahan-starling")).chi == pytest.approx(
        float(gas.chi_carnahan_starling(phi)))


# ------------------------------------------------------------------------------ collision integrals
@pytest.mark.parametrize("name", list(DENSE))
def test_closed_forms_against_quadrature(dim, name):
    alpha, x = (0.8, 0.15) if dim == 2 else (0.6, 0.4)
    r = quadrature_dense(name, alpha, x, dim, order=16)
    for c, v, e in zip(r.closed, r.values, r.errors):
        assert abs(c - v) <= 1e-9 * max(1.0, abs(c)) and abs(c - v) <= e + 1e-12, (name, r.closed, r.values, r.errors)


@pytest.mark.parametrize("name", ["B", "s_kappa", "g_kappa", "t_trace", "identity"])
def test_closed_forms_against_monte_carlo(dim, name):
    r = montecarlo_dense(name, 0.7, 0.3, dim, samples=100_000, seed=3)
    for c, v, e in zip(r.closed, r.values, r.errors):
        assert abs(c - v) < 4.5 * e + 1e-12, (name, r.closed, r.values, r.errors)


def test_the_independent_evaluation_can_fail():
    # the control: B with (1 + a2/16) instead of (1 - a2/16), and the t of the first derivation (a factor d)
    r = quadrature_dense("B", 0.8, 0.15, 2, order=16)
    assert abs(r.values[1] - r.closed[1]) < 1e-12 < 1e-2 < abs(r.values[1] + r.closed[1])
    t = quadrature_dense("t_trace", 0.8, 0.15, 3, order=16)
    assert abs(3 * t.closed[0] - t.values[0]) > 1.0


def test_shape_functions_that_share_an_integral():
    from deltagas.theory import enskog as E

    for d in (2, 3):
        for a, x, a2 in ((0.8, 0.1, -0.05), (0.3, 1.2, 0.1)):
            assert E.bulk_gradient(a, x, a2, d) == pytest.approx((d + 2) / d * E.eta_gradient(a, x, a2, d), rel=1e-15)
    assert closed_parts("identity", 0.8, 0.15, 2)[2] == 0.0


SYMBOLIC_FAST = ("B", "b_eta", "g_eta", "k_bulk", "b_kappa", "g_kappa", "z_u0", "identity")


@pytest.mark.parametrize("name", SYMBOLIC_FAST)
def test_closed_forms_are_exact(dim, name):
    pytest.importorskip("sympy")
    from deltagas.verify.dense import symbolic_parts

    for alpha, x in ((1.0, 0.0), (0.8, 0.1), (0.4, 0.9)):
        exact = symbolic_parts(name, alpha, x, dim)
        for c, s in zip(closed_parts(name, alpha, x, dim), exact):
            assert c == pytest.approx(s, rel=1e-12, abs=1e-13)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in DENSE if n not in SYMBOLIC_FAST])
def test_slow_closed_forms_are_exact(dim, name):
    test_closed_forms_are_exact(dim, name)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(DENSE))
def test_general_dimension_closed_forms(name):
    sp = pytest.importorskip("sympy")
    from deltagas.verify.dense import symbolic_dense

    g = symbolic_dense(name, None)
    d, al, D, a2, xi = sp.Symbol("d", positive=True), *sp.symbols("alpha Delta a2 xi", real=True)
    for dim in (2, 3):
        for alpha, x in ((0.8, 0.1), (0.4, 0.9)):
            for aa, xx in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)):
                v = float(g.subs({d: dim, al: alpha, D: x, a2: aa, xi: xx}))
                assert v == pytest.approx(float(DENSE[name].closed(alpha, x, aa, xx, dim)), rel=1e-12, abs=1e-13)
