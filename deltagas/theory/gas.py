"""Facts of the dilute and dense gas that the simulations and the comparisons need.

Everything here is kinetic theory of hard disks (d = 2) and spheres (d = 3), written once and used by the
DSMC, the MD and the hydrodynamics: collision frequencies and the mean free path of the Boltzmann gas, the
pair correlation at contact chi(phi) and the compressibility factor of the standard equations of state,
and the Enskog relations between them.

Units.  ``n`` is the number density, ``sigma`` the diameter, ``m`` the mass, ``v0 = (2T/m)^(1/2)`` (ap1.6),
``Delta* = Delta / v0`` (ap1.9); reduced rates are divided by ``n sigma^(d-1) v0`` (2.34).  Simulation time
is measured in mean free times ``tau = 1 / nu_E(T)``, ``nu_E`` the Boltzmann collision frequency of elastic
hard disks/spheres at the same temperature (a Maxwellian):

    nu_E = n sigma^(d-1) beta_d <g>_M = c_d n sigma^(d-1) v0,   c_d = 2^(1/2) pi^((d-1)/2) / Gamma(d/2),

i.e. 2 pi^(1/2) n sigma (T/m)^(1/2) for disks (c_2 = (2 pi)^(1/2)) and 4 pi^(1/2) n sigma^2 (T/m)^(1/2)
for spheres (c_3 = 2 (2 pi)^(1/2)).  ``beta_d = pi^((d-1)/2) / Gamma((d+1)/2)`` is the hemisphere integral of
|g_hat . s| (2 for disks, pi for spheres: sigma_T = beta_d sigma^(d-1) is the total cross section) and
``<g>_M = 2^(1/2) Gamma((d+1)/2) / Gamma(d/2) v0`` the mean relative speed of a Maxwellian.  The mean free
path is ``l = <|V|>_M / nu_E``: 1 / (2^(3/2) n sigma) for disks, 1 / (2^(1/2) pi n sigma^2) for spheres.

Enskog relations, for uncorrelated colliding pairs with pair correlation at contact chi:

    nu = chi nu_B,   nu_B = nu_E G,
    P / (n T) = 1 + 2^(d-1) phi chi [(1 + alpha)/2 + (2/pi)^(1/2) Delta* G],

with G = <g>/<g>_M the mean relative speed over its Maxwellian value (G = 1 - a2/16 for f_M (1 + a2 S2));
alpha = 1, Delta* = 0 gives the elastic virial theorem Z = 1 + 2^(d-1) phi chi.  The Delta term carries
momentum across contact as the restitution part does (the kick m Delta sigma_hat of (2.7)-(2.8)).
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
    """l = <|V|>_M / nu_E = Gamma((d+1)/2)/Gamma(d/2) / (c_d n sigma^(d-1)) (temperature independent).

    In units of 1/(n sigma^(d-1)) (``density = sigma = 1``): 1/(2^(1/2) beta_d), 0.3536 (d = 2), 0.2251 (d = 3).
    """
    dim = check_dim(dim)
    return math.gamma((dim + 1) / 2) / math.gamma(dim / 2) / (frequency_constant(dim) * density * sigma ** (dim - 1))


def g_moment_maxwell(q: float, dim: int) -> float:
    """<g^q>_M / v0^q for a Maxwellian pair: 2^(q/2) Gamma((d+q)/2) / Gamma(d/2) (g components have variance v0^2)."""
    dim = check_dim(dim)
    return 2.0 ** (q / 2) * math.gamma((dim + q) / 2) / math.gamma(dim / 2)


def g_moment_sonine(q: float, a2) -> np.ndarray:
    """First-Sonine ratio <g^q> / <g^q>_M = 1 + q (q - 2) a2 / 16 (the factors of (ap1.13))."""
    return 1.0 + q * (q - 2.0) * np.asarray(a2, dtype=float) / 16.0


def boltzmann_collision_frequency(density, temperature, mass=1.0, sigma=1.0, dim=2, a2=0.0, g_ratio=None):
    """Collision frequency per particle of the Boltzmann gas, nu_B = nu_E G with G = 1 - a2/16 (first
    Sonine, :func:`g_moment_sonine` at q = 1) or a measured ``g_ratio`` = <g>/<g>_M."""
    return nu_elastic(temperature, density, sigma, mass, dim) * _g_ratio(a2, g_ratio)


# ---------------------------------------------------------------------- Sonine polynomials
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


# ------------------------------------------------------------------------ equations of state
def chi_henderson(phi):
    """Pair correlation at contact of hard disks, Henderson: (1 - 7 phi/16) / (1 - phi)^2."""
    phi = np.asarray(phi, dtype=float)
    return (1 - 7 * phi / 16) / (1 - phi) ** 2


def z_henderson(phi):
    """Compressibility factor of hard disks, Henderson: (1 + phi^2/8) / (1 - phi)^2."""
    phi = np.asarray(phi, dtype=float)
    return (1 + phi**2 / 8) / (1 - phi) ** 2


def chi_carnahan_starling(phi):
    """Pair correlation at contact of hard spheres, Carnahan-Starling: (1 - phi/2) / (1 - phi)^3."""
    phi = np.asarray(phi, dtype=float)
    return (1 - phi / 2) / (1 - phi) ** 3


def z_carnahan_starling(phi):
    """Compressibility factor of hard spheres, Carnahan-Starling: (1 + phi + phi^2 - phi^3) / (1 - phi)^3."""
    phi = np.asarray(phi, dtype=float)
    return (1 + phi + phi**2 - phi**3) / (1 - phi) ** 3


def chi_log_slope_henderson(phi):
    """phi d ln chi / d phi of the Henderson contact value: phi [2/(1 - phi) - (7/16)/(1 - 7 phi/16)]."""
    phi = np.asarray(phi, dtype=float)
    return phi * (2.0 / (1.0 - phi) - (7.0 / 16.0) / (1.0 - 7.0 * phi / 16.0))


def chi_log_slope_carnahan_starling(phi):
    """phi d ln chi / d phi of the Carnahan-Starling contact value: phi [3/(1 - phi) - (1/2)/(1 - phi/2)]."""
    phi = np.asarray(phi, dtype=float)
    return phi * (3.0 / (1.0 - phi) - 0.5 / (1.0 - 0.5 * phi))


def chi_log_slope_eos(phi, dim):
    """phi d ln chi / d phi of :func:`chi_eos` (Henderson for d = 2, Carnahan-Starling for d = 3)."""
    return chi_log_slope_henderson(phi) if check_dim(dim) == 2 else chi_log_slope_carnahan_starling(phi)


def particle_volume(dim: int, sigma: float = 1.0) -> float:
    """Volume (area) of one sphere (disk) of diameter sigma: pi^(d/2) (sigma/2)^d / Gamma(d/2 + 1)."""
    return math.pi ** (dim / 2) / math.gamma(dim / 2 + 1) * (sigma / 2) ** dim


def packing_fraction(density, sigma=1.0, dim: int = 2):
    """phi = n times :func:`particle_volume` (the fraction of space the particles fill)."""
    return np.asarray(density, dtype=float) * particle_volume(check_dim(dim), sigma)


def chi_eos(phi, dim):
    """chi(phi) of the standard equation of state: Henderson (d = 2), Carnahan-Starling (d = 3)."""
    return chi_henderson(phi) if check_dim(dim) == 2 else chi_carnahan_starling(phi)


def z_eos(phi, dim):
    """P / (n T) of the standard equation of state: Henderson (d = 2), Carnahan-Starling (d = 3)."""
    return z_henderson(phi) if check_dim(dim) == 2 else z_carnahan_starling(phi)


# ------------------------------------------------------------------------ Enskog relations
def _g_ratio(a2, g_ratio):
    return (1 - np.asarray(a2) / 16) if g_ratio is None else np.asarray(g_ratio)


def pressure_factor(alpha=1.0, delta_star=0.0, a2=0.0, g_ratio=None):
    """[(1 + alpha)/2 + (2/pi)^(1/2) Delta* G]: the collisional pressure relative to the elastic one at the
    same chi, n, T (G as in :func:`boltzmann_collision_frequency`)."""
    return 0.5 * (1 + alpha) + math.sqrt(2 / math.pi) * np.asarray(delta_star) * _g_ratio(a2, g_ratio)


def enskog_z(phi, dim, chi=None, alpha=1.0, delta_star=0.0, a2=0.0):
    """P / (n T) = 1 + 2^(d-1) phi chi pressure_factor (chi defaults to the equation of state's)."""
    d = check_dim(dim)
    chi = chi_eos(phi, d) if chi is None else chi
    return 1 + 2 ** (d - 1) * np.asarray(phi) * chi * pressure_factor(alpha, delta_star, a2)


def chi_from_collision_frequency(nu, density, temperature, mass=1.0, sigma=1.0, dim=2, a2=0.0, g_ratio=None):
    """chi = nu / nu_B (Enskog)."""
    return np.asarray(nu) / boltzmann_collision_frequency(density, temperature, mass, sigma, dim, a2, g_ratio)


def chi_from_pressure(z, phi, dim, alpha=1.0, delta_star=0.0, a2=0.0, g_ratio=None):
    """chi from the compressibility factor z = P/(n T): (z - 1) / (2^(d-1) phi pressure_factor)."""
    d = check_dim(dim)
    return (np.asarray(z) - 1) / (2 ** (d - 1) * phi * pressure_factor(alpha, delta_star, a2, g_ratio))


def enskog_viscosity_ratio(phi, dim, chi=None):
    """eta_Enskog / eta_0 of elastic hard disks/spheres (first Sonine):
    (1/chi) [1 + 2^d phi chi / (d+2)]^2 + 2^(2d+2) d phi^2 chi / (pi (d+2)^2).
    (d = 2: 1/chi + 2 phi + (1 + 8/pi) phi^2 chi, Gass 1971.)"""
    d = check_dim(dim)
    chi = chi_eos(phi, d) if chi is None else chi
    phi = np.asarray(phi, dtype=float)
    return (1 + 2**d * phi * chi / (d + 2)) ** 2 / chi + 2 ** (2 * d + 2) * d * phi**2 * chi / (math.pi * (d + 2) ** 2)


def enskog_self_diffusion(density, temperature, mass=1.0, sigma=1.0, dim=2, chi=1.0):
    """Self-diffusion coefficient of elastic hard disks/spheres, first Chapman-Enskog approximation:
    D = d Gamma(d/2) (T/m)^(1/2) / (4 pi^((d-1)/2) n sigma^(d-1) chi)."""
    d = check_dim(dim)
    return (d * math.gamma(d / 2) * math.sqrt(temperature / mass)
            / (4 * math.pi ** ((d - 1) / 2) * density * sigma ** (d - 1) * chi))
