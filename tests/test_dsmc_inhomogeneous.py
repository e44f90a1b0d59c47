"""Inhomogeneous (shear-wave) DSMC: exact momentum book-keeping, conservation laws, the viscosity of the
elastic gas and of the steady state, resume, bad input."""

import math

import numpy as np
import pytest

from deltagas.dsmc import _kernels as K
from deltagas.dsmc import shear_wave, viscosity
from deltagas.dsmc.observables import beta, frequency_constant, mean_free_path


def _setup(R=2, per_cell=30, n_cells=40, kl=0.3, seed=3):
    ell = mean_free_path()
    length = 2 * math.pi / kl * ell
    n = per_cell * n_cells
    x = np.empty((R, n))
    v = np.empty((R, n, 2))
    K.init_positions(x, seed, length, 0)
    K.init_velocities(v, seed, 0, 0)
    k = 2 * math.pi / length
    v[:, :, 1] += 0.3 * math.sqrt(2.0) * np.sin(k * x)
    return x, v, length, k, n_cells


def _chunk(x, v, length, k, n_cells, per_cell, n_steps, alpha=1.0, delta=0.0, sample_every=1, seed=3, dt=0.1,
           cache_bytes=2**21):
    R, n = x.shape
    tau = 1 / (frequency_constant(2) * math.sqrt(2.0))
    rec = np.zeros((R, n_steps // sample_every, K.N_SREC))
    K.shear_chunk(x, v, np.empty_like(x), np.empty_like(v), np.zeros((R, n_cells + 1), np.int64),
                  np.zeros((R, n_cells + 1), np.int64), seed, 0, n_steps, sample_every, 0, alpha, delta, length,
                  n_cells, beta(2) / per_cell, dt * tau, k, 64, rec, cache_bytes)
    return rec


def test_shear_kernel_paths_draw_the_same_numbers():
    """Cells drawn the cache-resident way and the prefetching way give bit-identical runs."""
    x0, v0, length, k, n_cells = _setup(3, 40, 30)
    out = []
    for cache_bytes in (2**21, 0):
        x, v = x0.copy(), v0.copy()
        out.append((_chunk(x, v, length, k, n_cells, 40, 20, alpha=0.9, delta=0.3, cache_bytes=cache_bytes), x, v))
    for a, b in zip(out[0], out[1]):
        np.testing.assert_array_equal(a, b)


def test_momentum_book_keeping_is_exact_and_conservation_holds():
    """Within a step the collisions change A_s = (2/N) sum v_y sin(kx) by exactly k times the recorded
    collisional transfer (2/N) sum dv_y,i (sin k x_i - sin k x_j) / k; total momentum is conserved and, for the
    elastic gas, the energy."""
    x, v, length, k, n_cells = _setup()
    p0 = v.sum(axis=1)
    e0 = np.sum(v * v, axis=(1, 2))
    rec = _chunk(x, v, length, k, n_cells, 30, 60)
    np.testing.assert_allclose(rec[:, :, K.SREC_AS] - rec[:, :, K.SREC_AS_PRE], k * rec[:, :, K.SREC_XFER],
                               rtol=0, atol=1e-13)
    assert np.all(np.abs(rec[:, :, K.SREC_XFER]) > 0)
    np.testing.assert_allclose(v.sum(axis=1), p0, rtol=0, atol=1e-10)
    np.testing.assert_allclose(np.sum(v * v, axis=(1, 2)), e0, rtol=1e-12)
    assert np.all((x >= 0) & (x < length))
    # particles are sorted by cell after a step
    cells = np.floor(x * n_cells / length)
    assert np.all(np.diff(cells, axis=1) >= 0)
    # and with inelastic Delta-collisions the energy changes, the momentum does not
    x, v, length, k, n_cells = _setup(seed=4)
    p0 = v.sum(axis=1)
    _chunk(x, v, length, k, n_cells, 30, 30, alpha=0.8, delta=0.5)
    np.testing.assert_allclose(v.sum(axis=1), p0, rtol=0, atol=1e-10)


def test_elastic_shear_viscosity_is_the_boltzmann_value_roughly():
    """A quick, noisy run (k l = 0.3, dx = l/4): eta_bar within 10 % of 1, decay and flux estimates agree,
    the kinetic share of the flux is close to 1 for small cells, and T barely rises (viscous heating)."""
    res = shear_wave(1.0, k_l=0.3, delta=0.0, replicas=16, kicks=2, seed=1)
    assert abs(res.eta_bar.mean - 1) < max(0.1, 4 * res.eta_bar.err)
    assert res.eta_bar.err < 0.06
    assert abs(res.eta_bar.mean - res.eta_bar_flux.mean) < 3 * math.hypot(res.eta_bar.err, res.eta_bar_flux.err)
    assert 0.97 < res.kinetic_fraction.mean <= 1.0
    assert res.T.mean == pytest.approx(1.0, abs=0.05)
    assert res.amplitude[0] == pytest.approx(np.exp(-res.gamma.mean * res.t[0]), abs=0.1)


def test_steady_state_viscosity_and_cell_size_error():
    """alpha = 0.9: the wave decays in the self-maintained steady state at T_st; a coarse cell (dx = 1 l)
    raises the DSMC viscosity (collisional transfer) and lowers the kinetic share."""
    fine = shear_wave(0.9, k_l=0.3, replicas=16, kicks=2, seed=2)
    assert abs(fine.eta_bar.mean - fine.eta_bar_theory) < max(0.1, 4 * fine.eta_bar.err)
    assert fine.T.mean == pytest.approx(fine.T_ref, rel=0.02)
    coarse = shear_wave(0.9, k_l=0.3, cell=1.0, replicas=16, kicks=2, seed=2)
    assert coarse.kinetic_fraction.mean < fine.kinetic_fraction.mean - 0.05


def test_extrapolation_design_and_fit():
    res = viscosity(1.0, k_ls=(0.3, 0.5), cells=(0.25, 0.5), dts=(0.1,), replicas=6, kicks=1, delta=0.0, seed=5)
    assert len(res.runs) == 3
    assert set(res.coefficients["decay"]) == {"k_l^2", "cell^2"}
    assert math.isfinite(res.eta_bar.mean) and res.eta_bar.err > 0
    assert "extrapolated" in res.table()


def test_extrapolation_in_k_only_is_the_two_point_line():
    """Two k's at one requested cell width: the widths used, L/n_cells, differ (0.2493 l and 0.2513 l here),
    but only the k slope may be fitted (a 3-parameter fit to 2 points was singular)."""
    res = viscosity(1.0, k_ls=(0.3, 0.5), cells=(0.25,), dts=(0.1,), replicas=6, kicks=1, delta=0.0, seed=5)
    assert set(res.coefficients["decay"]) == {"k_l^2"}
    (r1, r2) = sorted(res.runs, key=lambda r: r.k_l)
    assert r1.cell != r2.cell
    x1, x2, y1, y2 = r1.k_l**2, r2.k_l**2, r1.eta_bar.mean, r2.eta_bar.mean
    assert res.eta_bar.mean == pytest.approx((y1 * x2 - y2 * x1) / (x2 - x1), rel=1e-12)
    with pytest.raises(ValueError, match="design points"):
        from deltagas.dsmc import extrapolate

        # two runs that vary k and the cell: three parameters
        extrapolate([r1, r2.__class__(**{**r2.__dict__, "parameters": {**r2.parameters, "cell_asked": 0.5}})])


def test_shear_resume_is_bit_identical(tmp_path):
    kw = dict(alpha=1.0, k_l=0.5, delta=0.0, replicas=3, kicks=2, seed=8, per_cell=10, chunk_steps=40)
    ref = shear_wave(**kw)
    ck = tmp_path / "shear.npz"
    part = shear_wave(**kw, checkpoint=ck, max_chunks=3)  # stops after the first kick (step 50)
    assert not part.complete
    done = shear_wave(**{**kw, "chunk_steps": 70}, checkpoint=ck, resume=True)
    np.testing.assert_array_equal(done.amplitude, ref.amplitude)
    assert done.eta_bar.mean == ref.eta_bar.mean


@pytest.mark.parametrize("kw,name", [
    ({"alpha": 0.9, "delta": 0.0}, "delta"), ({"alpha": 1.0, "delta": 1.0}, "delta"),
    ({"alpha": 0.9, "dt": 3.0}, "dt"), ({"alpha": 0.9, "cell": 5.0}, "cell"), ({"alpha": 0.9, "per_cell": 2}, "per_cell"),
    ({"alpha": 0.9, "k_l": 2.0}, "k_l"), ({"alpha": 0.9, "u0": 0.9}, "u0"), ({"alpha": 0.9, "replicas": 2}, "replicas"),
])
def test_bad_input(kw, name):
    with pytest.raises(ValueError, match=name):
        shear_wave(**kw)
