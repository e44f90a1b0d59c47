"""The engine's transfer sums (Einstein-Helfand moments) against their definition, rebuilt from the collision log."""

import numpy as np
import pytest

from deltagas.md import EventDrivenMD, random_configuration


def _reference(log, v0, n, mass, t_end):
    """sum of m v v dt over every free flight that starts at a collision, collisional sums, from the log."""
    d = v0.shape[1]
    vel = v0.copy()
    t_last = np.full(n, -np.inf)
    ks, kq = np.zeros((d, d)), np.zeros(d)
    W, cq = np.zeros((d, d)), np.zeros(d)
    for k in range(log["t"].size):
        t = log["t"][k]
        for p, vpre, vpost in ((log["i"][k], log["v1"][k], log["v1p"][k]), (log["j"][k], log["v2"][k], log["v2p"][k])):
            assert np.allclose(vel[p], vpre, rtol=0, atol=1e-12)
            if np.isfinite(t_last[p]):
                dt = t - t_last[p]
                ks += mass * dt * np.outer(vpre, vpre)
                kq += 0.5 * mass * dt * vpre @ vpre * vpre
            vel[p] = vpost
            t_last[p] = t
        r12 = log["r"][k] * log["sigma_hat"][k]  # from particle 2 to particle 1
        dv1 = log["v1p"][k] - log["v1"][k]
        W += mass * np.outer(dv1, r12)
        de1 = 0.5 * mass * (log["v1p"][k] @ log["v1p"][k] - log["v1"][k] @ log["v1"][k])
        de2 = 0.5 * mass * (log["v2p"][k] @ log["v2p"][k] - log["v2"][k] @ log["v2"][k])
        cq += 0.5 * (de1 - de2) * r12
    ok = np.isfinite(t_last)
    for p in np.nonzero(ok)[0]:
        dt = t_end - t_last[p]
        ks += mass * dt * np.outer(vel[p], vel[p])
        kq += 0.5 * mass * dt * vel[p] @ vel[p] * vel[p]
    return ks, kq, W, cq


@pytest.mark.parametrize("engine", ["lists", "cells"])
@pytest.mark.parametrize("alpha,delta", [(1.0, 0.0), (0.8, 0.3)])
def test_transfer_sums_are_their_definition(dim, alpha, delta, engine):
    n = 60 if dim == 2 else 80
    conf = random_configuration(n, 0.25, dim=dim, temperature=1.0, seed=2)
    md = EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, mass=1.5, log_collisions=100_000,
                                          engine=engine)
    v0 = md.velocities
    md.run(events=3000)
    md.sort()  # storage renumbered in spatial order: the sums follow the particles
    md.run(events=2000)  # two calls: the clock is synced and renormalised in between
    log = md.collision_log()
    assert log["t"].size == md.n_collisions < 100_000
    ks, kq, W, cq = _reference(log, v0, n, 1.5, md.time)
    s = md.transfer_sums()
    assert np.allclose(s["kinetic_stress"], ks, rtol=1e-10, atol=1e-9)
    assert np.allclose(s["kinetic_heat"], kq, rtol=1e-10, atol=1e-9)
    assert np.allclose(s["collisional_stress"], W, rtol=1e-10, atol=1e-9)
    assert np.allclose(s["collisional_heat"], cq, rtol=1e-10, atol=1e-9)
    assert md.all_collided


def test_kinetic_stress_is_n_t_times_time_on_average():
    # equipartition check of the integral: sum_i int m v_x^2 dt = N T t (elastic, T constant)
    conf = random_configuration(2000, 0.2, dim=2, temperature=1.0, seed=3)
    md = EventDrivenMD.from_configuration(conf, alpha=1.0, delta=0.0)
    md.run(30.0)
    s0, t0 = md.transfer_sums(), md.time
    md.run(60.0)
    s1 = md.transfer_sums()
    k = s1["kinetic_stress"] - s0["kinetic_stress"]
    T = md.temperature()
    assert np.trace(k) / 2 == pytest.approx(md.n * T * (md.time - t0), rel=1e-3)
    # and the collisional part is the virial pressure: (Z - 1) n T V t per diagonal component
    w = s1["collisional_stress"] - s0["collisional_stress"]
    assert np.trace(w) / 2 / (md.n * T * (md.time - t0)) == pytest.approx(0.5703, rel=5e-3)  # Henderson Z - 1


def test_set_velocities_closes_the_flights():
    conf = random_configuration(200, 0.2, dim=2, temperature=1.0, seed=4)
    md = EventDrivenMD.from_configuration(conf, alpha=1.0, delta=0.0)
    md.run(events=5000)
    before = md.transfer_sums()["kinetic_stress"]
    md.set_velocities(2.0 * md.velocities)
    after = md.transfer_sums()["kinetic_stress"]
    assert np.allclose(before, after, rtol=1e-13)
