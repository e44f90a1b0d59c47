"""Nonlinear Navier-Stokes solver for the Delta-model: (2.17)-(2.19) closed by (2.26), (2.27), (3.1).

Fields n, u_x, u_y, T on a periodic 1-D (x) or 2-D (x, y) box; the gas itself may be d = 2 or 3
(velocity components out of the plane of the box stay zero).  The method (details in docs/hydro.md and
``deltagas.hydro._fv``):

* conservative finite volumes for (n, n u, E), second-order MUSCL reconstruction of (n, u, p) with a slope
  limiter, HLLC interface fluxes for the Euler part (exact for isolated shear and contact waves), central
  second-order viscous and heat fluxes with the local eta, kappa, mu of :class:`~deltagas.hydro.closure.Closure`,
  the cooling term -(d/2) n T (zeta^(0) + zeta_1 div u) at cell centres;
* SSP Runge-Kutta 3 in time, explicit, with the step limited by advection (|u| + c)/h, diffusion
  4 D / h^2 and the stiffness of the cooling term (module constants ``C_ADV``, ``C_DIFF``, ``C_SRC``);
  ``time.dt = "auto"`` takes ``cfl`` times that limit, a fixed ``time.dt`` beyond it is refused;
* positivity: a cell whose reconstruction would make n or p <= 0 falls back to first order; if a stage
  still produces n <= 0, T <= 0 or a non-finite value, the step is retried with half the time step
  (automatic steps only, ``numerics.positivity_retries`` times) and otherwise stopped with
  :class:`PositivityError` naming the field, the place and the time - never a NaN.

Units: lengths in l = 1/(n_H sigma^(d-1)), times in tau = l / v_ref with v_ref = v0(T_ref) = (2 T_ref/m)^(1/2),
T_ref the steady temperature (4.1) unless ``state.temperature`` gives another.  Mass and momentum are
conserved to round-off (flux differences telescope); energy only in the elastic gas.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import config
from .._results import jsonable
from .._validation import check_alpha, check_dim, check_formulas
from .._version import __version__
from ..checkpoint import CheckpointError
from ..runner import run
from ..io import atomic_path, run_record, write_csv, write_json
from ..model import DeltaModel
from ..theory import make_theory
from . import _fv
from .analysis import Probe, linear_prediction, mode_fits
from .closure import Closure, conductivity_unit, viscosity_unit
from .modes import linear_modes, reference_state

#: Stability constants of SSP-RK3: the advective limit used with MUSCL/HLLC, and the reach of the
#: stability region along the negative real axis (2.5127) for diffusion and the cooling term.
C_ADV = 1.0
C_DIFF = 2.5
C_SRC = 2.5

CHECKPOINT_KIND = "hydro.run"
WAVE_KINDS = ("shear", "sound+", "sound-", "heat", "density", "temperature", "velocity", "custom")


class PositivityError(ValueError):
    """A stage of the time integration produced n <= 0, T <= 0 or a non-finite value."""


class StabilityError(ValueError):
    """A fixed time step exceeds the stability limit."""


# =================================================================================== configuration
_REQ = object()


def _err(path, msg):
    return ValueError(f"{path}: {msg}")


def _num(v, path, *, positive=False, nonneg=False, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _err(path, f"must be a number, got {v!r}")
    if integer:
        if isinstance(v, float) and not v.is_integer():
            raise _err(path, f"must be an integer, got {v!r}")
        v = int(v)
    else:
        v = float(v)
        if not math.isfinite(v):
            raise _err(path, f"must be finite, got {v!r}")
    if positive and not v > 0:
        raise _err(path, f"must be > 0, got {v!r}")
    if nonneg and v < 0:
        raise _err(path, f"must be >= 0, got {v!r}")
    return v


def _choice(choices):
    def f(v, path):
        if v not in choices:
            raise _err(path, f"must be one of {choices}, got {v!r}")
        return v
    return f


def _v_float(**kw):
    return lambda v, path: _num(v, path, **kw)


def _v_int(**kw):
    return lambda v, path: _num(v, path, integer=True, **kw)


def _v_bool(v, path):
    if not isinstance(v, bool):
        raise _err(path, f"must be true or false, got {v!r}")
    return v


def _v_str(v, path):
    if not isinstance(v, str) or not v:
        raise _err(path, f"must be a non-empty string, got {v!r}")
    return v


def _v_checked(check):
    """A validator from one of deltagas._validation's checks (its message, prefixed with the key path)."""
    def f(v, path):
        try:
            return check(v)
        except ValueError as exc:
            raise _err(path, str(exc)) from None
    return f


_v_alpha, _v_dim, _v_formulas = _v_checked(check_alpha), _v_checked(check_dim), _v_checked(check_formulas)


def _v_theory(v, path):
    """A theory name of the registry (:data:`deltagas.theory.THEORIES`)."""
    from ..theory import THEORIES

    return _choice(tuple(THEORIES))(v, path)


