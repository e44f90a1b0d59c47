"""Exact collision moments of the Sonine theories as fast closed forms, and the 1-D Maxwellian algebra.

The moments were derived once, exactly and for general d, by :mod:`deltagas.verify.symbolic`
(:func:`~deltagas.verify.symbolic.generate_sonine_moments`) and are stored in :mod:`._sonine_data` as
rational functions of d; here they are turned, per dimension, into polynomial tables in Delta* and alpha
(derivation and checks: docs/second-sonine.md).  Reduced units of the seed throughout: the reduced Maxwellian
M(c) = pi^(-d/2) exp(-c^2), u = c^2, rates in n sigma^(d-1) v0 (2.34).

==========================  ===================================================================================
``H{p}``                    Coll[phi1 phi2 (c1'^(2p) - c1^(2p))], phi/M = 1 + a2 S2 + a3 S3, every quadratic
                            term kept: the c^(2p) moment of the collision operator of (ap1.10); p = 1 gives
                            zeta0_bar = -(2/d) H1 ((ap1.3), (ap1.13))
``S_j_k``, ``V_j_k``,       int psi_j L[M chi_k] of the linearised operator (ap1.22) around phi (linear in a):
``T_j_k``                   traceless tensors D(c) u^j / D(c) u^k (``S``; as d D:D), vectors c u^j / c u^k
                            (``V``), scalars u^j / u^k (``T``)
==========================  ===================================================================================

:func:`moment` returns ``{(p2, p3, p4): value}`` (the coefficient of a2^p2 a3^p3 a4^p4), vectorised over
Delta* (complex allowed, for complex-step derivatives).
"""

from __future__ import annotations

import math
from fractions import Fraction
from functools import cache

import numpy as np

from ._sonine_data import KMAX, MOMENTS
from .sonine import _pref

#: names of the Sonine coefficients the stored moments carry
MOMENT_NAMES = tuple(f"a{k}" for k in range(2, KMAX + 1))


@cache
def _table(name: str, dim: int):
    """{(p2, p3, p4): array C[pD, palpha]} of one stored moment at one dimension (times pi^((d-1)/2)/Gamma(d/2))."""
    if name not in MOMENTS:
        raise ValueError(f"no stored collision moment {name!r}")
    terms = MOMENTS[name]
    d = Fraction(dim)
    env = {"d": d}
    raw = {}
    for (q2, q3, q4, pD, pa, spi, s2), expr in terms.items():
        value = float(eval(expr, {"__builtins__": {}}, env)) * math.sqrt(math.pi) ** spi * math.sqrt(2.0) ** s2
        raw.setdefault((q2, q3, q4), {})[(pD, pa)] = value
    out = {}
    for mono, cells in raw.items():
        nD = 1 + max(k[0] for k in cells)
        na = 1 + max(k[1] for k in cells)
        c = np.zeros((nD, na))
        for (pD, pa), v in cells.items():
            c[pD, pa] = v * _pref(dim)
        out[mono] = c
    return out


def moment(name: str, alpha, x, dim: int, x_derivative: bool = False) -> dict:
    """The stored collision moment ``name`` at (alpha, Delta* = x): ``{(p2, p3, p4): value}``
    (``x_derivative``: Delta* times its Delta*-derivative instead)."""
    x = np.asarray(x)
    out = {}
    for mono, c in _table(name, dim).items():
        coef = c @ (float(alpha) ** np.arange(c.shape[1]))  # polynomial in Delta*
        if x_derivative:
            coef = coef * np.arange(coef.size)
        val = coef[-1] + 0.0 * x
        for cj in coef[-2::-1]:
            val = val * x + cj
        out[mono] = val
    return out


