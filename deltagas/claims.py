"""The seed's qualitative claims (Secs. 3-4), each evaluated as a check that could fail.

``evaluate_claims(formulas)`` returns one :class:`Claim` per statement, with whether it holds for that
formula set and the numbers behind the verdict.  Steady-state claims use the seed's own procedure (the
closed forms of Sec. 4, ``method="closed"``); the detail reports the normal-solution outcome too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import config
from ._results import ResultMixin
from ._validation import check_formulas
from .theory import alpha_scan, normal_solutions, steady_state

#: alpha grid of the steady-state claims (the open interval (0, 1) sampled, plus the elastic end).
CLAIM_ALPHAS = np.linspace(0.01, 1.0, 100)
#: A minimum counts as a minimum when it lies this far (relative) below both ends of the alpha range.
MINIMUM_DEPTH = 0.01


@dataclass
class Claim(ResultMixin):
    key: str
    statement: str
    formulas: str
    holds: bool
    detail: str


def _decrease(formulas, dim):
    x = np.linspace(0.0, config.FIGURE_DELTA_STAR_MAX, 401)
    xw = np.linspace(0.0, 1.0, 2001)
    ok, notes = True, []
    for alpha in config.FIGURE_ALPHAS:
        s = normal_solutions(alpha, dim, formulas)
        for name in ("eta", "kappa", "mu"):
            f = getattr(s, name)
            if not np.all(np.diff(f(x)) < 0):
                ok = False
            d = np.diff(f(xw))
            if np.any(d > 0):
                notes.append(f"{name}(alpha={alpha:g}) first increases at Delta*={xw[np.argmax(d > 0)]:.3g}")
    return ok, "; ".join(notes) or "monotone on [0, 1]"


def _mu_sign(formulas, dim):
    x = np.linspace(0.0, 1.0, 2001)
    notes, ok = [], True
    for alpha in config.FIGURE_ALPHAS:
        mu = normal_solutions(alpha, dim, formulas).mu(x)
        change = np.nonzero(np.sign(mu[:-1]) != np.sign(mu[1:]))[0]
        ok &= change.size > 0
        notes.append(f"alpha={alpha:g}: " + (f"sign change at Delta*={x[change[0]]:.4g}" if change.size else "none"))
    return ok, "; ".join(notes)


def _scan(formulas, dim, method="closed"):
    return alpha_scan(CLAIM_ALPHAS, dim, method, formulas)


def _mu_st_negative(formulas, dim):
    c, n = _scan(formulas, dim), _scan(formulas, dim, "normal")
    inner = CLAIM_ALPHAS < 1.0
    ok = bool(np.all(c["mu"][inner] < 0))
    return ok, f"max mu_st over 0<alpha<1: closed {c['mu'][inner].max():.4g}, normal {n['mu'][inner].max():.4g}"


def _kappa_25(formulas, dim):
    c = steady_state(0.8, dim, "closed", formulas)
    n = steady_state(0.8, dim, "normal", formulas)
    drop = 1.0 - c.kappa
    return bool(0.20 <= drop <= 0.30), f"kappa_st(0.8) = {c.kappa:.4f} ({100 * drop:.1f}% below 1); normal {n.kappa:.4f}"


def _monotone(key, sign):
    def check(formulas, dim):
        c, n = _scan(formulas, dim), _scan(formulas, dim, "normal")
        ok = bool(np.all(sign * np.diff(c[key]) > 0))
        okn = bool(np.all(sign * np.diff(n[key]) > 0))
        return ok, f"closed: {'monotone' if ok else 'not monotone'}; normal: {'monotone' if okn else 'not monotone'}"

    return check


def _minimum(key):
    def check(formulas, dim):
        out = []
        verdict = None
        for method in ("closed", "normal"):
            s = _scan(formulas, dim, method)
            y = s[key]
            i = int(np.argmin(y))
            depth = min(y[0] - y[i], y[-1] - y[i]) / max(abs(y[i]), 1e-300)
            holds = 0 < i < y.size - 1 and depth > MINIMUM_DEPTH
            verdict = holds if verdict is None else verdict
            out.append(f"{method}: min {y[i]:.4g} at alpha={CLAIM_ALPHAS[i]:.2f}, depth {100 * depth:.2f}%")
        return verdict, "; ".join(out)

    return check


CLAIMS = (
    ("ns_decrease", "eta_bar, kappa_bar and mu_bar decrease monotonically with Delta* (d=2, alpha=0.8, 0.9, "
     "over the plotted range)", _decrease),
    ("mu_sign_change", "mu_bar becomes negative for large enough Delta*", _mu_sign),
    ("mu_st_negative", "mu_bar_st < 0 for every alpha", _mu_st_negative),
    ("kappa_st_25pct", "kappa_bar_st(alpha=0.8) is about 25% below its elastic value", _kappa_25),
    ("eta_st_increases", "eta_bar_st increases monotonically with alpha", _monotone("eta", +1)),
    ("zeta1_st_decreases", "zeta_1,st decreases monotonically with alpha", _monotone("zeta1", -1)),
    ("kappa_st_minimum", "kappa_bar_st has a minimum as a function of alpha", _minimum("kappa")),
    ("mu_st_minimum", "mu_bar_st has a minimum as a function of alpha", _minimum("mu")),
)


def evaluate_claims(formulas: str | None = None, dim: int = 2) -> list[Claim]:
    """Evaluate every claim of :data:`CLAIMS` for one formula set."""
    formulas = check_formulas(formulas)
    return [Claim(key, text, formulas, bool(ok), detail)
            for key, text, fn in CLAIMS for ok, detail in [fn(formulas, dim)]]


def claims_markdown(dim: int = 2) -> str:
    rows = {f: evaluate_claims(f, dim) for f in ("seed", "verified")}
    out = ["# The seed's qualitative claims\n\n",
           "| claim | as printed (seed) | verified | details (verified) |\n|---|---|---|---|\n"]
    for a, b in zip(rows["seed"], rows["verified"]):
        yn = lambda c: "holds" if c.holds else "**fails**"
        out.append(f"| {a.statement} | {yn(a)} | {yn(b)} | {b.detail} |\n")
    return "".join(out)
