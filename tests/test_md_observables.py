"""MD initial states and observables: lattice + melt, Maxwellian velocities, configurations on disk, the
equation-of-state and Enskog references, transverse currents, correlations, the MSD."""

import math

import numpy as np
import pytest

from deltagas.checkpoint import CheckpointError
from deltagas.md import (Configuration, EventDrivenMD, lattice_positions, load_configuration,
                         maxwellian_velocities, random_configuration, save_configuration)
from deltagas.md import observables as obs
from deltagas.md.initial import particle_volume


# ------------------------------------------------------------------------------------ initial states
@pytest.mark.parametrize("phi", [0.05, 0.3, 0.5])
def test_lattice_is_non_overlapping_at_phi(dim, phi):
    n = 500
    pos, L = lattice_positions(n, phi, dim, seed=3)
    assert pos.shape == (n, dim)
    assert n * particle_volume(dim) / L**dim == pytest.approx(phi, rel=1e-12)
    e = EventDrivenMD(pos, np.zeros((n, dim)), L)
    assert e.min_distance()[0] > 1.0


def test_too_dense_lattice_is_refused():
    with pytest.raises(ValueError, match="phi"):
        lattice_positions(50, 0.75, 2)


def test_maxwellian_velocities_exact_temperature_zero_momentum(dim):
    v = maxwellian_velocities(4000, dim, 2.5, 3.0, seed=5)
    assert np.abs(v.sum(axis=0)).max() < 1e-10
    assert obs.temperature(v, 3.0) == pytest.approx(2.5, rel=1e-13)
    assert abs(obs.a2(v)) < 0.06  # Gaussian: a2 = 0 within sampling noise
    assert np.array_equal(v, maxwellian_velocities(4000, dim, 2.5, 3.0, seed=5))
    assert not np.array_equal(v, maxwellian_velocities(4000, dim, 2.5, 3.0, seed=6))


def test_random_configuration_is_melted_reproducible_and_saved(dim, tmp_path):
    c = random_configuration(300, 0.3, dim, temperature=1.7, seed=2, melt=10)
    assert c.packing_fraction == pytest.approx(0.3, rel=1e-12)
    assert c.temperature() == pytest.approx(1.7, rel=1e-12)
    assert np.abs(c.velocities.sum(axis=0)).max() < 1e-10
    e = EventDrivenMD.from_configuration(c)
    assert e.min_distance()[0] >= 1.0 - 1e-12
    lat, _ = lattice_positions(300, 0.3, dim, seed=2)
    assert np.median(np.linalg.norm(c.positions - lat, axis=1)) > 0.3  # moved off the lattice
    c2 = random_configuration(300, 0.3, dim, temperature=1.7, seed=2, melt=10)
    assert np.array_equal(c.positions, c2.positions) and np.array_equal(c.velocities, c2.velocities)
    p = save_configuration(tmp_path / "c.npz", c)
    c3 = load_configuration(p)
    assert np.array_equal(c3.positions, c.positions) and np.array_equal(c3.box, c.box)
    assert c3.meta["seed"] == 2
    (tmp_path / "bad.npz").write_bytes(p.read_bytes()[:100])
    with pytest.raises(CheckpointError):
        load_configuration(tmp_path / "bad.npz")


def test_configuration_from_engine_keeps_images():
    e = EventDrivenMD([[1.0, 1.0], [5.0, 2.5]], [[3.0, 0.0], [0.0, 0.0]], [7.0, 8.0])
    e.run(5.0)
    c = Configuration.from_engine(e)
    e2 = EventDrivenMD.from_configuration(c)
    np.testing.assert_allclose(e2.unwrapped_positions(), e.unwrapped_positions())
    assert e2.time == e.time == pytest.approx(5.0)


# ------------------------------------------------------------------------------------ references
def test_equations_of_state_are_virial_forms():
    phi = np.linspace(0.01, 0.6, 25)
    np.testing.assert_allclose(obs.z_henderson(phi), 1 + 2 * phi * obs.chi_henderson(phi), rtol=1e-14)
    np.testing.assert_allclose(obs.z_carnahan_starling(phi), 1 + 4 * phi * obs.chi_carnahan_starling(phi),
                               rtol=1e-14)
    for d in (2, 3):
        np.testing.assert_allclose(obs.enskog_z(phi, d), obs.z_eos(phi, d), rtol=1e-14)
        np.testing.assert_allclose(obs.chi_from_pressure(obs.z_eos(phi, d), phi, d), obs.chi_eos(phi, d), rtol=1e-12)


