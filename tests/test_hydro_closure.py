import math
import warnings

import numpy as np
import pytest

from deltagas import DeltaModel, dimensional, steady_state
from deltagas.hydro import Closure, ClosureRangeError, conductivity_unit, mean_free_path_ratio, viscosity_unit


def test_reduced_units_are_the_textbook_hard_disk_and_sphere_values():
    # eta = (1/2 sigma) (m T / pi)^(1/2), kappa = (2/sigma) (T/(m pi))^(1/2) for disks;
    # eta = 5/(16 sigma^2) (m T/pi)^(1/2), kappa = 75/(64 sigma^2) (T/(m pi))^(1/2) for spheres,
    # divided by m v0 / sigma^(d-1) resp. v0 / sigma^(d-1), v0 = (2T/m)^(1/2)
    s = math.sqrt(2 * math.pi)
    assert viscosity_unit(2) == pytest.approx(1 / (2 * s), rel=1e-14)
    assert conductivity_unit(2) == pytest.approx(2 / s, rel=1e-14)
    assert viscosity_unit(3) == pytest.approx(5 / (16 * s), rel=1e-14)
    assert conductivity_unit(3) == pytest.approx(75 / (64 * s), rel=1e-14)
    # mean free path 1/(sqrt(2) n 2 sigma) (disks), 1/(sqrt(2) n pi sigma^2) (spheres), in l = 1/(n sigma^(d-1))
    assert mean_free_path_ratio(2) == pytest.approx(1 / (2 * math.sqrt(2)))
    assert mean_free_path_ratio(3) == pytest.approx(1 / (math.sqrt(2) * math.pi))


@pytest.mark.parametrize("alpha", [0.6, 0.9])
def test_dimensional_values_equal_the_theory_layer(dim, alpha):
    model = DeltaModel(alpha, delta=1.3, dim=dim, sigma=0.7, mass=2.1)
    c = Closure(model)
    T_st = c.steady_temperature
    for n, T in ((0.02, T_st), (0.3, 1.7 * T_st), (5.0, 0.9 * T_st)):
        v = c(n, T)
        ref = dimensional(model, n, T)
        for name in ("eta", "kappa", "mu", "zeta0", "zeta1"):
            assert float(getattr(v, name)) == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-300), name


def test_vectorised_over_a_grid_equals_pointwise():
    model = DeltaModel(0.8, 1.0, 2)
    c = Closure(model)
    T = c.steady_temperature * np.linspace(0.8, 1.5, 12).reshape(3, 4)
    n = np.linspace(0.5, 2.0, 12).reshape(3, 4)
    v = c(n, T)
    for i in np.ndindex(3, 4):
        w = c(float(n[i]), float(T[i]))
        for name in ("eta", "kappa", "mu", "zeta0", "T_dzeta0_dT", "zeta1"):
            assert getattr(v, name)[i] == pytest.approx(float(getattr(w, name)), rel=1e-14)
    assert v.eta.shape == (3, 4)


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_cooling_rate_and_its_derivatives_at_the_steady_state(dim, alpha):
    model = DeltaModel(alpha, 1.0, dim, sigma=1.2, mass=0.8)
    c = Closure(model)
    T, n = c.steady_temperature, 0.1
    v = c(n, T)
    nu = n * model.sigma ** (dim - 1) * math.sqrt(2 * T / model.mass)
    assert abs(float(v.zeta0)) / nu < 1e-12  # (4.1)
    # n d zeta0/dn = zeta0 (zeta0 ~ n): zero here; T d zeta0/dT by central differences
    h = 1e-5
    dn = (float(c(n * (1 + h), T).zeta0) - float(c(n * (1 - h), T).zeta0)) / (2 * h)
    assert abs(dn) / nu < 1e-10
    dT = (float(c(n, T * (1 + h)).zeta0) - float(c(n, T * (1 - h)).zeta0)) / (2 * h)
    assert float(v.T_dzeta0_dT) == pytest.approx(dT, rel=1e-6)
    assert float(v.T_dzeta0_dT) > 0  # a hotter gas cools: the steady temperature is restored
    # and everywhere: T d zeta0/dT along the normal a2 (reading R3), not at fixed a2
    for T2 in (0.9 * T, 1.6 * T):
        dT = (float(c(n, T2 * (1 + h)).zeta0) - float(c(n, T2 * (1 - h)).zeta0)) / (2 * h)
        assert float(c(n, T2).T_dzeta0_dT) == pytest.approx(dT, rel=1e-6)