def combine(parts: dict, a: dict, degree: int | None = None):
    """sum over monomials of parts[m] a2^m2 a3^m3 a4^m4 (total degree <= ``degree`` if given)."""
    tot = 0.0
    for (q2, q3, q4), v in parts.items():
        if degree is not None and q2 + q3 + q4 > degree:
            continue
        term = v
        for name, q in (("a2", q2), ("a3", q3), ("a4", q4)):
            if q:
                av = np.asarray(a[name])
                extra = np.ndim(term) - av.ndim
                term = term * (av.reshape(av.shape + (1,) * extra) if extra > 0 else av) ** q
        tot = tot + term
    return tot


# ---------------------------------------------------------------------- the 1-D Maxwellian algebra
# polynomials in u = c^2 are tuples of Fractions (coefficient of u^0, u^1, ...)
def maxwell_u_moment(n: int, dim: int) -> Fraction:
    """<u^n> over the reduced Maxwellian: Gamma(d/2 + n)/Gamma(d/2) = prod_{i<n} (d/2 + i)."""
    r = Fraction(1)
    for i in range(n):
        r *= Fraction(dim, 2) + i
    return r


def laguerre(p: int, dim: int, shift: int = 0) -> tuple:
    """Coefficients of L_p^(d/2 - 1 + shift)(u): S_p (shift 0, (ap1.12) for p = 2), the heat-flux (shift 1)
    and traceless-tensor (shift 2) Sonine polynomials."""
    a = Fraction(dim, 2) - 1 + shift
    out = []
    for k in range(p + 1):
        b = Fraction(1)
        for i in range(p - k):
            b *= a + k + 1 + i
        out.append(b * (-1) ** k / (math.factorial(p - k) * math.factorial(k)))
    return tuple(out)


def pmul(p: tuple, q: tuple) -> tuple:
    out = [Fraction(0)] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        for j, b in enumerate(q):
            out[i + j] += a * b
    return tuple(out)


def padd(*ps) -> tuple:
    n = max(len(p) for p in ps)
    return tuple(sum((p[i] if i < len(p) else Fraction(0)) for p in ps) for i in range(n))


def pscale(c, p: tuple) -> tuple:
    return tuple(Fraction(c) * a for a in p)


def pderiv(p: tuple) -> tuple:
    """d/du."""
    return tuple(i * p[i] for i in range(1, len(p))) or (Fraction(0),)


U = (Fraction(0), Fraction(1))


def average(p: tuple, dim: int, weight_power: int = 0) -> Fraction:
    """<u^weight_power p(u)> over the reduced Maxwellian."""
    return sum((c * maxwell_u_moment(i + weight_power, dim) for i, c in enumerate(p)), Fraction(0))


def family_matrix(family: str, test: list, trial: list, alpha, x, dim: int, kmax: int = 3):
    """Matrix elements int (X psi_p) L[M X chi_q] for test polynomials ``test`` and trial polynomials
    ``trial`` (tuples in u) from the stored monomial elements; returns {(p2, p3, p4): matrix}.

    Family ``"S"`` is divided by d here (the stored ones are d D:D).
    """
    stored = {}
    nt, nr = len(test), len(trial)
    for pi, tp in enumerate(test):
        for qi, tq in enumerate(trial):
            for j, cj in enumerate(tp):
                if cj == 0:
                    continue
                for k, ck in enumerate(tq):
                    if ck == 0:
                        continue
                    name = f"{family}_{j}_{k}"
                    if family == "V" and j == 0:
                        continue  # momentum: exactly zero
                    if family == "T" and j == 0:
                        continue  # number of particles: exactly zero
                    for mono, v in moment(name, alpha, x, dim).items():
                        if any(mono[i] for i in range(kmax - 1, 3)):
                            continue  # a coefficient beyond a_kmax
                        m = stored.setdefault(mono, [[0.0] * nr for _ in range(nt)])
                        m[pi][qi] = m[pi][qi] + float(cj) * float(ck) * v
    scale = 1.0 / dim if family == "S" else 1.0
    return {mono: _stack(m, scale) for mono, m in stored.items()}


def _stack(m, scale):
    rows = [np.stack(np.broadcast_arrays(*row), axis=-1) for row in m]
    return scale * np.stack(rows, axis=-2)
