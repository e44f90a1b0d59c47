"""Shear-wave viscosity on the slab DSMC: the viscosity of the elastic gas and of the steady state in d = 2 and
3, the cell-size error, the extrapolation, resume, bad input (the kernel itself: tests/test_dsmc_slab.py)."""

import math

import numpy as np
import pytest

from deltagas.dsmc import shear_wave, viscosity


def test_elastic_shear_viscosity_is_the_boltzmann_value_roughly(dim):
    """A quick, noisy run (k l = 0.3, dx = l/4): eta_bar within 10 % of 1, decay and flux estimates agree,
    the kinetic share of the flux is close to 1 for small cells, and T barely rises (viscous heating)."""
    res = shear_wave(1.0, k_l=0.3, delta=0.0, replicas=16, kicks=2, seed=1, dim=dim)
    assert res.dim == dim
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
