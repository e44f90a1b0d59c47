import numpy as np
import pytest

from deltagas.hydro import (
    WaveSetup,
    fit_complex_exponential,
    fit_damped_cosine,
    fit_exponential,
    fit_replicas,
    particle_probe,
    shear_record_to_probe,
    wave_comparison,
)


def test_wave_setup_hydro_and_linear_agree(tmp_path):
    s = WaveSetup(0.9, "density", length=32.0, amplitude=1e-3)
    res = wave_comparison(s, cells=32, t_end=40.0, figure=tmp_path / "w.png")
    assert res["hydro_max_deviation_from_linear"] < 0.02
    lam = res["linear_eigenvalues"]
    fit = res["hydro"]["fits"]
    for mode in ("sound+", "sound-", "heat"):
        assert fit[mode]["rate"] == pytest.approx(lam[mode][0], rel=0.02)
    assert fit["sound+"]["frequency"] == pytest.approx(lam["sound+"][1], rel=5e-3)
    assert (tmp_path / "w.png").stat().st_size > 1000
    assert s.default_t_end() > 0 and s.particle_parameters(0.01)["particles"] == pytest.approx(0.01 * 32 * 100 * 32 * 100)


def _sample(setup, n, rng):
    """Particles drawn from the initial profiles of a setup (rejection in x, local Maxwellian)."""
    L = setup.length
    xs = []
    while sum(len(x) for x in xs) < n:
        x = rng.uniform(0, L, 2 * n)
        dens = setup.initial_profiles(x)[0]
        xs.append(x[rng.uniform(0, 1.0 + setup.amplitude, x.size) < dens])
    x = np.concatenate(xs)[:n]
    dn, ux, uy, T = setup.initial_profiles(x)
    v0, Tst = 1.0, 0.5  # units with m = 1
    v = rng.normal(size=(n, 2)) * np.sqrt(T * Tst)[:, None]
    v[:, 0] += ux * v0
    v[:, 1] += uy * v0
    return x, v


@pytest.mark.parametrize("kind", ["shear", "density", "temperature"])
def test_particle_probe_reads_the_initial_wave(kind):
    rng = np.random.default_rng(3)
    s = WaveSetup(0.8, kind, length=20.0, amplitude=0.2)
    x, v = _sample(s, 400_000, rng)
    c = particle_probe(x, v, s.length, 1, v0=1.0, temperature=0.5)
    want = s.initial_coefficients()
    assert np.all(np.abs(c - want) < 5e-3), (c, want)  # statistical error ~ 1/sqrt(N)


def test_fits_recover_rates_with_honest_error_bars():
    t = np.linspace(0, 30, 120)
    true_r, true_w = -0.07, 0.4
    clean = np.exp((true_r + 1j * true_w) * t)
    f = fit_exponential(t, clean)
    assert f.rate == pytest.approx(true_r, rel=1e-12) and f.frequency == pytest.approx(true_w, rel=1e-12)
    pulls = []
    for seed in range(20):
        r = np.random.default_rng(seed)
        reps = np.real(clean)[None] + 0.02 * r.normal(size=(16, t.size))
        ff = fit_replicas(t, reps, fitter=fit_damped_cosine, guess=(1.0, -0.05, 0.35, 0.0))
        pulls.append((ff.rate - true_r) / ff.rate_err)
    pulls = np.array(pulls)
    assert np.all(np.isfinite(pulls)) and np.mean(np.abs(pulls) < 3) > 0.9  # error bars cover the truth
    assert 0.3 < np.std(pulls) < 2.0  # and are not grossly inflated
    # noisy complex amplitudes (complex nonlinear least squares, jackknife): unbiased, honest error bars
    pulls = []
    for seed in range(20):
        r = np.random.default_rng(100 + seed)
        reps = clean[None] + 0.05 * (r.normal(size=(16, t.size)) + 1j * r.normal(size=(16, t.size)))
        ff = fit_replicas(t, reps, fitter=fit_complex_exponential)
        pulls.append((ff.rate - true_r) / ff.rate_err)
    pulls = np.array(pulls)
    assert np.mean(np.abs(pulls) < 3) > 0.9 and abs(np.mean(pulls)) < 0.6 and 0.3 < np.std(pulls) < 2.0


def test_comparison_with_synthetic_particle_data(tmp_path):
    # noisy replicas of the exact linear shear decay must be reported consistent with it
    s = WaveSetup(0.9, "shear", length=24.0, amplitude=0.05)
    t = np.linspace(0, s.default_t_end() / 2, 40)
    lam = s.rates()["shear"].real
    rng = np.random.default_rng(5)
    a_cos = 0.05 * np.exp(lam * t)[None] + 2e-3 * rng.normal(size=(12, t.size))
    a_sin = 2e-3 * rng.normal(size=(12, t.size))
    part = shear_record_to_probe(t * 2.0, a_cos, a_sin, v0=1.0, tau=2.0)
    res = wave_comparison(s, part, cells=24, t_end=float(t[-1]), figure=tmp_path / "c.png")
    f = res["particles"]["fits"]["shear"]
    assert abs(f["rate"] - lam) < 3 * f["rate_err"] + 1e-12 and f["rate_err"] < 0.2 * abs(lam)
    assert res["hydro"]["fits"]["shear"]["rate"] == pytest.approx(lam, rel=0.01)


def test_bad_setups():
    with pytest.raises(ValueError, match="kind"):
        WaveSetup(0.9, "vortex", 10.0)
    with pytest.raises(ValueError, match="alpha"):
        WaveSetup(1.0, "shear", 10.0)
    with pytest.raises(ValueError, match="length"):
        WaveSetup(0.9, "shear", -1.0)


@pytest.mark.slow
def test_dsmc_shear_wave_against_hydrodynamics():
    pytest.importorskip("deltagas.dsmc")
    from deltagas.hydro.compare import dsmc_shear_comparison

    r = dsmc_shear_comparison(0.9, 0.2, replicas=8, kicks=2, seed=3)
    rr = r["rates"]
    assert rr["hydro"] == pytest.approx(rr["linear"], rel=5e-3)
    assert abs(rr["dsmc"] - rr["linear"]) < 4 * rr["dsmc_err"] and rr["dsmc_err"] < 0.1 * abs(rr["linear"])
