"""Error bars for time series of simulation observables: block averages and independent replicas."""

from __future__ import annotations

import math

import numpy as np

from ._results import MeanErr  # noqa: F401  (the estimate type of this module, defined with the results)


def block_average(samples, n_blocks: int = 16) -> MeanErr:
    """Mean of a (correlated) time series and the standard error from ``n_blocks`` contiguous blocks.

    The series is cut into ``n_blocks`` equal blocks (a remainder at the start is dropped, keeping the
    latest samples); the error is the standard deviation of the block means over sqrt(n_blocks - 1).
    Blocks must be longer than the correlation time for the error to be honest; :func:`block_scan`
    shows whether it has converged.
    """
    x = np.asarray(samples, dtype=float).ravel()
    if n_blocks < 2:
        raise ValueError(f"n_blocks must be >= 2, got {n_blocks}")
    if x.size < n_blocks:
        raise ValueError(f"need at least n_blocks={n_blocks} samples, got {x.size}")
    m = x.size // n_blocks
    blocks = x[x.size - m * n_blocks:].reshape(n_blocks, m).mean(axis=1)
    return MeanErr(float(blocks.mean()), float(blocks.std(ddof=1) / math.sqrt(n_blocks)), n_blocks)


def block_scan(samples, min_blocks: int = 4):
    """Standard error against block length (lengths 1, 2, 4, ...): it plateaus once blocks are longer
    than the correlation time.  Returns (block_lengths, errors)."""
    x = np.asarray(samples, dtype=float).ravel()
    lengths, errs = [], []
    m = 1
    while x.size // m >= min_blocks:
        nb = x.size // m
        b = x[x.size - nb * m:].reshape(nb, m).mean(axis=1)
        lengths.append(m)
        errs.append(float(b.std(ddof=1) / math.sqrt(nb)))
        m *= 2
    return np.array(lengths), np.array(errs)


def combine(estimates, inflate: bool = False) -> MeanErr:
    """Combine independent estimates (e.g. replicas with different seeds): inverse-variance weighted
    mean; if any error is zero, the plain mean of the replicas with their scatter.  With ``inflate``, the
    error is multiplied by sqrt(chi^2/dof) of the estimates about their mean when that exceeds 1 (the
    estimates disagree by more than their error bars say: the PDG scale factor)."""
    est = list(estimates)
    if not est:
        raise ValueError("no estimates to combine")
    m = np.array([e.mean for e in est])
    s = np.array([e.err for e in est])
    if np.all(s > 0):
        w = 1.0 / s**2
        mean = float(np.sum(w * m) / np.sum(w))
        err = float(1.0 / math.sqrt(np.sum(w)))
        if inflate and m.size > 1:
            chi2 = float(np.sum(w * (m - mean) ** 2)) / (m.size - 1)
            err *= max(1.0, math.sqrt(chi2))
        return MeanErr(mean, err, sum(e.n for e in est))
    err = float(m.std(ddof=1) / math.sqrt(m.size)) if m.size > 1 else 0.0
    return MeanErr(float(m.mean()), err, m.size)
