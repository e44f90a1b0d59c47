"""Dense MD runs (deltagas.md.dense): the Helfand analysis, the run, resumption, the comparison."""

import json
import math

import numpy as np
import pytest

from deltagas.md.dense import (MDDenseResult, _traceless_components, helfand_slope, mean_square_increment,
                               run_dense)


def test_mean_square_increment_against_the_obvious_loop():
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    m = mean_square_increment(x, 20)
    for lag in (0, 1, 7, 20):
        ref = np.mean((x[lag:] - x[:x.shape[0] - lag]) ** 2, axis=0)
        assert np.allclose(m[lag], ref, rtol=1e-12, atol=1e-12)


def test_helfand_slope_of_a_random_walk_and_its_error_bar():
    # <dx^2> = 2 D t for a random walk of diffusion coefficient D: slope 2 D; 40 walks, the error bars honest
    rng = np.random.default_rng(2)
    D, dt = 0.7, 0.5
    est, errs = [], []
    for _ in range(40):
        x = np.cumsum(rng.normal(scale=math.sqrt(2 * D * dt), size=(20000, 2)), axis=0)
        whole, per = helfand_slope(x, dt, (2.0, 10.0), 10)
        est.append(whole)
        errs.append(per.std(ddof=1) / math.sqrt(10))
    est = np.array(est)
    assert est.mean() == pytest.approx(2 * D, rel=0.01)
    assert np.std(est) == pytest.approx(np.mean(errs), rel=0.35)  # the block error bar is the scatter
    with pytest.raises(ValueError, match="quarter of a block"):
        helfand_slope(x, dt, (2.0, 400.0), 10)


def test_traceless_components_give_the_same_viscosity_in_every_direction():
    # an isotropic traceless tensor noise: all components have the same variance
    rng = np.random.default_rng(3)
    for d in (2, 3):
        A = rng.normal(size=(20000, d, d))
        S = 0.5 * (A + np.swapaxes(A, 1, 2))
        S -= np.eye(d)[None] * np.trace(S, axis1=1, axis2=2)[:, None, None] / d
        c = _traceless_components(S, d)
        assert c.shape[1] == (1 + 1 if d == 2 else 3 + 3)
        v = c.var(axis=0)
        assert np.allclose(v, v[0], rtol=0.05)


def test_dense_run_resumes_bit_for_bit_and_records_the_theories(tmp_path):
    kw = dict(alpha=0.9, phi=0.2, n=200, dim=2, seed=3, equilibration=20, duration=400, blocks=4,
              eh_window=(2.0, 10.0))
    full = run_dense(**kw)
    ck = tmp_path / "ck.npz"
    assert run_dense(**kw, checkpoint=ck, _stop_after=200) is None
    resumed = run_dense(**kw, checkpoint=ck, resume=True)
    a, b = full.as_dict(), resumed.as_dict()
    for k in ("wall_s", "events_per_s"):
        a.pop(k), b.pop(k)
    assert a == b
    back = MDDenseResult.from_dict(json.loads(full.to_json()))
    assert back.eta_bar.mean == full.eta_bar.mean
    th = full.theory
    assert th["enskog"]["z"] > 1.5 > th["dilute"]["z"] == 1.0
    assert th["enskog"]["eta"] > th["dilute"]["eta"] and full.kappa is None  # kappa only for alpha = 1
    rows = {r["quantity"]: r for r in full.comparison()}
    assert rows["Z"]["measured"] == pytest.approx(th["enskog"]["z"], rel=0.01)
    with pytest.raises(ValueError, match="duration"):
        run_dense(**{**kw, "duration": 50})
    with pytest.raises(ValueError, match="eh_window"):
        run_dense(**{**kw, "eh_window": (5.0, 1.0)})


def test_elastic_dense_run_measures_kappa_and_the_bulk_viscosity():
    r = run_dense(1.0, 0.25, 300, 2, seed=1, equilibration=20, duration=800, blocks=4, eh_window=(2.0, 10.0))
    assert r.kappa_bar is not None and r.eta_bulk_bar is not None
    assert r.T.err < 1e-10  # energy conservation
    # Enskog within a generous margin (short run): the right order and density scale
    th = r.theory["enskog"]
    assert abs(r.eta_bar.mean / th["eta"] - 1) < 4 * r.eta_bar.err / th["eta"] + 0.2
    assert abs(r.kappa_bar.mean / th["kappa"] - 1) < 4 * r.kappa_bar.err / th["kappa"] + 0.2


@pytest.mark.slow
def test_elastic_einstein_helfand_viscosity_is_the_enskog_one_at_moderate_density():
    # hard disks at phi = 0.1: MD viscosity within a few per cent of Enskog (Alder, Gass & Wainwright)
    r = run_dense(1.0, 0.1, 1000, 2, seed=5, duration=40000)
    th = r.theory["enskog"]
    assert r.eta_bar.err / r.eta_bar.mean < 0.04
    assert abs(r.eta_bar.mean / th["eta"] - 1) < 3 * r.eta_bar.err / th["eta"] + 0.05
