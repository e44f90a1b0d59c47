"""The public functions of the theory: they take a theory object (default: the seed's first Sonine).

``formulas=`` is kept as the short spelling of ``theory=FirstSonine(formulas)``; a theory given by name
(``theory="first-sonine"``) is built by :func:`make_theory` from the registry :data:`THEORIES`, which is how
the command line maps ``--theory NAME`` (and ``--formulas``, ``--phi``) to one object at the edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._results import ResultMixin
from .._validation import check_formulas, check_positive
from .._version import __version__
from .base import STEADY_METHODS, Coefficients, NormalSolutions, SteadyState, Theory
from .enskog import Enskog
from .first_sonine import FirstSonine
from .units import eta0, kappa0

#: theory classes by their ``--theory`` name
THEORIES: dict[str, type[Theory]] = {}


def register_theory(cls: type[Theory]) -> type[Theory]:
    """Make a :class:`Theory` subclass available by its :attr:`~Theory.name` (``--theory NAME``)."""
    if not (isinstance(cls, type) and issubclass(cls, Theory)):
        raise TypeError(f"{cls!r} is not a Theory subclass")
    THEORIES[cls.name] = cls
    return cls


register_theory(FirstSonine)
register_theory(Enskog)


def make_theory(name: str, **options) -> Theory:
    """A theory object from its name and options (options left at None take the theory's defaults;
    an option the theory does not have is refused naming it)."""
    if name not in THEORIES:
        raise ValueError(f"theory must be one of {tuple(THEORIES)}, got {name!r}")
    cls = THEORIES[name]
    given = {k: v for k, v in options.items() if v is not None}
    try:
        return cls(**given)
    except TypeError as exc:
        raise ValueError(f"theory {name!r} does not take the option(s) {sorted(given)}: {exc}") from None


def resolve_theory(theory=None, formulas: str | None = None) -> Theory:
    """The theory object meant by a ``theory`` argument (None, a name or an object) and ``formulas``.

    None gives ``FirstSonine(formulas)``; a name is built with ``formulas``; an object is returned as it
    is, and a ``formulas`` that contradicts its formula set is refused.
    """
    if theory is None:
        return FirstSonine(formulas)
    if isinstance(theory, str):
        return make_theory(theory, formulas=formulas)
    if not isinstance(theory, Theory):
        raise ValueError(f"theory must be a Theory object or one of {tuple(THEORIES)}, got {theory!r}")
    if formulas is not None and check_formulas(formulas) != theory.formulas:
        raise ValueError(f"formulas={formulas!r} contradicts the theory's formula set {theory.formulas!r}")
    return theory


# --------------------------------------------------------------------------------- the API
def steady_state(alpha, dim: int = 2, method: str = "closed", formulas: str | None = None,
                 theory=None) -> SteadyState:
    """The homogeneous steady state of the Delta-model and its transport coefficients.

    Parameters
    ----------
    alpha : float
        Restitution coefficient, 0 < alpha <= 1 (alpha = 1: Delta*_st = 0, the elastic gas).
    dim : int
        Dimension, 2 or 3.
    method : {"closed", "normal"}
        Source of the moments (a2, ...) at the steady state: the quasi-steady approximation (first Sonine:
        the seed's (4.5)), or the normal solution of the moment equations ((ap1.14)).
    formulas : {"verified", "seed"}
        Closed forms of nu_kappa and chi (see :mod:`deltagas.theory.frequencies`).
    theory : Theory or str, optional
        The theory (default ``FirstSonine(formulas)``).
    """
    return resolve_theory(theory, formulas).steady_state(alpha, dim, method)


def normal_solutions(alpha, dim: int = 2, formulas: str | None = None, method: str = "robust",
                     delta_star_max: float | None = None, theory=None) -> NormalSolutions:
    """The hydrodynamic normal solutions for one restitution coefficient (cached).

    Parameters
    ----------
    alpha : float
        Restitution coefficient, 0 < alpha <= 1.
    dim : int
        Dimension, 2 or 3.
    formulas : {"verified", "seed"}
        Closed forms of the collision frequencies (see :mod:`deltagas.theory.frequencies`).
    method : {"robust", "paper"}
        Identification of the normal solution (see :mod:`deltagas.theory.normal`).
    delta_star_max : float, default :data:`deltagas.config.DELTA_STAR_MAX`
        Upper end of the Delta* range.
    theory : Theory or str, optional
        The theory (default ``FirstSonine(formulas)``).
    """
    return resolve_theory(theory, formulas).normal_solutions(alpha, dim, method, delta_star_max)


def coefficients(alpha, delta_star, dim: int = 2, formulas: str | None = None, method: str = "robust",
                 delta_star_max: float | None = None, theory=None) -> Coefficients:
    """All hydrodynamic coefficients at one Delta*, from the normal solutions (arguments as
    :func:`normal_solutions`).

    Examples
    --------
    >>> c = coefficients(0.9, 0.05)
    >>> round(c.eta, 4)
    0.9934
    """
    return resolve_theory(theory, formulas).coefficients(alpha, delta_star, dim, method, delta_star_max)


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
                delta_star_max: float | None = None, theory=None) -> DimensionalCoefficients:
    """eta, kappa, mu, zeta^(0), zeta_1 for a :class:`~deltagas.model.DeltaModel` at (n, T)."""
    n = check_positive(density, "density")
    T = check_positive(temperature, "temperature")
    x = float(model.delta_star(T))
    c = coefficients(model.alpha, x, model.dim, formulas, method, delta_star_max, theory)
    e0 = float(eta0(T, model.mass, model.sigma, model.dim))
    k0 = float(kappa0(T, model.mass, model.sigma, model.dim))
    nu = n * model.sigma ** (model.dim - 1) * math.sqrt(2.0 * T / model.mass)
    return DimensionalCoefficients(
        density=n, temperature=T, delta_star=x,
        eta=c.eta * e0, kappa=c.kappa * k0, mu=c.mu * T * k0 / n,
        zeta0=c.zeta0 * nu, zeta1=c.zeta1, reduced=c,
    )


# ------------------------------------------------------------------------------ tables, scans
def steady_table(alphas=(0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0), dim: int = 2, methods=STEADY_METHODS,
                 formula_sets=("verified", "seed"), theory=None) -> list[SteadyState]:
    """Steady states on a grid of alpha, for each method and formula set (rows in that order)."""
    return [steady_state(a, dim, m, f, _with_formulas(theory, f))
            for f in formula_sets for m in methods for a in alphas]


def _with_formulas(theory, formulas):
    """The theory (None, a name or an object) with another formula set."""
    if theory is None or isinstance(theory, str):
        return theory
    return type(theory)(**{**theory.options, "formulas": formulas})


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


def alpha_scan(alphas, dim=2, method="closed", formulas=None, theory=None) -> dict:
    """Steady-state coefficients as arrays over ``alphas`` (for Figs. 6-9)."""
    th = resolve_theory(theory, formulas)
    rows = [th.steady_state(a, dim, method) for a in np.asarray(alphas, dtype=float)]
    keys = ("delta_star", "a2", "a2_slope", "a3", "eta", "kappa", "mu", "zeta1", "b2")
    out = {k: np.array([getattr(r, k) for r in rows]) for k in keys}
    out["alpha"] = np.asarray(alphas, dtype=float)
    return out