def test_identified_range(dim):
    c = Closure(DeltaModel(0.9, 1.0, dim))
    r = c.range
    st = steady_state(0.9, dim, "normal")
    assert r.delta_star_st == pytest.approx(st.delta_star, rel=1e-12)
    assert r.delta_star_lo == 0.0  # the cooling branch is identified to round-off
    assert r.delta_star_hi > 1.2 * st.delta_star
    # the scaled uncertainty crosses the tolerance at the upper end
    from deltagas.hydro.closure import _scaled_uncertainty

    below = max(np.max(u) for u in _scaled_uncertainty(c.solutions, np.array([r.delta_star_hi])).values())
    above = max(np.max(u) for u in _scaled_uncertainty(c.solutions, np.array([r.delta_star_hi * 1.01])).values())
    assert below <= r.tolerance < above
    T_min, T_max = c.temperature_range
    assert T_max == math.inf and T_min == pytest.approx(0.5 * (1.0 / r.delta_star_hi) ** 2)
    # a looser tolerance widens the range
    assert Closure(DeltaModel(0.9, 1.0, dim), tolerance=1e-2).range.delta_star_hi > r.delta_star_hi


def test_range_policy():
    model = DeltaModel(0.9, 1.0, 2)
    c = Closure(model)
    T_min = c.temperature_range[0]
    with pytest.raises(ClosureRangeError, match="temperature"):
        c(1.0, 0.9 * T_min)
    w = Closure(model, out_of_range="warn")
    with pytest.warns(RuntimeWarning, match="temperature"):
        v = w(1.0, np.array([0.9, 0.8]) * T_min)
    assert np.all(np.isfinite(v.eta)) and w.out_of_range_count == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        w(1.0, 0.7 * T_min)  # warned once only
    # beyond delta_star_max no normal solution exists: refused whatever the policy
    with pytest.raises(ClosureRangeError, match="delta_star_max"):
        w(1.0, 0.5 * model.mass * (model.delta / 11.0) ** 2)
    with pytest.raises(ValueError, match="out_of_range"):
        Closure(model, out_of_range="ignore")


def test_bad_fields_are_refused():
    c = Closure(DeltaModel(0.9, 1.0, 2))
    with pytest.raises(ValueError, match="density"):
        c(-1.0, c.steady_temperature)
    with pytest.raises(ValueError, match="temperature"):
        c(1.0, 0.0)
    with pytest.raises(ValueError, match="model"):
        Closure("alpha=0.9")


def test_elastic_and_cooling_gases():
    # Delta = 0: Delta* = 0 at every T; alpha = 1 gives the elastic Boltzmann values
    c = Closure(DeltaModel(1.0, 0.0, 3, sigma=2.0, mass=3.0))
    v = c(0.5, 4.0)
    assert float(v.eta) == pytest.approx(5 / (16 * 4.0) * math.sqrt(3.0 * 4.0 / math.pi), rel=1e-12)
    assert float(v.kappa) == pytest.approx(75 / (64 * 4.0) * math.sqrt(4.0 / (3.0 * math.pi)), rel=1e-12)
    assert float(v.mu) == 0.0 and float(v.zeta0) == 0.0 and float(v.zeta1) == 0.0
    assert c.steady_temperature == math.inf
    # inelastic hard disks without injection cool: zeta0 > 0, mu > 0 (the known HCS sign)
    h = Closure(DeltaModel(0.8, 0.0, 2))(1.0, 1.0)
    assert float(h.zeta0) > 0 and float(h.mu) > 0
