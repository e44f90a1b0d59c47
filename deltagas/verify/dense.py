"""Independent evaluation of the collision integrals of the Enskog theory (:mod:`deltagas.theory.enskog`).

Every shape function of the dense theory (the collisional transfer b_eta, b_kappa, g_eta, g_kappa, k_bulk,
the density sources s_eta, s_kappa, s_mu, r_b2 through t, the Euler part z_u0 and the pressure bracket B) is
a constant times one collision integral

    Coll_w[F] = int dc1 dc2 M(c1) M(c2) int dsigma Theta(-c12 . sigma) F(c1, c2, c1', c2', sigma),

in the seed's reduced units and sign convention (sigma from particle 2 to particle 1, approaching when
c12 . sigma < 0, (c1', c2') from :func:`deltagas.model.collide`).  Unlike :mod:`.integrals` no factor
|c12 . sigma| is implied: each integrand carries its own powers of s = |c12 . sigma|.  The derivation of the
integrands is docs/enskog.md; the table is ``DENSE``.

The integrands are written twice, independently of the closed forms:

* numerically (NumPy, for :func:`montecarlo_dense`), straight from the definitions with the weights
  phi0 = 1 + a2 S2(c^2), w(c) (the gradient of f^(0), c w = grad(M phi0)/M) and tau(c) (T d f^(0)/dT over M);
* symbolically (sympy, :func:`symbolic_dense`), in the frame of :mod:`.symbolic` (general d).

Each shape function is linear in a2 and in xi = Delta* da2/dDelta* (products a2 xi and a2^2 dropped, as in
the seed's first Sonine approximation); the three parts (1, a2, xi) are compared separately.  The Monte
Carlo estimator samples c1, c2 ~ N(0, I/2) and sigma uniform on the approaching hemisphere, weight
|S^(d-1)|/2; the a2 and xi parts are extracted from the integrand by exact central differences (the
integrands are at most quadratic in a2 and linear in xi).  ``K_raw`` checks the integration by parts behind
g_eta: the Monte Carlo integrates the collisional transfer of the f^(0) velocity gradient *before* it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np

from .._results import ResultMixin
from .._validation import check_alpha, check_delta_star, check_dim
from ..model import collide
from ..theory import enskog as E
from .montecarlo import _sphere_area, draw_pairs, sample_mean, stream
from ._common import check_count

PARTS = ("1", "a2", "xi")


def _omega(d):
    """omega_d = n sigma^d / phi = 2^d Gamma(d/2 + 1) / pi^(d/2)."""
    return 2.0**d * math.gamma(d / 2 + 1) / math.pi ** (d / 2)


def _pi_factor(d):
    """Pi_d = pi^((d-1)/2) / Gamma(d/2), the normalisation of the symbolic integrals."""
    return math.pi ** ((d - 1) / 2) / math.gamma(d / 2)


# ------------------------------------------------------------------------------------ numerical side
class _Batch:
    """Velocities of a batch of colliding pairs and the weights of f^(0) and its derivatives."""

    def __init__(self, c1, c2, sig, alpha, x, dim):
        self.c1, self.c2, self.sig, self.d = c1, c2, sig, dim
        self.s = -np.sum((c1 - c2) * sig, axis=-1)  # |c12 . sigma| > 0
        self.eps = 0.5 * (1.0 + alpha) * self.s + x  # the normal kick, (2.7)-(2.8)
        self.c1p, self.c2p = collide(c1, c2, sig, alpha, x)

    @staticmethod
    def dot(a, b):
        return np.sum(a * b, axis=-1)

    def s2(self, q):
        d = self.d
        return d * (d + 2) / 8.0 - 0.5 * (d + 2) * q + 0.5 * q * q

    def phi0(self, c, a2):
        return 1.0 + a2 * self.s2(self.dot(c, c))

    def w(self, c, a2):
        q = self.dot(c, c)
        return -2.0 * self.phi0(c, a2) + 2.0 * a2 * (q - 0.5 * (self.d + 2))

    def tau(self, c, a2, xi):
        q = self.dot(c, c)
        return -0.5 * (self.d * self.phi0(c, a2) + q * self.w(c, a2) + xi * self.s2(q))

    def h(self, c):
        q = self.dot(c, c)
        return (q - 0.5 * (self.d + 2))[..., None] * c


def _n_B(b, a2, xi):
    return b.phi0(b.c1, a2) * b.phi0(b.c2, a2) * b.s * b.eps


def _n_b_eta(b, a2, xi):
    d, dot, sg = b.d, b.dot, b.sig
    q1, q2 = dot(b.c1, b.c1), dot(b.c2, b.c2)
    return b.s * b.eps * (b.phi0(b.c1, a2) * (dot(sg, b.c2) ** 2 - q2 / d)
                          + b.phi0(b.c2, a2) * (dot(sg, b.c1) ** 2 - q1 / d))


def _n_K_raw(b, a2, xi):
    dot, sg = b.dot, b.sig
    return b.s * b.eps * (b.w(b.c1, a2) * b.phi0(b.c2, a2) * dot(sg, b.c1)
                          - b.phi0(b.c1, a2) * b.w(b.c2, a2) * dot(sg, b.c2))


def _n_k_bulk(b, a2, xi):
    q1, q2 = b.dot(b.c1, b.c1), b.dot(b.c2, b.c2)
    return b.s * b.eps * (b.phi0(b.c1, a2) * b.s2(q2) + b.s2(q1) * b.phi0(b.c2, a2))


def _dd(b, a, u, e):
    """D(a) : [u (x) e] = (a.u)(a.e) - a^2 (u.e)/d."""
    return b.dot(a, u) * b.dot(a, e) - b.dot(a, a) * b.dot(u, e) / b.d


def _n_s_eta(b, a2, xi):
    return (b.s * b.phi0(b.c1, a2) * b.w(b.c2, a2)
            * (_dd(b, b.c1p, b.c2, b.sig) - _dd(b, b.c1, b.c2, b.sig)))


def _dh_sigma(b):
    return b.dot(b.sig, b.h(b.c1p) - b.h(b.c1))


def _n_s_kappa(b, a2, xi):
    return b.s * b.phi0(b.c1, a2) * b.tau(b.c2, a2, xi) * _dh_sigma(b)


def _n_s_mu(b, a2, xi):
    return b.s * b.phi0(b.c1, a2) * b.phi0(b.c2, a2) * _dh_sigma(b)


def _heat_kick(b):
    return b.eps * b.dot(b.sig, b.c1) + 0.5 * b.eps * b.eps


def _n_b_kappa(b, a2, xi):
    return b.s * _heat_kick(b) * (b.phi0(b.c1, a2) * b.dot(b.sig, b.h(b.c2))
                                  + b.phi0(b.c2, a2) * b.dot(b.sig, b.h(b.c1)))


def _n_g_kappa(b, a2, xi):
    return b.s * _heat_kick(b) * (b.tau(b.c1, a2, xi) * b.phi0(b.c2, a2)
                                  - b.phi0(b.c1, a2) * b.tau(b.c2, a2, xi))


def _grad_u_weight(b, a2):
    return b.s * b.phi0(b.c1, a2) * b.w(b.c2, a2) * b.dot(b.sig, b.c2)


def _n_z_u0(b, a2, xi):
    de = 0.5 * (b.dot(b.c1p, b.c1p) + b.dot(b.c2p, b.c2p) - b.dot(b.c1, b.c1) - b.dot(b.c2, b.c2))
    return _grad_u_weight(b, a2) * de


def _n_t_trace(b, a2, xi):
    q1, q1p = b.dot(b.c1, b.c1), b.dot(b.c1p, b.c1p)
    return _grad_u_weight(b, a2) * (q1p * q1p - q1 * q1)


def _n_identity(b, a2, xi):
    return _grad_u_weight(b, a2) * (b.dot(b.c1p, b.c1p) - b.dot(b.c1, b.c1))


# ------------------------------------------------------------------------------------ symbolic side
class _Frame:
    """The integrand algebra of :mod:`.symbolic` (general or fixed d): vectors as (e1, e2, perp) tuples of
    polynomials in (x1, x2, R, st, g, x, Delta, alpha, a2, xi)."""

    def __init__(self, dim):
        import sympy as sp

        self.sp = sp
        self.d = d = sp.Symbol("d", positive=True) if dim is None else sp.Integer(dim)
        self.al, self.D, self.a2, self.xi = sp.symbols("alpha Delta a2 xi", real=True)
        x1, x2, R, st, g, x = sp.symbols("x1 x2 R st g x", real=True)
        self.R = R
        self.gens = (x1, x2, R, st, g, x, self.D, self.al, self.a2, self.xi)
        self.dom = sp.QQ.frac_field(d) if dim is None else sp.QQ
        P = self.P
        self.half = P(sp.Rational(1, 2))
        G = (P(x1), P(x2), P(1))  # the third slot multiplies G_perp: dot() turns it into |G_perp|^2 = R
        gv = (P(g), P(0), P(0))
        self.sig = (P(-x), P(st), P(0))
        self.s = P(g * x)
        self.eps = P((1 + self.al) / 2) * self.s + P(self.D)
        self.c1 = self.add(G, self.scale(self.half, gv))
        self.c2 = self.add(G, self.scale(self.half, gv), -1)
        self.c1p = self.add(self.c1, self.scale(self.eps, self.sig))
        self.c2p = self.add(self.c2, self.scale(self.eps, self.sig), -1)

    def P(self, e):
        return self.sp.Poly(e, *self.gens, domain=self.dom)

    def dot(self, u, v):
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2] * self.P(self.R)

    def add(self, u, v, c=1):
        return tuple(a + self.P(c) * b for a, b in zip(u, v))

    def scale(self, a, v):
        return tuple(a * vi for vi in v)

    def s2(self, q):
        d, P = self.d, self.P
        return P(d * (d + 2) / 8) - P((d + 2) / self.sp.Integer(2)) * q + self.half * q * q

    def phi0(self, c):
        return self.P(1) + self.P(self.a2) * self.s2(self.dot(c, c))

    def w(self, c):
        q = self.dot(c, c)
        return self.P(-2) * self.phi0(c) + self.P(2 * self.a2) * (q - self.P((self.d + 2) / self.sp.Integer(2)))

    def tau(self, c):
        q = self.dot(c, c)
        return self.P(-self.sp.Rational(1, 2)) * (self.P(self.d) * self.phi0(c) + q * self.w(c)
                                                   + self.P(self.xi) * self.s2(q))

    def h(self, c):
        q = self.dot(c, c)
        return self.scale(q - self.P((self.d + 2) / self.sp.Integer(2)), c)

    def linear(self, F):
        """Drop a2^2, a2 xi and xi^2 (first Sonine)."""
        sp = self.sp
        keep = {m: c for m, c in F.terms() if m[8] + m[9] <= 1}
        return sp.Poly.from_dict(keep, *self.gens, domain=self.dom) if keep else self.P(0)


def _sym_integrand(name, f: _Frame):
    dot, c1, c2, c1p, c2p, sg, s, eps = f.dot, f.c1, f.c2, f.c1p, f.c2p, f.sig, f.s, f.eps
    P, d = f.P, f.d
    q1, q2, q1p, q2p = dot(c1, c1), dot(c2, c2), dot(c1p, c1p), dot(c2p, c2p)

    def dd(a, u, e):
        return dot(a, u) * dot(a, e) - dot(a, a) * dot(u, e) / P(d)

    dh = dot(sg, tuple(a - b for a, b in zip(f.h(c1p), f.h(c1))))
    kick = eps * dot(sg, c1) + f.half * eps * eps
    gu = s * f.phi0(c1) * f.w(c2) * dot(sg, c2)
    table = {
        "B": lambda: f.phi0(c1) * f.phi0(c2) * s * eps,
        "b_eta": lambda: s * eps * (f.phi0(c1) * (dot(sg, c2) ** 2 - q2 / P(d)) + f.phi0(c2) * (dot(sg, c1) ** 2 - q1 / P(d))),
        "g_eta": lambda: s * eps * (f.w(c1) * f.phi0(c2) * dot(sg, c1) - f.phi0(c1) * f.w(c2) * dot(sg, c2)),
        "k_bulk": lambda: s * eps * (f.phi0(c1) * f.s2(q2) + f.s2(q1) * f.phi0(c2)),
        "s_eta": lambda: s * f.phi0(c1) * f.w(c2) * (dd(c1p, c2, sg) - dd(c1, c2, sg)),
        "s_kappa": lambda: s * f.phi0(c1) * f.tau(c2) * dh,
        "s_mu": lambda: s * f.phi0(c1) * f.phi0(c2) * dh,
        "b_kappa": lambda: s * kick * (f.phi0(c1) * dot(sg, f.h(c2)) + f.phi0(c2) * dot(sg, f.h(c1))),
        "g_kappa": lambda: s * kick * (f.tau(c1) * f.phi0(c2) - f.phi0(c1) * f.tau(c2)),
        "z_u0": lambda: gu * f.half * (q1p + q2p - q1 - q2),
        "t_trace": lambda: gu * (q1p * q1p - q1 * q1),
        "identity": lambda: gu * (q1p - q1),
    }
    return table[name]()


# ------------------------------------------------------------------------------------- the registry
@dataclass(frozen=True)
class DenseIntegral:
    """One shape function of the Enskog theory and the collision integral that defines it.

    ``closed(alpha, x, a2, xi, d)``: the closed form (:mod:`deltagas.theory.enskog`); ``factor(d)``: the
    constant c with closed form = c Coll_w[integrand]; ``numeric``: the NumPy integrand ``(batch, a2, xi)``.
    """

    name: str
    equation: str
    closed: Callable
    factor: Callable
    numeric: Callable
    description: str


def _mk(name, eq, closed, factor, numeric, desc):
    return DenseIntegral(name, eq, closed, factor, numeric, desc)


DENSE: dict[str, DenseIntegral] = {q.name: q for q in (
    _mk("B", "(E.4)", lambda a, x, a2, xi, d: E.pressure_bracket(a, x, a2),
        lambda d: math.gamma(d / 2) / math.pi ** (d / 2), _n_B, "collisional pressure bracket B"),
    _mk("b_eta", "(E.27)", lambda a, x, a2, xi, d: E.eta_collisional(a, x, a2, d),
        lambda d: 2.0 * _omega(d) / ((d - 1) * (d + 2)), _n_b_eta, "collisional transfer of the kinetic stress"),
    _mk("g_eta", "(E.25)", lambda a, x, a2, xi, d: E.eta_gradient(a, x, a2, d),
        lambda d: 2.0 * math.sqrt(2.0) * _pi_factor(d) * _omega(d) ** 2 / (d * (d + 2) ** 2), _n_K_raw,
        "shear viscosity of the f^(0) velocity-gradient transfer (before the integration by parts)"),
    _mk("k_bulk", "(E.28)", lambda a, x, a2, xi, d: E.bulk_b2(a, x, a2, d),
        lambda d: -4.0 * math.sqrt(2.0) * _pi_factor(d) * _omega(d) / (d * d * (d + 2)), _n_k_bulk,
        "bulk viscosity carried by Tr C (per b2)"),
    _mk("s_eta", "(E.22)", lambda a, x, a2, xi, d: E.eta_source_density(a, x, a2, d),
        lambda d: -2.0 * _omega(d) / ((d - 1) * (d + 2)), _n_s_eta, "density source of (2.28)"),
    _mk("s_kappa", "(E.35)", lambda a, x, a2, xi, d: E.kappa_source_density(a, x, a2, xi, d),
        lambda d: 4.0 * _omega(d) / (d * (d + 2)), _n_s_kappa, "density source of (2.29)"),
    _mk("s_mu", "(E.36)", lambda a, x, a2, xi, d: E.mu_source_density(a, x, a2, d),
        lambda d: 4.0 * _omega(d) / (d * (d + 2)), _n_s_mu, "density source of (2.30)"),
    _mk("b_kappa", "(E.38)", lambda a, x, a2, xi, d: E.kappa_collisional(a, x, a2, d),
        lambda d: 4.0 * _omega(d) / (d * (d + 2)), _n_b_kappa, "collisional transfer of the kinetic heat flux"),
    _mk("g_kappa", "(E.39)", lambda a, x, a2, xi, d: E.kappa_gradient(a, x, a2, xi, d),
        lambda d: -(2.0**3.5) * (d - 1) * _pi_factor(d) * _omega(d) ** 2 / (d * d * (d + 2) ** 2), _n_g_kappa,
        "heat conductivity of the f^(0) temperature-gradient transfer"),
    _mk("z_u0", "(E.45)", lambda a, x, a2, xi, d: E.zeta_u_gradient(a, x, a2, d),
        lambda d: -2.0 * _omega(d) / (d * d), _n_z_u0, "Euler cooling from the f^(0) velocity gradient"),
    _mk("t_trace", "(E.47)", lambda a, x, a2, xi, d: E.trace_transfer(a, x, a2, d),
        lambda d: _omega(d) / (d * 2.0 ** (d - 1)), _n_t_trace, "c^4 moment of the transfer term of Tr C"),
    _mk("identity", "(E.46)",
        lambda a, x, a2, xi, d: -d * 2.0 ** (d - 1) * E.pressure_bracket(a, x, a2)
        - 0.5 * d * d * E.zeta_u_gradient(a, x, a2, d),
        _omega, _n_identity, "energy moment of the transfer term: -d (Z-1) - (d^2/2) zeta_U0 per phi chi"),
)}


def get_dense(name) -> DenseIntegral:
    if name not in DENSE:
        raise ValueError(f"quantity must be one of {tuple(DENSE)}, got {name!r}")
    return DENSE[name]


def closed_parts(name, alpha, delta_star, dim) -> tuple:
    """The (1, a2, xi) parts of a closed form at one point (exact: the closed forms are linear in both)."""
    q = get_dense(name)
    f = lambda a2, xi: float(q.closed(alpha, delta_star, a2, xi, dim))  # noqa: E731
    c = f(0.0, 0.0)
    return c, f(1.0, 0.0) - c, f(0.0, 1.0) - c


# ------------------------------------------------------------------------------------- Monte Carlo
@dataclass
class DenseResult(ResultMixin):
    """Closed form and independent value of one dense shape function at one point, per part (1, a2, xi)."""

    quantity: str
    method: str
    dim: int
    alpha: float
    delta_star: float
    closed: tuple
    values: tuple
    errors: tuple
    settings: dict

    def deviations(self) -> tuple:
        """|closed - value| / error per part (inf where the error is 0 and they differ)."""
        out = []
        for c, v, e in zip(self.closed, self.values, self.errors):
            out.append(abs(c - v) / e if e > 0 else (0.0 if c == v else math.inf))
        return tuple(out)


def _parts_of(fn, b):
    f00 = fn(b, 0.0, 0.0)
    fa = 0.5 * (fn(b, 1.0, 0.0) - fn(b, -1.0, 0.0))  # exact: at most quadratic in a2
    fx = 0.5 * (fn(b, 0.0, 1.0) - fn(b, 0.0, -1.0))  # exact: linear in xi
    return np.stack([f00, fa, fx])


def montecarlo_dense(name, alpha, delta_star, dim, samples=400_000, seed=0) -> DenseResult:
    """Monte Carlo value of a dense shape function (all three parts) beside its closed form."""
    q = get_dense(name)
    alpha, dim = check_alpha(alpha), check_dim(dim)
    x = float(check_delta_star(delta_star))
    samples = check_count(samples, "samples", 2)
    rng = stream(seed, "dense_" + name, alpha, x, dim)
    area_half = 0.5 * _sphere_area(dim)

    def batch(m):
        c1, c2, sig, _ = draw_pairs(rng, m, dim)
        return area_half * _parts_of(q.numeric, _Batch(c1, c2, sig, alpha, x, dim))

    mean, err = sample_mean(batch, samples, 3)
    k = q.factor(dim)
    return DenseResult(quantity=name, method="montecarlo", dim=dim, alpha=alpha, delta_star=x,
                       closed=closed_parts(name, alpha, x, dim), values=tuple(float(v) for v in k * mean),
                       errors=tuple(float(e) for e in abs(k) * err), settings={"samples": samples, "seed": seed})


# ------------------------------------------------------------------------------------- quadrature
def quadrature_dense(name, alpha, delta_star, dim, order=None) -> DenseResult:
    """Deterministic value of a dense shape function (all three parts) beside its closed form, on the grid of
    :mod:`.quadrature` (whose outer weight carries |c12 . sigma|: every dense integrand has that factor, see
    ``DENSE``), at ``order`` and ``2 order`` nodes; the error bar is the difference plus a round-off floor."""
    from .. import config
    from .quadrature import BLOCK, ROUNDOFF, _grid

    q = get_dense(name)
    alpha, dim = check_alpha(alpha), check_dim(dim)
    x = float(check_delta_star(delta_star))
    order = check_count(config.QUADRATURE_ORDER if order is None else order, "order", 2)

    def integral(n):
        g, sig, w_out, c_in, w_in = _grid(dim, n, True)
        step = max(1, BLOCK // len(w_in))
        acc, scale = np.zeros(3), np.zeros(3)
        for lo in range(0, len(w_out), step):
            hi = min(lo + step, len(w_out))
            gb = g[lo:hi, None, :]
            c1, c2 = c_in[None, :, :] + 0.5 * gb, c_in[None, :, :] - 0.5 * gb
            sg = np.broadcast_to(sig[lo:hi, None, :], c1.shape)
            b = _Batch(c1, c2, sg, alpha, x, dim)
            f = _parts_of(q.numeric, b) / b.s  # the grid weight already holds s = |c12 . sigma|
            acc += np.einsum("k,pkj,j->p", w_out[lo:hi], f, w_in)
            scale += np.einsum("k,pkj,j->p", w_out[lo:hi], np.abs(f), w_in)
        return acc, scale

    coarse, _ = integral(order)
    fine, scale = integral(2 * order)
    k = q.factor(dim)
    err = abs(k) * (np.abs(fine - coarse) + ROUNDOFF * scale)
    return DenseResult(quantity=name, method="quadrature", dim=dim, alpha=alpha, delta_star=x,
                       closed=closed_parts(name, alpha, x, dim), values=tuple(float(v) for v in k * fine),
                       errors=tuple(float(e) for e in err), settings={"order": order})


# ------------------------------------------------------------------------------------- symbolic
@lru_cache(maxsize=None)
def symbolic_dense(name: str, dim: int | None = None):
    """The exact shape function as a sympy expression in alpha, Delta (= Delta*), a2, xi (and d when
    ``dim`` is None): factor(d) times the frame integral of its integrand (sympy required)."""
    import sympy as sp

    from .symbolic import frame_moment

    get_dense(name)
    f = _Frame(dim)
    poly = f.linear(_sym_integrand(name, f))
    val = frame_moment(poly, f.d, f.dom, f.gens)
    d = f.d
    pi_d = sp.pi ** ((d - 1) / 2) / sp.gamma(d / 2)
    omega = 2**d * sp.gamma(d / 2 + 1) / sp.pi ** (d / 2)
    factor = {
        "B": sp.gamma(d / 2) / sp.pi ** (d / 2),
        "b_eta": 2 * omega / ((d - 1) * (d + 2)),
        "g_eta": 2 * sp.sqrt(2) * pi_d * omega**2 / (d * (d + 2) ** 2),
        "k_bulk": -4 * sp.sqrt(2) * pi_d * omega / (d**2 * (d + 2)),
        "s_eta": -2 * omega / ((d - 1) * (d + 2)),
        "s_kappa": 4 * omega / (d * (d + 2)),
        "s_mu": 4 * omega / (d * (d + 2)),
        "b_kappa": 4 * omega / (d * (d + 2)),
        "g_kappa": -(2 ** sp.Rational(7, 2)) * (d - 1) * pi_d * omega**2 / (d**2 * (d + 2) ** 2),
        "z_u0": -2 * omega / d**2,
        "t_trace": omega / (d * 2 ** (d - 1)),
        "identity": omega,
    }[name]
    return sp.simplify(sp.expand(factor * pi_d * val))


def symbolic_parts(name, alpha, delta_star, dim) -> tuple:
    """The (1, a2, xi) parts of the exact shape function at one point, as floats."""
    import sympy as sp

    ex = symbolic_dense(name, dim)
    al, D, a2, xi = sp.symbols("alpha Delta a2 xi", real=True)
    sub = {al: alpha, D: delta_star}
    p0 = ex.subs({**sub, a2: 0, xi: 0})
    pa = sp.diff(ex, a2).subs({**sub, a2: 0, xi: 0})
    px = sp.diff(ex, xi).subs({**sub, a2: 0, xi: 0})
    return float(p0), float(pa), float(px)


# ------------------------------------------------------------------------------------- report
@dataclass
class DenseReport(ResultMixin):
    """Closed forms of the dense theory against Monte Carlo (and, with sympy, exact) values."""

    rows: list
    samples: int
    seed: int
    worst_sigma: float
    exact_max_abs: float

    def table(self) -> str:
        lines = [f"Enskog collision integrals: closed form vs Monte Carlo ({self.samples} samples), parts (1, a2, xi)",
                 f"{'quantity':<10} {'d':>2} {'alpha':>6} {'Delta*':>7}   part  closed           Monte Carlo "
                 f"         dev/sigma   |closed - exact|"]
        for r in self.rows:
            for p, c, v, e, dv, ex in zip(PARTS, r["closed"], r["values"], r["errors"], r["sigma"], r["exact"]):
                exs = "   -" if ex is None else f"{ex:9.2e}"
                lines.append(f"{r['quantity']:<10} {r['dim']:>2} {r['alpha']:6.3g} {r['delta_star']:7.3g}   "
                             f"{p:<4} {c: .10f}  {v: .10f} +- {e:.1e}  {dv:6.2f}      {exs}")
        lines.append(f"worst deviation {self.worst_sigma:.2f} sigma; largest |closed - exact| "
                     f"{self.exact_max_abs:.2e}")
        return "\n".join(lines)


def verify_dense(points=((0.8, 0.15), (0.5, 0.6), (1.0, 0.0)), dims=(2, 3), samples=400_000, seed=0,
                 exact=True) -> DenseReport:
    """Every dense shape function at ``points`` (alpha, Delta*) in ``dims``: closed form vs Monte Carlo and,
    if sympy is installed and ``exact``, vs the symbolic evaluation."""
    try:
        import sympy  # noqa: F401
    except ImportError:  # pragma: no cover
        exact = False
    rows, worst, exmax = [], 0.0, 0.0
    for d in dims:
        for name in DENSE:
            for a, x in points:
                r = montecarlo_dense(name, a, x, d, samples, seed)
                ex = [None] * 3
                if exact:
                    sym = symbolic_parts(name, a, x, d)
                    ex = [abs(c - s) for c, s in zip(r.closed, sym)]
                    exmax = max(exmax, max(ex))
                dev = r.deviations()
                worst = max(worst, max(dev))
                rows.append({"quantity": name, "dim": d, "alpha": a, "delta_star": x, "closed": r.closed,
                             "values": r.values, "errors": r.errors, "sigma": dev, "exact": ex})
    return DenseReport(rows=rows, samples=samples, seed=seed, worst_sigma=worst, exact_max_abs=exmax)
