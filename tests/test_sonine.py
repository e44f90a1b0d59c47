
import numpy as np
import pytest

from deltagas import a2_hcs, a2_quasi_steady, zeta0_bar
from deltagas.theory.sonine import (
    A0, A1, B0, B1, S2, a2_ode_coefficients, a2_rhs, complex_step, maxwellian_moment, zeta0_bar_factor,
)

from naive import a2_van_noije_ernst

ALPHAS = [0.2, 0.5, 0.8, 0.95, 1.0]


def test_sonine_polynomial_orthogonality(dim):
    # <S2> = 0 and <c^2 S2> = 0 over the Maxwellian, <c^4 S2> = d(d+2)/4  (used in (ap1.14), (ap3.3))
    m = [maxwellian_moment(k, dim) for k in range(5)]
    s2 = lambda k: dim * (dim + 2) / 8 * m[k] - (dim + 2) / 2 * m[k + 1] + 0.5 * m[k + 2]
    assert s2(0) == pytest.approx(0, abs=1e-12)
    assert s2(1) == pytest.approx(0, abs=1e-12)
    assert s2(2) == pytest.approx(dim * (dim + 2) / 4)
    assert S2(0.0, dim) == pytest.approx(dim * (dim + 2) / 8)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_zeta0_is_A0_plus_A1_a2(dim, alpha):
    # (ap1.13) and (ap1.15)-(ap1.16): zeta0_bar = K/(d+2) (A0 + A1 a2), the identity behind (ap1.14)
    x = np.linspace(0, 2, 21)
    for a2 in (-0.3, 0.0, 0.7):
        lhs = zeta0_bar(alpha, x, a2, dim)
        rhs = zeta0_bar_factor(dim) / (dim + 2) * (A0(alpha, x, dim) + A1(alpha, x, dim) * a2)
        np.testing.assert_allclose(lhs, rhs, rtol=1e-13, atol=1e-14)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_regular_value_at_zero_is_van_noije_ernst(dim, alpha):
    # at Delta* = 0 the regular solution of (ap1.14) is -p/q = (4.5): the van Noije-Ernst HCS value
    assert a2_quasi_steady(alpha, 0.0, dim) == pytest.approx(a2_van_noije_ernst(alpha, dim), abs=1e-14)
    assert a2_hcs(alpha, dim) == pytest.approx(a2_van_noije_ernst(alpha, dim), abs=1e-15)


def test_elastic_limit_a2_vanishes(dim):
    eps, p, q = a2_ode_coefficients(1.0, 0.0, dim)
    assert eps == 0.0 and p == 0.0 and q == pytest.approx(4.0 * (1 - dim))
    assert zeta0_bar(1.0, 0.0, 0.0, dim) == 0.0
    assert a2_quasi_steady(1.0, 0.0, dim) == 0.0


def test_a2_rhs_is_printed_equation(dim):
    # (ap1.14) written as printed
    al, x, a2 = 0.7, 0.13, 0.02
    a0, a1, b0, b1 = A0(al, x, dim), A1(al, x, dim), B0(al, x, dim), B1(al, x, dim)
    printed = (4 / x + (4 * a1 + b1) / (a0 * x)) * a2 + 4 / x + b0 / (a0 * x)
    assert a2_rhs(al, x, a2, dim) == pytest.approx(printed, rel=1e-13)


def test_cooling_rate_signs(dim):
    # cooling below the steady state, heating above it; elastic gas only heats (Delta > 0)
    assert zeta0_bar(0.8, 0.01, 0.0, dim) > 0
    assert zeta0_bar(0.8, 1.0, 0.0, dim) < 0
    assert np.all(zeta0_bar(1.0, np.linspace(1e-3, 3, 50), 0.0, dim) < 0)


def test_complex_step_derivative():
    f = lambda t: np.sin(t) * t**2
    assert complex_step(f, 0.7) == pytest.approx(np.cos(0.7) * 0.49 + 2 * 0.7 * np.sin(0.7), rel=1e-14)


@pytest.mark.parametrize("bad,match", [((0.0, 0.1), "alpha"), ((1.1, 0.1), "alpha"), ((0.9, -0.1), "delta_star")])
def test_bad_input(bad, match):
    with pytest.raises(ValueError, match=match):
        zeta0_bar(*bad)
    with pytest.raises(ValueError, match="dim"):
        zeta0_bar(0.9, 0.1, 0.0, 4)
