"""Euler and Navier-Stokes transport coefficients as normal solutions of the seed's ODEs.

The hydrodynamic a2(Delta*) is the normal solution of (ap1.14); with it, the reduced coefficients
eta_bar, kappa_bar, mu_bar (2.31) are the normal solutions of (2.28)-(2.30), and b2 of (ap3.3), which gives
the Euler coefficient zeta_1 = zeta1_bar * b2 (ap3.4).  All equations are cast in the form

    eps(x) * x dy/dx = p(x) + q(x) y

of :mod:`deltagas.normal`:

==========  ===========  =================================  ==============================================
equation    eps          p                                  q
==========  ===========  =================================  ==============================================
(ap1.14)    A0           4 A0 + B0                          4 A0 + 4 A1 + B1
(2.28)      zeta/2       C_eta                              -(nu_eta - zeta/2)
(2.29)      zeta/2       C_kappa (1 + 2 a2 - x a2'/2)       -(nu_kappa + x zeta'/2 - 2 zeta)
(2.30)      zeta/2       C_kappa a2 + zeta kappa_bar        -(nu_mu - 3 zeta/2)
(ap3.3)     zeta         -2 x a2'                           3 zeta + 8 chi/(d(d+2)) + 4 d zb1 (1+a2) - d zb1 x a2'
==========  ===========  =================================  ==============================================

with zeta = zeta0_bar(x, a2(x)), zeta' its *total* derivative d zeta0_bar / d Delta* (reading R3 of
``docs/seed-readings.md``), zb1 = zeta1_bar (reading R2: the "zeta_1" inside the bracket of (ap3.3) is
zeta1_bar = zeta_1 / b_2), C_eta = :func:`~deltagas.frequencies.eta_source` and
C_kappa = :func:`~deltagas.frequencies.kappa_source`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from . import config
from ._results import ResultMixin
from ._validation import check_alpha, check_delta_star, check_dim, check_formulas, check_positive
from ._version import __version__
from .frequencies import (
    _chi,
    _nu_eta_bar,
    _nu_kappa_bar,
    _zeta1_bar,
    eta0,
    eta_source,
    kappa0,
    kappa_source,
)
from .normal import GridFunction, SingularLinearODE, common_part, solve_normal, trajectory
from .steady import steady_delta_star
from .sonine import (
    _a2_quasi_steady,
    _zeta0_bar,
    _zeta0_bar_da2,
    _zeta0_bar_dlnx,
    a2_ode_coefficients,
)

COEFFICIENT_KEYS = ("a2", "zeta0", "nu_eta", "nu_kappa", "eta", "kappa", "mu", "zeta1", "b2")


# ------------------------------------------------------------------------ the ODE coefficients
def a2_equation(alpha: float, dim: int) -> SingularLinearODE:
    """(ap1.14) as ``A0 x a2' = (4 A0 + B0) + (4 A0 + 4 A1 + B1) a2``."""

    def coef(x):
        return a2_ode_coefficients(alpha, x, dim)

    return SingularLinearODE(
        "a2", lambda x: coef(x)[0], lambda x: coef(x)[1], lambda x: coef(x)[2]
    )


@dataclass(frozen=True)
class _Background:
    """a2(x) and x a2'(x) along the hydrodynamic solution, with the derived rates."""

    alpha: float
    dim: int
    formulas: str
    a2: object  # callable x -> a2
    a2s: object  # callable x -> x da2/dx

    def zeta(self, x):
        return _zeta0_bar(self.alpha, x, self.a2(x), self.dim)

    def zeta_s(self, x):
        """Total x d zeta0_bar / dx along a2(x) (reading R3)."""
        a2 = self.a2(x)
        return _zeta0_bar_dlnx(self.alpha, x, a2, self.dim) + _zeta0_bar_da2(self.alpha, x, self.dim) * self.a2s(x)


def eta_equation(bg: _Background) -> SingularLinearODE:
    """(2.28): (zeta/2) x eta' + (nu_eta - zeta/2) eta = C_eta."""
    c = eta_source(bg.dim)
    return SingularLinearODE(
        "eta",
        lambda x: 0.5 * bg.zeta(x),
        lambda x: c + 0.0 * x,
        lambda x: -(_nu_eta_bar(bg.alpha, x, bg.a2(x), bg.dim) - 0.5 * bg.zeta(x)),
    )


