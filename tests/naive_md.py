"""Brute-force reference for the event-driven MD engine: all pairs, all 3^d periodic images, no cells, no
calendar, every particle streamed at every event, the collision rule taken from deltagas.model.collide.

O(N^2 3^d) per collision and written to be obviously right, not fast.
"""

from __future__ import annotations

import itertools

import numpy as np

from deltagas.model import collide


class NaiveMD:
    def __init__(self, positions, velocities, box, alpha=1.0, delta=0.0, sigma=1.0, mass=1.0):
        self.pos = np.array(positions, dtype=float)
        self.vel = np.array(velocities, dtype=float)
        n, d = self.pos.shape
        self.box = np.broadcast_to(np.asarray(box, dtype=float), (d,)).copy()
        self.pos %= self.box
        self.alpha, self.delta, self.sigma, self.mass = alpha, delta, sigma, mass
        self.t = 0.0
        self.i, self.j = np.triu_indices(n, k=1)
        self.shifts = np.array(list(itertools.product((-1, 0, 1), repeat=d)), dtype=float) * self.box

    def next_collision(self):
        """(dt, i, j): the earliest future collision over all pairs and images."""
        dr = (self.pos[self.i] - self.pos[self.j])[:, None, :] - self.shifts[None, :, :]  # r_i - (r_j + s)
        g = (self.vel[self.i] - self.vel[self.j])[:, None, :]
        b = np.sum(dr * g, axis=-1)
        g2 = np.sum(g * g, axis=-1)
        c = np.sum(dr * dr, axis=-1) - self.sigma**2
        disc = b * b - g2 * c
        ok = (b < 0) & (disc > 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            dt = np.where(ok, (-b - np.sqrt(np.where(ok, disc, 0.0))) / np.where(ok, g2, 1.0), np.inf)
        dt = np.where(ok & (c <= 0), 0.0, dt)  # overlapping and approaching: now
        dt = dt.min(axis=1)
        k = int(np.argmin(dt))
        return float(dt[k]), int(self.i[k]), int(self.j[k])

    def step(self):
        dt, i, j = self.next_collision()
        if not np.isfinite(dt):
            raise RuntimeError("no more collisions")
        self.pos += self.vel * dt
        self.t += dt
        self.pos %= self.box
        r = self.pos[i] - self.pos[j]
        r -= self.box * np.round(r / self.box)  # nearest image at contact
        s = r / np.linalg.norm(r)  # sigma_hat from j to i
        self.vel[i], self.vel[j] = collide(self.vel[i], self.vel[j], s, self.alpha, self.delta)
        return self.t, i, j, float(np.linalg.norm(r))

    def run(self, n_collisions):
        """The next n_collisions collisions as an array of (t, i, j, |r_ij|)."""
        return np.array([self.step() for _ in range(n_collisions)])

    def kinetic_energy(self):
        return 0.5 * self.mass * float(np.sum(self.vel**2))


def _image_diff(a, b, box):
    d = a - b
    return d - box * np.round(d / box)


def shadow_check(dim, alpha, delta, collisions=None, events=None, n=50, phi=0.2, seed=11, engine="lists", **kw):
    """Run an engine event by event; before each of its collisions let the all-pairs reference predict,
    from the engine's current state, the next colliding pair, its time and every position at that time,
    and compare.  Stops after ``collisions`` collisions or ``events`` events.  Returns the largest time
    and position differences (relative to 1 + t and to sigma = 1) and the engine's counters; raises
    AssertionError at the first collision of another pair."""
    from deltagas.md import EventDrivenMD, random_configuration

    conf = random_configuration(n, phi, dim, seed=seed, melt=3)
    cap = collisions if collisions is not None else events
    e = EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine=engine, log_collisions=cap + 1,
                                         **kw)
    ref = NaiveMD(conf.positions, conf.velocities, conf.box, alpha, delta)
    max_dt = max_dx = 0.0
    while (collisions is None or e.n_collisions < collisions) and (events is None or e.n_events < events):
        k = e.n_collisions
        ref.pos[:] = e.positions
        ref.vel[:] = e.velocities
        t0 = e.time
        dt, i, j = ref.next_collision()
        while e.n_collisions == k:
            e.run(events=1)
        L = e.collision_log()
        assert (int(L["i"][k]), int(L["j"][k])) == (min(i, j), max(i, j)), (k, L["i"][k], L["j"][k], i, j)
        max_dt = max(max_dt, abs(L["t"][k] - (t0 + dt)) / (1.0 + abs(t0 + dt)))
        x_ref = (ref.pos + ref.vel * dt) % ref.box
        max_dx = max(max_dx, float(np.abs(_image_diff(e.positions, x_ref, ref.box)).max()))
    c = e.counters
    return {"max_dt": max_dt, "max_dx": max_dx, **c}
