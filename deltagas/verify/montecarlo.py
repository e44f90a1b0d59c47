"""Monte Carlo evaluation of the collision integrals of :mod:`deltagas.verify.integrals`.

The collision functional is an expectation over two reduced-Maxwellian velocities and a uniform unit
vector,

    Coll[F] = E[ |S^(d-1)| Theta(-c12 . sigma) |c12 . sigma| F ],   c1, c2 ~ N(0, I/2),  sigma ~ U(S^(d-1)),

with |S^1| = 2 pi and |S^2| = 4 pi.  The estimator used maps sigma to the approaching hemisphere,
sigma_h = -sign(c12 . sigma) sigma (sigma_h is then uniform on {c12 . sigma_h < 0}), and averages
(|S^(d-1)| / 2) |c12 . sigma_h| F(c1, c2, c1', c2'); it has the same expectation and no wasted samples.
(c1', c2') come from :func:`deltagas.model.collide`.  The error bar is the standard error of the mean
(sample standard deviation / sqrt(N)), accumulated over batches with Chan's pairwise update.

Reproducibility
---------------
Each integral has its own random stream, ``numpy.random.Generator(PCG64(SeedSequence(entropy=seed,
spawn_key=(integrand, dim, alpha, delta_star))))``, where the integrand name and the exact bit patterns
of the float64 values alpha and Delta* are encoded as integers.  A result therefore depends only on
(seed, integral, d, alpha, Delta*, samples) -- not on the order in which points are evaluated, nor on
which other points a grid contains.  Quantities that share an integral (zeta0, A0, A1; B0, B1) share
its samples, so their Monte Carlo values are exactly proportional, as the closed forms are.
"""

from __future__ import annotations

import math

import numpy as np

from .. import config
from ..model import collide
from ._common import IntegralResult, check_count, check_point, result_from_integral
from .integrals import INTEGRANDS, Pair

#: Samples per vectorised batch (results depend on it through the order of the draws; keep it fixed).
BATCH = 50_000


def _sphere_area(dim: int) -> float:
    """|S^(d-1)| = 2 pi^(d/2) / Gamma(d/2)."""
    return 2.0 * math.pi ** (dim / 2) / math.gamma(dim / 2)


def _float_key(x: float) -> int:
    return int(np.float64(x).view(np.uint64))


def stream(seed, integrand: str, alpha: float, delta_star: float, dim: int) -> np.random.Generator:
    """The random generator of one integral at one point (see the module docstring)."""
    seed = check_count(seed, "seed", 0)
    key = (int.from_bytes(integrand.encode("ascii"), "little"), int(dim), _float_key(alpha), _float_key(delta_star))
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(entropy=seed, spawn_key=key)))


def draw_pairs(rng, b, dim):
    """A batch of b (c1, c2, sigma): reduced-Maxwellian velocities and sigma uniform on the approaching
    hemisphere (c12 . sigma < 0), with gn = c12 . sigma of the original draw (|gn| the normal speed)."""
    c1 = rng.normal(0.0, math.sqrt(0.5), size=(b, dim))
    c2 = rng.normal(0.0, math.sqrt(0.5), size=(b, dim))
    sig = rng.standard_normal((b, dim))
    sig /= np.linalg.norm(sig, axis=-1, keepdims=True)
    gn = np.sum((c1 - c2) * sig, axis=-1)
    sig *= np.where(gn > 0.0, -1.0, 1.0)[:, None]  # onto the approaching hemisphere
    return c1, c2, sig, gn


def sample_mean(batches, samples, width):
    """Mean and standard error of the mean of the rows of ``batches(b)`` (an array (width, b) per call, for
    batches of at most :data:`BATCH` samples, ``samples`` in all), by Chan's pairwise update."""
    n_tot = 0
    mean = np.zeros(width)
    m2 = np.zeros(width)
    done = 0
    while done < samples:
        b = min(BATCH, samples - done)
        done += b
        x = batches(b)
        bm = x.mean(axis=1)
        bm2 = ((x - bm[:, None]) ** 2).sum(axis=1)
        n_new = n_tot + b
        delta = bm - mean
        mean = mean + delta * (b / n_new)
        m2 = m2 + bm2 + delta**2 * (n_tot * b / n_new)
        n_tot = n_new
    var = m2 / (n_tot - 1) if n_tot > 1 else np.full(width, math.inf)
    return mean, np.sqrt(var / n_tot)


