"""Deterministic quadrature of the collision integrals of :mod:`deltagas.verify.integrals`.

Coordinates
-----------
With C = (c1 + c2)/2 and g = c1 - c2 (unit Jacobian) the product of reduced Maxwellians factorises into
two normal densities,

    M(c1) M(c2) dc1 dc2 = N(C; 0, I/4) N(g; 0, I) dC dg,

so Coll[F] = E_{C, g}[ int dsigma Theta(-g . sigma) |g . sigma| F ].  Every integrand is a function of dot
products only (invariant under O(d)), so the direction of g is fixed to e1 and |g| = r carries the chi
density p_d(r) = r^(d-1) exp(-r^2/2) / (2^(d/2-1) Gamma(d/2)).  The remaining rules:

* r: Gauss-Legendre with ``order`` nodes on [0, L], L = :data:`RADIAL_CUTOFF` (the neglected tail is
  below exp(-L^2/2) r^15 ~ 1e-28 of the integral);
* sigma, d = 2: sigma = (cos t, sin t), t on the half circle (pi/2, 3pi/2) where g . sigma < 0,
  Gauss-Legendre with ``order`` nodes;
* sigma, d = 3: sigma = (u, (1-u^2)^(1/2) cos p, (1-u^2)^(1/2) sin p), dsigma = du dp, u in (-1, 0),
  Gauss-Legendre with ``order`` nodes in u.  The azimuth p is integrated exactly: a rotation about e1
  moves sigma(u, p) to sigma(u, 0) and is absorbed by the isotropic C-average, giving a factor 2 pi;
* C: tensor Gauss-Hermite with :data:`HERMITE_ORDER` = 7 nodes per axis, exact for the polynomials of
  degree <= 13 in C that occur (degree <= 12).  For d = 3 the C_3 -> -C_3 reflection (which fixes g and
  sigma(u, 0)) folds the third axis onto its 4 non-negative nodes.

The actual vectors c1 = C + g/2, c2 = C - g/2 and sigma are built on this grid and passed to
:func:`deltagas.model.collide`; nothing of the symbolic algebra is used.  The result is the value at
2 n nodes, with error bar |Q(n) - Q(2n)| + 1e-13 * sum |w F| (a round-off floor on the scale of the sum).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .. import config
from ..model import collide
from ._common import IntegralResult, check_count, check_point, result_from_integral
from .integrals import INTEGRANDS, Pair, get_quantity

#: Upper end of the relative-speed interval [0, L] (in units of v0).
RADIAL_CUTOFF = 14.0
#: Gauss-Hermite nodes per axis of the centre-of-mass velocity (exact to degree 13).
HERMITE_ORDER = 7
#: Relative round-off floor of the error bar (times sum |w F|).
ROUNDOFF = 1e-13
#: Points per vectorised block (small enough to stay in cache: ~ a few arrays of BLOCK x d doubles).
BLOCK = 1 << 14


@lru_cache(maxsize=16)
def _grid(dim: int, order: int, reduced: bool = True, hermite: int = HERMITE_ORDER):
    """Nodes and weights: outer (r, angle) grid -> g, sigma, weight; inner C grid -> C, weight.

    The outer weight includes p_d(r), |g . sigma| and the angular measure; the inner weights sum to 1.
    ``reduced=False`` (d = 3) integrates the azimuth of sigma by Gauss-Legendre on [0, 2 pi) with
    ``order`` nodes and keeps the full C_3 axis instead of using the two symmetries -- a check of them.
    """
    x, w = np.polynomial.legendre.leggauss(order)
    r = 0.5 * RADIAL_CUTOFF * (x + 1.0)
    wr = 0.5 * RADIAL_CUTOFF * w
    pr = r ** (dim - 1) * np.exp(-0.5 * r * r) / (2.0 ** (dim / 2 - 1) * math.gamma(dim / 2))
    if dim == 2:
        t = math.pi + 0.5 * math.pi * x  # (pi/2, 3pi/2)
        wa = 0.5 * math.pi * w
        sig = np.stack([np.cos(t), np.sin(t)], axis=-1)
    elif reduced:
        u = 0.5 * (x - 1.0)  # (-1, 0)
        wa = 0.5 * w * 2.0 * math.pi  # du, times the exact azimuthal integral
        sig = np.stack([u, np.sqrt(1.0 - u * u), np.zeros_like(u)], axis=-1)
    else:
        u = np.repeat(0.5 * (x - 1.0), order)
        ph = np.tile(math.pi * (x + 1.0), order)  # [0, 2 pi)
        wa = np.repeat(0.5 * w, order) * np.tile(math.pi * w, order)
        st = np.sqrt(1.0 - u * u)
        sig = np.stack([u, st * np.cos(ph), st * np.sin(ph)], axis=-1)
    # outer product (r, angle)
    na = len(wa)
    rr = np.repeat(r, na)
    w_out = np.repeat(wr * pr, na) * np.tile(wa, order)
    sig_out = np.tile(sig, (order, 1))
    g_out = np.zeros((order * na, dim))
    g_out[:, 0] = rr
    w_out = w_out * np.abs(np.sum(g_out * sig_out, axis=-1))  # |g . sigma|, with Theta(-g . sigma) = 1
    # centre-of-mass velocity C ~ N(0, I/4): C_i = x_i / sqrt(2), weights w_i / sqrt(pi)
    hx, hw = np.polynomial.hermite.hermgauss(hermite)
    cx, cw = hx / math.sqrt(2.0), hw / math.sqrt(math.pi)
    axes = [(cx, cw)] * dim
    if dim == 3 and reduced:
        keep = cx >= 0.0
        folded = np.where(np.isclose(cx[keep], 0.0, atol=1e-14), 1.0, 2.0) * cw[keep]
        axes[2] = (cx[keep], folded)
    mesh = np.meshgrid(*[a[0] for a in axes], indexing="ij")
    wmesh = np.meshgrid(*[a[1] for a in axes], indexing="ij")
    c_in = np.stack([m.ravel() for m in mesh], axis=-1)
    w_in = np.prod(np.stack([m.ravel() for m in wmesh], axis=-1), axis=-1)
    for a in (g_out, sig_out, w_out, c_in, w_in):
        a.setflags(write=False)
    return g_out, sig_out, w_out, c_in, w_in


def _integrate_blocks(keys, points, dim, order, lo_hi, fine, reduced=True):
    """Weighted sums over the outer-grid rows ``lo_hi`` (a list of (lo, hi)); see :func:`_integrate`."""
    g, sig, w_out, c_in, w_in = _grid(dim, order, reduced)
    nk = len(keys)
    acc = np.zeros((len(points), nk, 2))
    absacc = np.zeros((len(points), nk, 2))
    for lo, hi in lo_hi:
        gb = g[lo:hi, None, :]
        c1 = c_in[None, :, :] + 0.5 * gb  # c1 = C + g/2
        c2 = c_in[None, :, :] - 0.5 * gb  # c2 = C - g/2
        s = sig[lo:hi, None, :]
        pre = Pair(c1, c2, None, None, dim)
        wo = w_out[lo:hi]
        for i, (alpha, delta_star) in enumerate(points):
            c1p, c2p = collide(c1, c2, s, alpha, delta_star)  # (2.7)-(2.8)
            pair = pre.after(c1p, c2p)
            for j, k in enumerate(keys):
                for p, f in enumerate(INTEGRANDS[k](pair)):
                    acc[i, j, p] += wo @ (f @ w_in)
                    if fine:
                        absacc[i, j, p] += wo @ (np.abs(f) @ w_in)
    return acc, absacc


def _integrate(keys, points, dim, order, fine=True, reduced=True):
    """Coll[F] of the integrands ``keys`` at several points ``[(alpha, delta_star), ...]``, one order.

    The grid (and the pre-collisional invariants) are built once per block of :data:`BLOCK` points and
    shared by the points; :func:`deltagas.model.collide` is called for every point.  Returns arrays
    ``values[point, key, part]`` and (if ``fine``) ``scale[point, key, part]`` = sum |w F|, the scale of
    the round-off floor.
    """
    _, _, w_out, _, w_in = _grid(dim, order, reduced)
    step = max(1, BLOCK // len(w_in))
    blocks = [(lo, min(lo + step, len(w_out))) for lo in range(0, len(w_out), step)]
    return _integrate_blocks(keys, points, dim, order, blocks, fine, reduced)


def integrate_many(keys, points, dim, order=None, *, reduced=True):
    """Quadrature of several raw integrands at several points, at ``order`` and ``2 order`` nodes.

    Parameters
    ----------
    keys : iterable of str
        Integrand names of :data:`deltagas.verify.integrals.INTEGRANDS`.
    points : sequence of (alpha, delta_star)
        Validated points (reduced units).
    dim : int
    order : int, default ``config.QUADRATURE_ORDER``
        Gauss-Legendre order n of the radial and polar rules.
    reduced : bool, default True
        Use the azimuthal and C_3-reflection symmetries (d = 3); False integrates the azimuth by
        Gauss-Legendre and keeps the full C grid (slower; a check of the reduction).

    Returns
    -------
    list of dict
        Per point ``{key: (values[2], errors[2])}``: the a2^0 and a2^1 parts of Coll[F] at 2 n nodes and
        their error bars |Q(n) - Q(2n)| + ROUNDOFF * sum |w F|.
    """
    order = check_count(config.QUADRATURE_ORDER if order is None else order, "order", 2)
    keys = tuple(dict.fromkeys(keys))
    for k in keys:
        if k not in INTEGRANDS:
            raise ValueError(f"unknown integrand {k!r}; known: {tuple(INTEGRANDS)}")
    points = [(float(a), float(x)) for a, x in points]
    coarse, _ = _integrate(keys, points, dim, order, fine=False, reduced=reduced)
    fine, scale = _integrate(keys, points, dim, 2 * order, fine=True, reduced=reduced)
    err = np.abs(coarse - fine) + ROUNDOFF * scale
    return [{k: (fine[i, j].copy(), err[i, j].copy()) for j, k in enumerate(keys)} for i in range(len(points))]


def integrate(keys, alpha, delta_star, dim, order=None):
    """:func:`integrate_many` at one point: ``{key: (values[2], errors[2])}``."""
    return integrate_many(keys, [(alpha, delta_star)], dim, order)[0]


def quadrature(quantity, alpha, delta_star, dim, order=None) -> IntegralResult:
    """Independent value of a seed quantity by deterministic quadrature of its collision integral.

    Parameters
    ----------
    quantity : str
        ``"zeta0"`` (ap1.13), ``"A0"``, ``"A1"`` (ap1.15)-(ap1.16), ``"B0"``, ``"B1"`` (ap1.17)-(ap1.18),
        ``"nu_eta"`` (ap2.5), ``"nu_kappa"`` (ap2.6), ``"zeta1"`` (ap3.6), ``"chi"`` (ap3.7), or the
        controls ``"momentum"`` (2.11) and ``"momentum1"``.
    alpha : float
        Restitution coefficient, 0 < alpha <= 1.
    delta_star : float
        Delta* >= 0.
    dim : int
        2 or 3.
    order : int, default ``config.QUADRATURE_ORDER``
        Gauss-Legendre order n of the radial and angular rules; the value is taken at 2 n and the error
        bar is |Q(n) - Q(2n)| plus a round-off floor.

    Returns
    -------
    IntegralResult
        Unpacks as ``q0, q1, err0, err1``.
    """
    q, alpha, delta_star, dim = check_point(quantity, alpha, delta_star, dim)
    order = check_count(config.QUADRATURE_ORDER if order is None else order, "order", 2)
    values, errors = integrate((q.integrand,), alpha, delta_star, dim, order)[q.integrand]
    return result_from_integral(q, values, errors, alpha, delta_star, dim, "quadrature", {"order": order})


def quadrature_all(quantities, alpha, delta_star, dim, order=None) -> dict:
    """:func:`quadrature` of several quantities at one point, sharing the integrals (zeta0, A0, A1, ...)."""
    qs = [get_quantity(name) for name in quantities]
    _, alpha, delta_star, dim = check_point(qs[0].name if qs else "zeta0", alpha, delta_star, dim)
    order = check_count(config.QUADRATURE_ORDER if order is None else order, "order", 2)
    raw = integrate([q.integrand for q in qs], alpha, delta_star, dim, order)
    return {
        q.name: result_from_integral(q, *raw[q.integrand], alpha, delta_star, dim, "quadrature",
                                     {"order": order})
        for q in qs
    }


def integrate_function(fn, alpha, delta_star, dim, order=None, hermite: int = 11):
    """Coll[F] of an arbitrary integrand by the same quadrature: ``fn(c1, c2, c1p, c2p)`` returns an array
    (..., P) of P parts (e.g. the a-monomial parts of a Sonine moment).  ``hermite`` nodes per axis of the
    centre-of-mass velocity (exact to degree 2 hermite - 1: 11 covers the degree-20 integrands of the
    second-Sonine theory).  Returns (values (P,), errors (P,)) at 2 ``order`` with |Q(n) - Q(2n)| + round-off."""
    order = check_count(config.QUADRATURE_ORDER if order is None else order, "order", 2)
    out = []
    for n in (order, 2 * order):
        g, sig, w_out, c_in, w_in = _grid(dim, n, True, hermite)
        step = max(1, BLOCK // len(w_in))
        acc = absacc = 0.0
        for lo in range(0, len(w_out), step):
            hi = min(lo + step, len(w_out))
            gb = g[lo:hi, None, :]
            c1, c2 = c_in[None, :, :] + 0.5 * gb, c_in[None, :, :] - 0.5 * gb
            c1p, c2p = collide(c1, c2, sig[lo:hi, None, :], alpha, delta_star)  # (2.7)-(2.8)
            f = np.asarray(fn(c1, c2, c1p, c2p))
            acc = acc + np.einsum("i,ijp,j->p", w_out[lo:hi], f, w_in)
            absacc = absacc + np.einsum("i,ijp,j->p", w_out[lo:hi], np.abs(f), w_in)
        out.append((acc, absacc))
    (q1, _), (q2, scale) = out
    return q2, np.abs(q2 - q1) + ROUNDOFF * scale