def _v_word_or_positive(word, what):
    """A validator accepting the keyword ``word`` or a number > 0 (``what``: its name in the message)."""
    def f(v, path):
        if v == word:
            return v
        if isinstance(v, str):
            raise _err(path, f"must be \"{word}\" or {what} > 0, got {v!r}")
        return _num(v, path, positive=True)
    return f


_v_temperature = _v_word_or_positive("steady", "a temperature")
_v_dt = _v_word_or_positive("auto", "a time step")


def _v_list(item, nmin=1, nmax=2):
    def f(v, path):
        if not isinstance(v, (list, tuple)) or not nmin <= len(v) <= nmax:
            raise _err(path, f"must be a list of {nmin} to {nmax} entries, got {v!r}")
        return [item(x, f"{path}[{i}]") for i, x in enumerate(v)]
    return f


def _v_cells(v, path):
    out = _v_list(_v_int(positive=True))(v, path)
    if any(c < 4 for c in out):
        raise _err(path, f"needs at least 4 cells along each axis, got {out}")
    return out


_SCHEMA = {
    "model": {
        "alpha": (_v_alpha, _REQ),
        "delta": (_v_float(nonneg=True), 1.0),
        "dim": (_v_dim, 2),
        "sigma": (_v_float(positive=True), 1.0),
        "mass": (_v_float(positive=True), 1.0),
        "formulas": (_v_formulas, None),
        "method": (_choice(("robust", "paper")), "robust"),
        "theory": (_v_theory, "first-sonine"),
        "phi": (_v_float(nonneg=True), 0.0),
    },
    "state": {
        "density": (_v_float(positive=True), None),
        "temperature": (_v_temperature, "steady"),
    },
    "domain": {
        "cells": (_v_cells, _REQ),
        "length": (_v_list(_v_float(positive=True)), _REQ),
    },
    "initial": {
        "waves": (None, []),  # validated separately
        "noise": (_v_float(nonneg=True), 0.0),
        "noise_modes": (_v_int(positive=True), 3),
        "seed": (_v_int(nonneg=True), 0),
    },
    "time": {
        "t_end": (_v_float(positive=True), _REQ),
        "dt": (_v_dt, "auto"),
        "cfl": (_v_float(positive=True), None),
        "output_every": (_v_float(positive=True), None),
        "series_every": (_v_int(positive=True), 1),
    },
    "numerics": {
        "limiter": (_choice(_fv.LIMITERS), None),
        "riemann": (_choice(_fv.RIEMANN_SOLVERS), None),
        "closure_tolerance": (_v_float(positive=True), None),
        "out_of_range": (_choice(("error", "warn")), None),
        "positivity_retries": (_v_int(nonneg=True), None),
    },
    "output": {
        "dir": (_v_str, "hydro_out"),
        "checkpoint_every": (_v_int(positive=True), None),
        "fields": (_v_bool, True),
    },
}

_WAVE_SCHEMA = {
    "kind": (_choice(WAVE_KINDS), _REQ),
    "mode": (_v_list(_v_int()), _REQ),
    "amplitude": (_v_float(nonneg=True), _REQ),
    "phase": (_v_float(), 0.0),
    "density": (_v_float(), 0.0),
    "velocity": (_v_list(_v_float(), 1, 2), [0.0, 0.0]),
    "temperature": (_v_float(), 0.0),
}


def _config_defaults():
    return {
        ("time", "cfl"): config.HYDRO_CFL,
        ("numerics", "limiter"): config.HYDRO_LIMITER,
        ("numerics", "riemann"): config.HYDRO_RIEMANN,
        ("numerics", "closure_tolerance"): config.HYDRO_CLOSURE_TOLERANCE,
        ("numerics", "out_of_range"): config.HYDRO_OUT_OF_RANGE,
        ("numerics", "positivity_retries"): config.HYDRO_POSITIVITY_RETRIES,
        ("output", "checkpoint_every"): config.HYDRO_CHECKPOINT_EVERY,
        ("model", "formulas"): config.DEFAULT_FORMULAS,
    }


def _check_keys(table, allowed, path):
    if not isinstance(table, dict):
        raise _err(path, f"must be a table, got {table!r}")
    for k in table:
        if k not in allowed:
            where = f"{path}.{k}" if path else k
            raise ValueError(f"unknown key '{where}' (allowed in [{path or 'top level'}]: {', '.join(allowed)})")


