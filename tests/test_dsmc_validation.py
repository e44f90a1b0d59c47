"""Long DSMC validations (``pytest --slow``; minutes).  The complete numbers come from
``scripts/dsmc_validate.py`` (docs/dsmc.md); these tests pin the DSMC claims of docs/dsmc.md at a smaller cost."""

import math

import pytest

from deltagas import a2_hcs, steady_state
from deltagas.dsmc import cooling, relax_collapse, shear_wave, steady, extrapolate

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("alpha", [0.5, 0.6, 0.7, 0.8, 0.9, 0.95])
def test_steady_delta_star_within_one_percent_of_the_theory(alpha):
    res = steady(alpha, dim=2, n=100_000, replicas=2, seed=11)
    th = steady_state(alpha, 2)
    assert abs(res.delta_star.mean / th.delta_star - 1) < 0.01
    assert res.delta_star.err / th.delta_star < 2e-4
    # a2,st: DSMC is more negative than first Sonine by 9-20 % (reported, not a defect of either)
    assert 1.0 < res.a2.mean / th.a2 < 1.3
    # with the measured a2 the cooling rate (ap1.13) vanishes within 0.15 % of the measured Delta*_st
    assert abs(res.theory["delta_star_with_dsmc_a2"] / res.delta_star.mean - 1) < 1.5e-3


def test_elastic_collision_frequency_is_the_boltzmann_value(dim):
    res = steady(1.0, dim=dim, delta=0.0, n=100_000, replicas=2, seed=3, t_run=2000)
    assert res.energy_drift < 1e-12
    assert abs(res.nu_ratio.mean - 1) < 5 * res.nu_ratio.err and res.nu_ratio.err < 1e-4
    assert abs(res.a2.mean) < 5 * res.a2.err


@pytest.mark.parametrize("alpha", [0.5, 0.9])
def test_hcs_a2_and_haff(dim, alpha):
    res = cooling(alpha, dim=dim, n=200_000, replicas=2, seed=5, t_max=80, transient=30)
    assert res.zeta_bar_haff.mean == pytest.approx(res.zeta_bar.mean, rel=3e-3)
    # the first-Sonine a2 of the HCS is off by ~10 % at these alpha (larger at alpha = 0.5, d = 2)
    assert abs(res.a2.mean - a2_hcs(alpha, dim)) < 0.15 * abs(a2_hcs(alpha, dim)) + 0.003


def test_relaxation_runs_collapse_onto_one_curve():
    col = relax_collapse(0.9, n=200_000, replicas=8, seed=2, t_max=120)
    assert col.collapse_chi2 < 2.0
    assert col.transient_chi2 > 5 * col.collapse_chi2
    assert col.max_deviation < 0.01  # DSMC vs the first-Sonine normal solution


def test_elastic_viscosity_is_above_first_sonine():
    """eta_bar(k -> 0) of elastic hard disks: Boltzmann 1.022 (first Sonine: 1); two k at fine dx, dt."""
    runs = [shear_wave(1.0, k, 0.25, 0.1, delta=0.0, replicas=256, kicks=4, seed=40 + i) for i, k in
            enumerate((0.25, 0.4))]
    res = extrapolate(runs)
    assert abs(res.eta_bar.mean - 1.022) < 4 * res.eta_bar.err + 0.01
    assert res.eta_bar.err < 0.02
    assert math.isfinite(res.eta_bar_flux.mean)
