"""Observables of the DSMC runs and the kinetic-theory reference values they are compared with.

Units.  ``n`` is the number density, ``sigma`` the diameter, ``m`` the mass, ``v0 = (2T/m)^(1/2)`` (ap1.6),
``Delta* = Delta / v0`` (ap1.9); reduced rates are divided by ``n sigma^(d-1) v0`` (2.34).  Time is
measured in mean free times ``tau = 1 / nu_E(T)`` where ``nu_E`` is the Boltzmann collision frequency of
elastic hard disks/spheres at the same temperature (a Maxwellian):

    nu_E = n sigma^(d-1) beta_d <g>_M = c_d n sigma^(d-1) v0,   c_d = 2^(1/2) pi^((d-1)/2) / Gamma(d/2),

i.e. 2 pi^(1/2) n sigma (T/m)^(1/2) for disks (c_2 = (2 pi)^(1/2)) and 4 pi^(1/2) n sigma^2 (T/m)^(1/2)
for spheres (c_3 = 2 (2 pi)^(1/2)).  ``beta_d = pi^((d-1)/2) / Gamma((d+1)/2)`` is the hemisphere integral of
|g_hat . s| (2 for disks, pi for spheres: sigma_T = beta_d sigma^(d-1) is the total cross section) and
``<g>_M = 2^(1/2) Gamma((d+1)/2) / Gamma(d/2) v0`` the mean relative speed of a Maxwellian.  The mean free
path is ``l = <|V|>_M / nu_E``: 1 / (2^(3/2) n sigma) for disks, 1 / (2^(1/2) pi n sigma^2) for spheres.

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

import math

import numpy as np

from .._validation import check_dim


# ---------------------------------------------------------------------------- geometry, rates
def beta(dim: int, p: int = 0) -> float:
    """B_{d,p} = int ds Theta(g_hat . s) (g_hat . s)^(p+1) = pi^((d-1)/2) Gamma((p+2)/2) / Gamma((p+d+1)/2).

    ``beta(d, 0)`` is beta_d (2 in d = 2, pi in d = 3), the total cross section per sigma^(d-1).
    """
    dim = check_dim(dim)
    return math.pi ** ((dim - 1) / 2) * math.gamma((p + 2) / 2) / math.gamma((p + dim + 1) / 2)


def frequency_constant(dim: int) -> float:
    """c_d = nu_E / (n sigma^(d-1) v0) = 2^(1/2) pi^((d-1)/2) / Gamma(d/2): (2 pi)^(1/2) (d = 2), 2 (2 pi)^(1/2) (d = 3)."""
    dim = check_dim(dim)
    return math.sqrt(2.0) * math.pi ** ((dim - 1) / 2) / math.gamma(dim / 2)


def v0(temperature, mass=1.0):
    """Thermal speed v0 = (2T/m)^(1/2), (ap1.6)."""
    return np.sqrt(2.0 * np.asarray(temperature, dtype=float) / mass)


def nu_elastic(temperature, density=1.0, sigma=1.0, mass=1.0, dim: int = 2):
    """Boltzmann collision frequency per particle of elastic hard disks/spheres at temperature T:
    nu_E = c_d n sigma^(d-1) v0(T)."""
    return frequency_constant(dim) * density * sigma ** (dim - 1) * v0(temperature, mass)


def mean_free_time(temperature, density=1.0, sigma=1.0, mass=1.0, dim: int = 2):
    """tau = 1 / nu_E(T)."""
    return 1.0 / nu_elastic(temperature, density, sigma, mass, dim)


def mean_free_path(density=1.0, sigma=1.0, dim: int = 2) -> float:
    """l = <|V|>_M / nu_E = Gamma((d+1)/2)/Gamma(d/2) / (c_d n sigma^(d-1)) (temperature independent)."""
    dim = check_dim(dim)
    return math.gamma((dim + 1) / 2) / math.gamma(dim / 2) / (frequency_constant(dim) * density * sigma ** (dim - 1))


def g_moment_maxwell(q: float, dim: int) -> float:
    """<g^q>_M / v0^q for a Maxwellian pair: 2^(q/2) Gamma((d+q)/2) / Gamma(d/2) (g components have variance v0^2)."""
    dim = check_dim(dim)
    return 2.0 ** (q / 2) * math.gamma((dim + q) / 2) / math.gamma(dim / 2)


def g_moment_sonine(q: float, a2) -> np.ndarray:
    """First-Sonine ratio <g^q> / <g^q>_M = 1 + q (q - 2) a2 / 16 (the factors of (ap1.13))."""
    return 1.0 + q * (q - 2.0) * np.asarray(a2, dtype=float) / 16.0


# ------------------------------------------------------------------------ velocity moments
def sonine_norm(p: int, dim: int) -> float:
    """<S_p(c^2)^2>_M = Gamma(p + d/2) / (p! Gamma(d/2)) for S_p the Laguerre polynomial L_p^(d/2 - 1)."""
    return math.gamma(p + dim / 2) / (math.factorial(p) * math.gamma(dim / 2))


def sonine_polynomial(p: int, x, dim: int):
    """S_p(x) = L_p^(d/2 - 1)(x), x = c^2; S_2 is (ap1.12)."""
    a = dim / 2 - 1
    x = np.asarray(x, dtype=float)
    if p == 0:
        return np.ones_like(x)
    if p == 1:
        return a + 1 - x
    if p == 2:
        return x * x / 2 - (a + 2) * x + (a + 2) * (a + 1) / 2
    if p == 3:
        return -x**3 / 6 + (a + 3) * x * x / 2 - (a + 2) * (a + 3) * x / 2 + (a + 1) * (a + 2) * (a + 3) / 6
    raise ValueError(f"sonine polynomial order p must be 0..3, got {p}")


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