def validate_config(raw: dict) -> dict:
    """Check a configuration (parsed TOML) and return it complete, with every default filled in.

    Raises ValueError naming the offending key for unknown keys, missing required keys, wrong types and
    out-of-range values (negative density, T <= 0, ...)."""
    raw = copy.deepcopy(raw)
    _check_keys(raw, _SCHEMA, "")
    defaults = _config_defaults()
    out = {}
    for sec, keys in _SCHEMA.items():
        table = raw.get(sec, {})
        _check_keys(table, keys, sec)
        out[sec] = {}
        for k, (val, default) in keys.items():
            path = f"{sec}.{k}"
            if k in table:
                v = table[k]
                out[sec][k] = val(v, path) if val is not None else v
            elif default is _REQ:
                raise ValueError(f"missing required key '{path}'")
            else:
                d = defaults.get((sec, k), default)
                out[sec][k] = d if val is None or d is None else val(d, path)
    # cross checks
    dom = out["domain"]
    if len(dom["cells"]) != len(dom["length"]):
        raise ValueError(f"domain.length: needs one entry per axis of domain.cells ({len(dom['cells'])}), "
                         f"got {len(dom['length'])}")
    ndim = len(dom["cells"])
    waves = out["initial"]["waves"]
    if not isinstance(waves, list):
        raise ValueError("initial.waves: must be a list of tables ([[initial.waves]])")
    clean = []
    for i, w in enumerate(waves):
        path = f"initial.waves[{i}]"
        _check_keys(w, _WAVE_SCHEMA, path)
        cw = {}
        for k, (val, default) in _WAVE_SCHEMA.items():
            if k in w:
                cw[k] = val(w[k], f"{path}.{k}")
            elif default is _REQ:
                raise ValueError(f"missing required key '{path}.{k}'")
            else:
                cw[k] = copy.deepcopy(default)
        if len(cw["mode"]) != ndim or all(m == 0 for m in cw["mode"]):
            raise ValueError(f"{path}.mode: needs {ndim} integer(s), not all zero, got {cw['mode']}")
        if cw["kind"] != "custom" and (cw["density"] != 0 or cw["temperature"] != 0 or any(cw["velocity"])):
            raise ValueError(f"{path}: density/velocity/temperature are only for kind = \"custom\"")
        cw["velocity"] = (list(cw["velocity"]) + [0.0])[:2]
        clean.append(cw)
    out["initial"]["waves"] = clean
    m, st = out["model"], out["state"]
    if not m["phi"] < 1.0:
        raise ValueError(f"model.phi: must be a packing fraction in [0, 1), got {m['phi']!r}")
    if m["phi"] > 0.0:
        if m["theory"] == "first-sonine":
            raise ValueError("model.phi: the first-sonine theory is dilute; use model.theory = \"enskog\" for a "
                             "packing fraction > 0")
        from ..theory.gas import particle_volume

        n_phi = m["phi"] / particle_volume(m["dim"], m["sigma"])
        if st["density"] is None:
            st["density"] = n_phi
        elif abs(st["density"] / n_phi - 1.0) > 1e-9:
            raise ValueError(f"state.density: {st['density']:g} contradicts model.phi = {m['phi']:g} "
                             f"(which means n = {n_phi:.10g} sigma^-{m['dim']}); give one of them")
    elif st["density"] is None:
        st["density"] = 1.0
    t = out["time"]
    if t["output_every"] is None:
        t["output_every"] = t["t_end"] / 10.0
    if out["model"]["formulas"] is None:
        out["model"]["formulas"] = config.DEFAULT_FORMULAS
    return out


def load_config(source) -> dict:
    """A validated configuration from a TOML file path, a TOML string or a dict."""
    if isinstance(source, dict):
        return validate_config(source)
    p = Path(source)
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source and "=" not in source):
        if not p.exists():
            raise ValueError(f"config file {p} does not exist")
        try:
            raw = tomllib.loads(p.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"config file {p} is not valid TOML: {exc}") from None
    else:
        try:
            raw = tomllib.loads(str(source))
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"config is not valid TOML: {exc}") from None
    return validate_config(raw)


def _physics_parameters(cfg: dict) -> dict:
    """What a checkpoint must match: everything but the output section."""
    return {k: v for k, v in cfg.items() if k != "output"}


# ======================================================================================= units
@dataclass(frozen=True)
class Units:
    """Dimensional values of the solver's units (k_B = 1): n_H, T_ref, l = 1/(n_H sigma^(d-1)),
    v_ref = (2 T_ref/m)^(1/2), tau = l/v_ref."""

    density: float
    temperature: float
    length: float
    velocity: float
    time: float
    delta_star: float  # Delta / v_ref


# ====================================================================================== solver
class _DenseEOS:
    """p = rho theta Z(phi_H rho, Delta*(theta)) and c^2 = theta [p_n + (2/d) Z p_T] in the solver's units, from
    the closure's theory at any (rho, theta) (the face states of the Riemann solver)."""

    def __init__(self, solver):
        self.s = solver

    def state(self, rho, theta):
        """(p, c) at the states (rho, theta)."""
        s = self.s
        x = s.units.delta_star / np.sqrt(2.0 * theta)
        e = s.closure.reduced(x, check=False, phi=s.phi * rho)
        return rho * theta * e["z"], np.sqrt(theta * (e["p_n"] + 2.0 / s.dim * e["z"] * e["p_T"]))