def test_boltzmann_collision_frequency_by_monte_carlo(dim):
    """nu_B = n sigma^(d-1) beta_d <g> (1 - a2/16): check <g> and the a2 = 0 prefactor by sampling."""
    rng = np.random.default_rng(0)
    v1, v2 = rng.normal(size=(2, 400_000, dim))  # T/m = 1
    g = np.linalg.norm(v1 - v2, axis=1).mean()
    beta = math.pi ** ((dim - 1) / 2) / math.gamma((dim + 1) / 2)  # int d s Theta(g.s) g.s / g
    assert obs.boltzmann_collision_frequency(1.0, 1.0, 1.0, 1.0, dim) == pytest.approx(beta * g, rel=3e-3)


def test_pressure_factor_delta_term_by_monte_carlo(dim):
    """The collisional momentum transfer m sigma [(1+alpha)/2 |g_n| + Delta] per collision, averaged with
    the collision rate, equals the elastic value times pressure_factor (Maxwellian)."""
    rng = np.random.default_rng(1)
    alpha, delta = 0.7, 0.4
    n = 400_000
    g = rng.normal(size=(n, dim)) * math.sqrt(2.0)  # relative velocity, T/m = 1
    s = rng.normal(size=(n, dim))
    s /= np.linalg.norm(s, axis=1)[:, None]
    gn = np.sum(g * s, axis=1)
    w = np.where(gn < 0, -gn, 0.0)  # collision rate weight Theta(-g.s) |g.s|
    elastic = np.mean(w * 2 * w)
    delta_model = np.mean(w * ((1 + alpha) / 2 * 2 * w + 2 * delta))
    dstar = delta / math.sqrt(2.0)  # v0 = sqrt(2 T / m)
    assert delta_model / elastic == pytest.approx(float(obs.pressure_factor(alpha, dstar)), rel=5e-3)


def test_enskog_viscosity_ratio_matches_gass_for_disks():
    phi = 0.2
    chi = float(obs.chi_henderson(phi))
    gass = 1 / chi + 2 * phi + (1 + 8 / math.pi) * phi**2 * chi
    assert obs.enskog_viscosity_ratio(phi, 2) == pytest.approx(gass, rel=1e-14)
    assert obs.enskog_viscosity_ratio(1e-9, 3) == pytest.approx(1.0, rel=1e-6)


# ------------------------------------------------------------------------------------ currents, MSD
def test_transverse_currents_match_the_definition(dim):
    rng = np.random.default_rng(2)
    box = np.array([7.0, 9.0, 11.0][:dim])
    pos = rng.uniform(0, 1, (50, dim)) * box
    vel = rng.normal(size=(50, dim))
    J = obs.transverse_currents(pos, vel, box, (1, 3))
    for q, (a, b, m) in enumerate(obs.transverse_modes(dim, (1, 3))):
        ref = np.sum(vel[:, b] * np.exp(-2j * np.pi * m * pos[:, a] / box[a]))
        assert J[q] == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert len(J) == 2 * dim * (dim - 1)


def test_time_correlation_matches_direct_average():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(300, 2)) + 1j * rng.normal(size=(300, 2))
    C = obs.time_correlation(x, 20)
    for lag in (0, 1, 7, 20):
        ref = np.mean((x[lag:] * np.conj(x[:300 - lag])).real, axis=0)
        np.testing.assert_allclose(C[lag], ref, rtol=1e-12)


def test_fit_decay_recovers_the_rate():
    t = np.linspace(0, 5, 200)
    rng = np.random.default_rng(4)
    c = 0.9 * np.exp(-1.3 * t) + 1e-3 * rng.normal(size=t.size)
    g, a = obs.fit_decay(t, c, 0.2, 2.0)
    assert g == pytest.approx(1.3, rel=0.01) and a == pytest.approx(0.9, rel=0.01)


def test_msd_of_free_flight_is_ballistic():
    v = np.array([[1.0, 2.0], [0.0, -1.0]])
    msd = obs.MeanSquareDisplacement(10, 2, 2, 2)
    for s in range(40):
        msd.add(v * s * 0.5)
    lags, m = msd.msd()
    np.testing.assert_allclose(m, np.mean(np.sum(v**2, axis=1)) * (lags * 0.5) ** 2, rtol=1e-12)
    msd2 = obs.MeanSquareDisplacement(10, 2, state=msd.state())
    assert np.array_equal(msd2.msd()[1], m)
