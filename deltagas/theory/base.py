"""The theory seam: one interface for every approximation to the Chapman-Enskog solution of the Delta-model.

A *theory* is an approximation scheme (first Sonine as in the seed, a higher Sonine order, the Enskog
equation at finite density, ...).  It is an object; every consumer (the steady state, the coefficients,
the hydrodynamic closure and modes, the comparisons of the simulations) receives one and never asks which
implementation it holds.  A theory does not know alpha or d: they are arguments of its methods, so that
one object describes the scheme for every state (``steady_state(0.8, theory=FirstSonine())``).

What a theory provides (the abstract methods of :class:`Theory`):

==============================  ==============================================================================
``zeta0_bar``                   the reduced cooling rate zeta0_bar (2.34) at Delta* for given velocity moments
``zeta0_bar_partials``          Delta* d zeta0_bar/dDelta* at fixed moments and d zeta0_bar/d a_k
``quasi_steady_moments``        the moments with the Delta*-derivative terms of their equations dropped ((4.5))
``moment_solutions``            the hydrodynamic (normal) solutions a_k(Delta*) of the moment equations
``collision_frequencies``       nu_eta_bar, nu_kappa_bar at Delta* (2.34)
``steady_coefficients``         eta_bar, kappa_bar, mu_bar, zeta_1 where zeta0_bar = 0 ((4.1a)-(4.4))
``build_normal_solutions``      the normal solutions of the transport equations, one identification method
==============================  ==============================================================================

Written here once, for every theory: the *total* slope of the cooling rate along the hydrodynamic moments
(reading R3 of docs/seed-readings.md), the steady state (4.1) and its two methods, the result objects, the
uncertainty propagation, and the caches (keyed by the theory, the state and every numerical setting they
read, :func:`deltagas.config.numerics_key`).
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, ClassVar, Mapping

import numpy as np
from scipy.optimize import brentq

from .. import config
from .._results import ResultMixin
from .._validation import check_alpha, check_delta_star, check_dim, check_formulas, check_positive
from .._version import __version__
from .sonine import A0, complex_step

COEFFICIENT_KEYS = ("a2", "zeta0", "nu_eta", "nu_kappa", "eta", "kappa", "mu", "zeta1", "b2")
STEADY_METHODS = ("closed", "normal")
#: the keys of :meth:`Theory.steady_coefficients`
STEADY_KEYS = ("zeta0", "nu_eta", "nu_kappa", "eta", "kappa", "mu", "zeta1", "b2")


def _freeze(value):
    if isinstance(value, Mapping):
        return tuple(sorted((k, _freeze(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


# ------------------------------------------------------------------------------ functions of Delta*
class DerivedFunction:
    """A function of Delta* computed from other solutions, with an uncertainty (the interface of
    :class:`~deltagas.theory.normal.GridFunction` that the consumers use: call and ``uncertainty``)."""

    def __init__(self, name: str, value: Callable, uncertainty: Callable):
        self.name, self._value, self._uncertainty = name, value, uncertainty

    def __repr__(self):
        return f"<DerivedFunction {self.name}>"

    def __call__(self, delta_star):
        x = np.asarray(delta_star, dtype=float)
        y = self._value(x)
        return float(y) if x.ndim == 0 else np.asarray(y, dtype=float)

    def uncertainty(self, delta_star):
        x = np.asarray(delta_star, dtype=float)
        u = self._uncertainty(x)
        return float(u) if x.ndim == 0 else np.asarray(u, dtype=float)


# ------------------------------------------------------------------------------------ results
@dataclass(kw_only=True)
class _TheoryValues(ResultMixin):
    """The coefficients of a theory at one state, in the seed's reduced units (fields of both results)."""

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
    a3: float = 0.0
    phi: float = 0.0
    chi: float = 1.0
    z: float = 1.0
    eta_bulk: float = 0.0
    theory: dict = field(default_factory=dict)
    uncertainty: dict = field(default_factory=dict)
    version: str = __version__

    def table(self, keys=None) -> str:
        """The readable table; a dense state (phi > 0) also shows phi, chi, z and eta_bulk."""
        keys = tuple(keys or self._table_keys)
        if self.phi and "phi" not in keys:
            i = keys.index("method") if "method" in keys else len(keys)
            keys = keys[:i] + ("phi", "chi", "z", "eta_bulk") + keys[i:]
        return super().table(keys)