@dataclass
class RunResult:
    """What a run produced: time series, final fields (dimensional), fits of the probes, file paths."""

    config: dict
    units: Units
    t: float
    steps: int
    series_columns: list
    series: np.ndarray
    fields: dict
    summary: dict
    files: list = field(default_factory=list)
    completed: bool = True


class HydroSolver:
    """The nonlinear solver for one validated configuration (see :func:`load_config`).

    Examples
    --------
    >>> s = HydroSolver({"model": {"alpha": 0.9}, "domain": {"cells": [32], "length": [32.0]},
    ...                  "initial": {"waves": [{"kind": "shear", "mode": [1], "amplitude": 1e-3}]},
    ...                  "time": {"t_end": 20.0}})                      # doctest: +SKIP
    >>> r = s.run()                                                       # doctest: +SKIP
    >>> r.summary["probes"][0]["modes"]["shear"]["rel_err_rate"]          # doctest: +SKIP
    """

    def __init__(self, cfg):
        self.cfg = load_config(cfg)
        c = self.cfg
        m, st, dom, num = c["model"], c["state"], c["domain"], c["numerics"]
        self.dim = int(m["dim"])
        self.model = DeltaModel(m["alpha"], m["delta"], self.dim, m["sigma"], m["mass"])
        opts = {"phi": m["phi"]} if m["phi"] > 0 else {}
        self.theory = make_theory(m["theory"], formulas=m["formulas"], **opts)
        self.phi = float(m["phi"])  # packing fraction of n_H (dense theories: the local one is phi n/n_H)
        self.closure = Closure(self.model, method=m["method"], tolerance=num["closure_tolerance"],
                               out_of_range=num["out_of_range"], theory=self.theory)
        self._eos = _DenseEOS(self) if self.closure.is_dense else None
        # reference temperature
        if st["temperature"] == "steady":
            T_ref = self.closure.steady_temperature
            if not math.isfinite(T_ref):
                raise ValueError("state.temperature: \"steady\" needs a steady state (alpha < 1 and delta > 0); "
                                 f"alpha = {m['alpha']:g}, delta = {m['delta']:g} has none - give a temperature")
        else:
            T_ref = float(st["temperature"])
        n_H = float(st["density"])
        ell = 1.0 / (n_H * m["sigma"] ** (self.dim - 1))
        v_ref = math.sqrt(2.0 * T_ref / m["mass"])
        self.units = Units(n_H, T_ref, ell, v_ref, ell / v_ref, m["delta"] / v_ref)
        self.steady = (self.closure.delta_star_st > 0 and m["delta"] > 0
                       and abs(self.units.delta_star / self.closure.delta_star_st - 1.0) < 1e-12)
        self.elastic = m["alpha"] == 1.0 and m["delta"] == 0.0
        self.reference = None
        if self.steady or self.elastic:
            self.reference = reference_state(m["alpha"], self.dim, method="normal",
                                             solutions=self.closure.solutions, theory=self.theory)
        # grid
        self.shape = tuple(int(n) for n in dom["cells"])
        self.lengths = tuple(float(v) for v in dom["length"])
        self.h = tuple(L / n for L, n in zip(self.lengths, self.shape))
        axes = [(np.arange(n) + 0.5) * hx for n, hx in zip(self.shape, self.h)]
        self.coords = tuple(np.meshgrid(*axes, indexing="ij"))
        self.cell_volume = float(np.prod(self.h))
        self.ce, self.ck = viscosity_unit(self.dim), conductivity_unit(self.dim)
        self.limiter, self.riemann = num["limiter"], num["riemann"]
        self.retries = int(num["positivity_retries"])
        tm = c["time"]
        self.fixed_dt = None if tm["dt"] == "auto" else float(tm["dt"])
        self.cfl = float(tm["cfl"])
        if self.cfl > 1.0:
            raise ValueError(f"time.cfl: must be <= 1 (a fraction of the stability limit), got {self.cfl:g}")
        # probes: one per initial wave (deduplicated)
        modes = []
        for w in c["initial"]["waves"]:
            if tuple(w["mode"]) not in modes:
                modes.append(tuple(w["mode"]))
        self.probes = [Probe.from_mode(mm, self.lengths) for mm in modes]
        self._phases = [p.phase(self.coords) for p in self.probes]
        # state
        self.t = 0.0
        self.step_count = 0
        self.U = self.initial_state()
        self.series = []
        self.out_index = 0
        self._last_dt_limit = None
        self._limit_parts = {}

    # ------------------------------------------------------------------------ initial state
    def _wave_fields(self, w):
        probe = Probe.from_mode(w["mode"], self.lengths)
        kv = probe.kvec()
        arg = kv[0] * self.coords[0] + (kv[1] * self.coords[1] if len(self.coords) > 1 else 0.0) + w["phase"]
        kx, ky = probe.k_hat
        px, py = probe.k_perp
        A = w["amplitude"]
        z = np.zeros(self.shape)
        kind = w["kind"]
        if kind == "shear":
            c = A * np.cos(arg)
            return z, px * c, py * c, z
        if kind == "density":
            return A * np.cos(arg), z, z, z
        if kind == "temperature":
            return z, z, z, A * np.cos(arg)
        if kind == "velocity":
            c = A * np.cos(arg)
            return z, kx * c, ky * c, z
        if kind == "custom":
            c = np.cos(arg)
            return (A * w["density"] * c, A * w["velocity"][0] * c, A * w["velocity"][1] * c,
                    A * w["temperature"] * c)
        # eigenvector of a longitudinal mode
        if self.reference is None:
            raise ValueError(f"initial.waves: kind = \"{kind}\" needs the linear modes of a steady reference "
                             "state (state.temperature = \"steady\", alpha < 1, delta > 0, or the elastic gas)")
        lm = linear_modes(None, self.dim, np.geomspace(min(1e-4, probe.k / 2), probe.k, 60),
                          reference=self.reference)
        v = lm.eigenvectors[kind][-1]
        v = v / np.max(np.abs(v))
        e = np.exp(1j * arg)
        dn, du, dT = (A * np.real(vi * e) for vi in v)
        return dn, kx * du, ky * du, dT

    def initial_state(self):
        c = self.cfg["initial"]
        dn = np.zeros(self.shape)
        ux, uy, dT = dn.copy(), dn.copy(), dn.copy()
        for w in c["waves"]:
            a, b, cc, d = self._wave_fields(w)
            dn += a
            ux += b
            uy += cc
            dT += d
        if c["noise"] > 0:
            rng = np.random.default_rng(c["seed"])
            K = c["noise_modes"]
            for f in (dn, ux, uy, dT):
                for mvec in np.ndindex(*(2 * K + 1,) * len(self.shape)):
                    mm = np.array(mvec) - K
                    if not np.any(mm):
                        continue
                    kv = 2 * np.pi * mm / np.array(self.lengths)
                    arg = sum(kv[i] * self.coords[i] for i in range(len(self.shape)))
                    f += c["noise"] / (2 * K + 1) * rng.standard_normal() * np.cos(arg + 2 * np.pi * rng.random())
        rho = 1.0 + dn
        theta = 0.5 * (1.0 + dT)
        if np.any(rho <= 0):
            i = np.unravel_index(np.argmin(rho), rho.shape)
            raise ValueError(f"initial.waves: the initial perturbation makes the density negative "
                             f"(n/n_H = {rho[i]:.4g} at {self._where(i)}); reduce the amplitudes")
        if np.any(theta <= 0):
            i = np.unravel_index(np.argmin(theta), theta.shape)
            raise ValueError(f"initial.waves: the initial perturbation makes the temperature negative "
                             f"(T/T_ref = {2 * theta[i]:.4g} at {self._where(i)}); reduce the amplitudes")
        U = _fv.conserved(rho, ux, uy, theta, self.dim)
        self._coefficients(rho, theta, 0.0)  # closure range check of the initial state
        return U

    def _where(self, idx):
        return "x = " + ", ".join(f"{self.coords[a][idx]:.4g}" for a in range(len(self.shape))) + " l"

    # ------------------------------------------------------------------------- closure
    def _coefficients(self, rho, theta, t):
        T2 = 2.0 * theta  # T / T_ref
        sq = np.sqrt(T2)
        x = self.units.delta_star / sq
        if not np.all(self.closure.range.contains(x)) or np.any(x > self.closure.delta_star_max):
            bad = ~self.closure.range.contains(x)
            i = np.unravel_index(int(np.argmax(np.where(bad, np.abs(x - self.closure.delta_star_st), -1))),
                                 x.shape)
            self.closure.check(x, where=f" at t = {t:.6g} tau, {self._where(i)} (T/T_ref = {T2[i]:.4g})")
        r = self.closure.reduced(x, check=False, phi=self.phi * rho if self.closure.is_dense else None)
        return {
            "z": r["z"], "p_n": r["p_n"], "p_T": r["p_T"],  # the equation of state (E.4)-(E.5), 1 if dilute
            "eta_bulk": self.ce * r["eta_bulk"] * sq if self.closure.is_dense else None,  # (E.31)
            "eta": self.ce * r["eta"] * sq,  # (2.31)-(2.32)
            "kappa": self.ck * r["kappa"] * sq,  # (2.31), (2.33)
            "mu": theta * self.ck * sq * r["mu"] / rho,  # (2.31): mu = T kappa0 mu_bar / n
            "zeta0": rho * sq * r["zeta0"],  # (2.34)
            "theta_dzeta0": rho * sq * (0.5 * r["zeta0"] - 0.5 * r["zeta0_s"]),
            "zeta1": r["zeta1"],  # (3.1)
            "delta_star": x,
        }

    # -------------------------------------------------------------------------- right-hand side
    def _check_state(self, U, t, stage):
        rho, ux, uy, theta = _fv.primitives(U, self.dim)
        for name, f in (("density", rho), ("temperature", theta)):
            bad = ~np.isfinite(f) | (f <= 0)
            if np.any(bad):
                i = np.unravel_index(int(np.argmax(bad)), f.shape)
                val = f[i] if name == "density" else 2 * f[i]
                raise PositivityError(
                    f"{name} became {'non-finite' if not np.isfinite(val) else 'non-positive'} "
                    f"({name[0]}/{name[0]}_ref = {val:.4g}) at t = {t:.6g} tau, {self._where(i)}, "
                    f"in RK stage {stage}")
        return rho, ux, uy, theta

    def rhs(self, U, t, stage=1):
        rho, ux, uy, theta = self._check_state(U, t, stage)
        co = self._coefficients(rho, theta, t)
        p = rho * theta  # the kinetic pressure n T (the whole pressure of a dilute gas)
        eos = self._eos if self.closure.is_dense else None
        dU = _fv.inviscid_divergence(rho, ux, uy, p, self.h, self.dim, self.limiter, self.riemann, eos, theta)
        dU += _fv.dissipative_divergence(rho, ux, uy, theta, co["eta"], co["kappa"], co["mu"], self.h, self.dim,
                                         co["eta_bulk"])
        div = _fv.divergence(ux, uy, self.h)
        dU[3] -= 0.5 * self.dim * p * (co["zeta0"] + co["zeta1"] * div)  # (2.19), (3.1): (d/2) n T zeta
        return dU, (rho, ux, uy, theta, co, div)

    def stability_limit(self, prim) -> tuple[float, dict]:
        """The largest stable time step for the current fields and its three parts."""
        rho, ux, uy, theta, co, div = prim
        d = self.dim
        # sound speed with the Euler term: theta [p_n + p_T (2 Z/d + |zeta_1|)] (1 + 2/d + |zeta_1| if dilute)
        c = np.sqrt(theta * (co["p_n"] + 2.0 * co["p_T"] * co["z"] / d + co["p_T"] * np.abs(co["zeta1"])))
        adv = 0.0
        for a, hx in enumerate(self.h):
            u = ux if a == 0 else uy
            adv += float(np.max(np.abs(u) + c)) / hx
        visc = 2.0 * (d - 1) / d * co["eta"] + (0.0 if co["eta_bulk"] is None else co["eta_bulk"])
        D = max(float(np.max(visc / rho)), float(np.max(2.0 / d * co["kappa"] / rho)))
        diff = 4.0 * D * sum(1.0 / hx**2 for hx in self.h)
        src = float(np.max(np.abs(co["zeta0"] + co["theta_dzeta0"]) + np.abs(co["zeta1"] * div)))
        rate = adv / C_ADV + diff / C_DIFF + src / C_SRC
        parts = {"advection": C_ADV / adv if adv else math.inf, "diffusion": C_DIFF / diff if diff else math.inf,
                 "cooling": C_SRC / src if src else math.inf}
        return 1.0 / rate, parts

    def _rk3(self, U, dt, t, L0):
        L1, _ = (L0, None) if L0 is not None else self.rhs(U, t, 1)
        U1 = U + dt * L1
        L2, _ = self.rhs(U1, t + dt, 2)
        U2 = 0.75 * U + 0.25 * (U1 + dt * L2)
        L3, _ = self.rhs(U2, t + 0.5 * dt, 3)
        U3 = U / 3.0 + 2.0 / 3.0 * (U2 + dt * L3)
        self._check_state(U3, t + dt, "final")
        return U3

    def advance(self, t_stop: float) -> float:
        """One time step, not beyond ``t_stop``; returns the step taken."""
        L0, prim = self.rhs(self.U, self.t, 1)
        lim, parts = self.stability_limit(prim)
        self._last_dt_limit, self._limit_parts = lim, parts
        if self.fixed_dt is not None:
            if self.fixed_dt > lim:
                raise StabilityError(
                    f"time.dt = {self.fixed_dt:.6g} exceeds the stability limit {lim:.6g} (in tau) at t = "
                    f"{self.t:.6g} (advection {parts['advection']:.4g}, diffusion {parts['diffusion']:.4g}, "
                    f"cooling {parts['cooling']:.4g}); use a smaller time.dt or \"auto\"")
            dt = self.fixed_dt
        else:
            dt = self.cfl * lim
        remaining = t_stop - self.t
        if dt >= remaining or remaining - dt < 1e-6 * dt:
            dt, snap = remaining, True
        else:
            snap = False
        tries = 0
        while True:
            try:
                U = self._rk3(self.U, dt, self.t, L0)
                break
            except PositivityError as exc:
                if self.fixed_dt is not None or tries >= self.retries:
                    hint = ("use a smaller time.dt" if self.fixed_dt is not None else
                            f"also after {tries} halvings of the time step")
                    raise PositivityError(f"{exc}; {hint} (the flow is not resolved: refine the grid, lower the "
                                          "amplitudes, or use a more dissipative numerics.limiter)") from None
                dt *= 0.5
                snap = False
                tries += 1
                L0 = None
        self.U = U
        self.t = t_stop if snap else self.t + dt
        self.step_count += 1
        return dt

    # ------------------------------------------------------------------------- diagnostics
    def series_columns(self):
        cols = ["t", "mass", "momentum_x", "momentum_y", "energy", "n_min", "n_max", "T_min", "T_max",
                "delta_star_min", "delta_star_max"]
        for p in self.probes:
            tag = "k" + "_".join(str(m) for m in p.mode)
            for q in ("n", "upar", "uperp", "T"):
                cols += [f"{tag}_{q}_re", f"{tag}_{q}_im"]
        return cols

    def record(self):
        rho, ux, uy, theta = _fv.primitives(self.U, self.dim)
        V = self.cell_volume
        tot = self.U.reshape(4, -1).sum(axis=1) * V
        x = self.units.delta_star / np.sqrt(2.0 * theta)
        row = [self.t, tot[0], tot[1], tot[2], tot[3], rho.min(), rho.max(), 2 * theta.min(), 2 * theta.max(),
               x.min(), x.max()]
        for p, ph in zip(self.probes, self._phases):
            cc = p.coefficients(ph, rho - 1.0, ux, uy, 2.0 * theta - 1.0)
            for v in cc:
                row += [v.real, v.imag]
        self.series.append(np.array(row, dtype=float))

    def fields(self) -> dict:
        """Dimensional fields n, u_x, u_y, T and the cell-centre coordinates (in l and dimensional)."""
        rho, ux, uy, theta = _fv.primitives(self.U, self.dim)
        u = self.units
        out = {"n": rho * u.density, "ux": ux * u.velocity, "uy": uy * u.velocity, "T": 2 * theta * u.temperature,
               "t": np.array(self.t), "t_dimensional": np.array(self.t * u.time)}
        for a, name in enumerate("xy"[: len(self.shape)]):
            out[name] = self.coords[a]
        return out

    def probe_history(self):
        """Times and complex probe coefficients (nt, n_probes, 4) from the recorded series."""
        S = np.array(self.series)
        t = S[:, 0]
        c = S[:, 11:].reshape(S.shape[0], len(self.probes), 4, 2)
        return t, c[..., 0] + 1j * c[..., 1]

    def summary(self) -> dict:
        S = np.array(self.series)
        first, last = S[0], S[-1]
        def rel(i):
            ref = abs(first[i]) if abs(first[i]) > 0 else max(abs(first[1]), 1.0)
            return float(abs(last[i] - first[i]) / ref)
        out = {
            "t": self.t, "steps": self.step_count,
            "conservation": {"mass_rel_change": rel(1),
                             "momentum_x_change": float(abs(last[2] - first[2]) / first[1]),
                             "momentum_y_change": float(abs(last[3] - first[3]) / first[1]),
                             "energy_rel_change": rel(4)},
            "extremes": {"n_min": float(S[:, 5].min()), "n_max": float(S[:, 6].max()),
                         "T_min": float(S[:, 7].min()), "T_max": float(S[:, 8].max())},
            "closure": {"delta_star_range": [self.closure.range.delta_star_lo, self.closure.range.delta_star_hi],
                        "limited_by": self.closure.range.limited_by,
                        "out_of_range_points": self.closure.out_of_range_count},
            "last_dt_limit": self._last_dt_limit, "limit_parts": self._limit_parts,
            "probes": [],
        }
        if self.reference is not None and len(self.series) >= 3:
            t, c = self.probe_history()
            for j, p in enumerate(self.probes):
                pred = linear_prediction(self.reference, p.k, c[0, j], t)
                scale = float(np.max(np.abs(c[0, j]))) or 1.0
                out["probes"].append({
                    "mode": list(p.mode), "k": p.k,
                    "max_deviation_from_linear": float(np.max(np.abs(c[:, j] - pred)) / scale),
                    "modes": mode_fits(self.reference, p, t, c[:, j]),
                })
        return jsonable(out)

    # ------------------------------------------------------------------------------- run
    def output_times(self):
        t_end, dto = self.cfg["time"]["t_end"], self.cfg["time"]["output_every"]
        n = int(math.floor(t_end / dto * (1.0 + 1e-12)))
        ts = [j * dto for j in range(n + 1)]
        if t_end - ts[-1] > 1e-9 * dto:
            ts.append(t_end)
        else:
            ts[-1] = t_end
        return ts

    def _restore(self, state):
        if state["U"].shape != self.U.shape:
            raise CheckpointError(f"checkpoint: state shape {state['U'].shape} does not match the grid {self.U.shape}")
        self.U = np.array(state["U"], dtype=float)
        self.t = float(state["t"])
        self.step_count = int(state["step"])
        self.out_index = int(state["out_index"])
        self.series = [np.array(r) for r in state["series"]]

    def _write_fields(self, out_dir, j):
        f = self.fields()
        meta = json.dumps(jsonable({"t": self.t, "t_dimensional": self.t * self.units.time, "index": j,
                                    "parameters": self.cfg, "units": self.units.__dict__, "version": __version__}))
        path = Path(out_dir) / f"fields_{j:05d}.npz"
        with atomic_path(path, suffix=".npz") as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, meta=np.array(meta), **f)
        return path

    def _write_series(self, out_dir):
        return write_csv(Path(out_dir) / "series.csv", self.series_columns(), [list(r) for r in self.series])

    def run(self, out_dir=None, resume: bool = False, progress: bool = False, max_steps: int | None = None):
        """Integrate to ``time.t_end``.

        Parameters
        ----------
        out_dir : path, optional
            Where to write run.json, fields_*.npz, series.csv, summary.json and checkpoint.npz (default:
            nothing is written; ``output.dir`` is used by the CLI).
        resume : bool
            Continue from ``out_dir/checkpoint.npz`` (parameters must match; the result is bit-identical
            to an uninterrupted run).
        progress : bool
            Show a tqdm progress bar over simulated time.
        max_steps : int, optional
            Stop (with a checkpoint) after this many steps in this call.
        """
        out = Path(out_dir) if out_dir is not None else None
        ckpt = out / "checkpoint.npz" if out is not None else None
        files = []
        if resume:
            if out is None:
                raise ValueError("resume needs an output directory with a checkpoint")
        elif out is not None:
            if ckpt.exists():
                raise ValueError(f"output.dir: {out} already holds a run (checkpoint.npz); continue it with "
                                 "--resume or choose another output directory")
            out.mkdir(parents=True, exist_ok=True)
            rec = run_record("deltagas hydro run", self.cfg, units=self.units.__dict__,
                             closure=repr(self.closure), reference=self.reference)
            files.append(write_json(out / "run.json", rec))
        stepper = _Stepper(self, out, files)
        if not resume:
            self.record()
            if out is not None and self.cfg["output"]["fields"]:
                files.append(self._write_fields(out, 0))
            self.out_index = 1
        status = run(stepper, checkpoint=ckpt, resume=resume, every_chunks=self.cfg["output"]["checkpoint_every"],
                     max_chunks=max_steps, progress=progress, desc="hydro", unit="tau", leave=True,
                     bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} tau [{elapsed}<{remaining}]")
        completed = status.complete
        summ = self.summary()
        summ["wall_s"] = status.wall_s
        summ["completed"] = completed
        if out is not None:
            files.append(ckpt)
            files.append(self._write_series(out))
            if completed:
                files.append(write_json(out / "summary.json", run_record("deltagas hydro run", self.cfg, **summ)))
        return RunResult(self.cfg, self.units, self.t, self.step_count, self.series_columns(),
                         np.array(self.series), self.fields(), summ, [str(f) for f in files], completed)


