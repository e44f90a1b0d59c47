"""Shear viscosity and heat conductivity of the elastic hard-disk/sphere Boltzmann gas beyond first Sonine.

The Chapman-Enskog equations of the elastic gas (alpha = 1, Delta = 0), L[A] = c (c^2 - (d+2)/2) f_M and
L[B] = (c c - c^2 I / d) f_M (c = V / v0, f_M = pi^(-d/2) exp(-c^2)), are solved by the Galerkin (Sonine)
method with N polynomials:

    A = c sum_{p=1..N} a_p S_p^(d/2)(c^2),    B = (c c - c^2 I/d) sum_{p=0..N-1} b_p S_p^(d/2+1)(c^2),

S_p^(m) the Sonine (associated Laguerre) polynomials.  The source projects onto the first polynomial only
(c^2 - (d+2)/2 = -S_1^(d/2)), so kappa_N / kappa_1 = M_11 (M^-1)_11 with the bracket matrix
M_pq = [c S_p, c S_q] (and eta_N / eta_1 = M_00 (M^-1)_00 with the tensor brackets).  kappa_1, eta_1 are the
elastic limits of (2.32)-(2.33), i.e. 1 in the seed's units: these ratios are the converged Boltzmann values
of kappa_bar and eta_bar of elastic disks/spheres as N grows.

Brackets: [F, G] = E_{C, g}[ int dsigma Theta(-g . sigma) |g . sigma| Delta F . Delta G ] (Delta F = F(c1') +
F(c2') - F(c1) - F(c2)), in the coordinates of :mod:`deltagas.verify.quadrature` (C = (c1 + c2)/2 ~ N(0, I/4),
g = c1 - c2 ~ N(0, I) fixed along e1 with its chi-distributed length; the azimuth of sigma about g absorbed by
the isotropic C-average in d = 3), evaluated by Gauss rules that are exact for the polynomials in C (Hermite)
and converge exponentially in |g| (Legendre on [0, 14]) and in the angle of sigma (Legendre in the angle,
where the integrand is a trigonometric polynomial).  Checked against the classical hard-sphere values
(Chapman and Cowling: eta 1.016, kappa 1.025) in tests/test_verify.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.special import eval_genlaguerre

from .._results import ResultMixin
from .._validation import check_dim
from .._version import __version__

RADIAL_CUTOFF = 14.0


@dataclass
class SoninePoint(ResultMixin):
    """eta_N / eta_1 and kappa_N / kappa_1 of the elastic gas for N = 1 .. ``orders`` (lists)."""

    dim: int
    orders: list
    eta_ratio: list
    kappa_ratio: list
    quadrature: dict
    version: str = __version__

    @property
    def eta(self) -> float:
        """The highest order's eta / eta_1."""
        return self.eta_ratio[-1]

    @property
    def kappa(self) -> float:
        """The highest order's kappa / kappa_1."""
        return self.kappa_ratio[-1]

    def table(self) -> str:
        lines = [f"elastic hard {'disks' if self.dim == 2 else 'spheres'}: Sonine series of eta and kappa "
                 f"(in units of the first approximation)", f"{'N':>3} {'eta_N/eta_1':>14} {'kappa_N/kappa_1':>16}"]
        for n, e, k in zip(self.orders, self.eta_ratio, self.kappa_ratio):
            lines.append(f"{n:>3} {e:>14.8f} {k:>16.8f}")
        return "\n".join(lines)


