import math

import numpy as np
import pytest

from deltagas import DeltaModel
from deltagas.hydro import (
    Closure,
    dispersion_figure,
    full_matrix,
    linear_modes,
    linear_prediction,
    longitudinal_matrix,
    propagate,
    reference_state,
    stability_scan,
)


def _textbook(dim, n, T, m, sigma):
    """Dilute elastic hard disks / spheres, first Chapman-Enskog approximation (Chapman & Cowling)."""
    if dim == 2:
        eta = 1.0 / (2 * sigma) * math.sqrt(m * T / math.pi)
        kappa = 2.0 / sigma * math.sqrt(T / (m * math.pi))
    else:
        eta = 5.0 / (16 * sigma**2) * math.sqrt(m * T / math.pi)
        kappa = 75.0 / (64 * sigma**2) * math.sqrt(T / (m * math.pi))
    gamma = (dim + 2) / dim
    cs = math.sqrt(gamma * T / m)
    chi = kappa / (n * (dim + 2) / 2)  # thermal diffusivity kappa / (n c_p)
    Gamma = 0.5 * (2 * (dim - 1) / dim * eta / (m * n) + (gamma - 1) * chi)
    return eta, kappa, cs, chi, Gamma


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_transverse_mode_is_minus_eta_k2_over_m_n_exactly(dim, alpha):
    # the full (d+2) x (d+2) operator, assembled component by component, for an oblique wave vector:
    # d - 1 eigenvalues equal -eta k^2/(m n) with eta the dimensional viscosity of the closure at T_st,
    # the other three are the longitudinal ones
    model = DeltaModel(alpha, delta=0.7, dim=dim, sigma=1.3, mass=2.0)
    c = Closure(model)
    n, T = 0.05, c.steady_temperature
    ref = reference_state(alpha, dim)
    rng = np.random.default_rng(1)
    for _ in range(3):
        kvec = rng.normal(size=dim) * 0.07
        k = float(np.linalg.norm(kvec))
        ev = np.linalg.eigvals(full_matrix(kvec, ref))
        ell = 1.0 / (n * model.sigma ** (dim - 1))
        nu = math.sqrt(2 * T / model.mass) / ell
        lam_t = -float(c(n, T).eta) * (k / ell) ** 2 / (model.mass * n) / nu  # reduced
        close = np.abs(ev - lam_t) < 1e-12 * abs(lam_t)
        assert np.count_nonzero(close) == dim - 1
        lon = np.linalg.eigvals(longitudinal_matrix(k, ref))
        rest = ev[~close]
        assert all(np.min(np.abs(rest - z)) < 1e-10 * abs(z) for z in lon)
    lm = linear_modes(alpha, dim, [0.01, 0.1])
    assert lm.eigenvalues["shear"] == pytest.approx(-ref.nu_s * np.array([0.01, 0.1]) ** 2, rel=1e-15)


def test_elastic_limit_is_the_textbook_sound_and_heat_modes(dim):
    # alpha = 1 (Delta*_st = 0, the elastic gas): lambda = +-i c_s k - Gamma k^2 (sound) and -chi k^2 (heat)
    n, T, m, sigma = 0.03, 2.5, 1.7, 0.8
    eta, kappa, cs, chi, Gamma = _textbook(dim, n, T, m, sigma)
    ks = np.array([1e-3, 3e-3, 1e-2])
    lm = linear_modes(1.0, dim, ks)
    kd, lam = lm.dimensional(n, T, sigma, m)
    assert lam["shear"] == pytest.approx(-eta * kd**2 / (m * n), rel=1e-12)
    res_s = np.abs(lam["sound+"] - (1j * cs * kd - Gamma * kd**2)) / (Gamma * kd**2)
    res_m = np.abs(lam["sound-"] - (-1j * cs * kd - Gamma * kd**2)) / (Gamma * kd**2)
    res_h = np.abs(lam["heat"] + chi * kd**2) / (chi * kd**2)
    # the textbook forms are the O(k^2) truncation: the residual relative to the k^2 term is O(k) (sound,
    # the next term ~ k^3) and O(k^2) (heat)
    assert np.all(res_s < 2 * ks) and np.all(res_m < 2 * ks) and np.all(res_h < 5 * ks**2)
    assert res_s[0] < res_s[-1] / 5 and res_h[0] < res_h[-1] / 50
    r = lm.reference
    assert (r.z_T, r.zeta1, r.mu_bar, r.eta_bar, r.kappa_bar) == pytest.approx((0, 0, 0, 1, 1), abs=1e-14)
    assert r.c_adiabatic**2 * 2 * T / m == pytest.approx(cs**2, rel=1e-14)


