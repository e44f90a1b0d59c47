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

from functools import lru_cache

try:  # pragma: no cover - optional dependency
    import sympy as sp
except ImportError:  # pragma: no cover
    sp = None

QUANTITIES = ("zeta0", "B", "nu_eta", "nu_kappa", "zeta1", "chi")


def _require():
    if sp is None:  # pragma: no cover
        raise ImportError("deltagas.verify.symbolic needs sympy: pip install 'deltagas[symbolic]'")


@lru_cache(maxsize=None)
def derive(quantity: str, dim: int | None = None):
    """Exact a2^0 and a2^1 coefficients of ``quantity`` / (pi^((d-1)/2)/Gamma(d/2)).

    Parameters
    ----------
    quantity : {"zeta0", "B", "nu_eta", "nu_kappa", "zeta1", "chi"}
        zeta0_bar (ap1.13); ``"B"`` = B0 + B1 a2 of (ap1.17)-(ap1.18) *times* Gamma(d/2)/pi^((d-1)/2)
        (i.e. the returned pair is B0, B1 themselves); nu_eta_bar (ap2.5); nu_kappa_bar (ap2.6); zeta1_bar
        (ap3.6); chi (ap3.7).
    dim : int or None
        A fixed dimension, or None for general d (slower).

    Returns
    -------
    (sympy.Expr, sympy.Expr)
        In the symbols ``alpha``, ``Delta`` (= Delta*) and, for general d, ``d``.
    """
    _require()
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {QUANTITIES}, got {quantity!r}")
    d = sp.Symbol("d", positive=True) if dim is None else sp.Integer(dim)
    al, D, a2 = sp.symbols("alpha Delta a2", real=True)
    x1, x2, R, st, g, x = sp.symbols("x1 x2 R st g x", real=True)
    gens = (x1, x2, R, st, g, x, D, al, a2)
    dom = sp.QQ.frac_field(d) if dim is None else sp.QQ
    P = lambda e: sp.Poly(e, *gens, domain=dom)
    half = P(sp.Rational(1, 2))

    def dot(u, v):
        return u[0] * v[0] + u[1] * v[1] + u[2] * v[2] * P(R)

    def add(u, v, c=1):
        return tuple(a + P(c) * b for a, b in zip(u, v))

    def scale(a, v):
        return tuple(a * vi for vi in v)

    G = (P(x1), P(x2), P(1))  # the third slot multiplies G_perp: dot() turns it into |G_perp|^2 = R
    gv = (P(g), P(0), P(0))
    sig = (P(-x), P(st), P(0))
    s = P(g * x)
    gp = add(gv, scale(P(2 * D) + P(1 + al) * s, sig))
    c1, c2 = add(G, scale(half, gv)), add(G, scale(half, gv), -1)
    c1p, c2p = add(G, scale(half, gp)), add(G, scale(half, gp), -1)
    sq = {k: dot(v, v) for k, v in (("1", c1), ("2", c2), ("1p", c1p), ("2p", c2p))}
    S2 = lambda c2sq: P(d * (d + 2) / 8) - P((d + 2) / sp.Integer(2)) * c2sq + half * c2sq * c2sq
    S1, S2b = S2(sq["1"]), S2(sq["2"])

    def moment(F):
        return frame_moment(F * s, d, dom, gens)

    if quantity == "zeta0":
        F0, F1 = sq["1p"] - sq["1"], (sq["1p"] - sq["1"]) * (S1 + S2b)
        f = -2 / d
    elif quantity == "B":
        dd = sq["1p"] ** 2 - sq["1"] ** 2
        F0, F1 = dd, dd * (S1 + S2b)
        f = 2 * sp.sqrt(2)
    elif quantity in ("nu_eta", "nu_kappa"):
        if quantity == "nu_eta":
            pair = lambda a, b, aa, bb: dot(a, b) * dot(a, b) - aa * bb * P(1 / d)
            f = -4 / ((d - 1) * (d + 2))
        else:
            k2 = P((d + 2) / sp.Integer(2))
            pair = lambda a, b, aa, bb: (aa - k2) * (bb - k2) * dot(a, b)
            f = -4 / (d * (d + 2))
        t1 = pair(c2, c1p, sq["2"], sq["1p"]) - pair(c2, c1, sq["2"], sq["1"])
        t2 = pair(c1, c1p, sq["1"], sq["1p"]) - pair(c1, c1, sq["1"], sq["1"])
        F0, F1 = t1 + t2, S1 * t1 + S2b * t2
    elif quantity == "zeta1":
        de = half * (sq["1p"] + sq["2p"] - sq["1"] - sq["2"])
        F0, F1 = de * S2b, de * S1 * S2b
        f = -4 / d**2
    else:  # chi
        d4 = sq["1p"] ** 2 + sq["2p"] ** 2 - sq["1"] ** 2 - sq["2"] ** 2
        F0, F1 = d4 * S2b, d4 * S1 * S2b
        f = sp.Integer(1)
    return sp.simplify(f * moment(F0)), sp.simplify(f * moment(F1))


def frame_moment(F, d, dom, gens):
    """E over the Maxwellian pair and int dsigma Theta over the collision hemisphere of a polynomial ``F`` in
    the frame variables (x1, x2, R, st, g, x) followed by parameter symbols (``gens``), divided by
    pi^((d-1)/2)/Gamma(d/2) (the method of the module docstring; no weight |g . sigma| is implied)."""
    x = gens[5]
    params = gens[6:]
    tot = 0
    for mon, coef in F.terms():
        p1, p2, pr, ps, pg, px = mon[:6]
        if p1 % 2 or p2 % 2 or ps % 2:
            continue
        w = dom.to_sympy(coef) * _gauss(p1) * _gauss(p2) * _rmom(pr, d)
        for sym, pw in zip(params, mon[6:]):
            w *= sym**pw
        ang = sp.Poly(sp.expand(x**px * (1 - x**2) ** (ps // 2)), x)
        for (k,), c in ang.terms():
            tot += w * c * _beta_eg(k, pg, d)
    return sp.expand(tot)


def _gauss(p):
    """E[x^p] for x ~ N(0, 1/4)."""
    if p % 2:
        return 0
    return sp.factorial2(p - 1) / sp.Integer(4) ** (p // 2) if p else sp.Integer(1)


def _rmom(k, d):
    """E[|G_perp|^(2k)] for d - 2 components of variance 1/4."""
    r = sp.Integer(1)
    for i in range(k):
        r *= (d - 2 + 2 * i) / sp.Integer(4)
    return r


def _beta_eg(k, n, d):
    """int dsigma Theta(x) x^k * E|g|^n divided by pi^((d-1)/2)/Gamma(d/2)."""
    m = n - k
    assert m % 2 == 0
    rf = sp.Integer(1)
    if m >= 0:
        for i in range(m // 2):
            rf *= (k + d) / sp.Integer(2) + i
    else:
        for i in range(-m // 2):
            rf /= (n + d) / sp.Integer(2) + i
    return sp.gamma(sp.Rational(k + 1, 2)) * sp.sqrt(2) ** n * rf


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