@dataclass(kw_only=True)
class Coefficients(_TheoryValues):
    """Hydrodynamic coefficients at one Delta*, in the seed's reduced units.

    ``zeta0`` is zeta0_bar (2.34); ``nu_eta``, ``nu_kappa`` (2.34); ``eta``, ``kappa``, ``mu`` the reduced
    eta_bar, kappa_bar, mu_bar (2.31), always in the dilute units (2.32)-(2.33) at the same temperature;
    ``zeta1`` the Euler coefficient (3.1) (dimensionless); ``b2`` its Sonine coefficient (ap3.2); ``a3`` the
    third Sonine coefficient (0 by construction in first Sonine).  Dense theories fill ``phi`` (packing
    fraction), ``chi`` (pair correlation at contact), ``z`` = p/(nT) and ``eta_bulk`` (bulk viscosity in the
    units of eta); the dilute gas has 0, 1, 1, 0.  ``theory`` names the theory and its options;
    ``uncertainty`` holds the identification uncertainty of each value.
    """

    _table_keys = ("alpha", "dim", "delta_star") + COEFFICIENT_KEYS + ("a3", "method", "formulas", "theory")


@dataclass(kw_only=True)
class SteadyState(_TheoryValues):
    """Coefficients of the homogeneous steady state, in the seed's reduced units.

    ``delta_star`` is Delta*_st (4.1); ``a2_slope`` is (d a2 / d Delta*)_st; ``zeta0`` the residual of (4.1);
    ``eta``, ``kappa``, ``mu`` are eta_bar_st, kappa_bar_st, mu_bar_st (4.2)-(4.4); ``zeta1`` is zeta_1,st
    (4.1a) and ``b2`` = zeta_1,st / zeta1_bar; ``a3`` as in :class:`Coefficients`, and the dense-gas fields
    ``phi``, ``chi``, ``z``, ``eta_bulk`` likewise.  ``moments`` and ``moment_slopes`` hold every moment of
    the theory and its slope d a_k/d Delta* at the steady state.
    """

    a2_slope: float
    moments: dict = field(default_factory=dict)
    moment_slopes: dict = field(default_factory=dict)

    _table_keys = ("alpha", "dim", "delta_star", "a2", "a2_slope", "a3", "zeta0", "nu_eta", "nu_kappa", "eta",
                   "kappa", "mu", "zeta1", "b2", "method", "formulas", "theory")

    def temperature(self, delta, mass: float = 1.0) -> float:
        """Steady temperature for a given Delta: T_st = m Delta^2 / (2 Delta*_st^2) (from (ap1.9))."""
        delta = check_positive(delta, "delta")
        mass = check_positive(mass, "mass")
        if self.delta_star == 0.0:
            return math.inf
        return 0.5 * mass * (delta / self.delta_star) ** 2