def kappa_equation(bg: _Background) -> SingularLinearODE:
    """(2.29): (zeta/2) x kappa' + (nu_kappa + x zeta'/2 - 2 zeta) kappa = C_kappa (1 + 2 a2 - x a2'/2)."""
    c = kappa_source(bg.dim)
    return SingularLinearODE(
        "kappa",
        lambda x: 0.5 * bg.zeta(x),
        lambda x: c * (1.0 + 2.0 * bg.a2(x) - 0.5 * bg.a2s(x)),
        lambda x: -(
            _nu_kappa_bar(bg.alpha, x, bg.a2(x), bg.dim, bg.formulas) + 0.5 * bg.zeta_s(x) - 2.0 * bg.zeta(x)
        ),
    )


def mu_equation(bg: _Background, kappa) -> SingularLinearODE:
    """(2.30): (zeta/2) x mu' + (nu_mu - 3 zeta/2) mu - zeta kappa = C_kappa a2."""
    c = kappa_source(bg.dim)
    return SingularLinearODE(
        "mu",
        lambda x: 0.5 * bg.zeta(x),
        lambda x: c * bg.a2(x) + bg.zeta(x) * kappa(x),
        lambda x: -(_nu_kappa_bar(bg.alpha, x, bg.a2(x), bg.dim, bg.formulas) - 1.5 * bg.zeta(x)),
    )


def b2_equation(bg: _Background) -> SingularLinearODE:
    """(ap3.3), with zeta1_bar inside the bracket (reading R2)."""
    d = bg.dim

    def q(x):
        a2 = bg.a2(x)
        zb1 = _zeta1_bar(bg.alpha, x, a2, d)
        return (
            3.0 * bg.zeta(x)
            + 8.0 * _chi(bg.alpha, x, a2, d, bg.formulas) / (d * (d + 2))
            + 4.0 * d * zb1 * (1.0 + a2)
            - d * zb1 * bg.a2s(x)
        )

    return SingularLinearODE("b2", lambda x: bg.zeta(x), lambda x: -2.0 * bg.a2s(x), q)


# -------------------------------------------------------------------------------- the result
@dataclass
class Coefficients(ResultMixin):
    """Hydrodynamic coefficients at one Delta*, in the seed's reduced units.

    ``zeta0`` is zeta0_bar (2.34); ``nu_eta``, ``nu_kappa`` (2.34); ``eta``, ``kappa``, ``mu`` the reduced
    eta_bar, kappa_bar, mu_bar (2.31); ``zeta1`` the Euler coefficient (3.1) (dimensionless); ``b2`` its
    Sonine coefficient (ap3.2).  ``uncertainty`` holds the identification uncertainty of each.
    """

    alpha: float
    dim: int
    delta_star: float
    a2: float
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

    _table_keys = ("alpha", "dim", "delta_star") + COEFFICIENT_KEYS + ("method", "formulas")


