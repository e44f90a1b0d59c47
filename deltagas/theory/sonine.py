"""First-Sonine theory of the zeroth-order (homogeneous) distribution: cooling rate and a2.

Reduced units of the seed: velocities in v0 = (2T/m)^(1/2), Delta* = Delta/v0, frequencies in
n sigma^(d-1) v0 (2.34).  Every function is vectorised over ``delta_star`` and ``a2`` (NumPy broadcasting)
and accepts complex ``delta_star`` so that derivatives can be taken by complex-step differentiation.

Equation map
------------
=============================  ====================================================
(ap1.12)                       :func:`S2`
(ap1.13), (2.34)               :func:`zeta0_bar`
(ap1.15)-(ap1.18)              :func:`A0`, :func:`A1`, :func:`B0`, :func:`B1`
(ap1.14)                       :func:`a2_ode_coefficients`, :func:`a2_rhs`
(4.5)                          :func:`a2_quasi_steady`
=============================  ====================================================
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_alpha, check_delta_star, check_dim

SQRT_PI_2 = math.sqrt(math.pi / 2.0)
SQRT_2PI = math.sqrt(2.0 * math.pi)


def _pref(dim: int) -> float:
    """pi^((d-1)/2) / Gamma(d/2), the angular factor common to all collision integrals."""
    return math.pi ** ((dim - 1) / 2) / math.gamma(dim / 2)


def S2(c2, dim: int):
    """Second Sonine polynomial S^(2)(c^2) = d(d+2)/8 - (d+2)/2 c^2 + c^4/2, (ap1.12)."""
    return dim * (dim + 2) / 8.0 - (dim + 2) / 2.0 * c2 + 0.5 * c2 * c2


def maxwellian_moment(k: int, dim: int) -> float:
    """<c^(2k)> over the reduced Maxwellian pi^(-d/2) exp(-c^2): Gamma(d/2 + k)/Gamma(d/2)."""
    return math.gamma(dim / 2 + k) / math.gamma(dim / 2)


# ------------------------------------------------------------------------------------------ cooling
def zeta0_bar_factor(dim: int) -> float:
    """Prefactor 2^(3/2) pi^((d-1)/2) / (Gamma(d/2) d) of (ap1.13) in reduced units (2.34)."""
    return 2.0**1.5 * _pref(dim) / dim


def _zeta0_bar(alpha, x, a2, dim):
    # (ap1.13) divided by n sigma^(d-1) v0, i.e. (2.34)
    return zeta0_bar_factor(dim) * (
        0.5 * (1.0 - alpha**2) * (1.0 + 3.0 * a2 / 16.0)
        - alpha * SQRT_PI_2 * x
        - (1.0 - a2 / 16.0) * x * x
    )


def _zeta0_bar_dlnx(alpha, x, a2, dim):
    """Delta* (d zeta0_bar / d Delta*) at fixed a2 (partial derivative of (ap1.13))."""
    return zeta0_bar_factor(dim) * (-alpha * SQRT_PI_2 * x - 2.0 * (1.0 - a2 / 16.0) * x * x)


def _zeta0_bar_da2(alpha, x, dim):
    """d zeta0_bar / d a2 of (ap1.13)."""
    return zeta0_bar_factor(dim) * (3.0 * (1.0 - alpha**2) / 32.0 + x * x / 16.0)


def zeta0_bar(alpha, delta_star, a2=0.0, dim: int = 2):
    """Reduced zeroth-order cooling rate zeta0_bar = zeta^(0) / (n sigma^(d-1) v0), (ap1.13) with (2.34).

    Positive: the gas cools; negative: the Delta-injection heats it.  Linear in a2 (first Sonine).

    Parameters
    ----------
    alpha : float
        Restitution coefficient, 0 < alpha <= 1.
    delta_star : float or array
        Delta* = Delta / v0(T) >= 0.
    a2 : float or array, default 0
        Second Sonine (kurtosis) coefficient of f^(0), (ap1.11).
    dim : int
        Dimension d.
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    x = check_delta_star(delta_star)
    return _zeta0_bar(alpha, x, np.asarray(a2, dtype=float) if np.ndim(a2) else float(a2), dim)


# --------------------------------------------------------------------------------- the a2 equation
def A0(alpha, x, dim):
    """A0(alpha, Delta*) = (d+2) [(1-alpha^2)/2 - (pi/2)^(1/2) alpha Delta* - Delta*^2], (ap1.15)."""
    return (dim + 2) * (0.5 * (1.0 - alpha**2) - SQRT_PI_2 * alpha * x - x * x)