def test_alpha_to_one_at_fixed_k_but_isothermal_sound_below_k_z_T(dim):
    # alpha -> 1: z_T = (T/nu) d zeta/dT -> 0 like 1 - alpha, and at fixed k the modes tend to the elastic
    # ones with an O(1 - alpha) error ...
    k = np.array([0.05])
    el = linear_modes(1.0, dim, k)
    errs, zT = [], []
    for eps in (1e-2, 1e-3):
        lm = linear_modes(1 - eps, dim, k)
        errs.append(max(abs(lm.eigenvalues[n][0] - el.eigenvalues[n][0]) for n in ("sound+", "heat", "shear")))
        zT.append(lm.reference.z_T / eps)
    assert errs[1] < errs[0] / 5
    assert zT[1] == pytest.approx(zT[0], rel=0.05) and zT[0] > 0  # z_T ~ (1 - alpha)
    # ... but the limits do not commute: for k << z_T sound is isothermal, c = (T/m)^(1/2) = v0/sqrt(2),
    # and the heat mode is gapped at -z_T; for z_T << k << 1 it is adiabatic
    lm = linear_modes(0.9, dim, [1e-5])
    assert lm.eigenvalues["sound+"][0].imag / 1e-5 == pytest.approx(math.sqrt(0.5), rel=1e-6)
    assert lm.eigenvalues["heat"][0].real == pytest.approx(-lm.reference.z_T, rel=1e-6)
    lm = linear_modes(0.9999, dim, [0.02])
    assert lm.eigenvalues["sound+"][0].imag / 0.02 == pytest.approx(lm.reference.c_adiabatic, rel=2e-3)


@pytest.mark.parametrize("alpha", [0.3, 0.8, 1.0])
def test_small_k_expansions(dim, alpha):
    ref = reference_state(alpha, dim)
    sk = ref.small_k()
    k = 1e-4
    lm = linear_modes(alpha, dim, [k / 10, k])
    s = lm.eigenvalues["sound+"][-1]
    assert s.imag / k == pytest.approx(sk["sound_speed"], rel=1e-6)
    assert -s.real / k**2 == pytest.approx(sk["sound_damping"], rel=1e-5)
    h = lm.eigenvalues["heat"][-1].real
    assert -(h + sk["heat_gap"]) / k**2 == pytest.approx(sk["heat_k2"], rel=1e-4)


def test_eigenvectors_and_labels():
    lm = linear_modes(0.8, 2)
    for i in (0, 50, 199):
        A = longitudinal_matrix(lm.k[i], lm.reference)
        for n in ("sound+", "sound-", "heat"):
            v, w, lam = lm.eigenvectors[n][i], lm.left[n][i], lm.eigenvalues[n][i]
            assert np.linalg.norm(A @ v - lam * v) < 1e-12 * max(1.0, abs(lam))
            assert np.vdot(w, v) == pytest.approx(1.0)
    assert np.all(lm.eigenvalues["sound+"].imag > 0) and np.all(lm.eigenvalues["sound-"].imag < 0)
    # the heat mode at small k is a pure temperature perturbation
    assert abs(lm.eigenvectors["heat"][0][2]) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_z_T_is_the_closure_derivative_and_z_n_vanishes(dim, alpha):
    ref = reference_state(alpha, dim)
    model = DeltaModel(alpha, 1.0, dim)
    c = Closure(model)
    n, T = 1.0, c.steady_temperature
    nu = n * math.sqrt(2 * T)
    assert ref.z_T == pytest.approx(float(c(n, T).T_dzeta0_dT) / nu, rel=1e-10)
    assert ref.z_T > 0 and abs(ref.z_n) < 1e-14
    closed = reference_state(alpha, dim, method="closed")
    assert closed.delta_star == pytest.approx(ref.delta_star, rel=1e-3)
    assert closed.z_T == pytest.approx(ref.z_T, rel=1e-2)


def test_linear_stability_over_alpha(dim):
    rows = stability_scan(dim, (0.1, 0.5, 0.8, 0.95, 1.0), np.geomspace(1e-4, 1.0, 80))
    for r in rows:
        assert r.stable and r.max_re < 0 and r.max_re_over_k2 < 0
        assert r.least_stable_mode == "shear"
        if r.alpha < 1:
            assert r.z_T > 0 and r.mu_bar < 0 and r.zeta1 > 0
    zT = [r.z_T for r in rows]
    assert all(a > b for a, b in zip(zT, zT[1:]))  # the heat gap closes as alpha -> 1


def test_linear_prediction_and_propagation_agree():
    ref = reference_state(0.8, 2)
    c0 = np.array([0.01, 0.0, 0.02, 0.005], dtype=complex)
    t = np.array([0.0, 3.0, 17.0])
    p = linear_prediction(ref, 0.2, c0, t)
    q = propagate(ref, 0.2, c0[[0, 1, 3]], t)
    assert np.allclose(p[:, [0, 1, 3]], q, rtol=1e-10, atol=1e-15)
    assert p[:, 2] == pytest.approx(0.02 * np.exp(-ref.nu_s * 0.04 * t))


def test_bad_input_and_figure(tmp_path):
    with pytest.raises(ValueError, match="k"):
        linear_modes(0.9, 2, [0.1, -0.2])
    with pytest.raises(ValueError, match="alpha"):
        reference_state(1.2)
    with pytest.raises(ValueError, match="method"):
        reference_state(0.9, method="robust")
    lm = linear_modes(0.9, 2, np.geomspace(1e-3, 1, 30))
    dispersion_figure(lm, tmp_path / "d.png", linear_modes(1.0, 2, lm.k))
    assert (tmp_path / "d.png").stat().st_size > 1000
    d = lm.as_dict()
    assert d["verdict"]["stable"] and len(d["eigenvalues"]["heat"]["re"]) == 30