class NormalSolutions:
    """The hydrodynamic normal solutions a2, eta_bar, kappa_bar, mu_bar, b2 for one (alpha, d, formulas).

    Attributes ``a2``, ``eta``, ``kappa``, ``mu``, ``b2`` are callables of Delta* (:class:`~deltagas.normal.GridFunction`)
    with ``derivative_s`` and ``uncertainty``.  Use :meth:`at` for a :class:`Coefficients`.
    """

    def __init__(self, alpha, dim, formulas, method, x_max, a2, eta, kappa, mu, b2, trajectories=None):
        self.alpha, self.dim, self.formulas, self.method, self.x_max = alpha, dim, formulas, method, x_max
        self.a2, self.eta, self.kappa, self.mu, self.b2 = a2, eta, kappa, mu, b2
        self.trajectories = trajectories or {}

    def __repr__(self):
        return (f"<NormalSolutions alpha={self.alpha:g} d={self.dim} formulas={self.formulas} "
                f"method={self.method} delta_star_st={self.delta_star_st:.8g}>")

    @property
    def delta_star_st(self) -> float:
        """Steady value of Delta*, the zero of zeta0_bar(Delta*, a2(Delta*)) (4.1)."""
        nodes = self.eta.nodes
        return float(nodes[0].delta_star) if nodes else 0.0

    def zeta0(self, x):
        return _zeta0_bar(self.alpha, np.asarray(x, dtype=float), self.a2(x), self.dim)

    def zeta1(self, x):
        return _zeta1_bar(self.alpha, np.asarray(x, dtype=float), self.a2(x), self.dim) * self.b2(x)

    def at(self, delta_star) -> Coefficients:
        x = check_delta_star(delta_star)
        if np.ndim(x):
            raise ValueError("delta_star must be a scalar for at(); evaluate the attributes for arrays")
        a2 = float(self.a2(x))
        al, d, f = self.alpha, self.dim, self.formulas
        ua2 = float(self.a2.uncertainty(x))
        zb1 = float(_zeta1_bar(al, x, a2, d))
        b2 = float(self.b2(x))
        vals = dict(
            a2=a2,
            zeta0=float(_zeta0_bar(al, x, a2, d)),
            nu_eta=float(_nu_eta_bar(al, x, a2, d)),
            nu_kappa=float(_nu_kappa_bar(al, x, a2, d, f)),
            eta=float(self.eta(x)),
            kappa=float(self.kappa(x)),
            mu=float(self.mu(x)),
            zeta1=zb1 * b2,
            b2=b2,
        )
        # uncertainties: own identification uncertainty, plus a2's through the explicit a2-dependence
        h = max(ua2, 1e-12)
        dz = abs(float(_zeta0_bar(al, x, a2 + h, d) - vals["zeta0"])) * ua2 / h
        dne = abs(float(_nu_eta_bar(al, x, a2 + h, d) - vals["nu_eta"])) * ua2 / h
        dnk = abs(float(_nu_kappa_bar(al, x, a2 + h, d, f) - vals["nu_kappa"])) * ua2 / h
        ub2 = float(self.b2.uncertainty(x))
        unc = dict(
            a2=ua2,
            zeta0=dz,
            nu_eta=dne,
            nu_kappa=dnk,
            eta=float(self.eta.uncertainty(x)),
            kappa=float(self.kappa.uncertainty(x)),
            mu=float(self.mu.uncertainty(x)),
            zeta1=abs(zb1) * ub2 + abs(float(_zeta1_bar(al, x, a2 + h, d)) - zb1) * ua2 / h * abs(b2),
            b2=ub2,
        )
        return Coefficients(alpha=al, dim=d, delta_star=float(x), method=self.method, formulas=f,
                            uncertainty=unc, **vals)


# ---------------------------------------------------------------------------- robust method
@lru_cache(maxsize=128)
def hydrodynamic_a2(alpha: float, dim: int, x_max: float) -> GridFunction:
    """The normal solution a2(Delta*) of (ap1.14) (robust method); it does not depend on ``formulas``."""
    return solve_normal(a2_equation(alpha, dim), x_max)


def _robust(alpha, dim, formulas, x_max):
    a2 = hydrodynamic_a2(alpha, dim, x_max)
    bg = _Background(alpha, dim, formulas, a2, a2.derivative_s)
    eta = solve_normal(eta_equation(bg), x_max)
    kappa = solve_normal(kappa_equation(bg), x_max)
    mu = solve_normal(mu_equation(bg, kappa), x_max)
    b2 = solve_normal(b2_equation(bg), x_max)
    return NormalSolutions(alpha, dim, formulas, "robust", x_max, a2, eta, kappa, mu, b2)


