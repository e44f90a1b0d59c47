"""The shear viscosity as a response (deltagas.md.response): the shared decay fit, the imposed waves, the
run in d = 2 and 3, resumption, bad input."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from deltagas.md import MDShearResponseResult, run_shear_response
from deltagas.md import observables as obs
from deltagas.md.response import _mode_response, _ResponseRunner
from deltagas.md.runs import decay_fit


def test_decay_fit_recovers_the_rates_and_the_k_to_zero_limit_of_exact_exponentials():
    # R_m(t) = exp(-eta(k) k^2 t / rho) with eta(k) = eta (1 - c k^2): the fit returns eta(k) exactly and the
    # linear extrapolation in k^2 returns eta; block curves with a known scatter give that scatter
    rho, eta, c, tau = 0.8, 1.3, 0.4, 0.5
    k = np.array([0.3, 0.6])
    t = np.arange(400) * 0.05
    eta_k = eta * (1 - c * k**2)
    Cw = np.exp(-np.outer(eta_k * k**2 / rho, t))
    rng = np.random.default_rng(4)
    scale = 1 + 0.01 * rng.normal(size=(8, 1))  # every block: the rates of both modes scaled alike
    Cb = np.exp(-(scale[:, :, None] * (eta_k * k**2 / rho)[None, :, None]) * t[None, None, :])
    windows, rate, rates, ek, ek_err, est = decay_fit(t, Cw, Cb, k, rho, tau)
    assert np.allclose(rate, eta_k * k**2 / rho, rtol=1e-8)
    assert np.allclose(ek, eta_k, rtol=1e-8)
    assert est.mean == pytest.approx(eta, rel=1e-8)
    assert np.allclose(ek_err, eta_k * scale.std(ddof=1) / math.sqrt(8), rtol=1e-6)
    for (t0, t1), g in zip(windows, rate):  # the window: from 2 tau to where the curve drops below the level
        assert t0 == pytest.approx(min(2 * tau, t1 / 4)) and math.exp(-g * t1) < 0.2 < math.exp(-g * (t1 - 0.05))


def test_the_imposed_wave_field_and_the_mode_response_against_obvious_loops():
    rng = np.random.default_rng(5)
    n, L = 400, np.array([12.0, 15.0])
    pos = rng.uniform(0, 1, (n, 2)) * L

    eng = SimpleNamespace(dim=2, n=n, n_events=0, n_collisions=0)  # what the runner's set-up reads
    r = _ResponseRunner(eng, 1.0, 0, 4, {}, None, 1, False, "", modes=(1, 2), amplitude=0.3, lag_dt=0.1,
                        n_lags=3, seed=9)
    du = r.wave_field(pos, L, 2)
    assert np.allclose(du.mean(axis=0), 0, atol=1e-14)  # no momentum added
    theta = np.random.default_rng((9, 0x5E4, 2)).uniform(0, 2 * math.pi, 4)
    ref = np.zeros((n, 2))
    for i in range(n):
        for (a, b, m), th in zip(obs.transverse_modes(2, (1, 2)), theta):
            ref[i, b] += 0.3 * math.sin(2 * math.pi * m * pos[i, a] / L[a] + th)
    ref -= ref.mean(axis=0)
    assert np.allclose(du, ref, atol=1e-12)
    # the imposed part of each current is |sum u_b exp(-i k x_a)| ~ N A / 2
    j = obs.transverse_currents(pos, du, L, (1, 2))
    assert np.allclose(np.abs(j), n * 0.3 / 2, rtol=0.2)
    # R_m = sum Re[D D0*] / sum |D0|^2 over replicas and the waves of mode m
    num, den = rng.normal(size=(5, 4, 4)), rng.uniform(1, 2, (5, 4))
    R = _mode_response(num, den, obs.transverse_modes(2, (1, 2)), (1, 2))
    for q, cols in enumerate(([0, 1], [2, 3])):
        ref = [sum(num[s, lag, c] for s in range(5) for c in cols) / sum(den[s, c] for s in range(5) for c in cols)
               for lag in range(4)]
        assert np.allclose(R[q], ref, rtol=1e-12)


@pytest.mark.parametrize("dim, n", [(2, 300), (3, 400)])
def test_the_elastic_response_viscosity_is_the_enskog_one(dim, n):
    # equilibrium hard disks/spheres at phi = 0.2: the decay of imposed waves gives eta_bar(k_1) near the
    # Enskog value (finite k lowers it a little: k l ~ 0.2); R(0) = 1, and the thermal T stays at T0 within the
    # heating by the waves
    r = run_shear_response(1.0, 0.2, n, dim, seed=1, replicas=40, blocks=4, equilibration=20)
    en = r.theory["enskog"]["eta"]
    assert r.response()["R"][0][0] == pytest.approx(1.0, abs=1e-12)
    assert r.rate[0] > 0 and r.rate[1] > r.rate[0] * 2  # the k^2 law: 4 x at m = 2 (3 sigma spread allowed)
    e1, de1 = r.eta_bar_k[0], r.eta_bar_k_err[0]
    assert de1 < 0.15 * e1
    assert abs(e1 - en) < 3 * de1 + 0.1 * en, (e1, de1, en)
    assert 1.0 - 0.01 < r.T.mean < 1.0 + r.heating + 0.01
    assert r.eta_bar.mean > r.theory["dilute"]["eta"] * 0.9  # the dense rise, not the dilute value
    back = MDShearResponseResult.from_dict(r.as_dict())
    assert back.eta_bar.mean == r.eta_bar.mean and back.k_l == r.k_l


def test_the_response_run_resumes_bit_for_bit(tmp_path):
    kw = dict(alpha=0.8, phi=0.2, n=150, dim=2, seed=2, replicas=8, blocks=2, equilibration=10, decays=1.8)
    full = run_shear_response(**kw)
    ck = tmp_path / "ck.npz"
    assert run_shear_response(**kw, checkpoint=ck, checkpoint_every=2, _stop_after=5) is None
    resumed = run_shear_response(**kw, checkpoint=ck, checkpoint_every=2, resume=True)
    a, b = full.as_dict(), resumed.as_dict()
    for key in ("wall_s",):
        a.pop(key), b.pop(key)
    assert a == b
    assert full.response()["R"] == resumed.response()["R"]


@pytest.mark.parametrize("kw, match", [
    (dict(amplitude=0.0), "amplitude"), (dict(amplitude=0.7), "amplitude"), (dict(modes=(1, 1)), "modes"),
    (dict(modes=(0,)), "modes"), (dict(replicas=3, blocks=2), "replicas"), (dict(blocks=1), "blocks"),
    (dict(decays=-1.0), "decays"), (dict(spacing=0.0), "spacing"), (dict(samples_per_decay=2), "samples_per_decay"),
    (dict(equilibration=-1.0), "equilibration"), (dict(phi=0.0), "phi"), (dict(alpha=1.2), "alpha")])
def test_bad_input_names_the_parameter(kw, match):
    base = dict(alpha=0.9, phi=0.2, n=100, dim=2)
    with pytest.raises(ValueError, match=match):
        run_shear_response(**(base | kw))