class _Stepper:
    """A :class:`HydroSolver` run as a stepper of :func:`deltagas.runner.run`: a chunk is one time step (with
    the records and output files it is due for); the snapshot holds the state arrays (replaced, never changed
    in place, by a step) and the number of series rows."""

    def __init__(self, solver, out, files):
        self.solver = solver
        self.out = out
        self.files = files
        self.kind = CHECKPOINT_KIND
        self.parameters = _physics_parameters(solver.cfg)
        self.times = solver.output_times()
        self.total = self.times[-1]

    @property
    def position(self):
        return self.solver.t

    def done(self):
        return self.solver.out_index >= len(self.times)

    def advance_chunk(self):
        s, out = self.solver, self.out
        t_stop = self.times[s.out_index]
        s.advance(t_stop)
        reached = s.t >= t_stop
        if reached or s.step_count % s.cfg["time"]["series_every"] == 0:
            s.record()
        if reached:
            if out is not None:
                if s.cfg["output"]["fields"]:
                    self.files.append(s._write_fields(out, s.out_index))
                self.files.append(s._write_series(out))
            s.out_index += 1

    def snapshot(self):
        s = self.solver
        U, t, step, out_index, rows = s.U, s.t, s.step_count, s.out_index, len(s.series)
        series = s.series
        return lambda: {"U": U, "t": np.array(t), "step": np.array(step), "out_index": np.array(out_index),
                        "series": np.array(series[:rows])}

    def restore(self, state):
        self.solver._restore(state)


def run_config(source, out_dir=None, resume: bool = False, progress: bool = True,
               max_steps: int | None = None) -> RunResult:
    """Load a configuration and run it (output in ``out_dir`` or ``output.dir``)."""
    cfg = load_config(source)
    solver = HydroSolver(cfg)
    return solver.run(out_dir or cfg["output"]["dir"], resume=resume, progress=progress, max_steps=max_steps)
