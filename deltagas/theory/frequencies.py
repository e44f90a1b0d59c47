"""Collision frequencies of the first-Sonine Chapman-Enskog solution, printed and verified side by side.

All rates are reduced by n sigma^(d-1) v0 (2.34).  Two closed forms of the seed disagree with an
independent evaluation of their defining collision integrals (see ``deltagas.verify`` and
``docs/seed-readings.md``):

* ``nu_kappa_bar`` (ap2.6): the term linear in Delta* carries (pi/2)^(1/2) in print; the integral (ap2.4)
  gives (2 pi)^(1/2), twice as large.
* ``chi`` (ap3.7): the term ``-4 Delta*^2 (32 + 15 a2)`` must read ``-4 Delta*^4 (32 + 15 a2)``; as printed the
  Delta*^4 term is missing and the Delta*^2 coefficient is off by 128 sqrt(2) / 2^11.

``formulas="seed"`` evaluates exactly what is printed; ``formulas="verified"`` (default) the corrected
forms.  Every other closed form of the seed agrees with its integral and has one implementation.

Equation map
------------
=====================  =========================================
(2.28) r.h.s., (4.2)   :func:`eta_source`
(2.29)-(2.30) r.h.s.   :func:`kappa_source`
(2.32), (2.33)         :func:`~deltagas.theory.units.eta0`, :func:`~deltagas.theory.units.kappa0`
(ap2.5), (2.34)        :func:`nu_eta_bar`
(ap2.6), (2.34)        :func:`nu_kappa_bar` (= nu_mu_bar)
(ap3.6)                :func:`zeta1_bar`
(ap3.7)                :func:`chi`
=====================  =========================================
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_alpha, check_delta_star, check_dim, check_formulas
from .sonine import SQRT_2PI, SQRT_PI_2, _pref

# ------------------------------------------------------------------------------------ constants
def eta_source(dim: int) -> float:
    """Right-hand side of (2.28): 2^(5/2) pi^((d-1)/2) / ((d+2) Gamma(d/2)).

    It equals the elastic nu_eta_bar, so that eta_bar = 1 for alpha = 1, Delta* = 0.
    """
    return 2.0**2.5 * _pref(dim) / (dim + 2)


def kappa_source(dim: int) -> float:
    """Prefactor of the right-hand sides of (2.29) and (2.30): 2^(5/2) (d-1) pi^((d-1)/2) / (d (d+2) Gamma(d/2))."""
    return eta_source(dim) * (dim - 1) / dim


# ----------------------------------------------------------------------------------- frequencies
def _nu_eta_bar(alpha, x, a2, dim):
    # (ap2.5) with (2.34)
    return (
        math.sqrt(2.0) * _pref(dim) / (dim * (dim + 2))
        * (
            (1.0 + alpha) * (2 * dim + 3 - 3.0 * alpha) * (1.0 - a2 / 32.0)
            + SQRT_2PI * (dim - 2.0 * alpha) * x
            - 2.0 * (1.0 + 3.0 * a2 / 32.0) * x * x
        )
    )


def _nu_kappa_bar(alpha, x, a2, dim, formulas):
    # (ap2.6) with (2.34); the Delta*-linear term: (pi/2)^(1/2) printed, (2 pi)^(1/2) verified
    c = SQRT_PI_2 if formulas == "seed" else SQRT_2PI
    return (
        _pref(dim) / (math.sqrt(2.0) * dim * (dim + 2))
        * (
            (1.0 + alpha) * (512.0 + 352.0 * dim - 96.0 * alpha * (dim + 8)) / 64.0
            + (1.0 + alpha) * (5.0 * dim + 4.0 - 3.0 * (4 - dim) * alpha) / 64.0 * a2
            - c * (2.0 * (1 - dim) + (dim + 8) * alpha) * x
            - (32.0 * (dim + 8) - 3.0 * (4 - dim) * a2) / 32.0 * x * x
        )
    )


def _zeta1_bar(alpha, x, a2, dim):
    # (ap3.6)
    return (
        _pref(dim) / (2.0**8.5 * dim**2)
        * (96.0 + 9.0 * a2 - 3.0 * alpha**2 * (32.0 + 3.0 * a2) + x * x * (64.0 + 30.0 * a2))
    )


def _chi(alpha, x, a2, dim, formulas):
    # (ap3.7); the term -4 Delta*^k (32 + 15 a2): k = 2 printed, k = 4 verified
    x2 = x * x
    xk = x2 if formulas == "seed" else x2 * x2
    a = alpha
    brace = (
        30.0 * a**4 * (32.0 - a2)
        - 5.0 * (544.0 + 7.0 * a2)
        - 4.0 * xk * (32.0 + 15.0 * a2)
        - 64.0 * (dim - 1) * a * (16.0 + a2)
        - 2.0 * dim * (992.0 + 17.0 * a2)
        + 3.0 * a**2 * (928.0 + 43.0 * a2 + 12.0 * x2 * (32.0 + 3.0 * a2) + 10.0 * dim * (32.0 - a2))
        + 6.0 * x2 * (288.0 - 45.0 * a2 + 64.0 * dim + 6.0 * dim * a2)
    )
    return (
        _pref(dim) / 2.0**11
        * (
            math.sqrt(2.0) * brace
            + 512.0 * math.sqrt(math.pi) * x * (2.0 + 7.0 * a + 3.0 * a**3 - 2.0 * dim * (1.0 - a))
        )
    )


def _args(alpha, delta_star, a2, dim):
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    x = check_delta_star(delta_star)
    a2 = np.asarray(a2, dtype=float) if np.ndim(a2) else float(a2)
    return alpha, x, a2, dim


def nu_eta_bar(alpha, delta_star, a2=0.0, dim: int = 2):
    """Reduced shear-viscosity collision frequency nu_eta / (n sigma^(d-1) v0), (ap2.5), (2.34).

    Linear in a2 (first Sonine); at Delta* = 0 the Brey-Cubero homogeneous-cooling value.
    """
    return _nu_eta_bar(*_args(alpha, delta_star, a2, dim))


def nu_kappa_bar(alpha, delta_star, a2=0.0, dim: int = 2, formulas: str | None = None):
    """Reduced heat-flux collision frequency nu_kappa = nu_mu, (ap2.6), (2.34).

    ``formulas="seed"`` uses the printed Delta*-linear coefficient (pi/2)^(1/2); ``"verified"`` (default)
    the value (2 pi)^(1/2) of the integral (ap2.4).
    """
    alpha, x, a2, dim = _args(alpha, delta_star, a2, dim)
    return _nu_kappa_bar(alpha, x, a2, dim, check_formulas(formulas))


nu_mu_bar = nu_kappa_bar


def zeta1_bar(alpha, delta_star, a2=0.0, dim: int = 2):
    """zeta1_bar = zeta_1 / b_2, (ap3.4) evaluated in (ap3.6) (reading Delta -> Delta* in (ap3.4))."""
    return _zeta1_bar(*_args(alpha, delta_star, a2, dim))


def chi(alpha, delta_star, a2=0.0, dim: int = 2, formulas: str | None = None):
    """The c^4-moment of the linearised collision operator acting on Tr C, (ap3.5) evaluated in (ap3.7).

    ``formulas="seed"``: exactly as printed; ``"verified"`` (default): with Delta*^4 in ``-4 Delta*^4 (32+15 a2)``.
    """
    alpha, x, a2, dim = _args(alpha, delta_star, a2, dim)
    return _chi(alpha, x, a2, dim, check_formulas(formulas))