def coefficient_trajectory(name: str, alpha, x0: float, y0: float, dim: int = 2, formulas: str | None = None,
                           a2_initial: float | None = None, x_target: float | None = None) -> GridFunction:
    """One of the seed's trajectories (Sec. 3, Fig. 2): the coefficient ``name`` (``"a2"``, ``"eta"``,
    ``"kappa"``, ``"b2"``) solved simultaneously with a2 from y(x0) = y0 and a2(x0) = ``a2_initial``
    (default: the near-steady value (4.5) at x0), towards the steady state, stopped at the first singular
    point (A0 = 0 or zeta0_bar = 0)."""
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    formulas = check_formulas(formulas)
    if name not in ("a2", "eta", "kappa", "b2"):
        raise ValueError(f"name must be one of a2, eta, kappa, b2, got {name!r}")
    x0 = check_positive(x0, "x0")
    if x_target is None:
        x_st = steady_delta_star(alpha, dim, hydrodynamic_a2(alpha, dim, max(config.DELTA_STAR_MAX, x0)))
        x_target = config.DELTA_STAR_MIN * 10 if x0 > x_st else max(config.DELTA_STAR_MAX, x0)
    a20 = float(_a2_quasi_steady(alpha, x0, dim)) if a2_initial is None else float(a2_initial)
    if name == "a2":
        return trajectory(a2_equation(alpha, dim), x0, float(y0), x_target)
    a2t = trajectory(a2_equation(alpha, dim), x0, a20, x_target)
    bg = _Background(alpha, dim, formulas, a2t, a2t.derivative_s)
    eq = {"eta": eta_equation, "kappa": kappa_equation, "b2": b2_equation}[name]
    return trajectory(eq(bg), x0, float(y0), a2t.info["stopped_at"])


# ----------------------------------------------------------------------------- paper method
def _assemble(name, trajs, x_grid, y_at_zero, node, x_max):
    """Common part of trajectories on ``x_grid`` as a GridFunction through the node value."""
    centre, spread, count = common_part(trajs, x_grid)
    good = np.isfinite(centre)
    x, y, u = x_grid[good], centre[good], spread[good]
    if node is not None:
        x, y, u = np.append(x, node.delta_star), np.append(y, node.value), np.append(u, 0.0)
    order = np.argsort(x)
    x, y, u = x[order], y[order], u[order]
    s = np.log(x)
    ys = np.gradient(y, s) if y.size > 1 else np.zeros_like(y)
    return GridFunction(name, s, y, ys, u, x_max, y_at_zero, [node] if node else [], "paper",
                        {"trajectories": trajs, "count": count})


def _paper(alpha, dim, formulas, x_max):
    lo, hi = config.PAPER_STARTS
    hi = min(hi, x_max)
    vals = config.PAPER_INITIAL_VALUES
    a2_eq = a2_equation(alpha, dim)
    # the robust solution is used only to know the singular points and their common node values
    ref = _cached(alpha, dim, formulas, "robust", x_max)
    x_c = ref.a2.nodes[0].delta_star if ref.a2.nodes else 0.0
    x_st = ref.delta_star_st
    first = min(x_c, x_st) if x_c and x_st else max(x_c, x_st)
    last = max(x_c, x_st)
    starts = [(x0, hi if x0 < first else config.DELTA_STAR_MIN * 10) for x0 in (lo, hi)
              if x0 < first or x0 > last]

    trajs = {name: [] for name in ("a2", "eta", "kappa", "mu", "b2")}
    for x0, target in starts:
        for name in ("a2", "eta", "kappa", "b2"):
            for v in vals[name]:
                trajs[name].append(coefficient_trajectory(name, alpha, x0, v, dim, formulas, x_target=target))
        # mu needs kappa along the same a2 trajectory (2.30)
        a2t = trajectory(a2_eq, x0, float(_a2_quasi_steady(alpha, x0, dim)), target)
        bg = _Background(alpha, dim, formulas, a2t, a2t.derivative_s)
        for k0 in vals["kappa"]:
            kt = trajectory(kappa_equation(bg), x0, k0, a2t.info["stopped_at"])
            for v in vals["mu"]:
                trajs["mu"].append(trajectory(mu_equation(bg, kt), x0, v, kt.info["stopped_at"]))

    nodes = [x for x in (x_c, x_st) if x > 0]
    grid = np.geomspace(lo, hi, 1200)
    for xc in nodes:
        grid = np.concatenate([grid, xc * np.exp(np.linspace(-0.05, 0.05, 101))])
    grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
    node_of = lambda sol: sol.nodes[0] if sol.nodes else None
    sols = {name: _assemble(name, trajs[name], grid, float(getattr(ref, name).y0), node_of(getattr(ref, name)), hi)
            for name in ("a2", "eta", "kappa", "mu", "b2")}
    return NormalSolutions(alpha, dim, formulas, "paper", hi, sols["a2"], sols["eta"], sols["kappa"],
                           sols["mu"], sols["b2"], trajectories=trajs)


