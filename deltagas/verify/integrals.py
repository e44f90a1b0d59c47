"""The collision integrals behind the seed's closed forms, written straight from the collision rule.

Everything is in the seed's reduced units: velocities in v0 = (2T/m)^(1/2), the reduced Maxwellian
M(c) = pi^(-d/2) exp(-c^2) and Delta* = Delta / v0; rates are in n sigma^(d-1) v0 (2.34).  The common
building block is the collision functional

    Coll[F] = int dc1 int dc2 M(c1) M(c2) int dsigma Theta(-c12 . sigma) |c12 . sigma| F(c1, c2, c1', c2'),

with (c1', c2') from :func:`deltagas.model.collide` (rule (2.7)-(2.8), Delta -> Delta*) and sigma over the
unit sphere S^(d-1).  It is the operator T0 of (2.6), which the identity (2.5) puts in place of the
restituting operator T0-bar of (2.2) inside every moment.

Every quantity of the first-Sonine theory is linear in a2 once a2^2 terms are dropped; with
phi_i = 1 + a2 S2(c_i^2) (ap1.11)-(ap1.12) an integrand F(a2) is a polynomial in a2 and its two
coefficient parts are F0 = F(0) and F1 = dF/da2 (0).  The quantity is Q = Q0 + Q1 a2 with
Q0 = Coll[F0], Q1 = Coll[F1].

==============  =================================  ==========================================================
integrand       seed equations                     F (before the a2-split)
==============  =================================  ==========================================================
``energy``      (2.12)-(2.13), (ap1.3), (ap1.13)   -(2/d) phi1 phi2 (c1'^2 - c1^2)   -> zeta0_bar, A0, A1
``c4``          (ap1.10), (ap1.14)-(ap1.18)        phi1 phi2 (c1'^4 - c1^4)          -> I4 -> B0, B1
``eta``         (ap1.22), (ap2.3), (ap2.5)         -4/((d-1)(d+2)) [phi1 D(c2):dD + phi2 D(c1):dD]
``kappa``       (ap1.22), (ap2.4), (ap2.6)         -4/(d(d+2)) [phi1 s(c2).ds + phi2 s(c1).ds]
``zeta1``       (ap1.33), (ap3.4), (ap3.6)         -(4/d^2) (1/2) (c1'^2 + c2'^2 - c1^2 - c2^2) phi1 S2(c2^2)
``chi``         (ap3.5), (ap3.7)                   (c1'^4 + c2'^4 - c1^4 - c2^4) phi1 S2(c2^2)
``momentum``    (2.11)                             (c1' + c2' - c1 - c2) . (c12, C)   (control: exactly 0)
``momentum1``   --                                 (c1' - c1) . (c12, C)   (control: not 0)
==============  =================================  ==========================================================

Here dD = D(c1') - D(c1) with D(a):D(b) = (a.b)^2 - a^2 b^2 / d (the traceless tensor (ap1.38)),
ds = s(c1') - s(c1) with s(a).s(b) = (a^2 - (d+2)/2)(b^2 - (d+2)/2) a.b (the heat-flux vector (ap1.44)),
and C = (c1 + c2)/2.

The quantities compared with the seed (:data:`QUANTITIES`) are linear maps of these integrals:

* zeta0_bar = Coll[energy]  (ap1.13), both parts;
* A0 + A1 a2 = (d + 2) zeta0_bar / K with K = 2^(3/2) pi^((d-1)/2) / (Gamma(d/2) d)  (ap1.15)-(ap1.16);
* B0 + B1 a2 = 2^(3/2) Gamma(d/2) pi^(-(d-1)/2) I4  (ap1.17)-(ap1.18).  This normalisation follows from
  multiplying (ap1.10) by c^4: the left side is (zeta0_bar/2)(d(d+2)/4)[Delta* a2' - 4(1 + a2)], and
  dividing by K d / 8 turns the balance into A0 Delta* a2' = 4 A0 + B0 + (4 A0 + 4 A1 + B1) a2, i.e. (ap1.14);
* nu_eta_bar (ap2.5), nu_kappa_bar (ap2.6), zeta1_bar (ap3.6), chi (ap3.7): Coll of their integrand.

Exchanging the particles (c1 <-> c2, sigma -> -sigma) gives two exact identities between the integrals:
the a2^1 part of ``c4`` equals the a2^0 part of ``chi``, and the a2^0 part of ``zeta1`` is the a2^1 part of
``energy`` divided by d.  In closed form the first reads chi(a2 = 0) = pi^((d-1)/2) / (2^(3/2) Gamma(d/2)) B1.

The closed forms are taken from the library (:mod:`deltagas.theory.sonine`, :mod:`deltagas.theory.frequencies`): the
"printed" set is the seed exactly as printed (``formulas="seed"``), the "verified" set the library's
corrected forms (``formulas="verified"``); they differ only for nu_kappa_bar and chi.  The coefficient
parts of a closed form are obtained by evaluating it at a2 = 0 and a2 = 1 (all are linear in a2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable


from ..theory import chi, nu_eta_bar, nu_kappa_bar, zeta0_bar, zeta1_bar
from ..theory.sonine import A0, A1, B0, B1

PARTS = ("a2^0", "a2^1")


# ----------------------------------------------------------------------------------------- helpers
def _dot(a, b):
    """a . b over the last (vector) axis, broadcasting the others."""
    out = a[..., 0] * b[..., 0]
    for i in range(1, a.shape[-1]):
        out = out + a[..., i] * b[..., i]
    return out


def s2(c2, dim: int):
    """Second Sonine polynomial S2(c^2) = d(d+2)/8 - (d+2)/2 c^2 + c^4/2, (ap1.12) (written out here)."""
    return dim * (dim + 2) / 8.0 - 0.5 * (dim + 2) * c2 + 0.5 * c2 * c2


def _dd(ab, a2, b2, dim):
    """D(a):D(b) = (a.b)^2 - a^2 b^2 / d, from the scalar invariants."""
    return ab * ab - a2 * b2 / dim


def _ss(ab, a2, b2, dim):
    """s(a).s(b) = (a^2 - (d+2)/2)(b^2 - (d+2)/2) a.b, from the scalar invariants."""
    h = 0.5 * (dim + 2)
    return (a2 - h) * (b2 - h) * ab


# -------------------------------------------------------------------------------------- integrands
class Pair:
    """Pre- and post-collisional reduced velocities of a batch of pairs, with cached dot products.

    Parameters
    ----------
    c1, c2, c1p, c2p : ndarray, shape (..., d)
        Broadcast-compatible arrays (c1' and c2' from :func:`deltagas.model.collide`).
    dim : int
    """

    _PRE = ("q1", "q2", "c1c2", "s2_1", "s2_2")

    def __init__(self, c1, c2, c1p, c2p, dim):
        self.c1, self.c2, self.c1p, self.c2p, self.dim = c1, c2, c1p, c2p, dim
        self._cache = {}

    def after(self, c1p, c2p):
        """A Pair with the same pre-collisional velocities (and their cached invariants) and new
        post-collisional ones; used to evaluate several (alpha, Delta*) on one grid."""
        other = Pair(self.c1, self.c2, c1p, c2p, self.dim)
        for k in self._PRE:
            getattr(self, k)
            other._cache[k] = self._cache[k]
        return other

    def _get(self, key, fn):
        v = self._cache.get(key)
        if v is None:
            v = self._cache[key] = fn()
        return v

    # squared speeds and dot products
    @property
    def q1(self):
        return self._get("q1", lambda: _dot(self.c1, self.c1))

    @property
    def q2(self):
        return self._get("q2", lambda: _dot(self.c2, self.c2))

    @property
    def q1p(self):
        return self._get("q1p", lambda: _dot(self.c1p, self.c1p))

    @property
    def q2p(self):
        return self._get("q2p", lambda: _dot(self.c2p, self.c2p))

    @property
    def c1c2(self):
        return self._get("c1c2", lambda: _dot(self.c1, self.c2))

    @property
    def c1c1p(self):
        return self._get("c1c1p", lambda: _dot(self.c1, self.c1p))

    @property
    def c2c1p(self):
        return self._get("c2c1p", lambda: _dot(self.c2, self.c1p))

    # Sonine polynomials of the pre-collisional speeds
    @property
    def s2_1(self):
        return self._get("s2_1", lambda: s2(self.q1, self.dim))

    @property
    def s2_2(self):
        return self._get("s2_2", lambda: s2(self.q2, self.dim))


def _pair(args):
    """Accept either a :class:`Pair` or the tuple (c1, c2, c1p, c2p, dim)."""
    if len(args) == 1 and isinstance(args[0], Pair):
        return args[0]
    return Pair(*args)


# Every integrand takes the pre- and post-collisional reduced velocities, (c1, c2, c1p, c2p, dim) with
# arrays of shape (..., d), or one Pair, and returns the pair (F0, F1) of its a2-coefficient parts.
def _f_energy(*args):
    """(ap1.3) with (2.12): -(2/d) phi1 phi2 (c1'^2 - c1^2)."""
    p = _pair(args)
    de = -(2.0 / p.dim) * (p.q1p - p.q1)
    return de, (p.s2_1 + p.s2_2) * de


def _f_c4(*args):
    """c^4 moment of (ap1.10): phi1 phi2 (c1'^4 - c1^4)."""
    p = _pair(args)
    d4 = p.q1p * p.q1p - p.q1 * p.q1
    return d4, (p.s2_1 + p.s2_2) * d4


def _f_eta(*args):
    """(ap2.3) with (ap1.22) and (2.5): -4/((d-1)(d+2)) [phi1 D(c2):dD(c1) + phi2 D(c1):dD(c1)]."""
    p = _pair(args)
    d = p.dim
    t1 = _dd(p.c2c1p, p.q2, p.q1p, d) - _dd(p.c1c2, p.q2, p.q1, d)  # D(c2) : [D(c1') - D(c1)]
    t2 = _dd(p.c1c1p, p.q1, p.q1p, d) - _dd(p.q1, p.q1, p.q1, d)  # D(c1) : [D(c1') - D(c1)]
    pref = -4.0 / ((d - 1) * (d + 2))
    return pref * (t1 + t2), pref * (p.s2_1 * t1 + p.s2_2 * t2)


def _f_kappa(*args):
    """(ap2.4) with (ap1.22) and (2.5): -4/(d(d+2)) [phi1 s(c2).ds(c1) + phi2 s(c1).ds(c1)]."""
    p = _pair(args)
    d = p.dim
    t1 = _ss(p.c2c1p, p.q2, p.q1p, d) - _ss(p.c1c2, p.q2, p.q1, d)  # s(c2) . [s(c1') - s(c1)]
    t2 = _ss(p.c1c1p, p.q1, p.q1p, d) - _ss(p.q1, p.q1, p.q1, d)  # s(c1) . [s(c1') - s(c1)]
    pref = -4.0 / (d * (d + 2))
    return pref * (t1 + t2), pref * (p.s2_1 * t1 + p.s2_2 * t2)


def _f_zeta1(*args):
    """(ap1.33) with (ap3.2), i.e. (ap3.4): -(4/d^2) (1/2) (e' - e) phi1 S2(c2^2)."""
    p = _pair(args)
    de = 0.5 * (p.q1p + p.q2p - p.q1 - p.q2)
    base = -(4.0 / p.dim**2) * de * p.s2_2
    return base, p.s2_1 * base


def _f_chi(*args):
    """(ap3.5): (c1'^4 + c2'^4 - c1^4 - c2^4) phi1 S2(c2^2)."""
    p = _pair(args)
    base = (p.q1p * p.q1p + p.q2p * p.q2p - p.q1 * p.q1 - p.q2 * p.q2) * p.s2_2
    return base, p.s2_1 * base


def _f_momentum(*args):
    """(2.11): total momentum change projected on c12 and on C = (c1 + c2)/2 (both exactly 0)."""
    p = _pair(args)
    dp = p.c1p + p.c2p - p.c1 - p.c2
    return _dot(dp, p.c1 - p.c2), _dot(dp, 0.5 * (p.c1 + p.c2))


def _f_momentum1(*args):
    """Control for the momentum test: the momentum change of particle 1 alone (not 0)."""
    p = _pair(args)
    dp = p.c1p - p.c1
    return _dot(dp, p.c1 - p.c2), _dot(dp, 0.5 * (p.c1 + p.c2))


#: Integrand name -> callable ``(c1, c2, c1p, c2p, dim) -> (F0, F1)`` (or ``(Pair) -> (F0, F1)``).
INTEGRANDS: dict[str, Callable] = {
    "energy": _f_energy,
    "c4": _f_c4,
    "eta": _f_eta,
    "kappa": _f_kappa,
    "zeta1": _f_zeta1,
    "chi": _f_chi,
    "momentum": _f_momentum,
    "momentum1": _f_momentum1,
}


# ------------------------------------------------------------------------------------ normalisations
def _k_factor(dim: int) -> float:
    """K = 2^(3/2) pi^((d-1)/2) / (Gamma(d/2) d), the prefactor of (ap1.13) (written out here)."""
    return 2.0**1.5 * math.pi ** ((dim - 1) / 2) / (math.gamma(dim / 2) * dim)


def _one(dim: int) -> float:
    return 1.0


def _a_factor(dim: int) -> float:
    return (dim + 2) / _k_factor(dim)


def _b_factor(dim: int) -> float:
    return 2.0**1.5 * math.gamma(dim / 2) * math.pi ** (-(dim - 1) / 2)


# -------------------------------------------------------------------------------- closed forms (seed)
def _lin(f):
    """(Q0, Q1) of a closed form f(a2) linear in a2: (f(0), f(1) - f(0))."""
    q0 = float(f(0.0))
    return q0, float(f(1.0)) - q0


def _cf_zeta0(alpha, x, dim, formulas):
    return _lin(lambda a2: zeta0_bar(alpha, x, a2, dim))


def _cf_a0(alpha, x, dim, formulas):
    return (float(A0(alpha, x, dim)),)


def _cf_a1(alpha, x, dim, formulas):
    return (float(A1(alpha, x, dim)),)


def _cf_b0(alpha, x, dim, formulas):
    return (float(B0(alpha, x, dim)),)


def _cf_b1(alpha, x, dim, formulas):
    return (float(B1(alpha, x, dim)),)


def _cf_nu_eta(alpha, x, dim, formulas):
    return _lin(lambda a2: nu_eta_bar(alpha, x, a2, dim))


def _cf_nu_kappa(alpha, x, dim, formulas):
    return _lin(lambda a2: nu_kappa_bar(alpha, x, a2, dim, formulas))


def _cf_zeta1(alpha, x, dim, formulas):
    return _lin(lambda a2: zeta1_bar(alpha, x, a2, dim))


def _cf_chi(alpha, x, dim, formulas):
    return _lin(lambda a2: chi(alpha, x, a2, dim, formulas))


def _cf_zero(alpha, x, dim, formulas):
    return 0.0, 0.0


# ---------------------------------------------------------------------------------------- registry
@dataclass(frozen=True)
class Quantity:
    """One closed form of the seed and the collision integral that defines it.

    Attributes
    ----------
    name : str
        Registry key (``"zeta0"``, ``"A0"``, ..., ``"chi"``).
    equation : str
        Seed equation(s) of the closed form and of its definition.
    integrand : str
        Key into :data:`INTEGRANDS`; several quantities can share one integral (zeta0, A0, A1).
    parts : tuple of int
        Which a2-coefficient parts of the integral the quantity reports (0: a2^0, 1: a2^1).  A0 and B0
        are the a2^0 parts of (d+2) zeta0_bar / K and of the c^4 balance, A1 and B1 their a2^1 parts.
    factor : callable
        ``factor(dim)``: the constant that turns Coll[integrand] into the quantity.
    closed_form : callable or None
        ``closed_form(alpha, delta_star, dim, formulas) -> tuple`` of the closed-form values of the
        reported parts (``formulas`` in {"seed", "verified"}); None for controls without one.
    description : str
        One line of text.
    """

    name: str
    equation: str
    integrand: str
    parts: tuple
    factor: Callable
    closed_form: Callable | None
    description: str = ""
    seed: bool = True

    @property
    def part_labels(self) -> tuple:
        """Labels ``"a2^0"`` / ``"a2^1"`` of the reported parts."""
        return tuple(PARTS[p] for p in self.parts)

    def build(self, c1, c2, c1p, c2p, dim):
        """The integrand's coefficient parts for this quantity (already multiplied by ``factor``).

        Returns a tuple with one array per reported part.
        """
        f = INTEGRANDS[self.integrand](c1, c2, c1p, c2p, dim)
        k = self.factor(dim)
        return tuple(k * f[p] for p in self.parts)

    def from_integral(self, values, dim):
        """Map the two coefficient parts of Coll[integrand] to the quantity's reported parts."""
        k = self.factor(dim)
        return tuple(k * float(values[p]) for p in self.parts)

    def printed(self, alpha, delta_star, dim):
        """Closed-form value(s) exactly as printed in the seed (``formulas="seed"``)."""
        return self.closed_form(alpha, delta_star, dim, "seed")

    def verified(self, alpha, delta_star, dim):
        """Corrected closed-form value(s) of the library (``formulas="verified"``)."""
        return self.closed_form(alpha, delta_star, dim, "verified")


QUANTITIES: dict[str, Quantity] = {
    q.name: q
    for q in (
        Quantity("zeta0", "(ap1.3), (ap1.13)", "energy", (0, 1), _one, _cf_zeta0,
                 "zeroth-order cooling rate zeta0_bar"),
        Quantity("A0", "(ap1.15)", "energy", (0,), _a_factor, _cf_a0,
                 "a2^0 part of (d+2) zeta0_bar / K"),
        Quantity("A1", "(ap1.16)", "energy", (1,), _a_factor, _cf_a1,
                 "a2^1 part of (d+2) zeta0_bar / K"),
        Quantity("B0", "(ap1.10), (ap1.17)", "c4", (0,), _b_factor, _cf_b0,
                 "a2^0 part of the c^4 moment of the collision integral"),
        Quantity("B1", "(ap1.10), (ap1.18)", "c4", (1,), _b_factor, _cf_b1,
                 "a2^1 part of the c^4 moment of the collision integral"),
        Quantity("nu_eta", "(ap2.3), (ap2.5)", "eta", (0, 1), _one, _cf_nu_eta,
                 "shear-viscosity collision frequency nu_eta_bar"),
        Quantity("nu_kappa", "(ap2.4), (ap2.6)", "kappa", (0, 1), _one, _cf_nu_kappa,
                 "heat-flux collision frequency nu_kappa_bar = nu_mu_bar"),
        Quantity("zeta1", "(ap3.4), (ap3.6)", "zeta1", (0, 1), _one, _cf_zeta1,
                 "Euler coefficient zeta1_bar = zeta_1 / b_2"),
        Quantity("chi", "(ap3.5), (ap3.7)", "chi", (0, 1), _one, _cf_chi,
                 "c^4 moment of the linearised operator on Tr C"),
    )
}

#: Controls, not closed forms of the seed: "momentum" (2.11) is exactly 0, "momentum1" is not.
AUXILIARY: dict[str, Quantity] = {
    "momentum": Quantity("momentum", "(2.11)", "momentum", (0, 1), _one, _cf_zero,
                         "total momentum change . (c12, C)", seed=False),
    "momentum1": Quantity("momentum1", "--", "momentum1", (0, 1), _one, None,
                          "momentum change of particle 1 . (c12, C)", seed=False),
}

#: The quantities of the seed, in report order.
SEED_QUANTITIES = tuple(QUANTITIES)


def get_quantity(quantity) -> Quantity:
    """Look up a :class:`Quantity` by name (seed quantities and controls); ValueError if unknown."""
    if isinstance(quantity, Quantity):
        return quantity
    if isinstance(quantity, str):
        if quantity in QUANTITIES:
            return QUANTITIES[quantity]
        if quantity in AUXILIARY:
            return AUXILIARY[quantity]
    raise ValueError(
        f"quantity must be one of {tuple(QUANTITIES) + tuple(AUXILIARY)}, got {quantity!r}"
    )


def closed_forms(quantity, alpha, delta_star, dim):
    """Printed and verified closed-form values of a quantity's parts.

    Returns
    -------
    printed, verified : tuple of float
        One value per reported part (see :attr:`Quantity.parts`).
    """
    q = get_quantity(quantity)
    if q.closed_form is None:
        raise ValueError(f"quantity {q.name!r} has no closed form")
    return q.printed(alpha, delta_star, dim), q.verified(alpha, delta_star, dim)
