"""Slow, obvious references for the DSMC kernels.

``kac_gillespie`` simulates the N-particle Kac process of the homogeneous Delta-model Boltzmann equation
literally: every pair (i, j) carries its own rate lambda sigma^(d-1) beta_d |g_ij| (lambda = n / (N - 1)),
the next collision happens after an exponential waiting time with the total rate, its pair is drawn with
probability proportional to its rate (all N (N - 1)/2 rates recomputed after every collision), and its unit
vector is drawn uniformly on the sphere and accepted with probability Theta(-g.s) |g_hat . s| (plain
rejection from the definition of the kernel (2.2), no impact parameter).  The collision is written out
component by component from (2.7)-(2.8).  No majorant, no time steps, no batching, no keyed random numbers.
"""

from __future__ import annotations

import math

import numpy as np


def beta_d(d):
    return math.pi ** ((d - 1) / 2) / math.gamma((d + 1) / 2)


def collide_components(v1, v2, s, alpha, delta):
    """(2.7)-(2.8), one component at a time."""
    d = len(v1)
    gn = sum((v1[a] - v2[a]) * s[a] for a in range(d))
    w1 = [v1[a] - 0.5 * (1.0 + alpha) * gn * s[a] + delta * s[a] for a in range(d)]
    w2 = [v2[a] + 0.5 * (1.0 + alpha) * gn * s[a] - delta * s[a] for a in range(d)]
    return w1, w2, gn


def sample_unit_vector_by_rejection(g, rng):
    """s with density proportional to Theta(-g.s) |g.s| on the unit sphere, by rejection from uniform s."""
    ghat = g / np.linalg.norm(g)
    while True:
        s = rng.normal(size=len(g))
        s /= np.linalg.norm(s)
        c = -float(ghat @ s)
        if c > 0 and rng.random() < c:
            return s


def kac_gillespie(v, alpha, delta, n_collisions, rng, density=1.0, sigma=1.0, mass=1.0, record_every=1):
    """Run the Kac process for ``n_collisions`` collisions from velocities v (N, d) (modified in place).

    Returns a dict: ``t`` (time of each record), ``hold`` (holding time of the state recorded), ``T`` and
    ``kurt`` (<v^4>/<v^2>^2) of the state recorded (the state *before* each collision), ``gn`` (|g.s| of
    each collision) and ``de`` (its energy change, measured, not from (2.9)).
    """
    n, d = v.shape
    lam = density / (n - 1) * sigma ** (d - 1) * beta_d(d)
    iu, ju = np.triu_indices(n, 1)
    t = 0.0
    out = {"t": [], "hold": [], "T": [], "kurt": [], "gn": [], "de": []}
    for c in range(n_collisions):
        g = v[iu] - v[ju]
        rates = lam * np.sqrt(np.sum(g * g, axis=1))
        total = rates.sum()
        wait = rng.exponential(1.0 / total)
        v2 = np.sum(v * v, axis=1)
        out["t"].append(t)
        out["hold"].append(wait)
        out["T"].append(mass * v2.mean() / d)
        out["kurt"].append(np.mean(v2 * v2) / v2.mean() ** 2)
        t += wait
        p = int(np.searchsorted(np.cumsum(rates), rng.random() * total))
        p = min(p, len(rates) - 1)
        i, j = iu[p], ju[p]
        s = sample_unit_vector_by_rejection(v[i] - v[j], rng)
        e_before = 0.5 * mass * (v[i] @ v[i] + v[j] @ v[j])
        w1, w2, gn = collide_components(list(v[i]), list(v[j]), list(s), alpha, delta)
        v[i] = w1
        v[j] = w2
        out["gn"].append(-gn)
        out["de"].append(0.5 * mass * (v[i] @ v[i] + v[j] @ v[j]) - e_before)
    return {k: np.array(x) for k, x in out.items()}


def time_weighted_blocks(values, weights, n_blocks):
    """Time-weighted mean of ``values`` with the standard error from ``n_blocks`` contiguous blocks."""
    values = np.asarray(values, dtype=float)
    weights = np.asarray(weights, dtype=float)
    m = len(values) // n_blocks
    means = []
    for b in range(n_blocks):
        sl = slice(b * m, (b + 1) * m)
        means.append(np.sum(values[sl] * weights[sl]) / np.sum(weights[sl]))
    means = np.array(means)
    return float(np.sum(values[: m * n_blocks] * weights[: m * n_blocks]) / np.sum(weights[: m * n_blocks])), \
        float(means.std(ddof=1) / math.sqrt(n_blocks))

