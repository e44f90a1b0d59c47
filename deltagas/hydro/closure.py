"""Constitutive closure of the balance equations (2.17)-(2.19): local n, T -> eta, kappa, mu, zeta^(0), zeta_1.

The Navier-Stokes fluxes (2.26)-(2.27) and the cooling rate zeta = zeta^(0) + zeta_1 div u (3.1) have
coefficients that depend on the local fields only through n, T and the local reduced speed
Delta* = Delta (m / 2T)^(1/2) (ap1.9).  From the normal solutions of :func:`deltagas.normal_solutions`
(reduced functions of Delta*) the dimensional values are (k_B = 1)

* eta   = eta_bar(Delta*) eta0(T)                         (2.31), (2.32)
* kappa = kappa_bar(Delta*) kappa0(T)                     (2.31), (2.33)
* mu    = T kappa0(T) mu_bar(Delta*) / n                  (2.31)
* zeta^(0) = n sigma^(d-1) v0(T) zeta0_bar(Delta*, a2(Delta*))      (2.34), (ap1.13)
* zeta_1 = zeta1_bar(Delta*, a2) b2(Delta*)  (dimensionless)        (3.1), (ap3.4)

and the temperature derivative of the cooling rate, needed by the linear theory and the time-step
control, is T d zeta^(0)/dT = n sigma^(d-1) v0 [zeta0_bar/2 - (Delta*/2) d zeta0_bar/d Delta*], the
Delta*-derivative taken along a2(Delta*) (reading R3 of docs/seed-readings.md).  Since zeta^(0) is
proportional to n, n d zeta^(0)/dn = zeta^(0): zero at the homogeneous steady state.

A dense theory (``theory.is_dense``, the Enskog theory of docs/enskog.md) is evaluated at the *local* packing
fraction phi = n pi^(d/2) (sigma/2)^d / Gamma(d/2+1) of every point (its normal solutions give the coefficients
at any phi, :meth:`~deltagas.theory.NormalSolutions.local`); it adds the bulk viscosity eta_b and the
equation of state p = n T Z (``z``, ``p_n``, ``p_T`` of :class:`ClosureValues`).  A dilute theory ignores n.

Where the closure is trusted
----------------------------
The normal solutions are identified to round-off on the cooling branch (Delta* < Delta*_st, a gas
hotter than the steady state) and near Delta*_st, but not far up the heating branch (a gas much colder
than T_st), where their identification uncertainty grows without bound (docs/normal-solutions.md).
:class:`Closure` computes, once per (theory, alpha, d, method, tolerance), the *identified range*
[Delta*_lo, Delta*_hi]: the largest interval around Delta*_st on which every coefficient's uncertainty,
scaled by the quantity it competes with in the equations, stays below ``tolerance``:

=========  ==================================================================
eta_bar    |eta_bar|                      (the viscous stress)
kappa_bar  |kappa_bar|                    (the Fourier heat flux)
mu_bar     |kappa_bar|                    (mu_bar grad n competes with kappa_bar grad T)
zeta_1     2/d                            (zeta_1 div u adds to the 2/d of the pressure work)
zeta0_bar  |zeta0_bar| + |Delta* zeta0_bar'| (the cooling rate and its T derivative)
=========  ==================================================================

Outside it the policy ``out_of_range`` applies: ``"error"`` (default) raises
:class:`ClosureRangeError` naming the temperature; ``"warn"`` warns once and uses the continuation
values of the normal solutions.  Beyond ``delta_star_max`` (where no normal solution was built) the
closure always refuses.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import config
from .._results import ResultMixin
from .._validation import check_positive
from .._version import __version__
from ..model import DeltaModel
from ..theory import Theory, conductivity_unit, eta0, kappa0, resolve_theory, viscosity_unit  # noqa: F401
from ..theory.gas import mean_free_path, packing_fraction

OUT_OF_RANGE_POLICIES = ("error", "warn")


class ClosureRangeError(ValueError):
    """The local Delta* (i.e. the temperature) left the range where the transport coefficients are
    identified."""


def mean_free_path_ratio(dim: int) -> float:
    """Elastic Boltzmann mean free path in units of l = 1/(n sigma^(d-1)) (:func:`deltagas.theory.gas.mean_free_path`):
    0.3536 (d = 2), 0.2251 (d = 3)."""
    return mean_free_path(1.0, 1.0, dim)


# ------------------------------------------------------------------------- identified range
@dataclass(frozen=True)
class IdentifiedRange:
    """Delta* interval on which the closure is trusted, and what ends it."""

    delta_star_lo: float
    delta_star_hi: float
    delta_star_st: float
    limited_by: str  # the coefficient whose uncertainty ends the range above Delta*_st
    tolerance: float

    def contains(self, delta_star) -> np.ndarray:
        x = np.asarray(delta_star, dtype=float)
        return (x >= self.delta_star_lo) & (x <= self.delta_star_hi)


def _scaled_uncertainty(sols, x):
    """Per-coefficient uncertainty divided by the quantity it competes with (module docstring)."""
    th, al, d = sols.theory, sols.alpha, sols.dim
    moments = sols.moments_at(x)
    eta, kap = sols.eta(x), sols.kappa(x)
    z0 = sols.zeta0(x)
    z0s = sols.zeta0_s(x)
    _, dz = th.zeta0_bar_partials(al, x, moments, d)
    z0_unc = sum(np.abs(dz[k]) * f.uncertainty(x) for k, f in sols.moments.items())
    tiny = 1e-300
    out = {
        "eta": sols.eta.uncertainty(x) / np.maximum(np.abs(eta), tiny),
        "kappa": sols.kappa.uncertainty(x) / np.maximum(np.abs(kap), tiny),
        "mu": sols.mu.uncertainty(x) / np.maximum(np.abs(kap), tiny),
        "zeta1": sols.zeta1.uncertainty(x) / (2.0 / d),
        "zeta0": z0_unc / np.maximum(np.abs(z0) + np.abs(z0s), 1e-12),
    }
    return out


def identified_range(sols, tolerance) -> IdentifiedRange:
    """The identified range of the closure for normal solutions ``sols`` (module docstring), by a scan on a
    fine log grid; cached by the solutions' theory, state, method, range and numerical settings."""
    return _identified_range(sols.theory, sols.alpha, sols.dim, sols.method, float(tolerance), sols.x_max,
                             config.numerics_key())


