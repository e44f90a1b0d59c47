"""The homogeneous steady state (4.1) and the closed forms (4.1a)-(4.4) of its coefficients.

At the steady state zeta0_bar(Delta*_st, a2) = 0 (4.1), every ODE of :mod:`deltagas.transport` loses its
derivative term, and the coefficients follow algebraically from a2,st and (d a2 / d Delta*)_st:

* ``method="closed"``: the seed's Sec. 4: a2 from the near-steady approximation (4.5) and its slope from
  differentiating (4.5) in Delta* (which (4.5) gives only roughly);
* ``method="normal"``: a2 and its slope from the normal solution of (ap1.14)
  (:func:`deltagas.transport.normal_solutions`), Delta*_st the zero of zeta0_bar along it.

The same closed forms are used for both, so that the difference between the methods is exactly the
difference of the a2 inputs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ._results import ResultMixin
from ._validation import check_alpha, check_dim, check_formulas, check_positive
from ._version import __version__
from .frequencies import _chi, _nu_eta_bar, _nu_kappa_bar, _zeta1_bar, eta_source, kappa_source
from .sonine import A0, _a2_quasi_steady, _zeta0_bar, _zeta0_bar_da2, _zeta0_bar_dlnx, complex_step

STEADY_METHODS = ("closed", "normal")


@dataclass
class SteadyState(ResultMixin):
    """Coefficients of the homogeneous steady state, in the seed's reduced units.

    ``delta_star`` is Delta*_st (4.1); ``a2_slope`` is (d a2 / d Delta*)_st; ``zeta0`` the residual of (4.1);
    ``eta``, ``kappa``, ``mu`` are eta_bar_st, kappa_bar_st, mu_bar_st (4.2)-(4.4); ``zeta1`` is zeta_1,st
    (4.1a) and ``b2`` = zeta_1,st / zeta1_bar.
    """

    alpha: float
    dim: int
    delta_star: float
    a2: float
    a2_slope: float
    zeta0: float
    nu_eta: float
    nu_kappa: float
    eta: float
    kappa: float
    mu: float
    zeta1: float
    b2: float
    method: str
    formulas: str
    uncertainty: dict = field(default_factory=dict)
    version: str = __version__

    _table_keys = ("alpha", "dim", "delta_star", "a2", "a2_slope", "zeta0", "nu_eta", "nu_kappa", "eta",
                   "kappa", "mu", "zeta1", "b2", "method", "formulas")

    def temperature(self, delta, mass: float = 1.0) -> float:
        """Steady temperature for a given Delta: T_st = m Delta^2 / (2 Delta*_st^2) (from (ap1.9))."""
        delta = check_positive(delta, "delta")
        mass = check_positive(mass, "mass")
        if self.delta_star == 0.0:
            return math.inf
        return 0.5 * mass * (delta / self.delta_star) ** 2


def closed_forms(alpha, delta_star, a2, a2_slope, dim, formulas):
    """(4.1a)-(4.4) for given Delta*_st, a2,st and (d a2/d Delta*)_st.  Returns a dict.

    (4.1a) zeta_1,st = 2 x a2' zb1 / {8 chi/(d(d+2)) + d zb1 [4 (a2 + 1) - x a2']}
    (4.2)  eta_st = C_eta / nu_eta
    (4.3)  kappa_st = C_kappa [1 + 2 a2 - x a2'/2] / [nu_kappa + (x/2) (d zeta0_bar / d Delta*)]
    (4.4)  mu_st = C_kappa a2 / nu_mu
    with x = Delta*_st, zb1 = zeta1_bar (ap3.6), chi (ap3.7), and the total derivative of zeta0_bar along
    a2(Delta*) (reading R3 of docs/seed-readings.md).
    """
    x, d = delta_star, dim
    xa = x * a2_slope  # Delta* da2/dDelta*
    zb1 = _zeta1_bar(alpha, x, a2, d)
    ch = _chi(alpha, x, a2, d, formulas)
    nue = _nu_eta_bar(alpha, x, a2, d)
    nuk = _nu_kappa_bar(alpha, x, a2, d, formulas)
    dzeta = _zeta0_bar_dlnx(alpha, x, a2, d) + _zeta0_bar_da2(alpha, x, d) * xa  # x d zeta / dx, total
    denom = 8.0 * ch / (d * (d + 2)) + d * zb1 * (4.0 * (a2 + 1.0) - xa)
    zeta1 = 2.0 * xa * zb1 / denom  # (4.1a)
    return {
        "zeta0": float(_zeta0_bar(alpha, x, a2, d)),
        "nu_eta": float(nue),
        "nu_kappa": float(nuk),
        "eta": float(eta_source(d) / nue),  # (4.2)
        "kappa": float(kappa_source(d) * (1.0 + 2.0 * a2 - 0.5 * xa) / (nuk + 0.5 * dzeta)),  # (4.3)
        "mu": float(kappa_source(d) * a2 / nuk),  # (4.4)
        "zeta1": float(zeta1),
        "b2": float(zeta1 / zb1),
    }


def steady_delta_star(alpha: float, dim: int, a2=None) -> float:
    """Steady Delta*: the zero of zeta0_bar(Delta*, a2(Delta*)) (4.1), 0 for alpha = 1.

    ``a2`` is a callable of Delta* (default: the near-steady form (4.5)); the zero lies near the zero of A0
    (reading R5 of docs/seed-readings.md), where the bracket starts.
    """
    if alpha == 1.0:
        return 0.0
    if a2 is None:
        a2 = lambda x: _a2_quasi_steady(alpha, x, dim)
    f = lambda x: float(_zeta0_bar(alpha, x, a2(x), dim))
    xc = brentq(lambda x: A0(alpha, x, dim), 0.0, 10.0)
    x_hi = getattr(a2, "x_max", math.inf)
    lo, hi = 0.5 * xc, min(1.5 * xc, x_hi)
    for _ in range(60):
        if f(lo) > 0 > f(hi):
            break
        lo, hi = 0.5 * lo, min(1.5 * hi, x_hi)
    return brentq(f, lo, hi, xtol=1e-16, rtol=1e-15)


def steady_state(alpha, dim: int = 2, method: str = "closed", formulas: str | None = None) -> SteadyState:
    """The homogeneous steady state of the Delta-model and its transport coefficients.

    Parameters
    ----------
    alpha : float
        Restitution coefficient, 0 < alpha <= 1 (alpha = 1: Delta*_st = 0, the elastic gas).
    dim : int
        Dimension, 2 or 3.
    method : {"closed", "normal"}
        Source of a2,st and its slope: the seed's (4.5), or the normal solution of (ap1.14).
    formulas : {"verified", "seed"}
        Closed forms of nu_kappa and chi (see :mod:`deltagas.frequencies`).
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    formulas = check_formulas(formulas)
    if method not in STEADY_METHODS:
        raise ValueError(f"method must be one of {STEADY_METHODS}, got {method!r}")
    unc = {}
    if alpha == 1.0:  # the elastic gas: Delta* -> 0, zeta0_bar = 0 there
        x, a2 = 0.0, 0.0
        if method == "closed":
            slope = float(complex_step(lambda t: _a2_quasi_steady(alpha, t, dim), 0.0))
        else:
            from . import config
            from .transport import hydrodynamic_a2

            slope = float(hydrodynamic_a2(alpha, dim, config.DELTA_STAR_MAX).derivative(1e-6))
    elif method == "closed":
        x = steady_delta_star(alpha, dim)
        a2 = float(_a2_quasi_steady(alpha, x, dim))
        slope = float(complex_step(lambda t: _a2_quasi_steady(alpha, t, dim), x))
    else:
        from . import config
        from .transport import hydrodynamic_a2

        a2f = hydrodynamic_a2(alpha, dim, config.DELTA_STAR_MAX)
        x = steady_delta_star(alpha, dim, a2f)
        a2 = float(a2f(x))
        slope = float(a2f.derivative_s(x)) / x
        unc = {"a2": float(a2f.uncertainty(x))}
    if x == 0.0:
        vals = {"zeta0": 0.0, "nu_eta": float(_nu_eta_bar(alpha, 0.0, 0.0, dim)),
                "nu_kappa": float(_nu_kappa_bar(alpha, 0.0, 0.0, dim, formulas)),
                "eta": 1.0, "kappa": 1.0, "mu": 0.0, "zeta1": 0.0, "b2": 0.0}
        vals["eta"] = float(eta_source(dim) / vals["nu_eta"])
        vals["kappa"] = float(kappa_source(dim) / vals["nu_kappa"])
    else:
        vals = closed_forms(alpha, x, a2, slope, dim, formulas)
    return SteadyState(alpha=alpha, dim=dim, delta_star=float(x), a2=float(a2), a2_slope=float(slope),
                       method=method, formulas=formulas, uncertainty=unc, **vals)


def steady_table(alphas=(0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0), dim: int = 2, methods=STEADY_METHODS,
                 formula_sets=("verified", "seed")) -> list[SteadyState]:
    """Steady states on a grid of alpha, for each method and formula set (rows in that order)."""
    return [steady_state(a, dim, m, f) for f in formula_sets for m in methods for a in alphas]


def markdown_table(rows: list[SteadyState]) -> str:
    """A Markdown table of steady-state values (one row per result)."""
    cols = ("alpha", "method", "formulas", "delta_star", "a2", "eta", "kappa", "mu", "zeta1")
    head = "| " + " | ".join(cols) + " |\n|" + "|".join("---" for _ in cols) + "|\n"
    body = ""
    for r in rows:
        d = r.as_dict()
        cells = [f"{d[c]:.6g}" if isinstance(d[c], float) else str(d[c]) for c in cols]
        body += "| " + " | ".join(cells) + " |\n"
    return head + body


def alpha_scan(alphas, dim=2, method="closed", formulas=None) -> dict:
    """Steady-state coefficients as arrays over ``alphas`` (for Figs. 6-9)."""
    rows = [steady_state(a, dim, method, formulas) for a in np.asarray(alphas, dtype=float)]
    keys = ("delta_star", "a2", "a2_slope", "eta", "kappa", "mu", "zeta1", "b2")
    out = {k: np.array([getattr(r, k) for r in rows]) for k in keys}
    out["alpha"] = np.asarray(alphas, dtype=float)
    return out
