import math

import numpy as np
import pytest

from deltagas import chi, eta0, kappa0, nu_eta_bar, nu_kappa_bar, zeta1_bar
from deltagas.theory import eta_source, kappa_source


def _pref(dim):
    return math.pi ** ((dim - 1) / 2) / math.gamma(dim / 2)

from naive import elastic_reference


def test_elastic_frequencies_give_unit_coefficients(dim):
    # alpha = 1, Delta* = 0, a2 = 0: nu_eta_bar = C_eta and nu_kappa_bar = C_kappa, i.e. eta_bar = kappa_bar = 1
    assert nu_eta_bar(1.0, 0.0, 0.0, dim) == pytest.approx(eta_source(dim), rel=1e-14)
    for f in ("seed", "verified"):
        assert nu_kappa_bar(1.0, 0.0, 0.0, dim, f) == pytest.approx(kappa_source(dim), rel=1e-14)


def test_reference_coefficients_are_the_textbook_ones(dim):
    pe, pk = elastic_reference(dim)
    for T, m, s in [(1.0, 1.0, 1.0), (2.5, 0.3, 1.7)]:
        assert eta0(T, m, s, dim) == pytest.approx(pe * math.sqrt(m * T) / s ** (dim - 1), rel=1e-14)
        assert kappa0(T, m, s, dim) == pytest.approx(pk * math.sqrt(T / m) / s ** (dim - 1), rel=1e-14)


@pytest.mark.parametrize("alpha", [0.3, 0.7, 1.0])
def test_formula_sets_differ_only_where_printed_forms_are_wrong(dim, alpha):
    # at Delta* = 0 the two sets coincide; at Delta* > 0 nu_kappa differs by the (2 pi)^(1/2) - (pi/2)^(1/2)
    # coefficient of the Delta*-linear term (ap2.6) and chi by the Delta*^4 vs Delta*^2 term of (ap3.7)
    a2 = 0.05
    assert nu_kappa_bar(alpha, 0.0, a2, dim, "seed") == nu_kappa_bar(alpha, 0.0, a2, dim, "verified")
    assert chi(alpha, 0.0, a2, dim, "seed") == chi(alpha, 0.0, a2, dim, "verified")
    x = 0.3
    dnu = nu_kappa_bar(alpha, x, a2, dim, "verified") - nu_kappa_bar(alpha, x, a2, dim, "seed")
    expect = -_pref(dim) / (math.sqrt(2) * dim * (dim + 2)) * (math.sqrt(2 * math.pi) - math.sqrt(math.pi / 2)) \
        * (2 * (1 - dim) + (dim + 8) * alpha) * x
    assert dnu == pytest.approx(expect, rel=1e-12)
    dchi = chi(alpha, x, a2, dim, "verified") - chi(alpha, x, a2, dim, "seed")
    expect = _pref(dim) / 2**11 * math.sqrt(2) * (-4) * (32 + 15 * a2) * (x**4 - x**2)
    assert dchi == pytest.approx(expect, rel=1e-12)


def test_zeta1bar_has_no_linear_delta_term(dim):
    # (ap3.6) is quadratic in Delta* (no alpha Delta* term survives the integral (ap3.4))
    x = np.array([0.0, 0.1, 0.2])
    z = zeta1_bar(0.8, x, 0.0, dim)
    # quadratic in Delta*: second difference constant, first difference not
    assert np.diff(z, 2)[0] == pytest.approx(2 * (z[1] - z[0]), rel=1e-12)


def test_vectorised_and_bad_input(dim):
    x = np.linspace(0, 1, 7)
    assert nu_eta_bar(0.8, x, 0.0, dim).shape == (7,)
    with pytest.raises(ValueError, match="formulas"):
        nu_kappa_bar(0.8, 0.1, 0.0, dim, "printed")
    with pytest.raises(ValueError, match="temperature"):
        eta0(-1.0)


def test_chi_is_tied_to_B1_by_particle_exchange(dim):
    # Exchanging the two particles in (ap3.5) turns the a2^0 part of chi into the a2^1 part of the c^4
    # moment of the a2 equation, so chi(a2 = 0) = pi^((d-1)/2) / (2^(3/2) Gamma(d/2)) B1 with the
    # printed (and verified) B1 of (ap1.18).  The corrected chi satisfies it; the printed one only at
    # Delta* = 0 and 1.
    from deltagas.theory.sonine import B1

    for alpha, x in [(0.7, 0.3), (0.9, 0.05), (0.4, 1.3)]:
        ref = _pref(dim) / 2**1.5 * B1(alpha, x, dim)
        assert chi(alpha, x, 0.0, dim, "verified") == pytest.approx(ref, rel=1e-13)
        assert abs(chi(alpha, x, 0.0, dim, "seed") - ref) > 1e-4
