"""Reference units of the reduced theory: the elastic Boltzmann coefficients eta0, kappa0 (2.32)-(2.33).

Every theory (dilute or dense, any Sonine order) reports eta_bar = eta/eta0, kappa_bar = kappa/kappa0 and
mu_bar = n mu/(T kappa0) (2.31) in these same dilute units at the local temperature, so that its numbers
can be read beside the seed's.  Each reference formula is written here once.

=================  =====================================================================
(2.32)             :func:`eta0` = c_eta0(d) (m T)^(1/2) sigma^(-(d-1))
(2.33)             :func:`kappa0` = c_kappa0(d) (T/m)^(1/2) sigma^(-(d-1))
(2.32), (ap1.6)    :func:`viscosity_unit` = eta0 sigma^(d-1) / (m v0)
(2.33), (ap1.6)    :func:`conductivity_unit` = kappa0 sigma^(d-1) / v0
=================  =====================================================================
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_dim, check_positive
from .sonine import _pref


def _eta0_constant(dim: int) -> float:
    # (2.32): eta0 = (2+d)/8 Gamma(d/2) pi^(-(d-1)/2) (m T)^(1/2) sigma^(-(d-1))
    return (2 + dim) / 8.0 / _pref(dim)


def _kappa0_constant(dim: int) -> float:
    # (2.33): kappa0 = d (d+2)^2 / (16 (d-1)) Gamma(d/2) pi^(-(d-1)/2) (T/m)^(1/2) sigma^(-(d-1))
    return dim * (dim + 2) ** 2 / (16.0 * (dim - 1)) / _pref(dim)


def _reference_args(temperature, mass, sigma, dim):
    dim = check_dim(dim)
    mass = check_positive(mass, "mass")
    sigma = check_positive(sigma, "sigma")
    t = np.asarray(temperature, dtype=float)
    if np.any(t <= 0) or not np.all(np.isfinite(t)):
        raise ValueError("temperature must be finite and > 0")
    return t, mass, sigma, dim


def eta0(temperature, mass=1.0, sigma=1.0, dim: int = 2):
    """Elastic Boltzmann shear viscosity (first Sonine), (2.32):
    eta0 = (2+d)/8 Gamma(d/2) pi^(-(d-1)/2) (m T)^(1/2) sigma^(-(d-1)).  Vectorised over ``temperature``."""
    t, mass, sigma, dim = _reference_args(temperature, mass, sigma, dim)
    return _eta0_constant(dim) * np.sqrt(mass * t) * sigma ** (-(dim - 1))  # (2.32)


def kappa0(temperature, mass=1.0, sigma=1.0, dim: int = 2):
    """Elastic Boltzmann thermal conductivity (first Sonine, k_B = 1), (2.33):
    kappa0 = d (d+2)^2 / (16 (d-1)) Gamma(d/2) pi^(-(d-1)/2) (T/m)^(1/2) sigma^(-(d-1))."""
    t, mass, sigma, dim = _reference_args(temperature, mass, sigma, dim)
    return _kappa0_constant(dim) * np.sqrt(t / mass) * sigma ** (-(dim - 1))  # (2.33)


def viscosity_unit(dim: int) -> float:
    """c_eta = eta0 sigma^(d-1) / (m v0), from (2.32) with v0 = (2T/m)^(1/2) (ap1.6).

    eta / (m n v0 l) = c_eta eta_bar with l = 1/(n sigma^(d-1)) (kinematic viscosity in l v0);
    d = 2: 1/(2 sqrt(2 pi)) = 0.19947, d = 3: 5/(16 sqrt(2 pi)) = 0.12467 (the hard-disk/sphere values).
    """
    return _eta0_constant(check_dim(dim)) / math.sqrt(2.0)


def conductivity_unit(dim: int) -> float:
    """c_kappa = kappa0 sigma^(d-1) / v0, from (2.33) with (ap1.6).

    d = 2: 2/sqrt(2 pi) = 0.79788, d = 3: 75/(64 sqrt(2 pi)) = 0.46750.
    """
    return _kappa0_constant(check_dim(dim)) / math.sqrt(2.0)
