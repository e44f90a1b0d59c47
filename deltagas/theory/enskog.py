"""Revised Enskog theory of the Delta-model at finite density, first Sonine approximation.

The Enskog equation replaces the Boltzmann collision operator (2.1)-(2.2) by one in which the colliding
pair sits at its actual separation sigma, with the pair correlation at contact chi(phi) of the local density
(evaluated at the midpoint of the pair).  The derivation, its checks and the equation numbers (E.n) used
below are in ``docs/enskog.md``.  In short:

* homogeneous part: J_E[f, f] = chi J_B[f, f], so zeta^(0) = chi zeta^(0)_B, the a2 equation (ap1.14), the
  steady Delta*_st and a2 are those of the dilute theory (no phi dependence);
* equation of state (E.4): p = n T Z, Z = 1 + 2^(d-1) phi chi B, B = (1+alpha)/2 + (2/pi)^(1/2) Delta* (1 - a2/16);
* Navier-Stokes part: kinetic coefficients from the dilute equations (2.28)-(2.30), (ap3.3) with every rate
  multiplied by chi and new density-dependent sources; collisional transfer from f^(0) gradients and from
  f^(1).  With the kinetic solutions y (defined so that y -> the dilute coefficient as phi -> 0)::

      eta_bar   = (y_eta / chi) (1 + phi chi b_eta) + phi^2 chi g_eta                          (E.30)
      eta_b     = phi^2 chi g_bulk + phi k_bulk y_b                                              (E.31)
      kappa_bar = (y_kappa / chi) (1 + phi chi b_kappa) + phi^2 chi g_kappa                      (E.40)
      mu_bar    = (y_mu / chi) (1 + phi chi b_kappa)                                             (E.41)
      zeta_1    = phi chi z_u0 + zeta1_bar y_b,   b2 = y_b / chi                                  (E.50)

  where y_eta, y_kappa, y_mu, y_b solve the dilute equations with the sources::

      (2.28):  C_eta (1 + phi chi s_eta)
      (2.29):  C_kappa (1 + 2 a2 - x a2'/2 + phi chi s_kappa)
      (2.30):  C_kappa (a2 + phi chi e_h s_mu) + e_n zeta0_bar y_kappa,   e_n = 1 + phi dln chi/dphi,
               e_h = 1 + (phi/2) dln chi/dphi
      (ap3.3): -2 x a2' + phi chi r_b2

  (x = Delta*, x a2' = Delta* da2/dDelta* = ``xi``).  Each is linear, so y = y_dilute + (density terms) x
  (phi-independent basis solutions): the normal solutions at any packing fraction are sums of a few
  functions of Delta* computed once per (alpha, d).  phi = 0 gives today's first-Sonine numbers exactly.

Every shape function below (b_eta, g_eta, ...) is a closed form of one collision integral; each is checked
against a symbolic evaluation and a Monte Carlo evaluation of its defining integral
(:mod:`deltagas.verify.dense`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from .. import config
from .._validation import check_dim
from .base import DerivedFunction, NormalSolutions, Theory
from .first_sonine import FirstSonine, eta_equation, kappa_equation, mu_equation, b2_equation
from .frequencies import _chi as _x_operator
from .frequencies import _zeta1_bar, eta_source, kappa_source
from .gas import (
    chi_carnahan_starling,
    chi_henderson,
    chi_log_slope_carnahan_starling,
    chi_log_slope_henderson,
)
from .normal import SingularLinearODE, solve_normal

P2 = math.sqrt(2.0 / math.pi)
SQRT_PI_2 = math.sqrt(math.pi / 2.0)


# ----------------------------------------------------------------------- pair correlation at contact
@dataclass(frozen=True)
class ContactValue:
    """A pair correlation at contact chi(phi) with its logarithmic slope phi dln chi/dphi (both vectorised).

    ``name`` identifies it in the theory's options (results carry it); register more with
    :func:`register_contact_value`.
    """

    name: str
    value: Callable
    log_slope: Callable

    def __call__(self, phi):
        return self.value(phi)


def _constant(value: float):
    def chi(phi):
        return value + 0.0 * np.asarray(phi, dtype=float)

    def slope(phi):
        return 0.0 * np.asarray(phi, dtype=float)

    return ContactValue(f"{value!r}", chi, slope)


#: contact values by name; "eos" is resolved per dimension (Henderson for d = 2, Carnahan-Starling for d = 3)
CONTACT_VALUES: dict[str, ContactValue] = {
    "henderson": ContactValue("henderson", chi_henderson, chi_log_slope_henderson),
    "carnahan-starling": ContactValue("carnahan-starling", chi_carnahan_starling, chi_log_slope_carnahan_starling),
}


def register_contact_value(name: str, value: Callable, log_slope: Callable) -> ContactValue:
    """Make chi(phi) = ``value(phi)`` with phi dln chi/dphi = ``log_slope(phi)`` available as ``chi=name``."""
    if not isinstance(name, str) or not name or name == "eos":
        raise ValueError(f"chi name must be a non-empty string other than 'eos', got {name!r}")
    cv = ContactValue(name, value, log_slope)
    CONTACT_VALUES[name] = cv
    return cv


def contact_value(chi, dim: int) -> ContactValue:
    """The :class:`ContactValue` meant by a theory's ``chi`` option in dimension ``dim``: None or "eos" (the
    standard equation of state: Henderson for disks, Carnahan-Starling for spheres), a registered name, or a
    number (a constant contact value, slope 0: the density derivatives of chi then vanish)."""
    if chi is None or chi == "eos":
        return CONTACT_VALUES["henderson" if check_dim(dim) == 2 else "carnahan-starling"]
    if isinstance(chi, str):
        if chi not in CONTACT_VALUES:
            raise ValueError(f"chi must be 'eos', a number >= 1 or one of {tuple(CONTACT_VALUES)}, got {chi!r}")
        return CONTACT_VALUES[chi]
    return _constant(float(chi))


def _check_chi(chi):
    if chi is None or isinstance(chi, str):
        if isinstance(chi, str) and chi != "eos" and chi not in CONTACT_VALUES:
            raise ValueError(f"chi must be 'eos', a number >= 1 or one of {tuple(CONTACT_VALUES)}, got {chi!r}")
        return chi
    if isinstance(chi, bool) or not isinstance(chi, (int, float)) or not math.isfinite(chi) or chi < 1.0:
        raise ValueError(f"chi must be 'eos', a registered name or a number >= 1, got {chi!r}")
    return float(chi)


# ------------------------------------------------------------------------------- the shape functions
# Each is a function of (alpha, x = Delta*, a2[, xi = x a2'], d), vectorised; the density factors
# (phi chi, phi^2 chi) are applied by the caller.  Equation numbers refer to docs/enskog.md.
def pressure_bracket(alpha, x, a2):
    """B = (1 + alpha)/2 + (2/pi)^(1/2) Delta* (1 - a2/16): Z - 1 = 2^(d-1) phi chi B (E.4)."""
    return 0.5 * (1.0 + alpha) + P2 * x * (1.0 - a2 / 16.0)


def pressure_bracket_slope(alpha, x, a2, xi):
    """Delta* dB/dDelta* along a2(Delta*), with xi = Delta* da2/dDelta*: (2/pi)^(1/2) Delta* (1 - a2/16 - xi/16)."""
    return P2 * x * (1.0 - a2 / 16.0 - xi / 16.0)


def eta_collisional(alpha, x, a2, dim):
    """b_eta: collisional transfer of the kinetic stress, eta_c = phi chi b_eta eta_k (E.27):
    2^(d-1)/(d+2) [(1 + alpha) + (2/pi)^(1/2) Delta* (1 + 3 a2/32)]."""
    return 2.0 ** (dim - 1) / (dim + 2) * ((1.0 + alpha) + P2 * x * (1.0 + 3.0 * a2 / 32.0))


def _grad_bracket(alpha, x, a2):
    return (1.0 + alpha) * (1.0 - a2 / 16.0) + SQRT_PI_2 * x


def eta_gradient(alpha, x, a2, dim):
    """g_eta: shear viscosity of the collisional transfer from the gradients of f^(0) (E.25), in eta0 units per
    phi^2 chi: 2^(2d+1) d / (pi (d+2)^2) [(1 + alpha)(1 - a2/16) + (pi/2)^(1/2) Delta*]."""
    return 2.0 ** (2 * dim + 1) * dim / (math.pi * (dim + 2) ** 2) * _grad_bracket(alpha, x, a2)


def bulk_gradient(alpha, x, a2, dim):
    """g_bulk: bulk viscosity from the gradients of f^(0) (E.25), eta0 units per phi^2 chi:
    2^(2d+1) / (pi (d+2)) [(1 + alpha)(1 - a2/16) + (pi/2)^(1/2) Delta*]."""
    return 2.0 ** (2 * dim + 1) / (math.pi * (dim + 2)) * _grad_bracket(alpha, x, a2)


def bulk_b2(alpha, x, a2, dim):
    """k_bulk: bulk viscosity carried by the scalar part Tr C of f^(1) through the Delta kick (E.28),
    eta_b = phi chi k_bulk b2:  2^(d-2) pi^(d/2-1) / (d (d+2) Gamma(d/2)) Delta* (1 + 15 a2/32)."""
    return (2.0 ** (dim - 2) * math.pi ** (dim / 2 - 1) / (dim * (dim + 2) * math.gamma(dim / 2))
            * x * (1.0 + 15.0 * a2 / 32.0))


def eta_source_density(alpha, x, a2, dim):
    """s_eta: density part of the source of (2.28), C_eta (1 + phi chi s_eta) (E.22):
    2^(d-2)/(d+2) [(1 + alpha)(3 alpha - 1) + 4 (2/pi)^(1/2) (1 + 2 alpha) Delta* (1 - a2/16) + 4 Delta*^2]."""
    return 2.0 ** (dim - 2) / (dim + 2) * (
        (1.0 + alpha) * (3.0 * alpha - 1.0) + 4.0 * P2 * (1.0 + 2.0 * alpha) * x * (1.0 - a2 / 16.0) + 4.0 * x * x
    )


def kappa_source_density(alpha, x, a2, xi, dim):
    """s_kappa: density part of the source of (2.29) (E.35)."""
    a, x2, op = alpha, x * x, 1.0 + alpha
    lin = (48.0 * (6.0 * a * a + 8.0 * a + 1.0) + 64.0 * x2
           + a2 * (54.0 * a * a + 168.0 * a + 113.0 - 8.0 * dim - 4.0 * x2)
           - xi * (18.0 * a * a + 48.0 * a + 39.0 - 4.0 * x2))
    return 3.0 * 2.0 ** (dim - 3) / (dim + 2) * (
        op * op * (2.0 * a - 1.0) + a2 * op**3 - 0.25 * xi * op**3 + 4.0 * x2 * op + P2 * x * lin / 48.0
    )


def mu_source_density(alpha, x, a2, dim):
    """s_mu: density part of the source of (2.30), C_kappa (a2 + phi chi e_h s_mu) (E.36)."""
    a, x2 = alpha, x * x
    return 3.0 * 2.0 ** (dim - 2) / (dim + 2) * (
        a * (a * a - 1.0)
        + a2 * (12.0 * a**3 + (8.0 * dim + 28.0) * a + 8.0 * dim + 40.0) / 24.0
        + 4.0 * x2 * a
        + P2 * x * (64.0 * x2 + 96.0 * a * a - 48.0 + a2 * (18.0 * a * a + 8.0 * dim + 31.0 - 4.0 * x2)) / 24.0
    )


def kappa_collisional(alpha, x, a2, dim):
    """b_kappa: collisional transfer of the kinetic heat flux, kappa_c = phi chi b_kappa kappa_k and the same
    for mu (E.38): 3 2^(d-2)/(d+2) [(1 + alpha) + (2/pi)^(1/2) Delta* (1 - a2/32)]."""
    return 3.0 * 2.0 ** (dim - 2) / (dim + 2) * ((1.0 + alpha) + P2 * x * (1.0 - a2 / 32.0))


def kappa_gradient(alpha, x, a2, xi, dim):
    """g_kappa: heat conductivity from the temperature gradient of f^(0) (E.39), kappa0 units per phi^2 chi:
    2^(2d+1)(d-1)/(pi (d+2)^2) [(1 + alpha)(1 + 7 a2/16 - xi/8) + (pi/2)^(1/2) Delta*]."""
    return (2.0 ** (2 * dim + 1) * (dim - 1) / (math.pi * (dim + 2) ** 2)
            * ((1.0 + alpha) * (1.0 + 7.0 * a2 / 16.0 - xi / 8.0) + SQRT_PI_2 * x))


def zeta_u_gradient(alpha, x, a2, dim):
    """z_u0: Euler cooling coefficient from the velocity gradient of f^(0), zeta_U0 = phi chi z_u0 (E.45):
    -3 2^(d-2)/d [(1 - alpha^2) - (8/3)(2/pi)^(1/2) alpha Delta* (1 - a2/16) - (4/3) Delta*^2]."""
    return -3.0 * 2.0 ** (dim - 2) / dim * (
        (1.0 - alpha * alpha) - (8.0 / 3.0) * P2 * alpha * x * (1.0 - a2 / 16.0) - (4.0 / 3.0) * x * x
    )


def trace_transfer(alpha, x, a2, dim):
    """t: the c^4 moment of the velocity-gradient part of the collisional transfer term in the equation of
    Tr C (E.47), per phi chi and divided by 2^(d+2)/(d+2)."""
    a, x2, d = alpha, x * x, dim
    poly = (32.0 * x2 * x2 + x2 * (144.0 * a * a + 96.0 * a + 32.0 * d + 16.0)
            + (30.0 * a**4 + 24.0 * a**3 + (24.0 * d + 12.0) * a * a + (16.0 * d + 8.0) * a - 8.0 * d - 10.0)
            + a2 * (15.0 * a**4 + 12.0 * a**3 + (12.0 * d + 42.0) * a * a + (44.0 - 8.0 * d) * a - 20.0 * d - 1.0)
            + P2 * x * (64.0 * x2 + 128.0 * x2 * a - 4.0 * x2 * a2 - 8.0 * x2 * a2 * a + 128.0 * a**3 + 96.0 * a * a
                        + (64.0 * d + 32.0) * a + 32.0 * d + 16.0
                        + a2 * (24.0 * a**3 + 18.0 * a * a + (12.0 * d + 54.0) * a - 10.0 * d + 43.0)))
    return -poly / 32.0


def b2_source_density(alpha, x, a2, xi, dim):
    """r_b2: density part of the source of (ap3.3), -2 x a2' + phi chi r_b2 (E.48):
    2^(d-1) B [8 (1 + a2) - 2 xi] - d z_u0 [xi - 4 (1 + a2)] + 2^(d+2)/(d+2) t."""
    B = pressure_bracket(alpha, x, a2)
    return (2.0 ** (dim - 1) * B * (8.0 * (1.0 + a2) - 2.0 * xi)
            - dim * zeta_u_gradient(alpha, x, a2, dim) * (xi - 4.0 * (1.0 + a2))
            + 2.0 ** (dim + 2) / (dim + 2) * trace_transfer(alpha, x, a2, dim))


# ------------------------------------------------------------------------------------- the theory
@dataclass(frozen=True)
class _Dense:
    """phi, chi and its logarithmic slope at one (or an array of) packing fraction(s)."""

    phi: object
    chi: object
    slope: object  # phi dln chi/dphi

    @property
    def pc(self):
        return self.phi * self.chi

    @property
    def e_n(self):
        return 1.0 + self.slope

    @property
    def e_h(self):
        return 1.0 + 0.5 * self.slope


class Enskog(Theory):
    """The revised Enskog theory of the Delta-model at packing fraction ``phi`` (docs/enskog.md).

    Parameters
    ----------
    phi : float, default 0
        Packing fraction of the state, 0 <= phi < 1 (0: the dilute theory of ``base``, exactly).
    chi : None, "eos", str or float
        Pair correlation at contact: the standard equation of state (None or "eos": Henderson for d = 2,
        Carnahan-Starling for d = 3), a registered name (:data:`CONTACT_VALUES`) or a constant number >= 1.
    base : FirstSonine, optional
        The dilute theory the kinetic parts build on (default ``FirstSonine(formulas)``).
    formulas : {"verified", "seed"}, optional
        Shortcut for ``base=FirstSonine(formulas)``.

    Reduced units as everywhere: eta_bar, kappa_bar, mu_bar in the *dilute* units (2.32)-(2.33) at the same
    temperature; ``zeta0_bar`` and the frequencies are the Enskog rates (chi times the dilute ones) in
    n sigma^(d-1) v0.
    """

    name = "enskog"
    moment_names = ("a2",)
    methods = ("robust",)

    def __init__(self, phi: float = 0.0, chi=None, base: FirstSonine | None = None, formulas: str | None = None):
        if isinstance(phi, bool) or not isinstance(phi, (int, float)) or not math.isfinite(phi) \
                or not 0.0 <= phi < 1.0:
            raise ValueError(f"phi must be a packing fraction in [0, 1), got {phi!r}")
        self.phi = float(phi)
        self.chi_option = _check_chi(chi)
        if base is None:
            base = FirstSonine(formulas)
        elif not isinstance(base, FirstSonine):
            raise ValueError(f"base must be a FirstSonine theory (the collisional integrals are first-Sonine), "
                             f"got {base!r}")
        elif formulas is not None and base.formulas != formulas:
            raise ValueError(f"formulas={formulas!r} contradicts the base theory's {base.formulas!r}")
        self.base = base
        self._formulas = base.formulas

    @property
    def options(self) -> dict:
        chi = "eos" if self.chi_option is None else self.chi_option
        return {"phi": self.phi, "chi": chi, "formulas": self.formulas}

    def moments_key(self):
        return self.base.moments_key()  # a2 of (ap1.14): no phi dependence (E.9)

    @property
    def is_dense(self) -> bool:
        return self.phi > 0.0

    def with_phi(self, phi: float) -> "Enskog":
        """The same theory at another packing fraction."""
        return Enskog(phi, self.chi_option, self.base)

    # --- density factors ------------------------------------------------------------------------
    def density_factors(self, dim: int, phi=None) -> _Dense:
        """phi, chi(phi), phi dln chi/dphi in dimension ``dim`` (``phi`` defaults to the theory's; phi = 0 is
        the dilute gas, chi = 1, whatever the ``chi`` option)."""
        cv = contact_value(self.chi_option, dim)
        p = self.phi if phi is None else phi
        if np.ndim(p) == 0:
            p = float(p)
            if p == 0.0:
                return _Dense(0.0, 1.0, 0.0)
            return _Dense(p, float(cv.value(p)), float(cv.log_slope(p)))
        p = np.asarray(p, dtype=float)
        chi = np.where(p == 0.0, 1.0, cv.value(p))
        return _Dense(p, chi, np.where(p == 0.0, 0.0, cv.log_slope(p)))

    # --- homogeneous (E.6)-(E.9) ---------------------------------------------------------------------
    def zeta0_bar(self, alpha, x, moments, dim):
        return self.density_factors(dim).chi * self.base.zeta0_bar(alpha, x, moments, dim)

    def zeta0_bar_partials(self, alpha, x, moments, dim):
        chi = self.density_factors(dim).chi
        s, da = self.base.zeta0_bar_partials(alpha, x, moments, dim)
        return chi * s, {k: chi * v for k, v in da.items()}

    def quasi_steady_moments(self, alpha, x, dim):
        return self.base.quasi_steady_moments(alpha, x, dim)

    def moment_solutions(self, alpha, dim, x_max):
        return self.base.moment_solutions(alpha, dim, x_max)

    def collision_frequencies(self, alpha, x, moments, dim):
        chi = self.density_factors(dim).chi
        return {k: chi * v for k, v in self.base.collision_frequencies(alpha, x, moments, dim).items()}

    # --- equation of state and density derivatives -------------------------------------------------
    def equation_of_state(self, alpha, x, moments, moment_slopes, dim, phi=None) -> dict:
        """z = p/(nT), p_n = (1/T) dp/dn at fixed T, p_T = (1/n) dp/dT at fixed n (along a2(Delta*)), and
        zeta0_n = (n/zeta0) dzeta0/dn = 1 + phi dln chi/dphi (E.4), (E.5)."""
        de = self.density_factors(dim, phi)
        a2, xi = moments["a2"], moment_slopes["a2"]
        B = pressure_bracket(alpha, x, a2)
        c = 2.0 ** (dim - 1) * de.pc
        z = 1.0 + c * B
        return {"z": z, "p_n": z + c * de.e_n * B, "p_T": z - 0.5 * c * pressure_bracket_slope(alpha, x, a2, xi),
                "zeta0_n": de.e_n + 0.0 * z}

    def dense_values(self, alpha, x, moments, dim, extra=None):
        de = self.density_factors(dim)
        a2 = moments["a2"]
        b2 = 0.0 if not extra or "b2" not in extra or not math.isfinite(extra["b2"]) else float(extra["b2"])
        eb = de.phi * de.phi * de.chi * bulk_gradient(alpha, x, a2, dim) + de.pc * bulk_b2(alpha, x, a2, dim) * b2
        return {"phi": self.phi, "chi": float(de.chi), "z": float(1.0 + 2.0 ** (dim - 1) * de.pc
                                                                  * pressure_bracket(alpha, x, a2)),
                "eta_bulk": float(eb)}

    # --- the steady state (E.60)-(E.64) ----------------------------------------------------------------
    def steady_coefficients(self, alpha, dim, x, moments, moment_slopes):
        d, a2, xi = dim, moments["a2"], moment_slopes["a2"]
        dil = self.base.steady_coefficients(alpha, dim, x, moments, moment_slopes)
        de = self.density_factors(dim)
        pc, chi, ppc = de.pc, de.chi, de.phi * de.phi * de.chi
        fr = self.base.collision_frequencies(alpha, x, moments, dim)
        nue, nuk = fr["nu_eta"], fr["nu_kappa"]
        dz = self.base.zeta0_bar_slope(alpha, x, moments, moment_slopes, d)
        # kinetic parts: the dilute closed forms plus the density sources, over chi
        y_eta = dil["eta"] + eta_source(d) * pc * eta_source_density(alpha, x, a2, d) / nue
        y_kap = dil["kappa"] + kappa_source(d) * pc * kappa_source_density(alpha, x, a2, xi, d) / (nuk + 0.5 * dz)
        y_mu = dil["mu"] + kappa_source(d) * pc * de.e_h * mu_source_density(alpha, x, a2, d) / nuk
        # Tr C: (4.1a) with the density source r_b2 (E.48)
        zb1 = _zeta1_bar(alpha, x, a2, d)
        ch = _x_operator(alpha, x, a2, d, self.formulas)  # the c^4 moment of L on Tr C, (ap3.7)
        denom = 8.0 * ch / (d * (d + 2)) + d * zb1 * (4.0 * (a2 + 1.0) - xi)
        y_b = dil["b2"] + (-pc * b2_source_density(alpha, x, a2, xi, d)) / denom
        zeta1 = dil["zeta1"] + zb1 * (y_b - dil["b2"]) + pc * zeta_u_gradient(alpha, x, a2, d)
        bk = kappa_collisional(alpha, x, a2, d)
        return {
            "zeta0": float(chi * dil["zeta0"]),
            "nu_eta": float(chi * nue),
            "nu_kappa": float(chi * nuk),
            "eta": float(y_eta / chi * (1.0 + pc * eta_collisional(alpha, x, a2, d))
                         + ppc * eta_gradient(alpha, x, a2, d)),
            "kappa": float(y_kap / chi * (1.0 + pc * bk) + ppc * kappa_gradient(alpha, x, a2, xi, d)),
            "mu": float(y_mu / chi * (1.0 + pc * bk)),
            "zeta1": float(zeta1),
            "b2": float(y_b / chi),
        }

    # --- normal solutions ------------------------------------------------------------------------------
    def build_normal_solutions(self, alpha, dim, method, x_max):
        dil = self.base.normal_solutions(alpha, dim, method, x_max)
        basis = dense_basis(self.base, alpha, dim, x_max, config.numerics_key())
        return EnskogSolutions(self, alpha, dim, method, x_max, dil, basis)


# ----------------------------------------------------------------------------- density basis solutions
@dataclass(frozen=True)
class DenseBasis:
    """phi-independent normal solutions whose sums give every Enskog kinetic coefficient (module docstring):
    ``u_eta`` ((2.28) with source C_eta s_eta), ``u_kappa`` ((2.29), C_kappa s_kappa), ``w_mu1`` ((2.30),
    C_kappa s_mu), ``w_mu2`` ((2.30), zeta0_bar y_kappa,dilute), ``w_mu3`` ((2.30), zeta0_bar u_kappa),
    ``u_b2`` ((ap3.3), r_b2), and the background (a2, x a2')."""

    u_eta: object
    u_kappa: object
    w_mu1: object
    w_mu2: object
    w_mu3: object
    u_b2: object
    background: object


def _with_source(ode: SingularLinearODE, name: str, p) -> SingularLinearODE:
    """The equation ``ode`` (same eps, q) with another source p (linear superposition of sources)."""
    return SingularLinearODE(name, ode.eps, p, ode.q)


@lru_cache(maxsize=64)
def dense_basis(base: FirstSonine, alpha, dim, x_max, numerics) -> DenseBasis:
    """The :class:`DenseBasis` of one (base theory, alpha, d, range); cached with the numerical settings."""
    dil = base.normal_solutions(alpha, dim, "robust", x_max)
    bg = base.background(alpha, dim, dil.a2)
    d = dim
    ce, ck = eta_source(d), kappa_source(d)
    a2, xs = bg.a2, bg.a2s
    eq_eta = eta_equation(bg)
    eq_kap = kappa_equation(bg)
    eq_mu = mu_equation(bg, dil.kappa)
    eq_b2 = b2_equation(bg)
    u_eta = solve_normal(_with_source(eq_eta, "u_eta", lambda x: ce * eta_source_density(alpha, x, a2(x), d)), x_max)
    u_kap = solve_normal(_with_source(eq_kap, "u_kappa",
                                      lambda x: ck * kappa_source_density(alpha, x, a2(x), xs(x), d)), x_max)
    w1 = solve_normal(_with_source(eq_mu, "w_mu1", lambda x: ck * mu_source_density(alpha, x, a2(x), d)), x_max)
    w2 = solve_normal(_with_source(eq_mu, "w_mu2", lambda x: bg.zeta(x) * dil.kappa(x)), x_max)
    w3 = solve_normal(_with_source(eq_mu, "w_mu3", lambda x: bg.zeta(x) * u_kap(x)), x_max)
    u_b2 = solve_normal(_with_source(eq_b2, "u_b2", lambda x: b2_source_density(alpha, x, a2(x), xs(x), d)), x_max)
    return DenseBasis(u_eta, u_kap, w1, w2, w3, u_b2, bg)


class EnskogSolutions(NormalSolutions):
    """The Enskog normal solutions at the theory's packing fraction, and at any other one (:meth:`local`).

    Built from the dilute normal solutions of the base theory and the :class:`DenseBasis`; ``eta``,
    ``kappa``, ``mu``, ``zeta1``, ``eta_bulk`` and ``b2`` (in ``extra``) are functions of Delta* with
    identification uncertainties (the parts' uncertainties, weighted by the absolute values of their factors).
    """

    NAMES = ("eta", "kappa", "mu", "zeta1", "eta_bulk", "b2")

    def __init__(self, theory: Enskog, alpha, dim, method, x_max, dilute: NormalSolutions, basis: DenseBasis):
        self.dilute, self.basis = dilute, basis
        fns = {k: DerivedFunction(k, (lambda k: lambda x: self.value(k, x))(k),
                                  (lambda k: lambda x: self.value(k, x, uncertainty=True))(k)) for k in self.NAMES}
        super().__init__(theory, alpha, dim, method, x_max, dilute.moments, fns["eta"], fns["kappa"], fns["mu"],
                         fns["zeta1"], extra={"b2": fns["b2"]}, eta_bulk=fns["eta_bulk"])

    @property
    def delta_star_st(self) -> float:
        return self.dilute.delta_star_st  # chi does not move the zero of zeta0_bar (E.9)

    def value(self, key, x, phi=None, uncertainty=False):
        """One coefficient (a key of ``NAMES``) at Delta* ``x`` and packing fraction ``phi`` (default the
        theory's), combined from the dilute and basis solutions as in (E.30)-(E.50); ``uncertainty=True``
        gives its identification uncertainty instead."""
        x = np.asarray(x, dtype=float)
        al, d, dil, b = self.alpha, self.dim, self.dilute, self.basis
        de = self.theory.density_factors(d, phi)
        pc, chi = de.pc, de.chi
        a2 = dil.a2(x)
        f = (lambda g: g.uncertainty(x)) if uncertainty else (lambda g: g(x))
        w = np.abs if uncertainty else (lambda v: v)
        if key in ("eta_bulk", "b2"):
            y_b = f(dil.b2) + pc * f(b.u_b2)
            if key == "b2":
                return y_b / chi
            grad = 0.0 if uncertainty else de.phi * de.phi * chi * bulk_gradient(al, x, a2, d)
            return grad + de.phi * w(bulk_b2(al, x, a2, d)) * y_b
        if key == "zeta1":
            return f(dil.zeta1) + w(_zeta1_bar(al, x, a2, d)) * pc * f(b.u_b2) \
                + (0.0 if uncertainty else pc * zeta_u_gradient(al, x, a2, d))
        if key == "eta":
            y = f(dil.eta) + pc * f(b.u_eta)
            grad = 0.0 if uncertainty else de.phi * de.phi * chi * eta_gradient(al, x, a2, d)
            return y / chi * (1.0 + pc * w(eta_collisional(al, x, a2, d))) + grad
        bk = w(kappa_collisional(al, x, a2, d))
        if key == "kappa":
            y = f(dil.kappa) + pc * f(b.u_kappa)
            grad = 0.0 if uncertainty else de.phi * de.phi * chi * kappa_gradient(al, x, a2, dil.a2.derivative_s(x), d)
            return y / chi * (1.0 + pc * bk) + grad
        if key == "mu":
            y = (f(dil.mu) + pc * w(de.e_h) * f(b.w_mu1) + w(de.e_n - 1.0) * f(b.w_mu2)
                 + w(de.e_n) * pc * f(b.w_mu3))
            return y / chi * (1.0 + pc * bk)
        raise ValueError(f"key must be one of {self.NAMES}, got {key!r}")

    def local(self, x, phi=None) -> dict:
        """Reduced coefficients at Delta* ``x`` and packing fraction ``phi`` (arrays broadcast; default: the
        theory's): a2, eta, kappa, mu, zeta0, zeta0_s, zeta1, eta_bulk, z, p_n, p_T, zeta0_n."""
        x = np.asarray(x, dtype=float)
        th, al, d = self.theory, self.alpha, self.dim
        chi = th.density_factors(d, phi).chi
        mom, slopes = self.moments_at(x), self.moment_slopes_at(x)
        out = {k: self.value(k, x, phi) for k in ("eta", "kappa", "mu", "zeta1", "eta_bulk")}
        out["a2"] = mom["a2"]
        out["zeta0"] = chi * th.base.zeta0_bar(al, x, mom, d)
        out["zeta0_s"] = chi * th.base.zeta0_bar_slope(al, x, mom, slopes, d)
        out.update(th.equation_of_state(al, x, mom, slopes, d, phi))
        return out


__all__ = [
    "Enskog", "EnskogSolutions", "DenseBasis", "ContactValue", "CONTACT_VALUES", "register_contact_value",
    "contact_value", "pressure_bracket", "pressure_bracket_slope", "eta_collisional", "eta_gradient",
    "bulk_gradient", "bulk_b2", "eta_source_density", "kappa_source_density", "mu_source_density",
    "kappa_collisional", "kappa_gradient", "zeta_u_gradient", "trace_transfer", "b2_source_density",
    "dense_basis",
]