def A1(alpha, x, dim):
    """A1(alpha, Delta*) = (d+2)/16 [3(1-alpha^2)/2 + Delta*^2], (ap1.16)."""
    return (dim + 2) / 16.0 * (1.5 * (1.0 - alpha**2) + x * x)


def B0(alpha, x, dim):
    """B0(alpha, Delta*), (ap1.17)."""
    x2 = x * x
    return (
        SQRT_2PI * (1.0 + 2.0 * dim + 3.0 * alpha**2 + 4.0 * x2) * alpha * x
        - 3.0
        + 4.0 * x2 * x2
        + alpha**2
        + 2.0 * alpha**4
        - 2.0 * dim * (1.0 - alpha**2 - 2.0 * x2)
        + 2.0 * x2 * (1.0 + 6.0 * alpha**2)
    )


def B1(alpha, x, dim):
    """B1(alpha, Delta*), (ap1.18)."""
    x2 = x * x
    return SQRT_PI_2 * (2.0 - 2.0 * dim * (1.0 - alpha) + 7.0 * alpha + 3.0 * alpha**3) * x - (
        85.0
        + 4.0 * x2 * x2
        - 18.0 * (3.0 + 2.0 * alpha**2) * x2
        - (32.0 + 87.0 * alpha + 30.0 * alpha**3) * alpha
        - 2.0 * dim * (6.0 * x2 - (1.0 + alpha) * (31.0 - 15.0 * alpha))
    ) / 16.0


def a2_ode_coefficients(alpha, x, dim):
    """Coefficients (eps, p, q) of (ap1.14) written as ``eps * Delta* da2/dDelta* = p + q a2``.

    Multiplying (ap1.14) by A0 Delta*:  eps = A0,  p = 4 A0 + B0,  q = 4 A0 + 4 A1 + B1.
    """
    a0 = A0(alpha, x, dim)
    return a0, 4.0 * a0 + B0(alpha, x, dim), 4.0 * (a0 + A1(alpha, x, dim)) + B1(alpha, x, dim)


def a2_rhs(alpha, delta_star, a2, dim: int = 2):
    """Right-hand side of (ap1.14), d a2 / d Delta*, at a point (Delta*, a2).

    Singular where A0 = 0 (near, but not at, the steady state).
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    x = check_delta_star(delta_star)
    eps, p, q = a2_ode_coefficients(alpha, x, dim)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (p + q * np.asarray(a2, dtype=float)) / (eps * x)  # (ap1.14)


def _a2_quasi_steady(alpha, x, dim):
    a0 = A0(alpha, x, dim)
    return -(B0(alpha, x, dim) + 4.0 * a0) / (B1(alpha, x, dim) + 4.0 * (a0 + A1(alpha, x, dim)))


def a2_quasi_steady(alpha, delta_star, dim: int = 2):
    """Near-steady approximation (4.5): a2 = -(B0 + 4 A0) / (B1 + 4 (A0 + A1)).

    It is (ap1.14) with the derivative term dropped; at Delta* = 0 it is the exact regular value of the
    normal solution (the van Noije-Ernst homogeneous-cooling value, see :func:`a2_hcs`).
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    return _a2_quasi_steady(alpha, check_delta_star(delta_star), dim)


def a2_hcs(alpha, dim: int = 2) -> float:
    """First-Sonine a2 of the homogeneous cooling state of inelastic hard disks/spheres
    (van Noije and Ernst 1998): 16 (1-alpha)(1-2alpha^2) / [9 + 24 d - alpha (41 - 8 d) + 30 alpha^2 (1-alpha)].

    This literature formula is written independently of the seed; tests check that (ap1.14) at
    Delta* = 0 reproduces it.
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    return (
        16.0 * (1.0 - alpha) * (1.0 - 2.0 * alpha**2)
        / (9.0 + 24.0 * dim - alpha * (41.0 - 8.0 * dim) + 30.0 * alpha**2 * (1.0 - alpha))
    )


def complex_step(f, x, h: float = 1e-30):
    """Exact-to-round-off derivative of an analytic closed form: Im f(x + i h) / h."""
    return np.imag(f(np.asarray(x, dtype=complex) + 1j * h)) / h