# ---------------------------------------------------------------------------- normal solutions
class NormalSolutions:
    """The hydrodynamic normal solutions of one theory for one (alpha, d, identification method).

    ``moments`` maps the theory's moment names (``"a2"``, ...) to functions of Delta*; ``a2`` (and ``a3``,
    zero where the theory has none) are shortcuts.  ``eta``, ``kappa``, ``mu``, ``zeta1`` are functions of
    Delta* (reduced as in :class:`Coefficients`) with ``uncertainty``; ``extra`` holds theory-specific
    solutions (first Sonine: ``b2``), also reachable as attributes.  :meth:`at` gives a :class:`Coefficients`.
    """

    def __init__(self, theory: "Theory", alpha, dim, method, x_max, moments, eta, kappa, mu, zeta1,
                 extra=None, trajectories=None, eta_bulk=None):
        self.theory, self.alpha, self.dim, self.method, self.x_max = theory, alpha, dim, method, x_max
        self.moments = dict(moments)
        self.eta, self.kappa, self.mu, self.zeta1 = eta, kappa, mu, zeta1
        self.eta_bulk = _ZERO if eta_bulk is None else eta_bulk
        self.extra = dict(extra or {})
        self.trajectories = trajectories or {}

    def __getattr__(self, name):
        extra = self.__dict__.get("extra", {})
        if name in extra:
            return extra[name]
        raise AttributeError(name)

    def __repr__(self):
        return (f"<NormalSolutions {self.theory!r} alpha={self.alpha:g} d={self.dim} method={self.method} "
                f"delta_star_st={self.delta_star_st:.8g}>")

    @property
    def formulas(self) -> str:
        return self.theory.formulas

    @property
    def a2(self):
        return self.moments["a2"]

    @property
    def a3(self):
        return self.moments.get("a3", _ZERO)

    @property
    def delta_star_st(self) -> float:
        """Steady value of Delta*, the zero of zeta0_bar(Delta*, a_k(Delta*)) (4.1): the node of the transport
        equations (where their leading coefficient zeta0_bar/2 vanishes)."""
        nodes = getattr(self.eta, "nodes", None)
        if nodes is not None:
            return float(nodes[0].delta_star) if nodes else 0.0
        return self.theory.steady_delta_star(self.alpha, self.dim, self.moments_function())

    def moments_at(self, x) -> dict:
        return {k: f(x) for k, f in self.moments.items()}

    def moment_slopes_at(self, x) -> dict:
        return {k: f.derivative_s(x) for k, f in self.moments.items()}

    def moments_function(self) -> Callable:
        """x -> {name: a_k(x)}, the form :meth:`Theory.steady_delta_star` takes (knows its ``x_max``)."""
        fn = lambda x: self.moments_at(x)  # noqa: E731
        fn.x_max = self.x_max
        return fn

    def zeta0(self, x):
        """zeta0_bar (ap1.13) along the hydrodynamic moments."""
        x = np.asarray(x, dtype=float)
        return self.theory.zeta0_bar(self.alpha, x, self.moments_at(x), self.dim)

    def zeta0_s(self, x):
        """Delta* d zeta0_bar/dDelta*, the total derivative along the hydrodynamic moments (reading R3)."""
        x = np.asarray(x, dtype=float)
        return self.theory.zeta0_bar_slope(self.alpha, x, self.moments_at(x), self.moment_slopes_at(x), self.dim)

    def local(self, x, phi=None) -> dict:
        """Every reduced coefficient the hydrodynamic equations need at Delta* ``x`` (array): a2, eta, kappa,
        mu, zeta0, zeta0_s (total slope), zeta1, eta_bulk, and the equation of state z = p/(nT),
        p_n = (1/T) dp/dn, p_T = (1/n) dp/dT, zeta0_n = (n/zeta0) dzeta0/dn.  ``phi``: the local packing
        fraction, for theories that depend on the density (dense theories override this; a dilute theory's
        reduced coefficients do not depend on n, so it is ignored)."""
        x = np.asarray(x, dtype=float)
        th, al, d = self.theory, self.alpha, self.dim
        mom, slopes = self.moments_at(x), self.moment_slopes_at(x)
        out = {"a2": self.a2(x), "eta": self.eta(x), "kappa": self.kappa(x), "mu": self.mu(x),
               "zeta0": self.zeta0(x), "zeta0_s": self.zeta0_s(x), "zeta1": self.zeta1(x),
               "eta_bulk": self.eta_bulk(x)}
        out.update(th.equation_of_state(al, x, mom, slopes, d, phi))
        return out

    def at(self, delta_star) -> Coefficients:
        """All coefficients at one Delta*, with identification uncertainties: each solution's own, plus the
        moments' through the explicit moment dependence of zeta0_bar and the collision frequencies."""
        x = check_delta_star(delta_star)
        if np.ndim(x):
            raise ValueError("delta_star must be a scalar for at(); evaluate the attributes for arrays")
        th, al, d = self.theory, self.alpha, self.dim
        mom = {k: float(f(x)) for k, f in self.moments.items()}
        umom = {k: float(f.uncertainty(x)) for k, f in self.moments.items()}
        freqs = {k: float(v) for k, v in th.collision_frequencies(al, x, mom, d).items()}
        z0 = float(th.zeta0_bar(al, x, mom, d))
        b2 = self.extra.get("b2")
        vals = dict(
            a2=mom["a2"],
            zeta0=z0,
            nu_eta=freqs["nu_eta"],
            nu_kappa=freqs["nu_kappa"],
            eta=float(self.eta(x)),
            kappa=float(self.kappa(x)),
            mu=float(self.mu(x)),
            zeta1=float(self.zeta1(x)),
            b2=float(b2(x)) if b2 is not None else math.nan,
        )

        def propagated(fn, value):
            # |f(a_k + h) - f(a_k)| u_k / h summed over the moments, h = max(u_k, 1e-12)
            total = 0.0
            for k, u in umom.items():
                h = max(u, 1e-12)
                total += abs(float(fn({**mom, k: mom[k] + h}) - value)) * u / h
            return total

        unc = dict(
            a2=umom["a2"],
            zeta0=propagated(lambda m: th.zeta0_bar(al, x, m, d), z0),
            nu_eta=propagated(lambda m: th.collision_frequencies(al, x, m, d)["nu_eta"], freqs["nu_eta"]),
            nu_kappa=propagated(lambda m: th.collision_frequencies(al, x, m, d)["nu_kappa"], freqs["nu_kappa"]),
            eta=float(self.eta.uncertainty(x)),
            kappa=float(self.kappa.uncertainty(x)),
            mu=float(self.mu.uncertainty(x)),
            zeta1=float(self.zeta1.uncertainty(x)),
            b2=float(b2.uncertainty(x)) if b2 is not None else math.nan,
        )
        if "a3" in mom:
            unc["a3"] = umom["a3"]
        dense = th.dense_values(al, x, mom, d, extra=vals)
        return Coefficients(alpha=al, dim=d, delta_star=float(x), method=self.method, formulas=th.formulas,
                            a3=mom.get("a3", 0.0), theory=th.describe(), uncertainty=unc, **dense, **vals)


