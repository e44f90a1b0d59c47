"""The exact symbolic collision integrals (deltagas.verify.symbolic) against the closed forms."""


import pytest

sp = pytest.importorskip("sympy")

from deltagas.theory import chi, nu_eta_bar, nu_kappa_bar, zeta0_bar, zeta1_bar
from deltagas.theory.sonine import B0, B1
from deltagas.verify.symbolic import QUANTITIES, derive, exact_values

POINTS = [(1.0, 0.0), (0.8, 0.1), (0.5, 0.7), (0.3, 1.6)]


def closed(quantity, alpha, x, a2, dim, formulas):
    return {
        "zeta0": lambda: zeta0_bar(alpha, x, a2, dim),
        "B": lambda: B0(alpha, x, dim) + B1(alpha, x, dim) * a2,
        "nu_eta": lambda: nu_eta_bar(alpha, x, a2, dim),
        "nu_kappa": lambda: nu_kappa_bar(alpha, x, a2, dim, formulas),
        "zeta1": lambda: zeta1_bar(alpha, x, a2, dim),
        "chi": lambda: chi(alpha, x, a2, dim, formulas),
    }[quantity]()


@pytest.mark.parametrize("quantity", QUANTITIES)
def test_verified_closed_forms_are_exact(dim, quantity):
    for alpha, x in POINTS:
        q0, q1 = exact_values(quantity, alpha, x, dim)
        c0 = closed(quantity, alpha, x, 0.0, dim, "verified")
        c1 = closed(quantity, alpha, x, 1.0, dim, "verified") - c0
        assert c0 == pytest.approx(q0, rel=1e-12, abs=1e-13)
        assert c1 == pytest.approx(q1, rel=1e-12, abs=1e-13)


@pytest.mark.parametrize("quantity", QUANTITIES)
def test_printed_forms_are_exact_except_nu_kappa_and_chi(dim, quantity):
    wrong = False
    for alpha, x in POINTS:
        q0, q1 = exact_values(quantity, alpha, x, dim)
        c0 = closed(quantity, alpha, x, 0.0, dim, "seed")
        c1 = closed(quantity, alpha, x, 1.0, dim, "seed") - c0
        wrong |= abs(c0 - q0) > 1e-10 or abs(c1 - q1) > 1e-10
    assert wrong is (quantity in ("nu_kappa", "chi"))


def test_elastic_energy_conservation_and_momentum():
    # zeta0_bar vanishes identically for alpha = 1, Delta* = 0 (both a2 parts)
    z0, z1 = derive("zeta0", 2)
    al, D = sp.symbols("alpha Delta", real=True)
    assert sp.simplify(z0.subs({al: 1, D: 0})) == 0 and sp.simplify(z1.subs({al: 1, D: 0})) == 0


@pytest.mark.slow
@pytest.mark.parametrize("quantity", QUANTITIES)
def test_general_dimension_derivation_reduces_to_fixed_d(quantity):
    g0, g1 = derive(quantity, None)
    d, al, D = sp.Symbol("d", positive=True), *sp.symbols("alpha Delta", real=True)
    for dim in (2, 3):
        f0, f1 = derive(quantity, dim)
        for alpha, x in POINTS:
            sub = {d: dim, al: alpha, D: x}
            assert float(g0.subs(sub)) == pytest.approx(float(f0.subs({al: alpha, D: x})), rel=1e-12, abs=1e-14)
            assert float(g1.subs(sub)) == pytest.approx(float(f1.subs({al: alpha, D: x})), rel=1e-12, abs=1e-14)
