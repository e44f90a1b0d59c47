"""Compare the seed's printed closed forms with independent evaluations of their collision integrals.

:func:`verify_seed` evaluates every quantity of :data:`deltagas.verify.integrals.QUANTITIES` -- zeta0_bar
(ap1.13), A0, A1, B0, B1 (ap1.15)-(ap1.18), nu_eta_bar (ap2.5), nu_kappa_bar (ap2.6), zeta1_bar (ap3.6)
and chi (ap3.7) -- on a grid of (d, alpha, Delta*) by quadrature and/or Monte Carlo, and sets each
printed ("seed") and corrected ("verified") closed form beside the independent value.

A closed form is flagged (disagrees) when it differs from the independent value by more than
``config.VERIFY_SIGMAS`` error bars *and* by more than ``config.VERIFY_ABS_FLOOR``.  The error bar is
|Q(n) - Q(2n)| plus a round-off floor for quadrature, and the standard error for Monte Carlo.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import config
from .._results import ResultMixin, jsonable
from .._validation import check_alpha, check_delta_star, check_dim
from ._common import check_count
from .integrals import SEED_QUANTITIES, get_quantity
from .montecarlo import montecarlo_integrals
from .quadrature import integrate_many

METHODS = ("quadrature", "montecarlo", "both")


@dataclass
class VerificationRow:
    """One coefficient part of one quantity at one (d, alpha, Delta*), by one method.

    ``printed_deviation`` and ``verified_deviation`` are |closed form - independent| in error bars;
    ``*_agrees`` apply the rule |diff| <= max(sigmas * error, abs_floor).
    """

    quantity: str
    part: str
    dim: int
    alpha: float
    delta_star: float
    method: str
    equation: str
    printed: float
    verified: float
    independent: float
    error: float
    printed_deviation: float
    verified_deviation: float
    printed_agrees: bool
    verified_agrees: bool


@dataclass
class QuantitySummary:
    """Agreement of one quantity's printed and verified closed forms over the whole grid, one method.

    ``*_max_deviation`` is the largest |closed form - independent| in error bars, ``*_max_abs`` the
    largest absolute difference, ``*_disagreements`` the number of flagged rows and ``printed_worst`` the
    row (part, d, alpha, Delta*) of the largest printed deviation.
    """

    quantity: str
    method: str
    equation: str
    rows: int
    printed_agrees: bool
    printed_disagreements: int
    printed_max_deviation: float
    printed_max_abs: float
    printed_worst: dict
    verified_agrees: bool
    verified_disagreements: int
    verified_max_deviation: float
    verified_max_abs: float


@dataclass
class VerificationReport(ResultMixin):
    """Result of :func:`verify_seed`.

    Attributes
    ----------
    method : str
        ``"quadrature"``, ``"montecarlo"`` or ``"both"``.
    alphas, delta_stars, dims : tuple
        The grid.
    settings : dict
        Quadrature order, Monte Carlo samples and seed, the agreement rule (sigmas, abs_floor).
    rows : list of VerificationRow
    summary : list of QuantitySummary
        One entry per (quantity, method).
    cross_check : dict
        With ``method="both"``: per quantity the largest |Monte Carlo - quadrature| in Monte Carlo
        standard errors.
    timings : dict
        Wall-clock seconds per method.
    """

    method: str
    alphas: tuple
    delta_stars: tuple
    dims: tuple
    settings: dict
    rows: list = field(default_factory=list)
    summary: list = field(default_factory=list)
    cross_check: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    # -------------------------------------------------------------------------------- verdicts
    @property
    def disagreeing(self) -> list:
        """Names of the quantities whose printed form disagrees somewhere on the grid (any method)."""
        return [q for q in dict.fromkeys(s.quantity for s in self.summary)
                if any(not s.printed_agrees for s in self.summary if s.quantity == q)]

    @property
    def all_verified_agree(self) -> bool:
        """True when every verified (corrected) closed form agrees with every independent value."""
        return all(r.verified_agrees for r in self.rows)

    @property
    def all_printed_agree(self) -> bool:
        return all(r.printed_agrees for r in self.rows)

    def as_dict(self) -> dict:
        d = jsonable(self)
        d["disagreeing"] = self.disagreeing
        d["all_verified_agree"] = self.all_verified_agree
        d["all_printed_agree"] = self.all_printed_agree
        return d

    # -------------------------------------------------------------------------------- text
    def table(self) -> str:
        st = self.settings
        head = [
            f"Seed closed forms vs independent evaluation of the collision integrals ({self.method})",
            f"  dims {list(self.dims)}, alpha {list(self.alphas)}, Delta* {list(self.delta_stars)}",
            f"  quadrature order {st.get('order')} (error |Q(n)-Q(2n)| + round-off)"
            + (f"; Monte Carlo {st.get('samples')} samples, seed {st.get('seed')} (error = standard error)"
               if self.method != "quadrature" else ""),
            f"  flagged when |diff| > {st['sigmas']:g} error bars and > {st['abs_floor']:g};"
            " dev = |closed form - independent| / error",
            "",
        ]
        cols = (f"{'quantity':<9} {'part':<5} {'d':>1} {'alpha':>5} {'Delta*':>6} {'meth':<4} "
                f"{'printed':>19} {'independent':>19} {'error':>8} {'dev':>8} {'printed':<9} "
                f"{'dev(ver)':>8} {'verified':<9}")
        lines = head + [cols, "-" * len(cols)]
        for r in self.rows:
            lines.append(
                f"{r.quantity:<9} {r.part:<5} {r.dim:>1} {r.alpha:>5.3g} {r.delta_star:>6.3g} "
                f"{r.method[:4]:<4} {r.printed:>19.12g} {r.independent:>19.12g} {r.error:>8.1e} "
                f"{_fmt_dev(r.printed_deviation):>8} {_verdict(r.printed_agrees):<9} "
                f"{_fmt_dev(r.verified_deviation):>8} {_verdict(r.verified_agrees):<9}"
            )
        lines += ["", "Summary (max dev in error bars over the grid; max |diff| absolute)"]
        scol = (f"{'quantity':<9} {'equation':<19} {'meth':<4} {'rows':>4}  {'printed':<9} {'flagged':>7} "
                f"{'max dev':>9} {'max |diff|':>10}  {'verified':<9} {'max dev':>9} {'max |diff|':>10}")
        lines += [scol, "-" * len(scol)]
        for s in self.summary:
            lines.append(
                f"{s.quantity:<9} {s.equation:<19} {s.method[:4]:<4} {s.rows:>4}  "
                f"{_verdict(s.printed_agrees):<9} {s.printed_disagreements:>7} "
                f"{_fmt_dev(s.printed_max_deviation):>9} {s.printed_max_abs:>10.2e}  "
                f"{_verdict(s.verified_agrees):<9} {_fmt_dev(s.verified_max_deviation):>9} "
                f"{s.verified_max_abs:>10.2e}"
            )
        if self.cross_check:
            lines += ["", "Monte Carlo vs quadrature: max |MC - quad| in MC standard errors: "
                      + ", ".join(f"{k} {v:.2f}" for k, v in self.cross_check.items())]
        lines += [
            "",
            "Printed forms that disagree: " + (", ".join(self.disagreeing) or "none"),
            "All verified forms agree: " + ("yes" if self.all_verified_agree else "NO"),
            "Wall time: " + ", ".join(f"{k} {v:.2f} s" for k, v in self.timings.items()),
        ]
        return "\n".join(lines)


def _verdict(ok: bool) -> str:
    return "agrees" if ok else "DISAGREES"


def _fmt_dev(x: float) -> str:
    if not math.isfinite(x):
        return "inf"
    return f"{x:.3g}" if x < 1e4 else f"{x:.1e}"


def _deviation(diff: float, err: float) -> float:
    if err > 0:
        return abs(diff) / err
    return 0.0 if diff == 0 else math.inf


def _check_grid(values, name, check):
    if np.ndim(values) == 0:
        values = (values,)
    out = tuple(check(v) for v in values)
    if not out:
        raise ValueError(f"{name} must not be empty")
    return out


def verify_seed(
    alphas=(0.3, 0.5, 0.7, 0.9, 1.0),
    delta_stars=(0.0, 0.05, 0.2, 0.5, 1.0),
    dims=(2, 3),
    method: str = "quadrature",
    samples=None,
    seed=0,
    order=None,
    quantities=None,
    sigmas=None,
    abs_floor=None,
) -> VerificationReport:
    """Check the seed's printed closed forms against independent evaluations of their integrals.

    Parameters
    ----------
    alphas : sequence of float
        Restitution coefficients, each in (0, 1].
    delta_stars : sequence of float
        Values of Delta* >= 0.
    dims : sequence of int
        Dimensions (2 and/or 3).
    method : {"quadrature", "montecarlo", "both"}
        Deterministic quadrature (:func:`deltagas.verify.quadrature.quadrature`), Monte Carlo
        (:func:`deltagas.verify.montecarlo.montecarlo`) or both (rows for each, plus a cross-check).
    samples : int, default ``config.MC_SAMPLES``
        Monte Carlo samples per integral and point, >= 1.
    seed : int, default 0
        Monte Carlo seed (streams keyed by integral, d, alpha and Delta*).
    order : int, default ``config.QUADRATURE_ORDER``
        Quadrature order n (values at 2 n, error |Q(n) - Q(2n)|).
    quantities : sequence of str, optional
        Subset of ``("zeta0", "A0", "A1", "B0", "B1", "nu_eta", "nu_kappa", "zeta1", "chi")``.
    sigmas, abs_floor : float, optional
        Agreement rule, default ``config.VERIFY_SIGMAS`` and ``config.VERIFY_ABS_FLOOR``.

    Returns
    -------
    VerificationReport
        ``.table()``, ``.as_dict()``, ``.disagreeing``, ``.all_verified_agree``.
    """
    alphas = _check_grid(alphas, "alphas", check_alpha)
    delta_stars = _check_grid(delta_stars, "delta_stars", lambda x: float(check_delta_star(x, "delta_stars")))
    dims = tuple(dict.fromkeys(_check_grid(dims, "dims", check_dim)))
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    samples = check_count(config.MC_SAMPLES if samples is None else samples, "samples", 1)
    seed = check_count(seed, "seed", 0)
    order = check_count(config.QUADRATURE_ORDER if order is None else order, "order", 2)
    if quantities is None:
        quantities = SEED_QUANTITIES
    elif isinstance(quantities, str):
        quantities = (quantities,)
    qs = [get_quantity(name) for name in quantities]
    if not qs or any(not q.seed for q in qs):
        raise ValueError(f"quantities must be a non-empty subset of {SEED_QUANTITIES}")
    sigmas = float(config.VERIFY_SIGMAS if sigmas is None else sigmas)
    abs_floor = float(config.VERIFY_ABS_FLOOR if abs_floor is None else abs_floor)
    if not (sigmas > 0 and abs_floor >= 0):
        raise ValueError("sigmas must be > 0 and abs_floor >= 0")

    keys = tuple(dict.fromkeys(q.integrand for q in qs))
    points = [(a, x) for a in alphas for x in delta_stars]
    methods = ("quadrature", "montecarlo") if method == "both" else (method,)

    # raw[method][(dim, alpha, delta)] = {integrand: (values[2], errors[2])}
    raw, timings = {}, {}
    for m in methods:
        t0 = time.perf_counter()
        raw[m] = {}
        for d in dims:
            if m == "quadrature":
                for (a, x), res in zip(points, integrate_many(keys, points, d, order)):
                    raw[m][(d, a, x)] = res
            else:
                for a, x in points:
                    raw[m][(d, a, x)] = montecarlo_integrals(keys, a, x, d, samples, seed)
        timings[m] = time.perf_counter() - t0

    rows = []
    for q in qs:
        for m in methods:
            for d in dims:
                for a, x in points:
                    values, errors = raw[m][(d, a, x)][q.integrand]
                    indep = q.from_integral(values, d)
                    err = tuple(abs(q.factor(d)) * float(errors[p]) for p in q.parts)
                    printed, verified = q.printed(a, x, d), q.verified(a, x, d)
                    for i, label in enumerate(q.part_labels):
                        dp, dv = printed[i] - indep[i], verified[i] - indep[i]
                        tol = max(sigmas * err[i], abs_floor)
                        rows.append(VerificationRow(
                            quantity=q.name, part=label, dim=d, alpha=a, delta_star=x, method=m,
                            equation=q.equation, printed=float(printed[i]), verified=float(verified[i]),
                            independent=float(indep[i]), error=float(err[i]),
                            printed_deviation=_deviation(dp, err[i]), verified_deviation=_deviation(dv, err[i]),
                            printed_agrees=bool(abs(dp) <= tol), verified_agrees=bool(abs(dv) <= tol),
                        ))

    summary = []
    for q in qs:
        for m in methods:
            rs = [r for r in rows if r.quantity == q.name and r.method == m]
            worst = max(rs, key=lambda r: (r.printed_deviation, abs(r.printed - r.independent)))
            summary.append(QuantitySummary(
                quantity=q.name, method=m, equation=q.equation, rows=len(rs),
                printed_agrees=all(r.printed_agrees for r in rs),
                printed_disagreements=sum(not r.printed_agrees for r in rs),
                printed_max_deviation=max(r.printed_deviation for r in rs),
                printed_max_abs=max(abs(r.printed - r.independent) for r in rs),
                printed_worst={"part": worst.part, "dim": worst.dim, "alpha": worst.alpha,
                               "delta_star": worst.delta_star},
                verified_agrees=all(r.verified_agrees for r in rs),
                verified_disagreements=sum(not r.verified_agrees for r in rs),
                verified_max_deviation=max(r.verified_deviation for r in rs),
                verified_max_abs=max(abs(r.verified - r.independent) for r in rs),
            ))

    cross = {}
    if method == "both":
        for q in qs:
            quad = [r for r in rows if r.quantity == q.name and r.method == "quadrature"]
            mc = [r for r in rows if r.quantity == q.name and r.method == "montecarlo"]
            cross[q.name] = max(_deviation(b.independent - a.independent, b.error) for a, b in zip(quad, mc))

    return VerificationReport(
        method=method, alphas=alphas, delta_stars=delta_stars, dims=dims,
        settings={"order": order, "samples": samples if method != "quadrature" else None,
                  "seed": seed if method != "quadrature" else None,
                  "sigmas": sigmas, "abs_floor": abs_floor},
        rows=rows, summary=summary, cross_check=cross, timings=timings,
    )
