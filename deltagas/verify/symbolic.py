"""Exact (symbolic) evaluation of the seed's first-Sonine collision integrals, general dimension d.

This is how the corrected closed forms of :mod:`deltagas.theory.frequencies` were derived.  Requires sympy
(``pip install deltagas[symbolic]``).

Method
------
With G = (c1 + c2)/2 and g = c1 - c2 the Maxwellian weight M(c1) M(c2) dc1 dc2 is the Gaussian
N(G; 0, I/4) N(g; 0, I).  Write G = x1 e1 + x2 e2 + G_perp with e1 = g/|g| and sigma_hat =
cos(theta) e1 + sin(theta) e2, cos(theta) = -x (x = |g . sigma_hat|/|g| > 0 on the collision hemisphere).
Every integrand is a polynomial in x1, x2, |G_perp|^2, sin(theta), |g|, x (and Delta*, alpha, a2); the
Gaussian moments of x1, x2 (variance 1/4) and of |G_perp|^2 (d-2 components), the hemisphere moments
int dsigma Theta(x) x^k = pi^((d-1)/2) Gamma((k+1)/2) / Gamma((k+d)/2), and E|g|^n =
2^(n/2) Gamma((n+d)/2)/Gamma(d/2) then give each monomial exactly.  The collision rule enters through
g' = g + (2 Delta* + (1 + alpha) |g| x) sigma_hat, c1' = G + g'/2, c2' = G - g'/2, i.e. (2.7)-(2.8).

Each quantity is returned divided by pi^((d-1)/2) / Gamma(d/2), as two polynomials (the a2^0 and a2^1
coefficients).
"""

from __future__ import annotations

from functools import cache, lru_cache

try:  # pragma: no cover - optional dependency
    import sympy as sp
except ImportError:  # pragma: no cover
    sp = None

QUANTITIES = ("zeta0", "B", "nu_eta", "nu_kappa", "zeta1", "chi")


def _require():
    if sp is None:  # pragma: no cover
        raise ImportError("deltagas.verify.symbolic needs sympy: pip install 'deltagas[symbolic]'")


# ------------------------------------------------------------------------------ the generic engine
#: generators of the sparse polynomial ring of the integrands: the centre-of-mass components x1, x2 (along
#: g and along the in-plane part of sigma), R = |G_perp|^2, st = sin(theta), g = |c12|, x = |g.sigma|/|g|,
#: D = Delta*, al = alpha, d (the dimension, kept as a variable) and the Sonine coefficients a2, a3, a4
_GENS = ("x1", "x2", "R", "st", "g", "x", "D", "al", "d", "a2", "a3", "a4")
#: Sonine coefficients the engine can carry (the weights 1 + sum_k a_k S_k(c^2), k = 2 .. 4)
SONINE_COEFFICIENTS = ("a2", "a3", "a4")


@lru_cache(maxsize=1)
def _ring():
    from sympy.polys.rings import ring

    return ring(",".join(_GENS), sp.QQ)


class Kinematics:
    """The reduced velocities of one collision as vectors over the integrand ring.

    A vector is a triple (e1, e2, perp): its components along g_hat and along the in-plane direction of
    sigma, and the coefficient of G_perp; ``dot`` turns perp . perp into R.  ``c1, c2`` are pre-, ``c1p,
    c2p`` post-collisional ((2.7)-(2.8): g' = g + (2 Delta* + (1 + alpha) |g| x) sigma_hat), ``G`` the
    centre of mass; ``d`` and ``a`` (dict a2, a3, a4) are ring variables.
    """

    def __init__(self):
        R_, *gens = _ring()
        self.R = R_
        x1, x2, R, st, g, x, D, al, d, a2, a3, a4 = gens
        self._R = R
        self.d, self.D, self.alpha = d, D, al
        self.a = {"a2": a2, "a3": a3, "a4": a4}
        half = sp.QQ(1, 2)
        G = (x1, x2, R_(1))
        gv = (g, R_(0), R_(0))
        sig = (-x, st, R_(0))
        w = 2 * D + (1 + al) * g * x
        gp = self.add(gv, self.scale(w, sig))
        self.G = G
        self.c1, self.c2 = self.add(G, self.scale(half, gv)), self.add(G, self.scale(half, gv), -1)
        self.c1p, self.c2p = self.add(G, self.scale(half, gp)), self.add(G, self.scale(half, gp), -1)

    def dot(self, u, v):
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2] * self._R

    @staticmethod
    def add(u, v, c=1):
        return tuple(a + c * b for a, b in zip(u, v))

    @staticmethod
    def scale(a, v):
        return tuple(a * vi for vi in v)

    def laguerre(self, p: int, u, shift):
        """L_p^(d/2 - 1 + shift)(u): the Sonine polynomials of degree p (shift 0: S_p of (ap1.12) and the
        DSMC's a_p; shift 1: heat-flux vectors; shift 2: traceless tensors)."""
        a = self.d / 2 - 1 + shift
        out = self.R(0)
        for k in range(p + 1):
            b = self.R(1)
            for i in range(p - k):
                b = b * (a + k + 1 + i)
            out += b * (-u) ** k * sp.QQ(1, int(sp.factorial(p - k)) * int(sp.factorial(k)))
        return out

    def weight(self, u, kmax: int):
        """phi/M = 1 + sum_{k=2}^{kmax} a_k S_k(u) (kmax = 1: the Maxwellian; 2: first Sonine; 3: second)."""
        return self.R(1) + sum((self.a[f"a{k}"] * self.laguerre(k, u, 0) for k in range(2, kmax + 1)),
                               self.R(0))


