"""Observables of the DSMC runs (velocity moments, energy balance, log-derivatives).

The kinetic-theory reference values they are compared with (collision frequencies, mean free path and
time, Maxwellian relative-speed moments, Sonine polynomials) live in :mod:`deltagas.theory.gas` and are
re-exported here for the DSMC code.

Collision moments.  Each collision is recorded with its normal relative speed ``|g . s|``; the rates (per
particle and unit time) of sum 1, sum |g.s| and sum (g.s)^2 are

    Gamma_p = n sigma^(d-1) B_{d,p} <g^(p+1)>,   B_{d,p} = int ds Theta(g_hat . s) (g_hat . s)^(p+1)
            = pi^((d-1)/2) Gamma((p+2)/2) / Gamma((p+d+1)/2),

so the simulation measures <g>, <g^2> and <g^3> of the actual distribution.  These are the three
terms of the energy-change functional (2.13) and of the cooling rate (ap1.13), whose first-Sonine forms
use <g^q> = <g^q>_M [1 + q (q - 2) a2 / 16]: 1 - a2/16 (the Delta*^2 term), 1 (the Delta* term, exact)
and 1 + 3 a2/16 (the (1 - alpha^2) term).
"""

from __future__ import annotations


import numpy as np

from ..theory.gas import (  # noqa: F401  (re-exported: the DSMC's time and length units)
    beta,
    frequency_constant,
    g_moment_maxwell,
    g_moment_sonine,
    mean_free_path,
    mean_free_time,
    nu_elastic,
    sonine_norm,
    sonine_polynomial,
    v0,
)


# ------------------------------------------------------------------------ velocity moments
def sonine_coefficients(mean_v2, mean_v4, mean_v6, dim: int):
    """a2 and a3 of f = f_M [1 + a2 S_2(c^2) + a3 S_3(c^2)] from the peculiar-velocity moments
    <V^2>, <V^4>, <V^6> (any units): a_p = <S_p(c^2)> / <S_p^2>_M with c^2 = V^2 / v0^2, v0^2 = 2 <V^2> / d.

    a2 = d <V^4> / ((d + 2) <V^2>^2) - 1 (the kurtosis of (ap1.11)).  Returns (a2, a3), broadcast.
    """
    m2 = np.asarray(mean_v2, dtype=float)
    w2 = 2.0 * m2 / dim  # v0^2
    c4 = np.asarray(mean_v4, dtype=float) / w2**2
    c6 = np.asarray(mean_v6, dtype=float) / w2**3
    c2 = dim / 2.0
    a = dim / 2 - 1
    s2 = c4 / 2 - (a + 2) * c2 + (a + 2) * (a + 1) / 2
    s3 = -c6 / 6 + (a + 3) * c4 / 2 - (a + 2) * (a + 3) * c2 / 2 + (a + 1) * (a + 2) * (a + 3) / 6
    return s2 / sonine_norm(2, dim), s3 / sonine_norm(3, dim)


# --------------------------------------------------------------------------- energy balance
def energy_change_sum(n_coll, sum_gn, sum_gn2, alpha, delta, mass=1.0):
    """Total kinetic-energy change of a set of collisions from their sums, (2.9):
    sum_c m [Delta^2 - alpha Delta (g.s) - (1 - alpha^2)/4 (g.s)^2] with g.s = -|g.s| < 0."""
    return mass * (np.asarray(n_coll) * delta**2 + alpha * delta * np.asarray(sum_gn)
                   - 0.25 * (1.0 - alpha**2) * np.asarray(sum_gn2))


def central_log_derivative(t, y):
    """-(d ln y / dt) by centred differences on a (possibly non-uniform) grid (one-sided at the ends)."""
    t = np.asarray(t, dtype=float)
    ly = np.log(np.asarray(y, dtype=float))
    if t.ndim == 1:
        return -np.gradient(ly, t, axis=-1)
    return np.array([-np.gradient(row, tr) for row, tr in zip(ly, t)])