@lru_cache(maxsize=64)
def _identified_range(theory, alpha, dim, method, tolerance, delta_star_max, numerics) -> IdentifiedRange:
    sols = theory.normal_solutions(alpha, dim, method, delta_star_max)
    x_st = sols.delta_star_st
    x_max = sols.x_max
    x_min = config.DELTA_STAR_MIN
    # above the steady state (or above 0 for alpha = 1): first point where a scaled uncertainty exceeds tol
    start = max(x_st, x_min)
    xs = start * np.exp(np.linspace(0.0, math.log(x_max / start), 6001))
    unc = _scaled_uncertainty(sols, xs)
    worst = np.max(np.vstack(list(unc.values())), axis=0)
    bad = np.nonzero(worst > tolerance)[0]
    if bad.size:
        i = int(bad[0])
        hi = float(xs[max(i - 1, 0)])
        limited = max(unc, key=lambda k: unc[k][i])
    else:
        hi, limited = float(x_max), "delta_star_max"
    if hi <= x_st:
        hi, limited = x_st, limited
    # below: the cooling branch (regular, normally identified to round-off)
    lo = 0.0
    if x_st > x_min:
        xb = np.geomspace(x_min, x_st, 3001)
        ub = np.max(np.vstack(list(_scaled_uncertainty(sols, xb).values())), axis=0)
        badb = np.nonzero(ub > tolerance)[0]
        if badb.size:
            lo = float(xb[min(int(badb[-1]) + 1, xb.size - 1)])
    return IdentifiedRange(lo, hi, float(x_st), limited, float(tolerance))


# ---------------------------------------------------------------------------------- values
@dataclass
class ClosureValues(ResultMixin):
    """Dimensional coefficients at (n, T) (arrays of the broadcast shape of the inputs).

    ``eta`` (shear viscosity), ``kappa`` (thermal conductivity), ``mu`` (diffusive heat conductivity,
    J_q = -kappa grad T - mu grad n), ``zeta0`` (zeroth-order cooling rate, negative = heating),
    ``T_dzeta0_dT`` (T d zeta^(0)/dT at fixed n), ``zeta1`` (Euler coefficient of (3.1), dimensionless),
    ``delta_star`` (the local Delta*); ``eta_bulk`` (bulk viscosity), ``pressure`` (n T Z), ``z`` = p/(nT),
    ``p_n`` = (1/T) dp/dn and ``p_T`` = (1/n) dp/dT (1, 1, 1 and 0 for a dilute theory)."""

    delta_star: np.ndarray
    eta: np.ndarray
    kappa: np.ndarray
    mu: np.ndarray
    zeta0: np.ndarray
    T_dzeta0_dT: np.ndarray
    zeta1: np.ndarray
    eta_bulk: np.ndarray = 0.0
    pressure: np.ndarray = 0.0
    z: np.ndarray = 1.0
    p_n: np.ndarray = 1.0
    p_T: np.ndarray = 1.0
    version: str = __version__