class _Zero:
    """The zero function of Delta* (a moment a theory does not have)."""

    nodes: list = []

    def __call__(self, x):
        x = np.asarray(x, dtype=float)
        return 0.0 if x.ndim == 0 else np.zeros_like(x)

    derivative_s = uncertainty = __call__


_ZERO = _Zero()


# ------------------------------------------------------------------------------------- caches
@lru_cache(maxsize=128)
def _cached_moments(key, theory, alpha, dim, x_max, numerics):
    return theory.moment_solutions(alpha, dim, x_max)


@lru_cache(maxsize=64)
def _cached_normal(theory, alpha, dim, method, x_max, numerics):
    return theory.build_normal_solutions(alpha, dim, method, x_max)


# ------------------------------------------------------------------------------------- the interface
class Theory(abc.ABC):
    """An approximation to the normal (Chapman-Enskog) solution of the Delta-model kinetic equation.

    Subclasses set :attr:`name` (the ``--theory`` name), :attr:`moment_names` and :attr:`methods`, return
    their options from :attr:`options` (hashable values: the object's identity, in caches and in every
    result's ``theory`` record) and implement the abstract methods (module docstring).  Everything else
    is shared.  Theories compare equal when their class and options are equal.
    """

    #: the name of the theory (``--theory NAME``, the key of the registry, every result's ``theory`` record)
    name: ClassVar[str] = "theory"
    #: the velocity moments of f^(0) the theory carries (keys of every ``moments`` mapping)
    moment_names: ClassVar[tuple[str, ...]] = ("a2",)
    #: identification methods of the normal solutions it offers
    methods: ClassVar[tuple[str, ...]] = ("robust",)

    # --- identity ------------------------------------------------------------------------------
    @property
    def options(self) -> dict:
        """The options that define this theory object (``{"formulas": ...}`` at least)."""
        return {"formulas": self.formulas}

    @property
    def formulas(self) -> str:
        """The formula set of the seed's closed forms the theory builds on (``"verified"`` or ``"seed"``)."""
        return check_formulas(getattr(self, "_formulas", None))

    def describe(self) -> dict:
        """Name and options, for result records."""
        return {"name": self.name, **self.options}

    def __eq__(self, other):
        return type(self) is type(other) and _freeze(self.options) == _freeze(other.options)

    def __hash__(self):
        return hash((type(self).__qualname__, _freeze(self.options)))

    def __repr__(self):
        opts = ", ".join(f"{k}={v!r}" for k, v in self.options.items())
        return f"{type(self).__name__}({opts})"

    def moments_key(self):
        """What the moment solutions depend on (default: the whole theory); theories whose moments do not
        depend on some options (first Sonine: the formula set) return less, to share the cache."""
        return self

    # --- the homogeneous problem ---------------------------------------------------------------
    @abc.abstractmethod
    def zeta0_bar(self, alpha, x, moments: Mapping, dim):
        """Reduced cooling rate zeta0_bar = zeta^(0) / (n sigma^(d-1) v0) (2.34) at Delta* = ``x`` for the
        velocity moments ``moments`` (vectorised; complex ``x`` allowed)."""

    @abc.abstractmethod
    def zeta0_bar_partials(self, alpha, x, moments: Mapping, dim):
        """(Delta* d zeta0_bar/dDelta* at fixed moments, {name: d zeta0_bar/d a_k})."""

    @abc.abstractmethod
    def quasi_steady_moments(self, alpha, x, dim) -> dict:
        """The moments with the Delta*-derivative terms of their equations dropped (first Sonine: (4.5));
        exact at Delta* = 0 and a close approximation near the steady state.  Vectorised, complex allowed."""

    @abc.abstractmethod
    def moment_solutions(self, alpha, dim, x_max) -> dict:
        """The hydrodynamic (normal) solutions of the moment equations on [0, x_max]: {name: function of
        Delta* with ``derivative_s``, ``derivative``, ``uncertainty``} (uncached; use :meth:`moments`)."""

    @abc.abstractmethod
    def collision_frequencies(self, alpha, x, moments: Mapping, dim) -> dict:
        """{"nu_eta": nu_eta_bar, "nu_kappa": nu_kappa_bar} at Delta* for the moments (2.34)."""

    @abc.abstractmethod
    def steady_coefficients(self, alpha, dim, x, moments: Mapping, moment_slopes: Mapping) -> dict:
        """The coefficients (keys :data:`STEADY_KEYS`) where zeta0_bar = 0, from the moments and their slopes
        Delta* da_k/dDelta* there (first Sonine: the closed forms (4.1a)-(4.4))."""

    @abc.abstractmethod
    def build_normal_solutions(self, alpha, dim, method, x_max) -> NormalSolutions:
        """Build the normal solutions (uncached; use :meth:`normal_solutions`)."""

    # --- dense gas: the dilute defaults ---------------------------------------------------------
    #: True for a theory whose reduced coefficients depend on the density (its equation of state is not
    #: p = nT); consumers that need the local density (the hydrodynamic solver) ask this
    is_dense: ClassVar[bool] = False

    def dense_values(self, alpha, x, moments: Mapping, dim, extra: Mapping | None = None) -> dict:
        """phi, chi (contact value), z = p/(nT), eta_bulk (units of eta0) at Delta*: 0, 1, 1, 0 for a dilute gas.
        ``extra``: the other coefficients at that point (keys of :data:`STEADY_KEYS`), for a dense theory whose
        bulk viscosity depends on them."""
        return {"phi": 0.0, "chi": 1.0, "z": 1.0, "eta_bulk": 0.0}

    def equation_of_state(self, alpha, x, moments: Mapping, moment_slopes: Mapping, dim, phi=None) -> dict:
        """The pressure and the density dependence the hydrodynamic equations need, at Delta* ``x`` with
        moments and their slopes Delta* da_k/dDelta*: ``z`` = p/(nT), ``p_n`` = (1/T) dp/dn at fixed T,
        ``p_T`` = (1/n) dp/dT at fixed n, ``zeta0_n`` = (n/zeta0) dzeta0/dn at fixed T.  ``phi`` overrides the
        theory's packing fraction (dense theories).  A dilute gas: p = nT and zeta0 proportional to n, all 1."""
        one = 1.0 + 0.0 * np.asarray(x, dtype=float)
        one = float(one) if np.ndim(one) == 0 else one
        return {"z": one, "p_n": one, "p_T": one, "zeta0_n": one}

    # --- shared: the total slope of the cooling rate --------------------------------------------
    def zeta0_bar_slope(self, alpha, x, moments: Mapping, moment_slopes: Mapping, dim):
        """Delta* d zeta0_bar/dDelta* along moments a_k(Delta*) with slopes Delta* da_k/dDelta* (``moment_slopes``):
        the total derivative that (2.29) and (4.3) need (reading R3 of docs/seed-readings.md).  The one
        definition of this slope in the package."""
        s, partial = self.zeta0_bar_partials(alpha, x, moments, dim)
        for k in self.moment_names:
            s = s + partial[k] * moment_slopes[k]
        return s

    # --- shared: cached solutions ----------------------------------------------------------------
    def moments(self, alpha, dim: int = 2, x_max: float | None = None) -> dict:
        """The hydrodynamic moment solutions (cached by the theory, state and numerical settings)."""
        alpha, dim = check_alpha(alpha), check_dim(dim)
        x_max = float(config.DELTA_STAR_MAX if x_max is None else x_max)
        return _cached_moments(self.moments_key(), self, alpha, dim, x_max, config.numerics_key())

    def normal_solutions(self, alpha, dim: int = 2, method: str = "robust",
                         delta_star_max: float | None = None) -> NormalSolutions:
        """The normal solutions for one restitution coefficient (cached by the theory, state, method, range
        and numerical settings).  ``method`` is one of :attr:`methods`."""
        alpha, dim = check_alpha(alpha), check_dim(dim)
        if method not in self.methods:
            raise ValueError(f"method must be one of {self.methods} for {self.name}, got {method!r}")
        x_max = float(config.DELTA_STAR_MAX if delta_star_max is None
                      else check_positive(delta_star_max, "delta_star_max"))
        return _cached_normal(self, alpha, dim, method, x_max, config.numerics_key())

    def coefficients(self, alpha, delta_star, dim: int = 2, method: str = "robust",
                     delta_star_max: float | None = None) -> Coefficients:
        """All hydrodynamic coefficients at one Delta*, from the normal solutions."""
        x = check_delta_star(delta_star)
        sols = self.normal_solutions(alpha, dim, method, delta_star_max)
        if x > sols.x_max:
            raise ValueError(f"delta_star = {x:g} exceeds delta_star_max = {sols.x_max:g}")
        return sols.at(x)

    # --- shared: the steady state (4.1) ----------------------------------------------------------
    def steady_delta_star(self, alpha: float, dim: int, moments=None) -> float:
        """Steady Delta*: the zero of zeta0_bar(Delta*, a_k(Delta*)) (4.1), 0 for alpha = 1.

        ``moments`` is a callable x -> {name: value} (default: :meth:`quasi_steady_moments`); the zero lies
        near the Maxwellian one, the zero of A0 (ap1.15) (reading R5 of docs/seed-readings.md), where the
        bracket starts.
        """
        if alpha == 1.0:
            return 0.0
        if moments is None:
            moments = lambda x: self.quasi_steady_moments(alpha, x, dim)  # noqa: E731
        f = lambda x: float(self.zeta0_bar(alpha, x, moments(x), dim))  # noqa: E731
        xc = brentq(lambda x: A0(alpha, x, dim), 0.0, 10.0)
        x_hi = getattr(moments, "x_max", math.inf)
        lo, hi = 0.5 * xc, min(1.5 * xc, x_hi)
        for _ in range(60):
            if f(lo) > 0 > f(hi):
                break
            lo, hi = 0.5 * lo, min(1.5 * hi, x_hi)
        return brentq(f, lo, hi, xtol=1e-16, rtol=1e-15)

    def steady_state(self, alpha, dim: int = 2, method: str = "closed") -> SteadyState:
        """The homogeneous steady state and its coefficients.

        ``method="closed"``: the moments from :meth:`quasi_steady_moments` (the seed's (4.5)) and their slopes
        by differentiating it; ``"normal"``: the moments and slopes of the normal solutions
        (:meth:`moments`), Delta*_st the zero of zeta0_bar along them.  The same closed forms
        (:meth:`steady_coefficients`) serve both, so that the methods differ exactly by their moment inputs.
        alpha = 1 is the elastic gas (Delta*_st = 0).
        """
        alpha, dim = check_alpha(alpha), check_dim(dim)
        if method not in STEADY_METHODS:
            raise ValueError(f"method must be one of {STEADY_METHODS}, got {method!r}")
        names = self.moment_names
        unc = {}
        qs = lambda k: (lambda t: self.quasi_steady_moments(alpha, t, dim)[k])  # noqa: E731
        if method == "closed":
            x = self.steady_delta_star(alpha, dim)
            mom = {k: float(v) for k, v in self.quasi_steady_moments(alpha, x, dim).items()}
            slopes = {k: float(complex_step(qs(k), x)) for k in names}
        else:
            sol = self.moments(alpha, dim)
            if alpha == 1.0:
                x = 0.0
                slopes = {k: float(sol[k].derivative(1e-6)) for k in names}
            else:
                fn = lambda t: {k: sol[k](t) for k in names}  # noqa: E731
                fn.x_max = config.DELTA_STAR_MAX
                x = self.steady_delta_star(alpha, dim, fn)
                slopes = {k: float(sol[k].derivative_s(x)) / x for k in names}
            mom = {k: float(sol[k](x)) for k in names}
            unc = {k: float(sol[k].uncertainty(x)) for k in names}
        if alpha == 1.0:
            mom = {k: 0.0 for k in names}
        vals = self.steady_coefficients(alpha, dim, float(x), mom, {k: x * slopes[k] for k in names})
        dense = self.dense_values(alpha, float(x), mom, dim, extra=vals)
        return SteadyState(alpha=alpha, dim=dim, delta_star=float(x), a2=float(mom["a2"]),
                           a2_slope=float(slopes["a2"]), a3=float(mom.get("a3", 0.0)), method=method,
                           formulas=self.formulas, theory=self.describe(), uncertainty=unc,
                           moments={k: float(v) for k, v in mom.items()},
                           moment_slopes={k: float(v) for k, v in slopes.items()},
                           **dense, **{k: float(vals[k]) for k in STEADY_KEYS})
