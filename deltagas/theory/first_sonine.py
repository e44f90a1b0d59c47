"""The seed's theory: first Sonine approximation of f^(0) and of the Chapman-Enskog functions.

The hydrodynamic a2(Delta*) is the normal solution of (ap1.14); with it, the reduced coefficients
eta_bar, kappa_bar, mu_bar (2.31) are the normal solutions of (2.28)-(2.30), and b2 of (ap3.3), which gives
the Euler coefficient zeta_1 = zeta1_bar * b2 (ap3.4).  All equations are cast in the form

    eps(x) * x dy/dx = p(x) + q(x) y

of :mod:`deltagas.theory.normal`:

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
zeta1_bar = zeta_1 / b_2), C_eta = :func:`~deltagas.theory.frequencies.eta_source` and
C_kappa = :func:`~deltagas.theory.frequencies.kappa_source`.  At the steady state (eps = 0) every equation
reduces to y = -p/q: the closed forms (4.1a)-(4.4) of :func:`closed_forms`.

Two identifications of the normal solutions: ``"robust"`` (:func:`~deltagas.theory.normal.solve_normal`)
and ``"paper"``, the seed's trajectories from Delta*_0 = 0.005 and 10 (Sec. 3, Fig. 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import config
from .._validation import check_alpha, check_dim, check_formulas, check_positive
from .base import DerivedFunction, NormalSolutions, Theory
from .frequencies import _chi, _nu_eta_bar, _nu_kappa_bar, _zeta1_bar, eta_source, kappa_source
from .normal import GridFunction, SingularLinearODE, common_part, solve_normal, trajectory
from .sonine import _a2_quasi_steady, _zeta0_bar, _zeta0_bar_da2, _zeta0_bar_dlnx, a2_ode_coefficients


# ------------------------------------------------------------------------ the ODE coefficients
def a2_equation(alpha: float, dim: int) -> SingularLinearODE:
    """(ap1.14) as ``A0 x a2' = (4 A0 + B0) + (4 A0 + 4 A1 + B1) a2``."""

    def coef(x):
        return a2_ode_coefficients(alpha, x, dim)

    return SingularLinearODE(
        "a2", lambda x: coef(x)[0], lambda x: coef(x)[1], lambda x: coef(x)[2]
    )


@dataclass(frozen=True)
class Background:
    """a2(x) and x a2'(x) along a (hydrodynamic or trial) solution of (ap1.14), with the rates of a theory."""

    theory: "FirstSonine"
    alpha: float
    dim: int
    a2: object  # callable x -> a2
    a2s: object  # callable x -> x da2/dx

    @property
    def formulas(self) -> str:
        return self.theory.formulas

    def zeta(self, x):
        return self.theory.zeta0_bar(self.alpha, x, {"a2": self.a2(x)}, self.dim)

    def zeta_s(self, x):
        """Total x d zeta0_bar / dx along a2(x) (reading R3)."""
        return self.theory.zeta0_bar_slope(self.alpha, x, {"a2": self.a2(x)}, {"a2": self.a2s(x)}, self.dim)


def eta_equation(bg: Background) -> SingularLinearODE:
    """(2.28): (zeta/2) x eta' + (nu_eta - zeta/2) eta = C_eta."""
    c = eta_source(bg.dim)
    return SingularLinearODE(
        "eta",
        lambda x: 0.5 * bg.zeta(x),
        lambda x: c + 0.0 * x,
        lambda x: -(_nu_eta_bar(bg.alpha, x, bg.a2(x), bg.dim) - 0.5 * bg.zeta(x)),
    )


def kappa_equation(bg: Background) -> SingularLinearODE:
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


def mu_equation(bg: Background, kappa) -> SingularLinearODE:
    """(2.30): (zeta/2) x mu' + (nu_mu - 3 zeta/2) mu - zeta kappa = C_kappa a2."""
    c = kappa_source(bg.dim)
    return SingularLinearODE(
        "mu",
        lambda x: 0.5 * bg.zeta(x),
        lambda x: c * bg.a2(x) + bg.zeta(x) * kappa(x),
        lambda x: -(_nu_kappa_bar(bg.alpha, x, bg.a2(x), bg.dim, bg.formulas) - 1.5 * bg.zeta(x)),
    )


def b2_equation(bg: Background) -> SingularLinearODE:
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


# ----------------------------------------------------------------------- steady closed forms
def closed_forms(alpha, delta_star, a2, a2_slope, dim, formulas):
    """(4.1a)-(4.4) for given Delta*_st, a2,st and (d a2/d Delta*)_st.  Returns a dict.

    (4.1a) zeta_1,st = 2 x a2' zb1 / {8 chi/(d(d+2)) + d zb1 [4 (a2 + 1) - x a2']}
    (4.2)  eta_st = C_eta / nu_eta
    (4.3)  kappa_st = C_kappa [1 + 2 a2 - x a2'/2] / [nu_kappa + (x/2) (d zeta0_bar / d Delta*)]
    (4.4)  mu_st = C_kappa a2 / nu_mu
    with x = Delta*_st, zb1 = zeta1_bar (ap3.6), chi (ap3.7), and the total derivative of zeta0_bar along
    a2(Delta*) (reading R3 of docs/seed-readings.md).
    """
    return FirstSonine(formulas).steady_coefficients(alpha, dim, delta_star, {"a2": a2},
                                                     {"a2": delta_star * a2_slope})


