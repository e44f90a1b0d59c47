import numpy as np
import pytest

from deltagas import normal_solutions, steady_state
from deltagas.theory import FirstSonine, a2_quasi_steady, closed_forms, markdown_table, steady_table
from deltagas.theory.sonine import complex_step

ALPHAS = [0.3, 0.5, 0.7, 0.8, 0.9, 0.95]


@pytest.mark.parametrize("formulas", ["seed", "verified"])
@pytest.mark.parametrize("alpha", ALPHAS)
def test_odes_at_zero_cooling_rate_reproduce_the_closed_forms(dim, alpha, formulas):
    # (2.28)-(2.30) and (ap3.3) evaluated at zeta0_bar = 0 (their node values -p/q) must equal
    # (4.1a)-(4.4) fed with the same a2 and d a2/d Delta*
    s = normal_solutions(alpha, dim, formulas)
    x = s.delta_star_st
    cf = closed_forms(alpha, x, float(s.a2(x)), float(s.a2.derivative_s(x)) / x, dim, formulas)
    for name in ("eta", "kappa", "mu", "b2"):
        assert getattr(s, name).nodes[0].value == pytest.approx(cf[name], rel=1e-9, abs=1e-13), name
    assert abs(cf["zeta0"]) < 1e-12
    st = steady_state(alpha, dim, "normal", formulas)
    for name in ("eta", "kappa", "mu", "zeta1", "b2"):
        assert getattr(st, name) == pytest.approx(cf[name], rel=1e-7, abs=1e-12)


def test_closed_method_uses_4_5_and_its_slope(dim):
    st = steady_state(0.8, dim, "closed")
    assert st.a2 == pytest.approx(a2_quasi_steady(0.8, st.delta_star, dim), rel=1e-14)
    assert st.a2_slope == pytest.approx(complex_step(lambda t: FirstSonine().quasi_steady_moments(0.8, t, dim)["a2"], st.delta_star))
    assert abs(st.zeta0) < 1e-13


def test_closed_and_normal_differ_through_the_a2_slope():
    # same Delta*_st and a2 to a few 1e-3, but the slope of a2 from (4.5) is off by tens of percent,
    # which shows in zeta_1,st and kappa_st (and not in eta_st, which does not depend on the slope)
    c, n = steady_state(0.5, 2, "closed"), steady_state(0.5, 2, "normal")
    assert c.delta_star == pytest.approx(n.delta_star, rel=1e-4)
    assert c.a2 == pytest.approx(n.a2, rel=5e-3)
    assert abs(c.a2_slope / n.a2_slope - 1) > 0.2
    assert abs(c.zeta1 / n.zeta1 - 1) > 0.2
    assert abs(c.kappa / n.kappa - 1) > 5e-3
    assert c.eta == pytest.approx(n.eta, rel=1e-4)


@pytest.mark.parametrize("method", ["closed", "normal"])
def test_viscosity_expansion_5_2(method):
    # (5.2): eta_st = 1 - (17/64)(1 - alpha) + O((1 - alpha)^2)
    eps = np.array([1e-3, 2e-3, 4e-3])
    slope = np.array([(1 - steady_state(1 - e, 2, method).eta) / e for e in eps])
    # the first-order coefficient, with the O(eps) remainder removed by linear extrapolation
    c1 = 2 * slope[0] - slope[1]
    assert c1 == pytest.approx(17 / 64, abs=2e-4)
    assert np.all(np.abs(slope - 17 / 64) < 0.01)


def test_elastic_end(dim):
    for method in ("closed", "normal"):
        st = steady_state(1.0, dim, method)
        assert (st.delta_star, st.a2, st.eta, st.kappa, st.mu, st.zeta1) == pytest.approx((0, 0, 1, 1, 0, 0))


def test_steady_temperature_and_table():
    st = steady_state(0.9)
    assert st.temperature(0.2, mass=2.0) == pytest.approx(2.0 * 0.2**2 / (2 * st.delta_star**2))
    rows = steady_table((0.8, 0.9), 2)
    assert len(rows) == 8 and {r.method for r in rows} == {"closed", "normal"}
    md = markdown_table(rows)
    assert md.count("\n") == 10 and "| alpha |" in md


def test_bad_input():
    with pytest.raises(ValueError, match="alpha"):
        steady_state(1.5)
    with pytest.raises(ValueError, match="method"):
        steady_state(0.9, method="robust")
    with pytest.raises(ValueError, match="dim"):
        steady_state(0.9, dim=1)
    with pytest.raises(ValueError, match="delta"):
        steady_state(0.9).temperature(-1.0)