def _draw(rng, b, dim, alpha, delta_star):
    """One batch of :func:`draw_pairs` with the post-collisional velocities (2.7)-(2.8) and the weight
    (|S^(d-1)|/2) |c12 . sigma|."""
    c1, c2, sig, gn = draw_pairs(rng, b, dim)
    c1p, c2p = collide(c1, c2, sig, alpha, delta_star)  # (2.7)-(2.8)
    return c1, c2, c1p, c2p, 0.5 * _sphere_area(dim) * np.abs(gn)


def _estimate(integrand, alpha, delta_star, dim, samples, seed):
    """Mean and standard error of the two a2-parts of Coll[integrand]."""
    rng = stream(seed, integrand, alpha, delta_star, dim)
    fn = INTEGRANDS[integrand]

    def batch(b):
        c1, c2, c1p, c2p, w = _draw(rng, b, dim, alpha, delta_star)
        return np.stack([w * f for f in fn(Pair(c1, c2, c1p, c2p, dim))])  # (2, b)

    return sample_mean(batch, samples, 2)


def montecarlo_integrals(keys, alpha, delta_star, dim, samples=None, seed=0) -> dict:
    """Monte Carlo estimates of several raw integrands at one point.

    Returns ``{key: (values[2], standard_errors[2])}`` (a2^0 and a2^1 parts of Coll[F]).
    """
    samples = check_count(config.MC_SAMPLES if samples is None else samples, "samples", 1)
    out = {}
    for k in dict.fromkeys(keys):
        if k not in INTEGRANDS:
            raise ValueError(f"unknown integrand {k!r}; known: {tuple(INTEGRANDS)}")
        out[k] = _estimate(k, alpha, delta_star, dim, samples, seed)
    return out


def montecarlo(quantity, alpha, delta_star, dim, samples=None, seed=0) -> IntegralResult:
    """Independent value of a seed quantity by Monte Carlo integration of its collision integral.

    Parameters
    ----------
    quantity : str
        ``"zeta0"`` (ap1.13), ``"A0"``, ``"A1"`` (ap1.15)-(ap1.16), ``"B0"``, ``"B1"`` (ap1.17)-(ap1.18),
        ``"nu_eta"`` (ap2.5), ``"nu_kappa"`` (ap2.6), ``"zeta1"`` (ap3.6), ``"chi"`` (ap3.7), or the
        controls ``"momentum"`` (2.11) and ``"momentum1"``.
    alpha : float
        Restitution coefficient, 0 < alpha <= 1.
    delta_star : float
        Delta* >= 0.
    dim : int
        2 or 3.
    samples : int, default ``config.MC_SAMPLES``
        Number of (c1, c2, sigma) samples, >= 1 (>= 2 for a finite error bar).
    seed : int, default 0
        Non-negative entropy of the random streams.

    Returns
    -------
    IntegralResult
        Unpacks as ``q0, q1, err0, err1``; the errors are standard errors of the mean.
    """
    q, alpha, delta_star, dim = check_point(quantity, alpha, delta_star, dim)
    samples = check_count(config.MC_SAMPLES if samples is None else samples, "samples", 1)
    seed = check_count(seed, "seed", 0)
    values, errors = _estimate(q.integrand, alpha, delta_star, dim, samples, seed)
    return result_from_integral(q, values, errors, alpha, delta_star, dim, "montecarlo",
                                {"samples": samples, "seed": seed})


def montecarlo_function(fn, alpha, delta_star, dim, samples=None, seed=0, key: str = "function"):
    """Coll[F] of an arbitrary integrand ``fn(c1, c2, c1p, c2p) -> (..., P)`` by Monte Carlo (the estimator
    of ``_estimate``, the stream of :func:`stream` under the name ``key``).  Returns (means (P,),
    standard errors (P,))."""
    samples = check_count(config.MC_SAMPLES if samples is None else samples, "samples", 2)
    rng = stream(seed, key, alpha, delta_star, dim)
    xs = []
    done = 0
    while done < samples:
        b = min(BATCH, samples - done)
        done += b
        c1, c2, c1p, c2p, w = _draw(rng, b, dim, alpha, delta_star)
        xs.append(w[:, None] * np.asarray(fn(c1, c2, c1p, c2p)))
    x = np.concatenate(xs)
    return x.mean(axis=0), x.std(axis=0, ddof=1) / math.sqrt(len(x))
