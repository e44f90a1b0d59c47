import math

import numpy as np
import pytest

from deltagas import DeltaModel, coefficients, dimensional, eta0, kappa0, normal_solutions
from deltagas import FirstSonine, config
from deltagas.theory import coefficient_trajectory, hydrodynamic_a2

FS = FirstSonine()


def _zeta0_bar(alpha, x, a2, dim):
    return FS.zeta0_bar(alpha, x, {"a2": a2}, dim)

from naive import brey_cubero_hcs


@pytest.mark.parametrize("alpha", [0.3, 0.6, 0.9])
@pytest.mark.parametrize("formulas", ["seed", "verified"])
def test_homogeneous_cooling_limit_is_brey_cubero(dim, alpha, formulas):
    # Delta* = 0: the normal solutions equal the first-Sonine HCS coefficients of inelastic hard
    # disks/spheres (Brey, Dufty, Kim, Santos 1998; Brey & Cubero 2001), a2 the van Noije-Ernst value
    c = coefficients(alpha, 0.0, dim, formulas)
    ref = brey_cubero_hcs(alpha, dim)
    for key in ("a2", "eta", "kappa", "mu"):
        assert getattr(c, key) == pytest.approx(ref[key], rel=1e-12, abs=1e-13), key
    assert c.b2 == 0.0 and c.zeta1 == 0.0  # no Euler term in the HCS of a dilute gas
    # and the normal solution approaches these values continuously
    c1 = coefficients(alpha, 1e-4, dim, formulas)
    assert c1.eta == pytest.approx(ref["eta"], rel=1e-3)


def test_elastic_limit(dim):
    c = coefficients(1.0, 0.0, dim)
    assert (c.a2, c.eta, c.kappa, c.mu, c.zeta1) == pytest.approx((0.0, 1.0, 1.0, 0.0, 0.0), abs=1e-14)
    # alpha = 1 with Delta > 0 only heats: the steady state is Delta* = 0
    s = normal_solutions(1.0, dim)
    assert s.delta_star_st == 0.0 and not s.eta.nodes
    assert np.all(s.zeta0(np.linspace(1e-3, 1, 20)) < 0)


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_robust_and_seed_identification_agree_where_both_are_defined(dim, alpha):
    r = normal_solutions(alpha, dim, "verified", "robust")
    p = normal_solutions(alpha, dim, "verified", "paper")
    x_st = r.delta_star_st
    x = np.linspace(0.05 * x_st + 0.02, 0.98 * x_st, 25)
    for name in ("a2", "eta", "kappa", "mu", "b2"):
        fr, fp = getattr(r, name), getattr(p, name)
        tol = fr.uncertainty(x) + fp.uncertainty(x) + 1e-6  # + interpolation of the seed-method grid
        assert np.all(np.abs(fr(x) - fp(x)) <= tol), name
    # the seed's trajectories do converge there: small spread
    assert np.max(p.eta.uncertainty(x[x > 0.5 * x_st])) < 1e-4


def test_right_branch_is_ill_defined_far_from_the_steady_state():
    # the seed: "for Delta* >~ 0.2 the dependence on the initial value is rather strong" (alpha = 0.9)
    r = normal_solutions(0.9, 2, "seed")
    assert r.eta.uncertainty(0.1) < 1e-4
    assert r.eta.uncertainty(0.5) > 1e-2
    p = normal_solutions(0.9, 2, "seed", "paper")
    assert p.eta.uncertainty(0.12) < 1e-3 < p.eta.uncertainty(0.4)


def test_nodes_sit_at_the_steady_state_and_differ_from_the_a2_singularity(dim):
    for alpha in (0.5, 0.9):
        s = normal_solutions(alpha, dim)
        a2_node = s.a2.nodes[0].delta_star
        x_st = s.delta_star_st
        assert abs(_zeta0_bar(alpha, x_st, s.a2(x_st), dim)) < 1e-12
        assert x_st != pytest.approx(a2_node, rel=1e-5)  # close but not equal
        assert abs(x_st - a2_node) / x_st < 0.05
        for name in ("eta", "kappa", "mu", "b2"):
            (node,) = getattr(s, name).nodes
            assert node.kind == "attracting" and node.delta_star == pytest.approx(x_st, rel=1e-10)