def _gauss(p):
    """E[x^p] for x ~ N(0, 1/4)."""
    if p % 2:
        return 0
    return sp.QQ(int(sp.factorial2(p - 1)), 4 ** (p // 2)) if p else sp.QQ(1)


@lru_cache(maxsize=1)
def _dfield():
    dsym = sp.Symbol("d", positive=True)
    return dsym, sp.QQ.frac_field(dsym)


@cache
def _rmom_d(k):
    """E[|G_perp|^(2k)] for d - 2 components of variance 1/4 (polynomial in d)."""
    dsym, F = _dfield()
    r = F(1)
    for i in range(k):
        r *= (F(dsym) - 2 + 2 * i) / 4
    return r


@cache
def _angular(px, ps):
    """x^px (1 - x^2)^(ps/2) as [(k, rational)]."""
    xs = sp.Symbol("x")
    poly = sp.Poly(sp.expand(xs**px * (1 - xs**2) ** (ps // 2)), xs)
    return [(k, sp.QQ(int(sp.numer(c)), int(sp.denom(c)))) for (k,), c in poly.terms()]


@cache
def _hemisphere(k, n):
    """int dsigma Theta(x) x^k E|g|^n / (pi^((d-1)/2)/Gamma(d/2)) = Gamma((k+1)/2) 2^(n/2) Gamma((n+d)/2) /
    Gamma((k+d)/2), as (rational function of d, power of sqrt(pi), power of sqrt(2))."""
    dsym, F = _dfield()
    m = n - k
    rf = F(1)
    if m >= 0:
        for i in range(m // 2):
            rf *= (F(dsym) + k) / 2 + i
    else:
        for i in range(-m // 2):
            rf /= (F(dsym) + n) / 2 + i
    gam = sp.gamma(sp.Rational(k + 1, 2))
    c, spi = (sp.Rational(gam / sp.sqrt(sp.pi)), 1) if k % 2 == 0 else (sp.Rational(gam), 0)
    c = c * sp.Rational(2) ** (n // 2)
    return rf * F(sp.QQ(int(c.p), int(c.q))), spi, n % 2


def collision_moment(F) -> dict:
    """Coll[F] / (pi^((d-1)/2)/Gamma(d/2)) of a ring polynomial F(c1, c2, c1', c2') (kernel |g . sigma|
    added here), exactly, for general d.

    Returns ``{(p2, p3, p4, pD, palpha, spi, s2): rational function of d}``: the coefficient of
    a2^p2 a3^p3 a4^p4 Delta*^pD alpha^palpha sqrt(pi)^spi sqrt(2)^s2 (spi, s2 in {0, 1}).
    """
    _require()
    Rg, *gens = _ring()
    g, x = gens[4], gens[5]
    acc = {}
    for mon, c in (F * g * x).terms():
        p1, p2, pr, ps, pg, px, pD, pa, pd, q2, q3, q4 = mon
        if p1 % 2 or p2 % 2 or ps % 2:
            continue
        w = c * _gauss(p1) * _gauss(p2)
        for k, ck in _angular(px, ps):
            dp = acc.setdefault((q2, q3, q4, pD, pa, pr, pg, k), {})
            dp[pd] = dp.get(pd, 0) + w * ck
    dsym, Fd = _dfield()
    out = {}
    for (q2, q3, q4, pD, pa, pr, pg, k), dp in acc.items():
        poly = sum((Fd(v) * Fd(dsym) ** p for p, v in dp.items() if v), Fd(0))
        if poly == 0:
            continue
        val, spi, s2 = _hemisphere(k, pg)
        key = (q2, q3, q4, pD, pa, spi, s2)
        out[key] = out.get(key, Fd(0)) + poly * _rmom_d(pr) * val
    return {k: v for k, v in out.items() if v != 0}


def moment_expression(terms: dict, monomial=(0, 0, 0), dim: int | None = None):
    """The sympy expression (in alpha, Delta, and d unless ``dim`` is given) of one a-monomial of a
    :func:`collision_moment` result, still divided by pi^((d-1)/2)/Gamma(d/2)."""
    dsym, Fd = _dfield()
    al, D = sp.symbols("alpha Delta", real=True)
    tot = 0
    for (q2, q3, q4, pD, pa, spi, s2), v in terms.items():
        if (q2, q3, q4) != tuple(monomial):
            continue
        e = Fd.to_sympy(v)
        if dim is not None:
            e = e.subs(dsym, dim)
        tot += e * sp.sqrt(sp.pi) ** spi * sp.sqrt(2) ** s2 * D**pD * al**pa
    return sp.expand(tot)


def frame_moment(F, d, dom, gens):
    """E over the Maxwellian pair and int dsigma Theta over the collision hemisphere of a sympy ``Poly`` ``F``
    in the frame variables (x1, x2, R, st, g, x) followed by parameter symbols (``gens``; coefficients in
    ``dom``), divided by pi^((d-1)/2)/Gamma(d/2), as a sympy expression (in ``d`` unless it is an Integer).
    The Gaussian, |G_perp| and hemisphere moments of :func:`collision_moment`; no weight |g . sigma| is
    implied (the integrand carries its own)."""
    _require()
    dsym, Fd = _dfield()
    fixed = None if isinstance(d, sp.Symbol) else int(d)

    def expr(v):
        e = Fd.to_sympy(Fd(v))
        return e.subs(dsym, fixed) if fixed is not None else e

    def rat(q):
        return sp.Rational(int(q.numerator), int(q.denominator))

    params = gens[6:]
    tot = 0
    for mon, coef in F.terms():
        p1, p2, pr, ps, pg, px = mon[:6]
        if p1 % 2 or p2 % 2 or ps % 2:
            continue
        w = dom.to_sympy(coef) * rat(_gauss(p1)) * rat(_gauss(p2)) * expr(_rmom_d(pr))
        for sym, pw in zip(params, mon[6:]):
            w *= sym**pw
        for k, ck in _angular(px, ps):
            val, spi, s2 = _hemisphere(k, pg)
            tot += w * rat(ck) * expr(val) * sp.sqrt(sp.pi) ** spi * sp.sqrt(2) ** s2
    if fixed is None:
        tot = tot.subs(dsym, d)
    return sp.expand(tot)


# ------------------------------------------------------------------ the first-Sonine quantities
def _first_sonine_integrand(quantity, K):
    """(F0, F1): the a2^0 and a2^1 parts of the integrand of a first-Sonine quantity, and its factor."""
    d = K.d
    sq = {k: K.dot(v, v) for k, v in (("1", K.c1), ("2", K.c2), ("1p", K.c1p), ("2p", K.c2p))}
    S1, S2b = K.laguerre(2, sq["1"], 0), K.laguerre(2, sq["2"], 0)
    if quantity == "zeta0":
        return sq["1p"] - sq["1"], (sq["1p"] - sq["1"]) * (S1 + S2b), lambda dd: -2 / dd
    if quantity == "B":
        dd4 = sq["1p"] ** 2 - sq["1"] ** 2
        return dd4, dd4 * (S1 + S2b), lambda dd: 2 * sp.sqrt(2)
    if quantity in ("nu_eta", "nu_kappa"):
        if quantity == "nu_eta":  # d * D(a):D(b), the 1/d folded into the factor
            pair = lambda a, b, aa, bb: d * K.dot(a, b) ** 2 - aa * bb
            f = lambda dd: -4 / ((dd - 1) * (dd + 2) * dd)
        else:
            k2 = (d + 2) / 2
            pair = lambda a, b, aa, bb: (aa - k2) * (bb - k2) * K.dot(a, b)
            f = lambda dd: -4 / (dd * (dd + 2))
        t1 = pair(K.c2, K.c1p, sq["2"], sq["1p"]) - pair(K.c2, K.c1, sq["2"], sq["1"])
        t2 = pair(K.c1, K.c1p, sq["1"], sq["1p"]) - pair(K.c1, K.c1, sq["1"], sq["1"])
        return t1 + t2, S1 * t1 + S2b * t2, f
    if quantity == "zeta1":
        de = (sq["1p"] + sq["2p"] - sq["1"] - sq["2"]) * sp.QQ(1, 2)
        return de * S2b, de * S1 * S2b, lambda dd: -4 / dd**2
    d4 = sq["1p"] ** 2 + sq["2p"] ** 2 - sq["1"] ** 2 - sq["2"] ** 2  # chi
    return d4 * S2b, d4 * S1 * S2b, lambda dd: sp.Integer(1)


@cache
def derive(quantity: str, dim: int | None = None):
    """Exact a2^0 and a2^1 coefficients of ``quantity`` / (pi^((d-1)/2)/Gamma(d/2)).

    Parameters
    ----------
    quantity : {"zeta0", "B", "nu_eta", "nu_kappa", "zeta1", "chi"}
        zeta0_bar (ap1.13); ``"B"`` = B0 + B1 a2 of (ap1.17)-(ap1.18) *times* Gamma(d/2)/pi^((d-1)/2)
        (i.e. the returned pair is B0, B1 themselves); nu_eta_bar (ap2.5); nu_kappa_bar (ap2.6); zeta1_bar
        (ap3.6); chi (ap3.7).
    dim : int or None
        A fixed dimension, or None for general d.

    Returns
    -------
    (sympy.Expr, sympy.Expr)
        In the symbols ``alpha``, ``Delta`` (= Delta*) and, for general d, ``d``.

    The integrals are done by :func:`collision_moment` (general d, then ``d = dim``).
    """
    _require()
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {QUANTITIES}, got {quantity!r}")
    K = Kinematics()
    F0, F1 = _first_sonine_integrand(quantity, K)[:2]
    fac = _first_sonine_integrand(quantity, K)[2]
    dsym = _dfield()[0]
    dd = dsym if dim is None else sp.Integer(dim)
    out = []
    for F in (F0, F1):
        e = moment_expression(collision_moment(F), dim=dim)
        if dim is None:
            e = e.subs(dsym, sp.Symbol("d", positive=True))
        out.append(sp.simplify(fac(dd) * e))
    return tuple(out)


def exact_values(quantity: str, alpha: float, delta_star: float, dim: int):
    """(Q0, Q1): the exact a2^0 and a2^1 coefficients of ``quantity`` at one point, as floats, in the same
    normalisation as the closed forms (for ``"B"``: B0 and B1 themselves)."""
    _require()
    import math

    q0, q1 = derive(quantity, dim)
    al, D = sp.symbols("alpha Delta", real=True)
    sub = {al: alpha, D: delta_star}
    pref = 1.0 if quantity == "B" else math.pi ** ((dim - 1) / 2) / math.gamma(dim / 2)
    return float(q0.subs(sub)) * pref, float(q1.subs(sub)) * pref


# ------------------------------------------------------------ the moments of the Sonine theories
#: the test-function families of the linearised operator: "S" traceless tensors D(c) c^(2j) (shear),
#: "V" vectors c c^(2j) (heat flux), "T" scalars c^(2j) (the trace of the shear function, (ap3.1))
FAMILIES = ("S", "V", "T")
#: (j, k) ranges of the generated matrix elements of each family: test c^(2j), trial M c^(2k)
FAMILY_RANGES = {"S": (range(3), range(4)), "V": (range(4), range(5)), "T": (range(1, 4), range(4))}
#: the pairs left out (not needed by any theory, and the costliest): heat test u^3 with trial u^4
FAMILY_SKIP = {("V", 3, 4)}


def _contraction(family, K, a, b, aa, bb):
    """d D(a):D(b), a.b or 1 for the families (the 1/d of D:D is restored by the caller)."""
    if family == "S":
        return K.d * K.dot(a, b) ** 2 - aa * bb
    if family == "V":
        return K.dot(a, b)
    return K.R(1)


def homogeneous_moment_integrand(p: int, kmax: int, K=None):
    """phi1 phi2 (c1'^(2p) - c1^(2p)) / (M1 M2), phi/M = 1 + sum_k a_k S_k (k <= ``kmax``): the c^(2p)
    moment of the Boltzmann collision operator (ap1.10) for the Sonine-truncated f^(0), every quadratic
    term kept.  (p = 1: the energy, zeta0_bar = -(2/d) Coll.)"""
    K = K or Kinematics()
    q1, q2, q1p = K.dot(K.c1, K.c1), K.dot(K.c2, K.c2), K.dot(K.c1p, K.c1p)
    ww = K.weight(q1, kmax) * K.weight(q2, kmax)
    if kmax >= 4:  # a4 enters linearly only (the third-Sonine theory is linear in it)
        ww = ww.__class__(ww.ring, {m: c for m, c in ww.items() if m[11] == 0 or sum(m[9:]) == 1})
    return ww * (q1p**p - q1**p)


def linearized_integrand(family: str, j: int, k: int, kmax: int, K=None):
    """-[phi1 chi(c2) + chi(c1) phi2] . [psi(c1') - psi(c1)] / (M1 M2): the matrix element
    int psi L[M chi] of the linearised operator (ap1.22) around phi/M = 1 + sum a_k S_k, with
    psi = X(c) c^(2j), chi = X(c) c^(2k) and X the family's tensor (contracted; family "S" times d)."""
    K = K or Kinematics()
    q1, q2, q1p = K.dot(K.c1, K.c1), K.dot(K.c2, K.c2), K.dot(K.c1p, K.c1p)
    w1, w2 = K.weight(q1, kmax), K.weight(q2, kmax)
    t1 = _contraction(family, K, K.c2, K.c1p, q2, q1p) * q1p**j - _contraction(family, K, K.c2, K.c1, q2, q1) * q1**j
    t2 = _contraction(family, K, K.c1, K.c1p, q1, q1p) * q1p**j - _contraction(family, K, K.c1, K.c1, q1, q1) * q1**j
    return -(w1 * q2**k * t1 + w2 * q1**k * t2)


def _as_strings(terms):
    dsym, Fd = _dfield()
    return {key: str(sp.factor(Fd.to_sympy(v))) for key, v in sorted(terms.items())}


def generate_sonine_moments(kmax: int = 4, progress=print) -> dict:
    """Every collision moment of the Sonine theories with a2 .. a_kmax (3: a2, a3), exactly, for general d:
    ``H{p}`` (p = 1 .. kmax, :func:`homogeneous_moment_integrand`) and ``{family}_{j}_{k}``
    (:func:`linearized_integrand`, the ranges of :data:`FAMILY_RANGES`).  Values as in
    :func:`collision_moment`, the rational functions of d as strings."""
    import time

    K = Kinematics()
    out = {}
    for p in range(1, kmax + 1):
        t = time.time()
        out[f"H{p}"] = _as_strings(collision_moment(homogeneous_moment_integrand(p, kmax, K)))
        progress(f"H{p}: {len(out[f'H{p}'])} terms, {time.time() - t:.1f} s")
    for fam in FAMILIES:
        js, ks = FAMILY_RANGES[fam]
        for j in js:
            for k in ks:
                if (fam, j, k) in FAMILY_SKIP:
                    continue
                t = time.time()
                name = f"{fam}_{j}_{k}"
                out[name] = _as_strings(collision_moment(linearized_integrand(fam, j, k, kmax, K)))
                progress(f"{name}: {len(out[name])} terms, {time.time() - t:.1f} s")
    return out


def write_sonine_moments(path, kmax: int = 4) -> None:
    """Write :func:`generate_sonine_moments` as the Python module ``path`` (deltagas/theory/_sonine_data.py)."""
    import pprint

    data = generate_sonine_moments(kmax)
    text = ('"""Exact collision moments of the Sonine theories, for general d (generated; do not edit).\n\n'
            "Written by ``python -m deltagas.verify.symbolic`` (:func:`deltagas.verify.symbolic."
            "write_sonine_moments`).\nKeys and values: see :func:`deltagas.verify.symbolic.collision_moment`"
            " and :mod:`deltagas.theory.sonine_moments`.\n\"\"\"\n\n"
            f"KMAX = {kmax}\n\nMOMENTS = " + pprint.pformat(data, width=110, sort_dicts=True) + "\n")
    with open(path, "w") as fh:
        fh.write(text)


if __name__ == "__main__":  # pragma: no cover
    import sys

    write_sonine_moments(sys.argv[1] if len(sys.argv) > 1 else "deltagas/theory/_sonine_data.py",
                         int(sys.argv[2]) if len(sys.argv) > 2 else 4)
