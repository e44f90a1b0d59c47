"""Event-driven MD against the physics it must reproduce: the hard-disk/sphere equations of state and the
Enskog collision frequency (elastic), and the steady state of the dilute Boltzmann theory of the seed
(Delta-model).  Fast versions by default; the precise ones (numbers in docs/md.md) run with --slow or
through scripts/md_validate.py."""

import math

import pytest

from deltagas import steady_state
from deltagas.md import run_steady


def _within(x, ref, rel, nsig=4.0):
    """|x.mean - ref| <= rel |ref| + nsig x.err."""
    return abs(x.mean - ref) <= rel * abs(ref) + nsig * x.err


# ------------------------------------------------------------------------------------ elastic
def test_elastic_pressure_and_collision_frequency_fast(dim):
    """N = 500, phi = 0.3: Z vs Henderson (d = 2) / Carnahan-Starling (d = 3) within 1.5 %, chi from the
    collision frequency and from the virial pressure agree, nu vs Enskog chi nu_B."""
    r = run_steady(1.0, 0.3, 500, dim, seed=1, equilibration=20, samples=256, sample_every=1.0, blocks=16)
    assert r.T.mean == pytest.approx(1.0, rel=1e-10) and r.delta_star.mean == 0.0
    assert _within(r.Z, r.theory["Z_eos"], 0.015), (r.Z, r.theory["Z_eos"])
    assert abs(r.chi.mean - r.chi_virial.mean) < 0.01 * r.chi.mean + 4 * math.hypot(r.chi.err, r.chi_virial.err)
    assert _within(r.collision_frequency, r.theory["collision_frequency_enskog"], 0.015)
    assert abs(r.energy_per_collision.mean) < 1e-10


@pytest.mark.slow
@pytest.mark.parametrize("phi", [0.1, 0.2, 0.3, 0.4, 0.5])
def test_elastic_equation_of_state_within_one_percent(dim, phi):
    """N = 2000, 4000 collisions per particle: Z within 1 % of Henderson (disks) / Carnahan-Starling
    (spheres, phi = 0.45 in place of 0.5, which is past freezing), nu within 1 % of chi_eos nu_B."""
    if dim == 3 and phi == 0.5:
        phi = 0.45
    r = run_steady(1.0, phi, 2000, dim, seed=1, equilibration=200, samples=4000, sample_every=1.0, blocks=16)
    assert abs(r.Z.mean / r.theory["Z_eos"] - 1) < 0.01, (r.Z, r.theory["Z_eos"])
    assert abs(r.collision_frequency.mean / r.theory["collision_frequency_enskog"] - 1) < 0.01
    assert abs(r.chi.mean - r.chi_virial.mean) < 4 * math.hypot(r.chi.err, r.chi_virial.err) + 1e-3


# ------------------------------------------------------------------------------------ Delta-model
def test_delta_model_dilute_steady_state_fast():
    """d = 2, phi = 0.02, alpha = 0.9: Delta*_st within 2 % of the seed's dilute theory; the Delta term of
    the pressure makes chi from the virial agree with chi from the collision frequency; the energy gained
    and lost in collisions balances."""
    r = run_steady(0.9, 0.02, 600, 2, seed=2, equilibration=40, samples=256, sample_every=1.0, blocks=16)
    th = steady_state(0.9, 2).delta_star
    assert abs(r.delta_star.mean / th - 1) < 0.02, (r.delta_star, th)
    assert abs(r.chi.mean - r.chi_virial.mean) < 0.01 + 4 * math.hypot(r.chi.err, r.chi_virial.err)
    assert abs(r.energy_per_collision.mean) < 4 * r.energy_per_collision.err + 1e-3


def test_delta_star_does_not_depend_on_delta():
    """At fixed alpha the dynamics is invariant under scaling velocities and Delta by s and times by 1/s, so
    Delta*_st does not depend on Delta.  With s = 4 every floating-point operation scales exactly, so the
    two runs are the same trajectory bit for bit (a check of units throughout the engine and the runner)."""
    a = run_steady(0.8, 0.05, 300, 2, seed=3, equilibration=30, samples=128, blocks=8)
    b = run_steady(0.8, 0.05, 300, 2, delta=4 * a.delta, seed=3, equilibration=30, samples=128, blocks=8)
    assert b.collisions == a.collisions
    assert b.T.mean == 16 * a.T.mean and b.pressure.mean == 16 * a.pressure.mean
    assert b.delta_star.mean == a.delta_star.mean and b.Z.mean == a.Z.mean


@pytest.mark.slow
@pytest.mark.parametrize("alpha", [0.8, 0.9])
@pytest.mark.parametrize("phi", [0.01, 0.02])
def test_delta_model_dilute_delta_star_within_two_percent(alpha, phi):
    r = run_steady(alpha, phi, 4000, 2, seed=1, equilibration=300, samples=4000, sample_every=1.0, blocks=16)
    th = steady_state(alpha, 2).delta_star
    assert abs(r.delta_star.mean / th - 1) < 0.02, (r.delta_star, th)
    assert r.delta_star.err < 0.002 * th


@pytest.mark.slow
@pytest.mark.parametrize("phi", [0.1, 0.2, 0.3, 0.4])
def test_delta_model_density_effect_on_the_steady_temperature(phi):
    """phi = 0.1 ... 0.4, d = 2, alpha = 0.8: the revised Enskog theory keeps Delta*_st at its dilute value
    (chi multiplies every collision rate alike); the measured steady temperature stays within 3 % of the
    dilute theory (measured: it falls by 1.5 % at phi = 0.4, the density effect beyond Enskog), and the
    pressure follows the Enskog form with the Delta term within 1 % (the Delta term is 8 % of Z at
    phi = 0.4)."""
    r = run_steady(0.8, phi, 2000, 2, seed=1, equilibration=300, samples=3000, sample_every=1.0, blocks=16)
    assert abs(r.T.mean / r.theory["T"] - 1) < 0.03, (r.T, r.theory["T"])
    assert abs(r.Z.mean / r.theory["Z_enskog"] - 1) < 0.01, (r.Z, r.theory["Z_enskog"])
