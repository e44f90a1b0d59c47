"""Independent evaluation of the seed's collision integrals (deltagas.verify)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from deltagas import config
from deltagas.model import collide
from deltagas.verify import (
    QUANTITIES,
    closed_forms,
    montecarlo,
    quadrature,
    quadrature_all,
    verify_seed,
)
from deltagas.verify.integrals import INTEGRANDS, Pair
from deltagas.verify.quadrature import integrate_many

DIMS = (2, 3)
PRINTED_OK = ("zeta0", "A0", "A1", "B0", "B1", "nu_eta", "zeta1")
POINTS = ((0.5, 0.2), (0.9, 1.0), (1.0, 0.05), (0.3, 0.0))


def _pref(d):
    return math.pi ** ((d - 1) / 2) / math.gamma(d / 2)


@pytest.fixture(scope="module", params=DIMS, ids=lambda d: f"d{d}")
def quad_points(request):
    """Default-order quadrature of every quantity at POINTS, one dimension."""
    d = request.param
    return d, {pt: quadrature_all(list(QUANTITIES), *pt, d) for pt in POINTS}


# ------------------------------------------------------------------------------- quadrature vs closed forms
def test_quadrature_agrees_with_verified_forms(quad_points):
    d, res = quad_points
    for (a, x), by_q in res.items():
        for name, r in by_q.items():
            _, verified = closed_forms(name, a, x, d)
            for v, q, e, part in zip(verified, r.values, r.errors, r.parts):
                assert e < 1e-9, (name, part, a, x, e)
                assert abs(v - q) <= config.VERIFY_SIGMAS * e, (name, part, a, x, v, q, e)


def test_quadrature_agrees_with_printed_forms_except_nu_kappa_and_chi(quad_points):
    d, res = quad_points
    for (a, x), by_q in res.items():
        for name in PRINTED_OK:
            r = by_q[name]
            printed, _ = closed_forms(name, a, x, d)
            for p, q, e in zip(printed, r.values, r.errors):
                assert abs(p - q) <= config.VERIFY_SIGMAS * e, (name, a, x)
        # the a2^1 part of printed nu_kappa is right everywhere, and both forms are right at Delta* = 0
        pk, _ = closed_forms("nu_kappa", a, x, d)
        r = by_q["nu_kappa"]
        assert abs(pk[1] - r.q1) <= config.VERIFY_SIGMAS * r.err1
        if x == 0.0:
            for name in ("nu_kappa", "chi"):
                printed, _ = closed_forms(name, a, x, d)
                r = by_q[name]
                assert abs(printed[0] - r.q0) <= config.VERIFY_SIGMAS * r.err0
                assert abs(printed[1] - r.q1) <= config.VERIFY_SIGMAS * r.err1


def test_printed_nu_kappa_misses_half_the_linear_term(quad_points):
    """(ap2.6): printed - independent = +sqrt(pi/2) [2(1-d) + (d+8) alpha] Delta* P, i.e. the
    Delta*-linear coefficient of the integral is sqrt(2 pi), twice the printed sqrt(pi/2) term."""
    d, res = quad_points
    p = _pref(d) / (math.sqrt(2.0) * d * (d + 2))
    for (a, x), by_q in res.items():
        if x == 0.0:
            continue
        r = by_q["nu_kappa"]
        printed, _ = closed_forms("nu_kappa", a, x, d)
        expected = math.sqrt(math.pi / 2) * (2 * (1 - d) + (d + 8) * a) * x * p
        assert abs((printed[0] - r.q0) - expected) <= 5 * r.err0 + 1e-12
        assert abs(printed[0] - r.q0) > 1e3 * r.err0  # a real disagreement


def test_printed_chi_lacks_delta4_term(quad_points):
    """(ap3.7): printed - independent = -4 sqrt(2) (x^2 - x^4)(32 + 15 a2) pi^((d-1)/2) / (2^11 Gamma(d/2)),
    i.e. "-4 Delta*^2 (32 + 15 a2)" must read "-4 Delta*^4 (...)" (the two coincide at Delta* = 1)."""
    d, res = quad_points
    k = 4.0 * math.sqrt(2.0) * _pref(d) / 2.0**11
    for (a, x), by_q in res.items():
        r = by_q["chi"]
        printed, _ = closed_forms("chi", a, x, d)
        for part, (c, q, e) in enumerate(zip(printed, r.values, r.errors)):
            expected = -k * (x**2 - x**4) * (32.0 if part == 0 else 15.0)
            assert abs((c - q) - expected) <= 5 * e + 1e-12, (a, x, part)
            if 0.0 < x < 1.0:
                assert abs(c - q) > 1e3 * e


@pytest.mark.parametrize("d", DIMS)
def test_delta_polynomials_of_nu_kappa_and_chi(d):
    """Fit the independent values as polynomials in Delta*: nu_kappa is quadratic with linear
    coefficient twice the printed one; chi is quartic, with the Delta*^4 coefficient -4 sqrt(2)(32 + 15 a2)
    pi^((d-1)/2) / (2^11 Gamma(d/2)) that the printed form lacks."""
    alpha = 0.8
    xs = np.array([0.0, 0.25, 0.5, 0.75, 1.0, 1.25])
    res = integrate_many(["kappa", "chi"], [(alpha, x) for x in xs], d, order=24)
    kap = np.array([[r["kappa"][0][p] for r in res] for p in (0, 1)])
    chi = np.array([[r["chi"][0][p] for r in res] for p in (0, 1)])
    for p in (0, 1):
        ck = np.polynomial.polynomial.polyfit(xs, kap[p], 5)
        cc = np.polynomial.polynomial.polyfit(xs, chi[p], 5)
        assert np.all(np.abs(ck[3:]) < 1e-9)  # nu_kappa: no Delta*^3..5
        assert abs(cc[5]) < 1e-9  # chi: no Delta*^5
        printed_k = [closed_forms("nu_kappa", alpha, x, d)[0][p] for x in xs]
        printed_c = [closed_forms("chi", alpha, x, d)[0][p] for x in xs]
        pk = np.polynomial.polynomial.polyfit(xs, printed_k, 5)
        pc = np.polynomial.polynomial.polyfit(xs, printed_c, 5)
        if p == 0:
            assert ck[1] == pytest.approx(2.0 * pk[1], rel=1e-9)
        else:
            assert ck[1] == pytest.approx(pk[1], abs=1e-9)
        assert pc[4] == pytest.approx(0.0, abs=1e-9)
        k = 4.0 * math.sqrt(2.0) * _pref(d) / 2.0**11 * (32.0 if p == 0 else 15.0)
        assert cc[4] == pytest.approx(-k, rel=1e-7)


@pytest.mark.parametrize("d", DIMS)
def test_error_bar_is_honest_at_low_order(d):
    """|Q(n) - Q(2n)| bounds the actual error (against the verified forms) once the rule resolves."""
    for n in (8, 12):
        r = quadrature("chi", 0.7, 0.5, d, order=n)
        _, v = closed_forms("chi", 0.7, 0.5, d)
        for vi, qi, ei in zip(v, r.values, r.errors):
            assert abs(vi - qi) <= ei


@pytest.mark.parametrize("d", DIMS)
def test_exchange_identities(d):
    """Exchanging the particles maps the a2^1 part of one integral onto the a2^0 part of another:
    Coll[(S2_1 + S2_2)(c1'^4 - c1^4)] = chi_0 and zeta1_0 = zeta0_1 / d.  In closed form the first reads
    chi(a2 = 0) = pi^((d-1)/2) / (2^(3/2) Gamma(d/2)) B1 (ap1.18): it holds for the verified chi and fails
    for the printed one, so the seed's own B1 already implies the Delta*^4 reading of (ap3.7)."""
    pts = [(0.4, 0.0), (0.8, 0.35), (1.0, 0.7)]
    for (a, x), r in zip(pts, integrate_many(["c4", "chi", "energy", "zeta1"], pts, d, order=16)):
        assert abs(r["chi"][0][0] - r["c4"][0][1]) <= 5 * (r["chi"][1][0] + r["c4"][1][1])
        assert abs(r["zeta1"][0][0] - r["energy"][0][1] / d) <= 5 * (r["zeta1"][1][0] + r["energy"][1][1])
        k = _pref(d) / 2.0**1.5
        b1 = closed_forms("B1", a, x, d)[0][0]
        printed, verified = closed_forms("chi", a, x, d)
        assert verified[0] == pytest.approx(k * b1, abs=1e-12)
        if x > 0:
            assert abs(printed[0] - k * b1) > 1e-3
        z1 = closed_forms("zeta1", a, x, d)[0][0]
        assert z1 == pytest.approx(closed_forms("zeta0", a, x, d)[0][1] / d, abs=1e-14)


def test_symmetry_reduction_of_the_d3_grid():
    """The d = 3 grid integrates the azimuth exactly and folds C_3; the full grid gives the same."""
    keys = ["energy", "c4", "eta", "kappa", "zeta1", "chi"]
    red = integrate_many(keys, [(0.7, 0.5)], 3, order=8)[0]
    full = integrate_many(keys, [(0.7, 0.5)], 3, order=8, reduced=False)[0]
    for k in keys:
        np.testing.assert_allclose(red[k][0], full[k][0], rtol=1e-12, atol=1e-12)


# ----------------------------------------------------------------------------------------- physics
@pytest.mark.parametrize("d", DIMS)
def test_elastic_limit(d):
    """alpha = 1, Delta* = 0: no energy change (zeta0_bar = 0, also its a2 part) and the elastic
    nu_eta_bar = 4 sqrt(2) pi^((d-1)/2) / ((d+2) Gamma(d/2))."""
    z = quadrature("zeta0", 1.0, 0.0, d)
    assert abs(z.q0) < 1e-12 and abs(z.q1) < 1e-12
    z1 = quadrature("zeta1", 1.0, 0.0, d)
    assert abs(z1.q0) < 1e-12 and abs(z1.q1) < 1e-12
    nu = quadrature("nu_eta", 1.0, 0.0, d)
    assert nu.q0 == pytest.approx(4.0 * math.sqrt(2.0) * _pref(d) / (d + 2), rel=1e-12)
    # an inelastic or Delta-driven collision does change the energy
    assert quadrature("zeta0", 0.9, 0.0, d).q0 > 1e-3
    assert quadrature("zeta0", 1.0, 0.3, d).q0 < -1e-3


@pytest.mark.parametrize("d", DIMS)
def test_momentum_conservation_inside_integrand(d):
    """(2.11): Coll[(c1' + c2' - c1 - c2) . e] = 0, while one particle's momentum does change."""
    for method in (quadrature, montecarlo):
        kw = {"samples": 20_000} if method is montecarlo else {}
        m = method("momentum", 0.6, 0.4, d, **kw)
        assert abs(m.q0) < 1e-12 and abs(m.q1) < 1e-12
        m1 = method("momentum1", 0.6, 0.4, d, **kw)
        assert abs(m1.q0) > 1.0
    # pointwise, on random pairs, in every component
    rng = np.random.default_rng(1)
    c1, c2 = rng.normal(size=(2, 1000, d))
    s = rng.normal(size=(1000, d))
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    c1p, c2p = collide(c1, c2, s, 0.6, 0.4)
    assert np.max(np.abs(c1p + c2p - c1 - c2)) < 1e-13


def test_integrands_accept_arrays_or_pair():
    rng = np.random.default_rng(2)
    c1, c2 = rng.normal(size=(2, 50, 3))
    s = rng.normal(size=(50, 3))
    s /= np.linalg.norm(s, axis=1, keepdims=True)
    c1p, c2p = collide(c1, c2, s, 0.7, 0.1)
    for name, fn in INTEGRANDS.items():
        a = fn(c1, c2, c1p, c2p, 3)
        b = fn(Pair(c1, c2, c1p, c2p, 3))
        np.testing.assert_allclose(a, b, rtol=0, atol=0)
    q = QUANTITIES["A1"]
    (f1,) = q.build(c1, c2, c1p, c2p, 3)
    assert f1.shape == (50,)


# --------------------------------------------------------------------------------------- Monte Carlo
@pytest.mark.parametrize("d", DIMS)
def test_montecarlo_agrees_with_quadrature(d):
    a, x = 0.7, 0.5
    for name in ("zeta0", "B0", "B1", "nu_eta", "nu_kappa", "zeta1", "chi"):
        mc = montecarlo(name, a, x, d, samples=200_000, seed=3)
        qd = quadrature(name, a, x, d, order=24)
        for m, q, e in zip(mc.values, qd.values, mc.errors):
            assert 0 < e < math.inf
            assert abs(m - q) <= 5.0 * e, (name, m, q, e)


def test_montecarlo_reproducible_and_order_independent():
    a = montecarlo("nu_kappa", 0.5, 0.2, 2, samples=30_000, seed=7)
    montecarlo("chi", 0.9, 1.0, 3, samples=10_000, seed=7)  # unrelated work in between
    b = montecarlo("nu_kappa", 0.5, 0.2, 2, samples=30_000, seed=7)
    assert a.values == b.values and a.errors == b.errors
    c = montecarlo("nu_kappa", 0.5, 0.2, 2, samples=30_000, seed=8)
    assert c.values != a.values
    # zeta0 and A0 share the energy integral, so their estimates are exactly proportional
    z = montecarlo("zeta0", 0.5, 0.2, 2, samples=10_000, seed=7)
    a0 = montecarlo("A0", 0.5, 0.2, 2, samples=10_000, seed=7)
    assert a0.q0 == pytest.approx(4.0 * z.q0 / (2.0**1.5 * _pref(2) / 2), rel=1e-13)
    # a point's value does not depend on the grid order (nor on which other points it contains)
    kw = dict(alphas=(0.8,), dims=(2,), method="montecarlo", samples=5_000, seed=1, quantities=("nu_eta",))
    r1 = verify_seed(delta_stars=(0.1, 0.4), **kw)
    r2 = verify_seed(delta_stars=(0.4, 0.1), **kw)
    r3 = verify_seed(delta_stars=(0.4,), **kw)
    v1 = {(r.delta_star, r.part): r.independent for r in r1.rows}
    v2 = {(r.delta_star, r.part): r.independent for r in r2.rows}
    v3 = {(r.delta_star, r.part): r.independent for r in r3.rows}
    assert v1 == v2
    assert all(v3[k] == v1[k] for k in v3)


def test_result_unpacks():
    q0, q1, e0, e1 = quadrature("nu_eta", 0.8, 0.1, 2, order=12)
    assert q0 > 0 and q1 < 0 and e0 >= 0 and e1 >= 0
    q0, q1, e0, e1 = quadrature("A0", 0.8, 0.1, 2, order=12)
    assert math.isfinite(q0) and math.isnan(q1) and math.isnan(e1)
    q0, q1, e0, e1 = quadrature("B1", 0.8, 0.1, 2, order=12)
    assert math.isnan(q0) and math.isfinite(q1)


# ------------------------------------------------------------------------------------------- report
def test_verify_seed_tiny_grid():
    rep = verify_seed(alphas=(0.6, 1.0), delta_stars=(0.0, 0.3), dims=(2, 3))
    assert rep.disagreeing == ["nu_kappa", "chi"]
    assert rep.all_verified_agree
    by_q = {s.quantity: s for s in rep.summary}
    for name in PRINTED_OK:
        assert by_q[name].printed_agrees
        assert by_q[name].verified_agrees
    for name in ("nu_kappa", "chi"):
        assert not by_q[name].printed_agrees and by_q[name].printed_max_deviation > 1e6
        assert by_q[name].verified_agrees and by_q[name].verified_max_deviation < config.VERIFY_SIGMAS
        assert by_q[name].printed_worst["delta_star"] == 0.3
    # flagged rows are exactly those with Delta* > 0 (and, for nu_kappa, only the a2^0 part)
    flagged = {(r.quantity, r.part, r.delta_star) for r in rep.rows if not r.printed_agrees}
    assert flagged == {("nu_kappa", "a2^0", 0.3), ("chi", "a2^0", 0.3), ("chi", "a2^1", 0.3)}
    text = rep.table()
    assert "DISAGREES" in text and "Printed forms that disagree: nu_kappa, chi" in text
    d = rep.as_dict()
    json.dumps(d)
    assert d["disagreeing"] == ["nu_kappa", "chi"] and d["all_verified_agree"] is True
    assert len(d["rows"]) == len(rep.rows) and isinstance(d["rows"][0]["printed"], float)


def test_verify_seed_both_methods():
    rep = verify_seed(alphas=(0.8,), delta_stars=(1.0,), dims=(2,), method="both", samples=100_000, order=16)
    assert {r.method for r in rep.rows} == {"quadrature", "montecarlo"}
    assert set(rep.cross_check) == set(QUANTITIES)
    assert max(rep.cross_check.values()) < 5.0
    assert set(rep.timings) == {"quadrature", "montecarlo"}
    assert "Monte Carlo vs quadrature" in rep.table()
    assert "nu_kappa" in rep.disagreeing  # by quadrature; chi's printed form is right at Delta* = 1
    assert "chi" not in rep.disagreeing
    assert rep.all_verified_agree


# ---------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: quadrature("chi", 0.0, 0.1, 2), "alpha"),
        (lambda: quadrature("chi", 1.5, 0.1, 2), "alpha"),
        (lambda: quadrature("chi", 0.5, -0.1, 2), "delta_star"),
        (lambda: quadrature("chi", 0.5, 0.1, 4), "dim"),
        (lambda: quadrature("chi", 0.5, 0.1, 2, order=1), "order"),
        (lambda: quadrature("bogus", 0.5, 0.1, 2), "quantity"),
        (lambda: montecarlo("chi", 0.5, 0.1, 2, samples=0), "samples"),
        (lambda: montecarlo("chi", 0.5, 0.1, 2, samples=2.5), "samples"),
        (lambda: montecarlo("chi", 0.5, 0.1, 2, seed=-1), "seed"),
        (lambda: montecarlo("chi", float("nan"), 0.1, 2), "alpha"),
        (lambda: verify_seed(alphas=(0.5, 1.2)), "alpha"),
        (lambda: verify_seed(delta_stars=(-1.0,)), "delta_stars"),
        (lambda: verify_seed(dims=(1,)), "dim"),
        (lambda: verify_seed(method="exact"), "method"),
        (lambda: verify_seed(method="montecarlo", samples=0), "samples"),
        (lambda: verify_seed(quantities=("momentum",)), "quantities"),
        (lambda: verify_seed(alphas=()), "alphas"),
    ],
)
def test_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()