class Closure:
    """The closure for one model (cached normal solutions, vectorised evaluation, range policy).

    Parameters
    ----------
    model : DeltaModel
        alpha, Delta, d, sigma, m.
    formulas : {"verified", "seed"}
        Closed forms of the collision frequencies (docs/seed-readings.md).
    method : {"robust", "paper"}
        Identification of the normal solutions.
    tolerance : float, default :data:`deltagas.config.HYDRO_CLOSURE_TOLERANCE`
        Largest scaled identification uncertainty accepted (module docstring).
    out_of_range : {"error", "warn"}, default :data:`deltagas.config.HYDRO_OUT_OF_RANGE`
        What to do where the local Delta* leaves the identified range.

    Examples
    --------
    >>> from deltagas import DeltaModel
    >>> c = Closure(DeltaModel(0.9, delta=1.0))
    >>> v = c(density=0.01, temperature=c.steady_temperature)     # doctest: +SKIP
    >>> abs(v.zeta0) < 1e-12                                        # doctest: +SKIP
    True
    """

    def __init__(self, model: DeltaModel, formulas: str | None = None, method: str = "robust",
                 tolerance: float | None = None, out_of_range: str | None = None,
                 delta_star_max: float | None = None, theory: Theory | str | None = None):
        if not isinstance(model, DeltaModel):
            raise ValueError(f"model must be a DeltaModel, got {type(model).__name__}")
        self.model = model
        self.theory = resolve_theory(theory, formulas)
        self.formulas = self.theory.formulas
        self.method = method
        self.tolerance = check_positive(config.HYDRO_CLOSURE_TOLERANCE if tolerance is None else tolerance,
                                        "closure tolerance")
        policy = config.HYDRO_OUT_OF_RANGE if out_of_range is None else out_of_range
        if policy not in OUT_OF_RANGE_POLICIES:
            raise ValueError(f"out_of_range must be one of {OUT_OF_RANGE_POLICIES}, got {policy!r}")
        self.out_of_range = policy
        self.delta_star_max = float(config.DELTA_STAR_MAX if delta_star_max is None else delta_star_max)
        self.solutions = self.theory.normal_solutions(model.alpha, model.dim, method, self.delta_star_max)
        self.range = identified_range(self.solutions, self.tolerance)
        self._warned = False
        self.out_of_range_count = 0

    def __repr__(self):
        r = self.range
        return (f"<Closure alpha={self.model.alpha:g} delta={self.model.delta:g} d={self.model.dim} "
                f"{self.theory!r}/{self.method}: Delta* in [{r.delta_star_lo:.4g}, {r.delta_star_hi:.4g}] "
                f"(steady {r.delta_star_st:.6g}, limited by {r.limited_by})>")

    # --- the model's reference temperatures ------------------------------------------------------
    @property
    def delta_star_st(self) -> float:
        return self.range.delta_star_st

    @property
    def steady_temperature(self) -> float:
        """T_st = m Delta^2 / (2 Delta*_st^2) (4.1); inf for alpha = 1 or Delta = 0 (no steady state)."""
        x = self.delta_star_st
        if x == 0.0 or self.model.delta == 0.0:
            return math.inf
        return 0.5 * self.model.mass * (self.model.delta / x) ** 2

    @property
    def temperature_range(self) -> tuple[float, float]:
        """(T_min, T_max) corresponding to the identified Delta* range (T_max = inf when Delta*_lo = 0)."""
        if self.model.delta == 0.0:
            return (0.0, math.inf)
        m, D = self.model.mass, self.model.delta
        lo, hi = self.range.delta_star_lo, self.range.delta_star_hi
        return (0.5 * m * (D / hi) ** 2, math.inf if lo == 0.0 else 0.5 * m * (D / lo) ** 2)

    # --- range policy ---------------------------------------------------------------------------
    def check(self, delta_star, where: str = "") -> np.ndarray:
        """Apply the range policy to an array of Delta*; returns the mask of out-of-range points."""
        x = np.asarray(delta_star, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ClosureRangeError(f"temperature is not finite{where}: Delta* = {x[~np.isfinite(x)].ravel()[0]}")
        if np.any(x > self.delta_star_max):
            raise ClosureRangeError(
                f"temperature too low{where}: Delta* = {np.max(x):.4g} exceeds delta_star_max = "
                f"{self.delta_star_max:g}, beyond which no normal solution is built")
        bad = ~self.range.contains(x)
        if np.any(bad):
            self.out_of_range_count += int(np.count_nonzero(bad))
            xb = float(np.max(x[bad])) if np.any(x[bad] > self.range.delta_star_hi) else float(np.min(x[bad]))
            msg = (f"temperature{where} leaves the range where the transport coefficients are identified: "
                   f"Delta* = {xb:.6g} outside [{self.range.delta_star_lo:.6g}, {self.range.delta_star_hi:.6g}] "
                   f"(T/T_st = {(self.delta_star_st / xb) ** 2 if xb > 0 else math.inf:.4g}; "
                   f"{self.range.limited_by} uncertainty > {self.tolerance:g})")
            if self.out_of_range == "error":
                raise ClosureRangeError(msg + "; set numerics.out_of_range = 'warn' to continue anyway")
            if not self._warned:
                warnings.warn(msg + "; continuing with the continuation of the normal solutions",
                              RuntimeWarning, stacklevel=3)
                self._warned = True
        return bad

    # --- reduced values -------------------------------------------------------------------------
    def reduced(self, delta_star, check: bool = True, where: str = "", phi=None) -> dict:
        """Reduced coefficients at Delta* (array): a2, eta (eta_bar), kappa, mu (mu_bar), zeta0 (zeta0_bar),
        zeta0_s (Delta* d zeta0_bar/d Delta* along a2), zeta1, eta_bulk, and the equation of state z, p_n, p_T,
        zeta0_n (:meth:`~deltagas.theory.NormalSolutions.local`); ``phi``: the local packing fraction (dense
        theories; default the theory's)."""
        x = np.asarray(delta_star, dtype=float)
        if check:
            self.check(x, where)
        return self.solutions.local(x, phi)  # (ap1.13), (2.34), the total slope (reading R3), (ap3.4)

    @property
    def is_dense(self) -> bool:
        """Whether the coefficients depend on the local density (a dense theory)."""
        return bool(self.theory.is_dense)

    # --- dimensional values ---------------------------------------------------------------------
    def __call__(self, density, temperature, check: bool = True) -> ClosureValues:
        """Dimensional eta, kappa, mu, zeta^(0), T dzeta^(0)/dT, zeta_1 at local (n, T) (broadcast arrays)."""
        n = np.asarray(density, dtype=float)
        T = np.asarray(temperature, dtype=float)
        if np.any(~np.isfinite(n)) or np.any(n <= 0):
            raise ValueError("density must be finite and > 0")
        if np.any(~np.isfinite(T)) or np.any(T <= 0):
            raise ValueError("temperature must be finite and > 0")
        n, T = np.broadcast_arrays(n, T)
        m, sig, d = self.model.mass, self.model.sigma, self.model.dim
        x = self.model.delta_star(T)
        phi = packing_fraction(n, sig, d) if self.is_dense else None
        r = self.reduced(x, check, phi=phi)
        v0 = np.sqrt(2.0 * T / m)
        e0 = eta0(T, m, sig, d)  # (2.32)
        k0 = kappa0(T, m, sig, d)  # (2.33)
        nu = n * sig ** (d - 1) * v0  # (2.34)
        return ClosureValues(
            delta_star=x,
            eta=r["eta"] * e0,  # (2.31)
            kappa=r["kappa"] * k0,  # (2.31)
            mu=T * k0 * r["mu"] / n,  # (2.31)
            zeta0=nu * r["zeta0"],  # (2.34)
            T_dzeta0_dT=nu * (0.5 * r["zeta0"] - 0.5 * r["zeta0_s"]),
            zeta1=r["zeta1"],  # (3.1)
            eta_bulk=r["eta_bulk"] * e0,  # (E.31) of docs/enskog.md
            pressure=n * T * r["z"], z=r["z"], p_n=r["p_n"], p_T=r["p_T"],  # (E.4), (E.5)
        )
