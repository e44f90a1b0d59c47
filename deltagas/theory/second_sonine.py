"""Beyond the seed's first Sonine: f^(0) = f_M [1 + a2 S2 + a3 S3] and two Sonine polynomials in each
Chapman-Enskog function (derivation and checks: docs/second-sonine.md).

Homogeneous problem.  The c^(2p) moments (p = 2, 3) of (ap1.10), with M_p = <c^(2p)> = <u^p>_M (1 + sum_k
K_pk a_k / <u^p>_M), K_pk = <u^p S_k>_M, read

    (zeta0_bar / 2) sum_k K_pk Delta* a_k' = H_p(a) + p zeta0_bar(a) M_p(a) =: F_p(a),          (SS.1)

zeta0_bar(a) = -(2/d) H_1(a) (ap1.3), H_p the exact collision moments of :mod:`.sonine_moments` (quadratic in
a).  ``truncation`` says which powers of (a2, a3) are kept (Delta* a_k' counted as one power):
``"linear"`` (all first order: the seed's procedure of (ap1.14), singular where the Maxwellian cooling rate
vanishes), ``"quadratic"`` (a2^2 and a2 a3 kept, a3^2 dropped: a3 counted as second order) and ``"full"``
(the moment equations of the truncated distribution as they are).  At a3 = 0 the linear truncation of the
p = 2 equation is (ap1.14) itself.

Transport.  The shear function (ap1.36) as D(c) M [x0 + x1 L_1^(d/2+1)(c^2)], the heat functions (ap1.34)-
(ap1.35) as c M [x1 L_1^(d/2) + x2 L_2^(d/2)], Tr C (ap3.1) as M [b2 S2 + b3 S3] (``transport="two"``), or
the first polynomial only with every collision integral at the second-Sonine a2, a3 (``transport="one"``:
the seed's (2.28)-(2.30), (ap3.3)); Galerkin projection on the same polynomials gives, for y the vector of
coefficients, the singular linear systems

    (zeta0_bar/2) N Delta* y' + [(zeta0_bar/2) W + nu + ...] y = b,                               (SS.2)

whose normal solutions are found by :func:`deltagas.theory.normal.solve_normal` (vector form); at the
steady state they reduce to y = -Q^(-1) p, the generalisation of (4.1a)-(4.4).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cache

import numpy as np

from .. import config
from .._validation import check_formulas
from .base import DerivedFunction, NormalSolutions, Theory
from .normal import GridFunction, SingularLinearSystem, solve_normal_system
from .sonine import _pref
from .sonine_moments import (
    U,
    average,
    combine,
    family_matrix,
    laguerre,
    maxwell_u_moment,
    moment,
    padd,
    pderiv,
    pmul,
    pscale,
)

TRUNCATIONS = ("linear", "quadratic", "full")
#: Sonine polynomials per Chapman-Enskog function, by option name
TRANSPORTS = {"one": 1, "two": 2, "three": 3}
NAMES = ("a2", "a3")


def _names(kmax):
    return tuple(f"a{k}" for k in range(2, kmax + 1))


# ----------------------------------------------------------------------- polynomials in (a2, a3)
def _kept(mono, truncation, shift=0):
    q2, q3, q4 = mono
    deg = q2 + q3 + q4 + shift
    if truncation == "linear":
        return deg <= 1
    if q4 and deg > 1:
        return False  # a4 enters linearly only
    if truncation == "quadratic":
        return deg + q3 <= 2  # a3 counts as second order
    return True


def _pmul(p, q):
    out = {}
    for m1, v1 in p.items():
        for m2, v2 in q.items():
            m = tuple(i + j for i, j in zip(m1, m2))
            out[m] = out.get(m, 0.0) + v1 * v2
    return out


def _trunc(p, truncation, shift=0):
    return {m: v for m, v in p.items() if _kept(m, truncation, shift)}


def _peval(p, a):
    return combine(p, a)


def _pdiff(p, name):
    i = {"a2": 0, "a3": 1, "a4": 2}[name]
    out = {}
    for m, v in p.items():
        if m[i]:
            mm = list(m)
            mm[i] -= 1
            out[tuple(mm)] = out.get(tuple(mm), 0.0) + m[i] * v
    return out


# ------------------------------------------------------------------------- the homogeneous problem
@cache
def _k_matrix(dim, kmax=3):
    """K_pk = <u^p S_k>_M (rows p = 2 .. kmax; columns a2 .. a_kmax) and <u^p>_M."""
    ks = range(2, kmax + 1)
    k = np.array([[float(average(pmul(laguerre(kk, dim), (Fraction(0),) * p + (Fraction(1),)), dim))
                   for kk in ks] for p in ks])
    return k, np.array([float(maxwell_u_moment(p, dim)) for p in ks])


@dataclass(frozen=True)
class Homogeneous:
    """The moment equations (SS.1) at one (alpha, d), one truncation, as polynomials in (a2, a3)."""

    alpha: float
    dim: int
    truncation: str
    kmax: int = 3

    @property
    def names(self):
        return _names(self.kmax)

    def zeta(self, x, x_derivative=False):
        """zeta0_bar as {monomial: value} (ap1.3) with the exact H1 (quadratic in a); ``x_derivative``:
        Delta* d zeta0_bar/dDelta* at fixed a."""
        h1 = moment("H1", self.alpha, x, self.dim, x_derivative)
        return {m: -2.0 / self.dim * v for m, v in h1.items()}

    def zeta_kept(self, x, x_derivative=False):
        """zeta0_bar as kept by the truncation (linear: first order; quadratic: a2^2, a2 a3; full: all)."""
        return _trunc(self.zeta(x, x_derivative), self.truncation)

    def eps(self, x):
        """The leading coefficient zeta0_bar/2 of (SS.1), kept one order lower than F (it multiplies Delta* a')."""
        return {m: 0.5 * v for m, v in _trunc(self.zeta(x), self.truncation, shift=1).items()}

    def rows(self, x):
        """F_p(a) = H_p(a) + p zeta0_bar(a) M_p(a) of (SS.1), p = 2, 3, truncated (polynomials in a)."""
        K, up = _k_matrix(self.dim, self.kmax)
        z = self.zeta(x)
        rows = []
        for i, p in enumerate(range(2, self.kmax + 1)):
            hp = moment(f"H{p}", self.alpha, x, self.dim)
            mp = {(0, 0, 0): up[i]}
            for j in range(self.kmax - 1):
                mp[tuple(int(i2 == j) for i2 in range(3))] = K[i, j]
            f = dict(hp)
            for m, v in _pmul(z, mp).items():
                f[m] = f.get(m, 0.0) + p * v
            rows.append(_trunc(f, self.truncation))
        return rows

    def forcing(self, x):
        """K^(-1) F(a) as two polynomials in a (rows: the a2 and a3 equations)."""
        K, _ = _k_matrix(self.dim, self.kmax)
        rows = self.rows(x)
        kinv = np.linalg.inv(K)
        out = []
        n = self.kmax - 1
        for i in range(n):
            r = {}
            for j in range(n):
                for m, v in rows[j].items():
                    r[m] = r.get(m, 0.0) + kinv[i, j] * v
            out.append(r)
        return out

    def quasi_steady(self, x, iterations=12):
        """Solve F(a) = 0 (the derivative terms of (SS.1) dropped) by Newton from a = 0; exact at zeta0_bar = 0."""
        f = self.forcing(x)
        names = self.names
        jac = [[_pdiff(fi, n) for n in names] for fi in f]
        x = np.asarray(x)
        a = {n: 0.0 * x for n in names}
        for _ in range(iterations):
            m = _moments3(a)
            r = np.stack([np.broadcast_to(_peval(fi, m), x.shape) for fi in f], axis=-1)
            J = np.stack([np.stack([np.broadcast_to(_peval(jac[i][j], m) + 0.0 * x, x.shape)
                                    for j in range(len(names))], axis=-1) for i in range(len(names))], axis=-2)
            step = np.linalg.solve(J, r[..., None])[..., 0]
            a = {n: a[n] - step[..., i] for i, n in enumerate(names)}
            if self.truncation == "linear":
                break
        return a


# ------------------------------------------------------------------------------------- transport
@cache
def _basis(family: str, dim: int, n: int):
    """The Sonine polynomials of a family (tuples in u): shear L_q^(d/2+1), q = 0, 1, 2; heat L_q^(d/2),
    q = 1, 2, 3; trace S_q = L_q^(d/2-1), q = 2, 3; the first ``n`` of them (the trace: at most two)."""
    if family == "S":
        return tuple(laguerre(q, dim, 2) for q in (0, 1, 2)[:n])
    if family == "V":
        return tuple(laguerre(q, dim, 1) for q in (1, 2, 3)[:n])
    return tuple(laguerre(q, dim, 0) for q in (2, 3)[:n])


def _gram_weight(family, dim):
    """(constant, power of u) of the Gram weight: D:D = (d-1)/d u^2, c.c = u, 1."""
    return {"S": (Fraction(dim - 1, dim), 2), "V": (Fraction(1), 1), "T": (Fraction(1), 0)}[family]


@cache
def _static(family: str, dim: int, n: int, kmax: int = 3):
    """Gram N, scaling W (shear (d+3); heat-A d; trace (d+1) times the polynomial, plus 2u(P' - P)) and the
    source pieces of a family, all exact Maxwellian averages (floats)."""
    basis = _basis(family, dim, n)
    c, w = _gram_weight(family, dim)
    uw = (Fraction(0),) * w + (Fraction(1),)
    lead = {"S": dim + 3, "V": dim, "T": dim + 1}[family]

    def avg(p):
        return float(c * average(pmul(uw, p), dim))

    N = np.array([[avg(pmul(bp, bq)) for bq in basis] for bp in basis])
    W = np.array([[avg(pmul(bp, padd(pscale(lead, bq), pmul(pscale(2, U), padd(pderiv(bq), pscale(-1, bq))))))
                   for bq in basis] for bp in basis])
    ks = range(2, kmax + 1)
    S = {k: laguerre(k, dim, 0) for k in ks}
    # phi_hat = 1 + sum a_k S_k; psi_hat = d(phi/M)/du - phi_hat (i.e. exp(u) d(M phi_hat)/du)
    one = (Fraction(1),)
    parts = {"1": (one, pscale(-1, one))}  # (phi_hat, psi_hat) pieces: constant
    for k in ks:
        parts[f"a{k}"] = (S[k], padd(pderiv(S[k]), pscale(-1, S[k])))
    src = {}
    for key, (ph, ps) in parts.items():
        if family == "S":
            src[key] = np.array([2.0 * avg(pmul(bp, ps)) for bp in basis])
        elif family == "V":
            a_src = padd(pmul(padd(pscale(2, U), pscale(-2, one)), ps), pscale(dim, ph))
            b_src = padd(ph, ps)
            src[key] = (np.array([0.5 * avg(pmul(bp, a_src)) for bp in basis]),
                        np.array([-avg(pmul(bp, b_src)) for bp in basis]))
        else:
            h_src = padd(pscale(dim, ph), pmul(pscale(2, U), ps))
            src[key] = np.array([avg(pmul(bp, h_src)) for bp in basis])
    slope = {}  # the Delta* da_k/dDelta* pieces: <X P_p S_k>
    for k in ks:
        slope[f"a{k}"] = np.array([avg(pmul(bp, S[k])) for bp in basis])
    return N, W, src, slope, basis


def _col(v):
    return np.asarray(v)[..., None]


def _lin(parts, a):
    return parts["1"] + sum(_col(a[k]) * v for k, v in parts.items() if k != "1")


def _moments3(m):
    return {"a2": m["a2"], "a3": m.get("a3", 0.0), "a4": m.get("a4", 0.0)}


class _Rates:
    """The collision matrices and sources of (SS.2) at one (alpha, d), for ``n`` polynomials per family."""

    def __init__(self, alpha, dim, n, kmax=3):
        self.alpha, self.dim, self.n, self.kmax = alpha, dim, n, kmax

    def size(self, family):
        """Polynomials of a family (Tr C: at most two, S2 and S3)."""
        return min(self.n, 2) if family == "T" else self.n

    def static(self, family):
        return _static(family, self.dim, self.size(family), self.kmax)

    def nu(self, family, x, m):
        basis = self.static(family)[4]
        parts = family_matrix(family, list(basis), list(basis), self.alpha, x, self.dim, self.kmax)
        return combine(parts, _moments3(m))

    def zeta1_row(self, x, m):
        """Z_q: zeta_1 = sum_q Z_q b_q, (2/d^2) int u L[M S_q] ((ap1.33), (ap3.4))."""
        basis = self.static("T")[4]
        parts = family_matrix("T", [U], list(basis), self.alpha, x, self.dim, self.kmax)
        return 2.0 / self.dim**2 * combine(parts, _moments3(m))[..., 0, :]


def _solve(Q, p):
    return -np.linalg.solve(Q, p[..., None])[..., 0]


class Transport:
    """The transport systems (SS.2) at one (alpha, d): ``n`` = 2 (two Sonine polynomials) or 1.

    Every method takes Delta* ``x`` (array), the moments ``m`` {a2, a3} and their slopes ``s``
    {Delta* da_k/dDelta*} there, zeta0_bar ``z`` and its total slope ``zs`` = Delta* dzeta0_bar/dDelta*,
    and returns (eps, p, Q) of eps x y' = p + Q y, vectorised over x (p: (..., n), Q: (..., n, n)).
    """

    def __init__(self, alpha, dim, n, kmax=3):
        self.alpha, self.dim, self.n, self.kmax = alpha, dim, n, kmax
        self.names = _names(kmax)
        self.rates = _Rates(alpha, dim, n, kmax)

    def _common(self, family, x, m, z, w=None):
        N, W, src, slope, _ = self.rates.static(family)
        Ninv = np.linalg.inv(N)
        nu = self.rates.nu(family, x, m)
        W = W if w is None else w
        Q = -(0.5 * np.asarray(z)[..., None, None]) * (Ninv @ W) - np.einsum("ij,...jk->...ik", Ninv, nu)
        return N, Ninv, Q, src, slope

    def shear(self, x, m, s, z, zs):
        _, Ninv, Q, src, _ = self._common("S", x, m, z)
        b = _lin(src, m) + 0.0 * np.asarray(x)[..., None]
        return 0.5 * z, b @ Ninv.T, Q

    def heat_a(self, x, m, s, z, zs):
        _, Ninv, Q, src, slope = self._common("V", x, m, z)
        b = src["1"][0] + sum(_col(m[k]) * src[k][0] + 0.5 * _col(s[k]) * slope[k] for k in self.names)
        b = b + 0.0 * np.asarray(x)[..., None]
        Q = Q - 0.5 * np.asarray(zs)[..., None, None] * np.eye(self.n)
        return 0.5 * z, b @ Ninv.T, Q

    def heat_b(self, x, m, s, z, zs, ya):
        N, W, _, _, _ = self.rates.static("V")
        N, Ninv, Q, src, _ = self._common("V", x, m, z, w=W + N)
        b = src["1"][1] + sum(_col(m[k]) * src[k][1] for k in self.names) + 0.0 * np.asarray(x)[..., None]
        return 0.5 * z, b @ Ninv.T + _col(z) * ya, Q

    def trace(self, x, m, s, z, zs):
        _, Ninv, Q, src, slope = self._common("T", x, m, z)
        Z = self.rates.zeta1_row(x, m)
        h = _lin(src, m) + sum(_col(s[k]) * slope[k] for k in self.names) + 0.0 * np.asarray(x)[..., None]
        r = -sum(_col(s[k]) * slope[k] for k in self.names) + 0.0 * np.asarray(x)[..., None]
        hz = 0.5 * self.dim * h[..., :, None] * Z[..., None, :]
        Q = Q - np.einsum("ij,...jk->...ik", Ninv, hz)
        return z, 2.0 * (r @ Ninv.T), 2.0 * Q  # written with eps = zeta0_bar, as (ap3.3)

    # the reduced coefficients from the solution vectors
    def eta_bar(self, y):
        N = self.rates.static("S")[0]
        return -8.0 * np.sqrt(2.0) * _pref(self.dim) * N[0, 0] * y[..., 0] / ((self.dim - 1) * (self.dim + 2) ** 2)

    def kappa_bar(self, y):
        d = self.dim
        N = self.rates.static("V")[0]
        return 16.0 * np.sqrt(2.0) * (d - 1) * _pref(d) * N[0, 0] * y[..., 0] / (d**2 * (d + 2) ** 2)

    def zeta1(self, x, m, y):
        return np.sum(self.rates.zeta1_row(x, m) * y, axis=-1)

    def first_frequencies(self, x, m):
        """nu_eta_bar, nu_kappa_bar: the first-polynomial diagonal elements nu_00 / N_00 (2.34)."""
        out = {}
        for key, fam in (("nu_eta", "S"), ("nu_kappa", "V")):
            N = self.rates.static(fam)[0]
            out[key] = self.rates.nu(fam, x, m)[..., 0, 0] / N[0, 0]
        return out


# -------------------------------------------------------------------------------------- the theory
class SecondSonine(Theory):
    """f^(0) = f_M [1 + a2 S2 + a3 S3] and two Sonine polynomials per Chapman-Enskog function.

    Parameters
    ----------
    truncation : {"linear", "quadratic", "full"}
        Powers of (a2, a3) kept in the moment equations (SS.1) (module docstring; docs/second-sonine.md
        compares them with DSMC).
    transport : {"two", "one"}
        Sonine polynomials per Chapman-Enskog function: two (shear: L_0, L_1 of order d/2+1; heat: L_1, L_2
        of order d/2; Tr C: S2, S3), or one (the seed's (2.28)-(2.30), (ap3.3) with the second-Sonine a2, a3
        inside every collision integral).
    """

    name = "second-sonine"
    moment_names = NAMES
    methods = ("robust",)
    #: the highest Sonine coefficient of f^(0) (a_kmax)
    kmax = 3
    truncations = TRUNCATIONS
    default_transport = "two"

    def __init__(self, truncation: str | None = None, transport: str | None = None, formulas: str | None = None):
        truncation = "linear" if truncation is None else truncation
        transport = self.default_transport if transport is None else transport
        if truncation not in self.truncations:
            raise ValueError(f"truncation must be one of {self.truncations}, got {truncation!r}")
        if transport not in TRANSPORTS:
            raise ValueError(f"transport must be one of {TRANSPORTS}, got {transport!r}")
        if check_formulas(formulas) != "verified":
            raise ValueError("formulas: the second-Sonine theory has no printed variant (only 'verified')")
        self.truncation, self.transport = truncation, transport
        self._formulas = "verified"

    @property
    def options(self) -> dict:
        return {"truncation": self.truncation, "transport": self.transport}

    def moments_key(self):
        return (self.name, self.truncation)  # the moments do not depend on the transport option

    def _hom(self, alpha, dim):
        return Homogeneous(float(alpha), int(dim), self.truncation, self.kmax)

    def _tr(self, alpha, dim):
        return Transport(float(alpha), int(dim), TRANSPORTS[self.transport], self.kmax)

    # --- homogeneous ---------------------------------------------------------------------------
    def zeta0_bar(self, alpha, x, moments, dim):
        return combine(self._hom(alpha, dim).zeta_kept(x), {**_moments3(moments)})

    def zeta0_bar_partials(self, alpha, x, moments, dim):
        h = self._hom(alpha, dim)
        m = _moments3(moments)
        z = h.zeta_kept(x)
        return combine(h.zeta_kept(x, True), m), {k: combine(_pdiff(z, k), m) for k in self.moment_names}

    def quasi_steady_moments(self, alpha, x, dim):
        return self._hom(alpha, dim).quasi_steady(x)

    def collision_frequencies(self, alpha, x, moments, dim):
        return self._tr(alpha, dim).first_frequencies(x, moments)

    # --- the steady state -------------------------------------------------------------------------
    def steady_coefficients(self, alpha, dim, x, moments, moment_slopes):
        tr = self._tr(alpha, dim)
        m = {k: float(moments[k]) for k in self.moment_names}
        s = {k: float(moment_slopes[k]) for k in self.moment_names}
        z = float(self.zeta0_bar(alpha, x, m, dim))
        zs = float(self.zeta0_bar_slope(alpha, x, m, s, dim))
        if x == 0.0:
            z = zs = 0.0
        ye = _solve(tr.shear(x, m, s, z, zs)[2], tr.shear(x, m, s, z, zs)[1])
        _, pa, Qa = tr.heat_a(x, m, s, z, zs)
        ya = _solve(Qa, pa)
        _, pb, Qb = tr.heat_b(x, m, s, z, zs, ya)
        yb = _solve(Qb, pb)
        if x == 0.0:
            yt = np.zeros(tr.rates.size("T"))
        else:
            _, pt, Qt = tr.trace(x, m, s, z, zs)
            yt = _solve(Qt, pt)
        f = tr.first_frequencies(x, m)
        return {"zeta0": z, "nu_eta": float(f["nu_eta"]), "nu_kappa": float(f["nu_kappa"]),
                "eta": float(tr.eta_bar(ye)), "kappa": float(tr.kappa_bar(ya)), "mu": float(tr.kappa_bar(yb)),
                "zeta1": float(tr.zeta1(x, m, yt)), "b2": float(yt[0])}

    # --- the modified Sonine approximation (Garzo, Santos and Montanero 2007) -----------------------
    def modified_sonine_eta(self, alpha, dim: int = 2) -> float:
        """eta_bar_st in the modified first Sonine approximation: the shear function D(c) f^(0)(c) x (weighted
        with the homogeneous distribution of this theory instead of the Maxwellian), projected on D.  At the
        steady state the zeta0_bar terms of (ap1.36) vanish: nu' x = b0 with nu' = int D : L[D M phi_hat],
        phi_hat = 1 + a2 S2 + a3 S3 (quadratic in a), and eta_bar from int D:D f^(0) x ((ap1.40))."""
        st = self.steady_state(alpha, dim)
        m = _moments3(st.moments)
        trial = [laguerre(0, dim, 0)] + [laguerre(k, dim, 0) for k in range(2, self.kmax + 1)]
        row = combine(family_matrix("S", [laguerre(0, dim, 2)], trial, alpha, st.delta_star, dim, self.kmax), m)
        nu = float(row[..., 0, 0] + sum(m[f"a{k}"] * row[..., 0, i + 1] for i, k in enumerate(range(2, self.kmax + 1))))
        N, _, src, _, _ = _static("S", dim, 1, self.kmax)
        b0 = float(src["1"][0])
        c, w = _gram_weight("S", dim)
        uw = (Fraction(0),) * w + (Fraction(1),)
        n_mod = float(c * average(pmul(uw, (Fraction(1),)), dim)) + sum(
            m[f"a{k}"] * float(c * average(pmul(uw, laguerre(k, dim, 0)), dim)) for k in range(2, self.kmax + 1))
        x = b0 / nu
        return float(-8.0 * np.sqrt(2.0) * _pref(dim) * n_mod * x / ((dim - 1) * (dim + 2) ** 2))

    # --- normal solutions ---------------------------------------------------------------------------
    def moment_equation(self, alpha, dim, around=None) -> SingularLinearSystem:
        """(SS.1) as a linear singular system for (a2, a3): exact for the linear truncation; otherwise its
        Newton linearisation around the functions ``around`` (a2, a3 with ``derivative_s``) for the
        correction delta: eps(a) x delta' = [F(a) - eps(a) x a'] + [F_a(a) - x a' (grad eps)(a)] delta."""
        h = self._hom(alpha, dim)
        names = self.moment_names

        def coef(x):
            f, e = h.forcing(x), h.eps(x)
            if around is None:
                a = {k: 0.0 * x for k in names}
                sl = a
            else:
                a = {k: around[k](x) for k in names}
                sl = {k: around[k].derivative_s(x) for k in names}
            eps = combine(e, _moments3(a)) + 0.0 * x
            ge = [combine(_pdiff(e, k), _moments3(a)) + 0.0 * x for k in names]
            p = np.stack([combine(fi, _moments3(a)) + 0.0 * x - eps * sl[n] for fi, n in zip(f, names)], axis=-1)
            Q = np.stack([np.stack([combine(_pdiff(fi, k), _moments3(a)) + 0.0 * x - sl[n] * ge[j]
                                    for j, k in enumerate(names)], axis=-1) for fi, n in zip(f, names)], axis=-2)
            return eps, p, Q

        c = _Memo(coef)
        return SingularLinearSystem("moments", c.eps, c.p, c.Q, names)

    def moment_solutions(self, alpha, dim, x_max):
        if self.truncation == "linear":
            return dict(zip(self.moment_names, solve_normal_system(self.moment_equation(alpha, dim), x_max)))
        sol = SecondSonine("linear", self.transport).moments(alpha, dim, x_max)
        for _ in range(4):  # Newton: quadratic convergence from the linear truncation
            d2, d3 = solve_normal_system(self.moment_equation(alpha, dim, sol), x_max)
            sol = {"a2": _Sum(sol["a2"], d2), "a3": _Sum(sol["a3"], d3)}
            near = np.exp(d2.s) < config.SYSTEM_WEAK_START * self.steady_delta_star(alpha, dim)
            if max(np.max(np.abs(d2.y[near])), np.max(np.abs(d3.y[near]))) < 1e-10:
                break
        return sol

    def build_normal_solutions(self, alpha, dim, method, x_max):
        mom = self.moments(alpha, dim, x_max)
        tr = self._tr(alpha, dim)
        mn = self.moment_names

        def state(x):
            m = {k: mom[k](x) for k in mn}
            sl = {k: mom[k].derivative_s(x) for k in mn}
            return m, sl, self.zeta0_bar(alpha, x, m, dim), self.zeta0_bar_slope(alpha, x, m, sl, dim)

        def system(name, fn, family):
            c = _Memo(lambda x: fn(x, *state(x)))
            return SingularLinearSystem(name, c.eps, c.p, c.Q, tuple(f"y{i}" for i in range(tr.rates.size(family))))

        ye = solve_normal_system(system("eta", tr.shear, "S"), x_max)
        ya = solve_normal_system(system("kappa", tr.heat_a, "V"), x_max)
        ya_fn = lambda x: np.stack([g(x) for g in ya], axis=-1)
        yb = solve_normal_system(system("mu", lambda x, m, sl, z, zs: tr.heat_b(x, m, sl, z, zs, ya_fn(x)), "V"),
                                 x_max)
        yt = solve_normal_system(system("b", tr.trace, "T"), x_max)
        eta = _scaled(ye[0], float(tr.eta_bar(np.ones(tr.n))), "eta")
        kappa = _scaled(ya[0], float(tr.kappa_bar(np.ones(tr.n))), "kappa")
        mu = _scaled(yb[0], float(tr.kappa_bar(np.ones(tr.n))), "mu")

        def zeta1(x):
            return tr.zeta1(np.asarray(x), {k: mom[k](x) for k in mn}, np.stack([g(x) for g in yt], axis=-1))

        def zeta1_unc(x):
            row = np.abs(tr.rates.zeta1_row(np.asarray(x), {k: mom[k](x) for k in mn}))
            return np.sum(row * np.stack([g.uncertainty(x) for g in yt], axis=-1), axis=-1)

        extra = {"b2": yt[0]}
        if tr.n > 1:
            extra.update(b3=yt[1], eta_y1=ye[1], kappa_y2=ya[1], mu_y2=yb[1])
        if "a4" in mom:
            extra["a4"] = mom["a4"]
        return NormalSolutions(self, alpha, dim, method, x_max, mom, eta, kappa, mu,
                               DerivedFunction("zeta1", zeta1, zeta1_unc), extra=extra)


class _Memo:
    """(eps, p, Q) of one coefficient function, computed once per x array (the march asks for all three)."""

    def __init__(self, fn):
        self.fn, self._key, self._val = fn, None, None

    def _get(self, x):
        x = np.asarray(x, dtype=float)
        key = (x.shape, x.tobytes()) if x.size < 64 else (x.shape, x.size, float(x.flat[0]), float(x.flat[-1]),
                                                          float(np.sum(x)))
        if key != self._key:
            self._key, self._val = key, self.fn(x)
        return self._val

    def eps(self, x):
        return self._get(x)[0]

    def p(self, x):
        return self._get(x)[1]

    def Q(self, x):
        return self._get(x)[2]


class _Sum:
    """a + delta of two functions of Delta* (a Newton step of :meth:`SecondSonine.moment_solutions`)."""

    def __init__(self, a, b):
        self.a, self.b = a, b
        self.x_max = min(a.x_max, b.x_max)
        self.nodes = b.nodes
        self.name = getattr(b, "name", "")

    def __call__(self, x):
        return self.a(x) + self.b(x)

    def derivative_s(self, x):
        return self.a.derivative_s(x) + self.b.derivative_s(x)

    def derivative(self, x):
        return self.derivative_s(x) / np.asarray(x, dtype=float)

    def uncertainty(self, x):
        return self.a.uncertainty(x) + self.b.uncertainty(x)


def _scaled(g, c, name):
    """c times a GridFunction (the reduced coefficient from its Sonine component)."""
    from .normal import Node

    nodes = [Node(n.delta_star, c * n.value, n.exponent, n.kind) for n in g.nodes]
    return GridFunction(name, g.s, c * g.y, c * g.ys, abs(c) * g.unc, g.x_max, c * g.y0, nodes, g.method, g.info)


class ThirdSonine(SecondSonine):
    """f^(0) = f_M [1 + a2 S2 + a3 S3 + a4 S4] (linear truncation) and up to three Sonine polynomials per
    Chapman-Enskog function (shear L_0..L_2, heat L_1..L_3; Tr C keeps S2, S3): the next order of
    :class:`SecondSonine`, to see how the Sonine series converges (docs/second-sonine.md, section 5)."""

    name = "third-sonine"
    moment_names = ("a2", "a3", "a4")
    kmax = 4
    truncations = ("linear",)
    default_transport = "three"