@lru_cache(maxsize=8)
def _grid(dim, n_hermite, n_radial, n_angle):
    x, w = np.polynomial.legendre.leggauss(n_radial)
    r = 0.5 * RADIAL_CUTOFF * (x + 1.0)
    wr = 0.5 * RADIAL_CUTOFF * w * r ** (dim - 1) * np.exp(-0.5 * r * r)
    xa, wa = np.polynomial.legendre.leggauss(n_angle)
    if dim == 2:  # sigma = (cos t, sin t), t in (pi/2, 3 pi/2): g . sigma < 0
        t = math.pi + 0.5 * math.pi * xa
        sig = np.stack([np.cos(t), np.sin(t)], axis=-1)
        ws = 0.5 * math.pi * wa
    else:  # sigma = (-cos p, sin p, 0), p in (0, pi/2); dsigma = sin p dp dphi, the azimuth gives 2 pi
        p = 0.25 * math.pi * (xa + 1.0)
        sig = np.stack([-np.cos(p), np.sin(p), np.zeros_like(p)], axis=-1)
        ws = 0.25 * math.pi * wa * np.sin(p) * 2.0 * math.pi
    hx, hw = np.polynomial.hermite.hermgauss(n_hermite)
    cx, cw = hx / math.sqrt(2.0), hw / math.sqrt(math.pi)  # N(0, 1/4) per axis
    mesh = np.meshgrid(*([cx] * dim), indexing="ij")
    wmesh = np.meshgrid(*([cw] * dim), indexing="ij")
    c_in = np.stack([m.ravel() for m in mesh], axis=-1)
    w_in = np.prod(np.stack([m.ravel() for m in wmesh], axis=-1), axis=-1)
    return r, wr, sig, ws, c_in, w_in


def _kappa_basis(c, dim, n):
    """c S_p^(d/2)(c^2), p = 1 .. n: shape (n, ..., d)."""
    c2 = np.sum(c * c, axis=-1)
    return np.stack([c * eval_genlaguerre(p, dim / 2, c2)[..., None] for p in range(1, n + 1)])


def _eta_basis(c, dim, n):
    """(c c - c^2 I/d) S_p^(d/2+1)(c^2), p = 0 .. n-1, flattened to d*d components: (n, ..., d*d)."""
    c2 = np.sum(c * c, axis=-1)
    t = c[..., :, None] * c[..., None, :] - (c2[..., None, None] / dim) * np.eye(dim)
    t = t.reshape(c.shape[:-1] + (dim * dim,))
    return np.stack([t * eval_genlaguerre(p, dim / 2 + 1, c2)[..., None] for p in range(n)])


def _brackets(dim, n, n_hermite, n_radial, n_angle):
    r, wr, sig, ws, c_in, w_in = _grid(dim, n_hermite, n_radial, n_angle)
    mk = np.zeros((n, n))
    me = np.zeros((n, n))
    for ri, wri in zip(r, wr):
        g = np.zeros(dim)
        g[0] = ri
        c1 = c_in + 0.5 * g
        c2 = c_in - 0.5 * g
        for s, wsi in zip(sig, ws):
            gn = float(g @ s)
            c1p = c1 - gn * s  # elastic: (2.7)-(2.8) with alpha = 1, Delta = 0
            c2p = c2 + gn * s
            w = wri * wsi * abs(gn) * w_in
            for basis, m in ((_kappa_basis, mk), (_eta_basis, me)):
                dA = basis(c1p, dim, n) + basis(c2p, dim, n) - basis(c1, dim, n) - basis(c2, dim, n)
                m += np.einsum("pic,qic,i->pq", dA, dA, w)
    return mk, me


def elastic_sonine_series(dim=2, orders=6, n_hermite=None, n_radial=64, n_angle=48) -> SoninePoint:
    """eta_N / eta_1 and kappa_N / kappa_1 of elastic hard disks (d = 2) or spheres (d = 3) for N = 1 ..
    ``orders`` Sonine polynomials (see the module docstring).  ``n_hermite`` defaults to exactness for the
    highest order (degree 4 N + 2 in C)."""
    dim = check_dim(dim)
    orders = int(orders)
    if not 1 <= orders <= 10:
        raise ValueError(f"orders must be in 1 .. 10, got {orders}")
    n_hermite = (2 * orders + 3) if n_hermite is None else int(n_hermite)
    mk, me = _brackets(dim, orders, n_hermite, n_radial, n_angle)
    eta, kap = [], []
    for n in range(1, orders + 1):
        kap.append(float(mk[0, 0] * np.linalg.inv(mk[:n, :n])[0, 0]))
        eta.append(float(me[0, 0] * np.linalg.inv(me[:n, :n])[0, 0]))
    return SoninePoint(dim=dim, orders=list(range(1, orders + 1)), eta_ratio=eta, kappa_ratio=kap,
                       quadrature={"hermite": n_hermite, "radial": n_radial, "angle": n_angle,
                                   "radial_cutoff": RADIAL_CUTOFF})