def test_zeta1_is_zeta1bar_times_b2(dim):
    c = coefficients(0.8, 0.1, dim)
    from deltagas import zeta1_bar

    assert c.zeta1 == pytest.approx(zeta1_bar(0.8, 0.1, c.a2, dim) * c.b2, rel=1e-12)


def test_total_derivative_reading_of_zeta_prime_in_2_29():
    # reading R3: d zeta0_bar / d Delta* in (2.29) is the derivative along a2(Delta*), because it comes
    # from d(T zeta0)/dT in (ap1.49).  Check by differentiating the dimensional zeta0(T) numerically.
    alpha, dim = 0.8, 2
    a2 = hydrodynamic_a2(alpha, dim, config.DELTA_STAR_MAX)
    m = DeltaModel(alpha, delta=1.0, dim=dim)
    n = 1.0

    def zeta0(T):  # dimensional cooling rate along the normal solution, (2.34)
        x = float(m.delta_star(T))
        return n * float(m.v0(T)) * _zeta0_bar(alpha, x, a2(x), dim)

    T = float(m.temperature(0.1))
    h = 1e-5 * T
    d_Tzeta = ((T + h) * zeta0(T + h) - (T - h) * zeta0(T - h)) / (2 * h)  # d(T zeta0)/dT
    x = 0.1
    reduced = d_Tzeta / (n * float(m.v0(T)))
    total = 1.5 * _zeta0_bar(alpha, x, a2(x), dim) - 0.5 * FS.zeta0_bar_slope(
        alpha, x, {"a2": a2(x)}, {"a2": a2.derivative_s(x)}, dim)
    partial = 1.5 * _zeta0_bar(alpha, x, a2(x), dim) - 0.5 * FS.zeta0_bar_partials(alpha, x, {"a2": a2(x)}, dim)[0]
    assert reduced == pytest.approx(total, rel=1e-6)
    assert abs(reduced - partial) > 1e-4 * abs(reduced)


def test_trajectories_forget_their_initial_values_on_the_cooling_branch():
    s = normal_solutions(0.9, 2, "seed")
    for v in (0.0, 10.0):
        tr = coefficient_trajectory("eta", 0.9, 0.005, v, 2, "seed")
        assert tr.info["stopped_at"] < s.delta_star_st
        assert tr(0.05) == pytest.approx(s.eta(0.05), abs=1e-6)


def test_dimensional_coefficients_scale_with_temperature(dim):
    m = DeltaModel(0.85, delta=0.3, dim=dim, sigma=1.3, mass=2.0)
    n, T = 0.02, 0.4
    d = dimensional(m, n, T)
    c = d.reduced
    assert d.delta_star == pytest.approx(0.3 / math.sqrt(2 * T / 2.0))
    assert d.eta == pytest.approx(c.eta * eta0(T, 2.0, 1.3, dim))
    assert d.kappa == pytest.approx(c.kappa * kappa0(T, 2.0, 1.3, dim))
    assert d.mu == pytest.approx(c.mu * T * kappa0(T, 2.0, 1.3, dim) / n)
    assert d.zeta0 == pytest.approx(c.zeta0 * n * 1.3 ** (dim - 1) * math.sqrt(2 * T / 2.0))


def test_grid_refinement_changes_nothing_visible(monkeypatch):
    base = normal_solutions(0.8, 2, "verified")
    x = np.array([0.02, 0.1, 0.15, 0.17])
    monkeypatch.setattr(config, "GRID_STEP", config.GRID_STEP / 2)
    fine = normal_solutions(0.8, 2, "verified")  # a new solution: the caches are keyed by the grid step
    assert fine is not base
    for name in ("a2", "eta", "kappa", "mu", "b2"):
        np.testing.assert_allclose(getattr(base, name)(x), getattr(fine, name)(x), rtol=1e-7, atol=1e-9)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="alpha"):
        coefficients(0.0, 0.1)
    with pytest.raises(ValueError, match="delta_star"):
        coefficients(0.9, -0.1)
    with pytest.raises(ValueError, match="delta_star_max"):
        coefficients(0.9, 11.0)
    with pytest.raises(ValueError, match="dim"):
        coefficients(0.9, 0.1, dim=4)
    with pytest.raises(ValueError, match="method"):
        normal_solutions(0.9, method="magic")
    with pytest.raises(ValueError, match="formulas"):
        coefficients(0.9, 0.1, formulas="printed")