# --------------------------------------------------------------------------------- public API
METHODS = ("robust", "paper")


@lru_cache(maxsize=64)
def _cached(alpha, dim, formulas, method, x_max):
    if method == "robust":
        return _robust(alpha, dim, formulas, x_max)
    return _paper(alpha, dim, formulas, x_max)


def normal_solutions(alpha, dim: int = 2, formulas: str | None = None, method: str = "robust",
                     delta_star_max: float | None = None) -> NormalSolutions:
    """Build (and cache) the hydrodynamic normal solutions for one restitution coefficient.

    Parameters
    ----------
    alpha : float
        Restitution coefficient, 0 < alpha <= 1.
    dim : int
        Dimension, 2 or 3.
    formulas : {"verified", "seed"}
        Closed forms of the collision frequencies (see :mod:`deltagas.frequencies`).
    method : {"robust", "paper"}
        Identification of the normal solution (see :mod:`deltagas.normal`).
    delta_star_max : float, default :data:`deltagas.config.DELTA_STAR_MAX`
        Upper end of the Delta* range.
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    formulas = check_formulas(formulas)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    x_max = float(config.DELTA_STAR_MAX if delta_star_max is None else check_positive(delta_star_max, "delta_star_max"))
    return _cached(alpha, dim, formulas, method, x_max)


def coefficients(alpha, delta_star, dim: int = 2, formulas: str | None = None, method: str = "robust",
                 delta_star_max: float | None = None) -> Coefficients:
    """All hydrodynamic coefficients at one Delta*, from the normal solutions.

    Examples
    --------
    >>> c = coefficients(0.9, 0.05)
    >>> round(c.eta, 3)  # doctest: +SKIP
    """
    x = check_delta_star(delta_star)
    sols = normal_solutions(alpha, dim, formulas, method, delta_star_max)
    if x > sols.x_max:
        raise ValueError(f"delta_star = {x:g} exceeds delta_star_max = {sols.x_max:g}")
    return sols.at(x)


# ------------------------------------------------------------------------ dimensional values
@dataclass
class DimensionalCoefficients(ResultMixin):
    """Dimensional transport coefficients at density n and temperature T (k_B = 1).

    ``eta`` (2.31)-(2.32), ``kappa`` (2.31), (2.33), ``mu = T kappa0 mu_bar / n`` (2.31), ``zeta0`` the cooling
    rate zeta^(0) = zeta0_bar n sigma^(d-1) v0 (2.34) and ``zeta1`` (3.1, dimensionless).
    """

    density: float
    temperature: float
    delta_star: float
    eta: float
    kappa: float
    mu: float
    zeta0: float
    zeta1: float
    reduced: Coefficients
    version: str = __version__


def dimensional(model, density, temperature, formulas: str | None = None, method: str = "robust",
                delta_star_max: float | None = None) -> DimensionalCoefficients:
    """eta, kappa, mu, zeta^(0), zeta_1 for a :class:`~deltagas.model.DeltaModel` at (n, T)."""
    n = check_positive(density, "density")
    T = check_positive(temperature, "temperature")
    x = float(model.delta_star(T))
    c = coefficients(model.alpha, x, model.dim, formulas, method, delta_star_max)
    e0 = float(eta0(T, model.mass, model.sigma, model.dim))
    k0 = float(kappa0(T, model.mass, model.sigma, model.dim))
    nu = n * model.sigma ** (model.dim - 1) * math.sqrt(2.0 * T / model.mass)
    return DimensionalCoefficients(
        density=n, temperature=T, delta_star=x,
        eta=c.eta * e0, kappa=c.kappa * k0, mu=c.mu * T * k0 / n,
        zeta0=c.zeta0 * nu, zeta1=c.zeta1, reduced=c,
    )