# -------------------------------------------------------------------------------- the theory
class FirstSonine(Theory):
    """The seed's theory: f^(0) = f_M [1 + a2 S2] (ap1.11) and one Sonine polynomial in each
    Chapman-Enskog function (ap2.1), every collision integral linear in a2.

    Parameters
    ----------
    formulas : {"verified", "seed"}
        Closed forms of the collision frequencies: the two printed forms that differ from their integrals
        (nu_kappa (ap2.6), chi (ap3.7)) corrected (default) or exactly as printed (docs/seed-readings.md).
    """

    name = "first-sonine"
    moment_names = ("a2",)
    methods = ("robust", "paper")

    def __init__(self, formulas: str | None = None):
        self._formulas = check_formulas(formulas)

    def moments_key(self):
        return ("first-sonine",)  # a2 of (ap1.14) does not depend on the formula set

    # --- homogeneous --------------------------------------------------------------------------
    def zeta0_bar(self, alpha, x, moments, dim):
        return _zeta0_bar(alpha, x, moments["a2"], dim)  # (ap1.13), (2.34)

    def zeta0_bar_partials(self, alpha, x, moments, dim):
        return _zeta0_bar_dlnx(alpha, x, moments["a2"], dim), {"a2": _zeta0_bar_da2(alpha, x, dim)}

    def quasi_steady_moments(self, alpha, x, dim):
        return {"a2": _a2_quasi_steady(alpha, x, dim)}  # (4.5)

    def moment_solutions(self, alpha, dim, x_max):
        return {"a2": solve_normal(a2_equation(alpha, dim), x_max)}  # (ap1.14)

    def collision_frequencies(self, alpha, x, moments, dim):
        a2 = moments["a2"]
        return {"nu_eta": _nu_eta_bar(alpha, x, a2, dim),  # (ap2.5)
                "nu_kappa": _nu_kappa_bar(alpha, x, a2, dim, self.formulas)}  # (ap2.6)

    # --- the steady state -------------------------------------------------------------------------
    def steady_coefficients(self, alpha, dim, x, moments, moment_slopes):
        d, a2 = dim, moments["a2"]
        nue = _nu_eta_bar(alpha, x, a2, d)
        nuk = _nu_kappa_bar(alpha, x, a2, d, self.formulas)
        if x == 0.0:  # alpha = 1: the elastic gas
            return {"zeta0": 0.0, "nu_eta": float(nue), "nu_kappa": float(nuk),
                    "eta": float(eta_source(d) / nue), "kappa": float(kappa_source(d) / nuk),
                    "mu": 0.0, "zeta1": 0.0, "b2": 0.0}
        xa = moment_slopes["a2"]  # Delta* da2/dDelta*
        zb1 = _zeta1_bar(alpha, x, a2, d)
        ch = _chi(alpha, x, a2, d, self.formulas)
        dzeta = self.zeta0_bar_slope(alpha, x, moments, moment_slopes, d)  # x d zeta / dx, total (R3)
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

    # --- normal solutions ---------------------------------------------------------------------------
    def build_normal_solutions(self, alpha, dim, method, x_max):
        if method == "robust":
            return self._robust(alpha, dim, x_max)
        return self._paper(alpha, dim, x_max)

    def background(self, alpha, dim, a2) -> Background:
        """The rates along a solution ``a2`` of (ap1.14) (a function of Delta* with ``derivative_s``)."""
        return Background(self, alpha, dim, a2, a2.derivative_s)

    def _solutions(self, alpha, dim, method, x_max, a2, eta, kappa, mu, b2, trajectories=None):
        def zeta1(x):  # (ap3.4): zeta_1 = zeta1_bar b2
            return _zeta1_bar(alpha, x, a2(x), dim) * b2(x)

        def zeta1_uncertainty(x):  # b2's own, plus a2's through zeta1_bar
            a, ua2 = a2(x), a2.uncertainty(x)
            zb1 = _zeta1_bar(alpha, x, a, dim)
            h = np.maximum(ua2, 1e-12)
            return (np.abs(zb1) * b2.uncertainty(x)
                    + np.abs(_zeta1_bar(alpha, x, a + h, dim) - zb1) * ua2 / h * np.abs(b2(x)))

        return NormalSolutions(self, alpha, dim, method, x_max, {"a2": a2}, eta, kappa, mu,
                               DerivedFunction("zeta1", zeta1, zeta1_uncertainty), extra={"b2": b2},
                               trajectories=trajectories)

    def _robust(self, alpha, dim, x_max):
        a2 = self.moments(alpha, dim, x_max)["a2"]
        bg = self.background(alpha, dim, a2)
        eta = solve_normal(eta_equation(bg), x_max)
        kappa = solve_normal(kappa_equation(bg), x_max)
        mu = solve_normal(mu_equation(bg, kappa), x_max)
        b2 = solve_normal(b2_equation(bg), x_max)
        return self._solutions(alpha, dim, "robust", x_max, a2, eta, kappa, mu, b2)

    def trajectory(self, name: str, alpha, x0: float, y0: float, dim: int = 2, a2_initial: float | None = None,
                   x_target: float | None = None) -> GridFunction:
        """One of the seed's trajectories (Sec. 3, Fig. 2): the coefficient ``name`` (``"a2"``, ``"eta"``,
        ``"kappa"``, ``"b2"``) solved simultaneously with a2 from y(x0) = y0 and a2(x0) = ``a2_initial``
        (default: the near-steady value (4.5) at x0), towards the steady state, stopped at the first singular
        point (A0 = 0 or zeta0_bar = 0)."""
        alpha = check_alpha(alpha)
        dim = check_dim(dim)
        if name not in ("a2", "eta", "kappa", "b2"):
            raise ValueError(f"name must be one of a2, eta, kappa, b2, got {name!r}")
        x0 = check_positive(x0, "x0")
        if x_target is None:
            fn = self.moments(alpha, dim, max(config.DELTA_STAR_MAX, x0))["a2"]
            x_st = self.steady_delta_star(alpha, dim, _as_moments(fn))
            x_target = config.DELTA_STAR_MIN * 10 if x0 > x_st else max(config.DELTA_STAR_MAX, x0)
        a20 = float(_a2_quasi_steady(alpha, x0, dim)) if a2_initial is None else float(a2_initial)
        if name == "a2":
            return trajectory(a2_equation(alpha, dim), x0, float(y0), x_target)
        a2t = trajectory(a2_equation(alpha, dim), x0, a20, x_target)
        bg = self.background(alpha, dim, a2t)
        eq = {"eta": eta_equation, "kappa": kappa_equation, "b2": b2_equation}[name]
        return trajectory(eq(bg), x0, float(y0), a2t.info["stopped_at"])

    def _paper(self, alpha, dim, x_max):
        lo, hi = config.PAPER_STARTS
        hi = min(hi, x_max)
        vals = config.PAPER_INITIAL_VALUES
        a2_eq = a2_equation(alpha, dim)
        # the robust solution is used only to know the singular points and their common node values
        ref = self.normal_solutions(alpha, dim, "robust", x_max)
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
                    trajs[name].append(self.trajectory(name, alpha, x0, v, dim, x_target=target))
            # mu needs kappa along the same a2 trajectory (2.30)
            a2t = trajectory(a2_eq, x0, float(_a2_quasi_steady(alpha, x0, dim)), target)
            bg = self.background(alpha, dim, a2t)
            for k0 in vals["kappa"]:
                kt = trajectory(kappa_equation(bg), x0, k0, a2t.info["stopped_at"])
                for v in vals["mu"]:
                    trajs["mu"].append(trajectory(mu_equation(bg, kt), x0, v, kt.info["stopped_at"]))

        nodes = [x for x in (x_c, x_st) if x > 0]
        grid = np.geomspace(lo, hi, 1200)
        for xc in nodes:
            grid = np.concatenate([grid, xc * np.exp(np.linspace(-0.05, 0.05, 101))])
        grid = np.unique(grid[(grid >= lo) & (grid <= hi)])
        node_of = lambda sol: sol.nodes[0] if sol.nodes else None  # noqa: E731
        refs = {"a2": ref.a2, "eta": ref.eta, "kappa": ref.kappa, "mu": ref.mu, "b2": ref.b2}
        sols = {name: _assemble(name, trajs[name], grid, float(refs[name].y0), node_of(refs[name]), hi)
                for name in refs}
        return self._solutions(alpha, dim, "paper", hi, sols["a2"], sols["eta"], sols["kappa"], sols["mu"],
                               sols["b2"], trajectories=trajs)


def _as_moments(a2):
    """A function of Delta* as the moments callable of :meth:`Theory.steady_delta_star`."""
    fn = lambda x: {"a2": a2(x)}  # noqa: E731
    fn.x_max = getattr(a2, "x_max", np.inf)
    return fn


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


def coefficient_trajectory(name: str, alpha, x0: float, y0: float, dim: int = 2, formulas: str | None = None,
                           a2_initial: float | None = None, x_target: float | None = None) -> GridFunction:
    """:meth:`FirstSonine.trajectory` of ``FirstSonine(formulas)`` (the seed's Fig. 2)."""
    return FirstSonine(formulas).trajectory(name, alpha, x0, y0, dim, a2_initial, x_target)


def hydrodynamic_a2(alpha: float, dim: int, x_max: float | None = None) -> GridFunction:
    """The normal solution a2(Delta*) of (ap1.14) (robust method); it does not depend on the formula set."""
    return FirstSonine().moments(alpha, dim, x_max)["a2"]
