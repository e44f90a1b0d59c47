"""Particle simulations against hydrodynamics: the same small wave in the steady state, amplitude vs time.

:class:`WaveSetup` fixes a wave of the homogeneous steady state - a shear wave (u_y ~ cos kx), a density
wave (n ~ 1 + A cos kx at rest) or a temperature wave (T ~ T_st (1 + A cos kx)) - in a periodic box of
length L (in l = 1/(n_H sigma^(d-1))) along x.  It provides

* the initial profiles for a particle code (:meth:`WaveSetup.initial_profiles`) and the dimensional
  numbers (T_st, v0, l, tau, box size, particle number) for given n_H, sigma, m, Delta
  (:meth:`WaveSetup.particle_parameters`);
* the hydrodynamic run with :class:`~deltagas.hydro.solver.HydroSolver` (:meth:`WaveSetup.hydro_config`);
* the linear prediction c(t) = exp(L(k) t) c(0) (shear: exp(-nu_s k^2 t)).

:func:`particle_probe` turns particle snapshots (positions, velocities) into the same Fourier
coefficients (c_n, c_par, c_perp, c_T) that the solver records, and :func:`wave_comparison` puts the
three side by side: amplitude against time, decay rates of each mode with error bars (hydro: fit
residuals; particles: jackknife over independent replicas), and a figure.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .._results import jsonable
from .._validation import check_alpha, check_dim, check_positive
from .analysis import (
    _window_end,
    fit_complex_exponential,
    fit_exponential,
    fit_replicas,
    linear_prediction,
    mode_amplitudes,
)
from .closure import Closure
from .modes import LONGITUDINAL, linear_modes, reference_state

COMPARISON_KINDS = ("shear", "density", "temperature")
#: the probe coefficient that shows each wave: index into (c_n, c_par, c_perp, c_T)
_SIGNAL = {"shear": 2, "density": 0, "temperature": 3}


@dataclass(frozen=True)
class WaveSetup:
    """A small wave of the homogeneous steady state in a periodic box (lengths in l, times in tau)."""

    alpha: float
    kind: str
    length: float
    amplitude: float = 0.02
    mode: int = 1
    dim: int = 2
    formulas: str = "verified"

    def __post_init__(self):
        check_alpha(self.alpha)
        check_dim(self.dim)
        check_positive(self.length, "length")
        check_positive(self.amplitude, "amplitude")
        if self.kind not in COMPARISON_KINDS:
            raise ValueError(f"kind must be one of {COMPARISON_KINDS}, got {self.kind!r}")
        if self.alpha == 1.0:
            raise ValueError("alpha = 1 has no steady state with Delta > 0")

    @property
    def k(self) -> float:
        return 2.0 * math.pi * self.mode / self.length

    def reference(self):
        return reference_state(self.alpha, self.dim, self.formulas, "normal")

    def initial_coefficients(self) -> np.ndarray:
        """Probe coefficients (c_n, c_par, c_perp, c_T) at t = 0 of A cos(kx) in the chosen field."""
        c = np.zeros(4, dtype=complex)
        c[_SIGNAL[self.kind]] = 0.5 * self.amplitude
        return c

    def initial_profiles(self, x):
        """n/n_H, u_x/v0, u_y/v0, T/T_st at positions x (in l) at t = 0."""
        x = np.asarray(x, dtype=float)
        c = self.amplitude * np.cos(self.k * x)
        z = np.zeros_like(x)
        if self.kind == "shear":
            return 1.0 + z, z, c, 1.0 + z
        if self.kind == "density":
            return 1.0 + c, z, z, 1.0 + z
        return 1.0 + z, z, z, 1.0 + c

    def linear(self, t) -> np.ndarray:
        """The linear prediction of the probe coefficients (nt, 4)."""
        return linear_prediction(self.reference(), self.k, self.initial_coefficients(), np.asarray(t, dtype=float))

    def rates(self) -> dict:
        """Linear eigenvalues (reduced) of the four modes at this k."""
        lm = linear_modes(None, self.dim, np.geomspace(min(1e-4, self.k / 2), self.k, 60), reference=self.reference())
        return {n: complex(lm.eigenvalues[n][-1]) for n in ("shear",) + LONGITUDINAL}

    def hydro_config(self, cells: int = 64, t_end: float | None = None, output_every: float | None = None,
                     **numerics) -> dict:
        """A configuration for :class:`~deltagas.hydro.solver.HydroSolver` (1-D along x)."""
        if t_end is None:
            t_end = self.default_t_end()
        wave = {"kind": self.kind, "mode": [self.mode], "amplitude": self.amplitude}
        return {
            "model": {"alpha": self.alpha, "dim": self.dim, "formulas": self.formulas},
            "domain": {"cells": [cells], "length": [self.length]},
            "initial": {"waves": [wave]},
            "time": {"t_end": t_end, "output_every": output_every or t_end},
            "numerics": numerics,
        }

    def default_t_end(self) -> float:
        """Time over which the signal decays by a factor e^3 (slowest mode present)."""
        r = self.rates()
        if self.kind == "shear":
            rate = -r["shear"].real
        else:
            rate = min(-r["sound+"].real, -r["heat"].real)
        return 3.0 / rate

    def particle_parameters(self, density: float, sigma: float = 1.0, mass: float = 1.0, delta: float = 1.0,
                            width: float | None = None) -> dict:
        """Dimensional numbers for a particle simulation of this wave at number density n_H.

        ``width``: the box size across the wave (in l; default = length), for the particle number."""
        n = check_positive(density, "density")
        from ..model import DeltaModel

        cl = Closure(DeltaModel(self.alpha, delta, self.dim, sigma, mass))
        T = cl.steady_temperature
        ell = 1.0 / (n * sigma ** (self.dim - 1))
        v0 = math.sqrt(2.0 * T / mass)
        w = self.length if width is None else width
        box = [self.length * ell] + [w * ell] * (self.dim - 1)
        return {"T_st": T, "v0": v0, "l": ell, "tau": ell / v0, "box": box,
                "particles": n * float(np.prod(box)), "k": self.k / ell,
                "mean_free_path": ell / (math.sqrt(2.0) * math.pi ** ((self.dim - 1) / 2) / math.gamma((self.dim + 1) / 2))}


def particle_probe(x, v, length: float, mode: int, v0: float, temperature: float, mass: float = 1.0):
    """Probe coefficients (c_n, c_par, c_perp, c_T) of one particle snapshot.

    Parameters
    ----------
    x : (N,) positions along the wave (any unit, with ``length`` the box length in the same unit)
    v : (N, d) velocities (v[:, 0] along the wave, v[:, 1] across)
    v0, temperature : thermal velocity and temperature of the steady state (units of v)
    """
    x = np.asarray(x, dtype=float)
    v = np.asarray(v, dtype=float)
    d = v.shape[1]
    ph = np.exp(-2j * math.pi * mode * x / length)
    N = x.size
    cn = ph.sum() / N  # <n/n_H e^{-ikx}>
    cpar = (v[:, 0] * ph).sum() / (N * v0)  # momentum density ~ n u to linear order
    cperp = (v[:, 1] * ph).sum() / (N * v0)
    e = mass * np.sum(v * v, axis=1) / (d * temperature)  # n T/(n_H T_st) to linear order
    cT = (e * ph).sum() / N - cn
    return np.array([cn, cpar, cperp, cT])


def shear_record_to_probe(t, a_cos, a_sin, v0: float, tau: float = 1.0) -> dict:
    """Probe coefficients of a shear-wave record in the form of the DSMC kernel
    (A_c = (2/N) sum v_y cos kx, A_s = (2/N) sum v_y sin kx per replica, shape (n_rep, nt) or (nt,)):
    c_perp = (A_c - i A_s) / (2 v0); times divided by ``tau``.  Returns {"t", "c"} for
    :func:`wave_comparison`."""
    a_cos = np.atleast_2d(np.asarray(a_cos, dtype=float))
    a_sin = np.atleast_2d(np.asarray(a_sin, dtype=float))
    c = np.zeros(a_cos.shape + (4,), dtype=complex)
    c[..., 2] = (a_cos - 1j * a_sin) / (2.0 * v0)
    return {"t": np.asarray(t, dtype=float) / tau, "c": c}


def _hydro_run(setup: WaveSetup, cells: int, t_end: float, **numerics):
    from .solver import HydroSolver

    s = HydroSolver(setup.hydro_config(cells, t_end, **numerics))
    r = s.run()
    t, c = s.probe_history()
    return t, c[:, 0, :], r


def _mode_fit_table(ref, k, t, c, replicas=None, modes=None):
    """Fit each mode amplitude (those in ``modes``, default: those with an initial weight above 1e-3 of
    the largest); for replicas (n_rep, nt, 4), jackknife error bars."""
    out = {}
    amps = mode_amplitudes(ref, k, c)
    top = max(abs(a[0]) for a in amps.values()) or 1.0
    for name, a in amps.items():
        if (modes is not None and name not in modes) or (modes is None and abs(a[0]) < 1e-3 * top):
            continue
        try:
            if replicas is None:
                f = fit_exponential(t, a, t_max=_window_end(t, a, 1e-2, top), floor=1e-12 * top)
            else:
                ra = np.array([mode_amplitudes(ref, k, cr)[name] for cr in replicas])
                # fit while the replica mean stays above 5 standard errors (the replica scatter at each
                # time), by complex nonlinear least squares; jackknife over the replicas
                se = np.sqrt((np.var(ra.real, axis=0, ddof=1) + np.var(ra.imag, axis=0, ddof=1))
                             / ra.shape[0])
                keep = np.abs(ra.mean(axis=0)) > 5.0 * se
                last = int(np.argmin(keep)) if not keep.all() else keep.size
                last = max(last, 6)
                f = fit_replicas(t[:last], ra[:, :last], fitter=fit_complex_exponential)
            out[name] = f.as_dict()
        except (ValueError, np.linalg.LinAlgError):
            continue
    return out


def wave_comparison(setup: WaveSetup, particles: dict | None = None, cells: int = 64, t_end: float | None = None,
                    figure=None, **numerics) -> dict:
    """Hydrodynamics, linear theory and (optionally) particle data for one wave.

    Parameters
    ----------
    particles : dict, optional
        ``{"t": (nt,), "c": (n_rep, nt, 4)}``: probe coefficients of independent particle replicas at
        reduced times t (e.g. from :func:`particle_probe`), in the units of the setup.
    figure : path, optional
        Write the amplitude-vs-time figure there.

    Returns a dict with the curves, the linear eigenvalues and the fitted rates with error bars.
    """
    t_end = setup.default_t_end() if t_end is None else t_end
    ref = setup.reference()
    th, ch, run = _hydro_run(setup, cells, t_end, **numerics)
    lin = setup.linear(th)
    rates = setup.rates()
    res = {
        "setup": asdict(setup), "k": setup.k, "linear_eigenvalues": {n: [v.real, v.imag] for n, v in rates.items()},
        "hydro": {"t": th, "signal": ch[:, _SIGNAL[setup.kind]].real * 2.0, "fits": _mode_fit_table(ref, setup.k, th, ch)},
        "linear": {"t": th, "signal": lin[:, _SIGNAL[setup.kind]].real * 2.0},
        "hydro_max_deviation_from_linear": float(np.max(np.abs(ch - lin)) / (0.5 * setup.amplitude)),
    }
    if particles is not None:
        tp = np.asarray(particles["t"], dtype=float)
        cp = np.asarray(particles["c"], dtype=complex)
        if cp.ndim == 2:
            cp = cp[None]
        mean = cp.mean(axis=0)
        res["particles"] = {
            "t": tp, "signal": mean[:, _SIGNAL[setup.kind]].real * 2.0,
            "signal_err": (cp[:, :, _SIGNAL[setup.kind]].real * 2.0).std(axis=0, ddof=1) / math.sqrt(cp.shape[0])
            if cp.shape[0] > 1 else None,
            # the modes the wave excites (from its exact initial condition, not from the noisy particle one)
            "fits": _mode_fit_table(ref, setup.k, tp, mean, cp if cp.shape[0] > 1 else None,
                                    modes=list(res["hydro"]["fits"])),
            "replicas": int(cp.shape[0]),
        }
    if figure is not None:
        comparison_figure(res, figure)
    return jsonable(res)


def comparison_figure(res: dict, path):
    from ..io import pyplot, save_figure

    plt = pyplot()

    s = res["setup"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(res["linear"]["t"], res["linear"]["signal"], "k-", lw=1, label="linear theory")
    ax.plot(res["hydro"]["t"], res["hydro"]["signal"], "C0--", lw=1.5, label="Navier-Stokes solver")
    if "particles" in res:
        p = res["particles"]
        err = p.get("signal_err")
        if err is not None:
            ax.errorbar(p["t"], p["signal"], yerr=err, fmt="o", ms=3, color="C3", label=f"particles ({p['replicas']} runs)")
        else:
            ax.plot(p["t"], p["signal"], "o", ms=3, color="C3", label="particles")
    ax.set_xlabel(r"$t / \tau$")
    lab = {"shear": r"$2\,\mathrm{Re}\,\hat u_y(k)/v_0$", "density": r"$2\,\mathrm{Re}\,\delta\hat n(k)/n_H$",
           "temperature": r"$2\,\mathrm{Re}\,\delta\hat T(k)/T_{st}$"}[s["kind"]]
    ax.set_ylabel(lab)
    ax.set_title(rf"{s['kind']} wave, $\alpha$ = {s['alpha']:g}, d = {s['dim']}, $k\ell$ = {res['k']:.4g}", fontsize=10)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=130)
    return path


# ------------------------------------------------------------------------- DSMC (shear wave)
def dsmc_units(dim: int = 2) -> dict:
    """Conversion from the DSMC units of :mod:`deltagas.dsmc` (mean free path l_E = <|V|>/nu_E and mean free
    time 1/nu_E, nu_E = c_d n sigma^(d-1) v0) to the hydrodynamic units l = 1/(n sigma^(d-1)), tau = l/v0."""
    from ..dsmc.observables import frequency_constant, mean_free_path

    c = frequency_constant(dim)
    return {"time": 1.0 / c,  # t/tau = (t/tau_E) / c_d
            "length": mean_free_path(1.0, 1.0, dim),  # l_E / l
            "rate": c}  # lambda tau = (lambda tau_E) c_d


def dsmc_shear_comparison(alpha, k_l: float = 0.2, cells: int = 64, figure=None, **dsmc_kw) -> dict:
    """The transverse wave of point 4: DSMC (:func:`deltagas.dsmc.shear_wave`, d = 2) against the
    Navier-Stokes solver and the linear mode, from the same wave u_y = u0 v0 sin(kx) in the steady state.

    ``k_l`` is k times the DSMC mean free path; the other keywords go to :func:`deltagas.dsmc.shear_wave`
    (replicas, kicks, cell, dt, per_cell, u0, seed, ...).  Rates are in 1/tau (tau = l/v0(T_st),
    l = 1/(n sigma)); the DSMC rate and its error bar are those of its jackknife fit over its own window
    ``fit_window``, and the hydrodynamic amplitude is fitted over the same window.
    """
    from ..dsmc import shear_wave

    run = shear_wave(alpha, k_l=k_l, **dsmc_kw)
    u = dsmc_units(2)
    k = k_l / u["length"]
    setup = WaveSetup(alpha, "shear", length=2.0 * math.pi / k, amplitude=run.u0, dim=2)
    t_d = np.asarray(run.t, dtype=float) * u["time"]
    t_end = float(t_d[-1])
    th, ch, _ = _hydro_run(setup, cells, t_end)
    a_h = np.abs(ch[:, 2]) / abs(ch[0, 2])
    lam = setup.rates()["shear"].real
    w0, w1 = (run.fit_window[0] * u["time"], run.fit_window[1] * u["time"])
    fh = fit_exponential(th, a_h, t_min=w0, t_max=w1)
    g, ge = -run.gamma.mean * u["rate"], run.gamma.err * u["rate"]
    res = {
        "alpha": float(alpha), "k_l_dsmc": float(k_l), "k": k, "length": setup.length, "u0": run.u0,
        "fit_window": [w0, w1],
        "rates": {"linear": lam, "hydro": fh.rate, "hydro_err": fh.rate_err, "dsmc": g, "dsmc_err": ge,
                  "dsmc_theory_first_sonine_closed": -run.gamma_theory * u["rate"]},
        "dsmc_minus_linear_in_sigma": (g - lam) / ge if ge > 0 else math.nan,
        "dsmc_temperature_over_theory": run.T.mean / run.T_ref,
        "dsmc": {"t": t_d, "amplitude": run.amplitude, "amplitude_err": run.amplitude_err,
                 "eta_bar_decay": [run.eta_bar.mean, run.eta_bar.err],
                 "eta_bar_flux": [run.eta_bar_flux.mean, run.eta_bar_flux.err],
                 "cell": run.cell, "dt": run.dt, "n": run.n, "replicas": run.replicas, "kicks": run.kicks,
                 "wall_s": run.wall_s},
        "hydro": {"t": th, "amplitude": a_h},
        "linear": {"t": th, "amplitude": np.exp(lam * th)},
    }
    if figure is not None:
        _dsmc_figure(res, figure)
    return jsonable(res)


def _dsmc_figure(res, path):
    from ..io import pyplot, save_figure

    plt = pyplot()

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    d = res["dsmc"]
    r = res["rates"]
    ax.errorbar(d["t"], d["amplitude"], yerr=d["amplitude_err"], fmt="o", ms=2.5, color="C3", elinewidth=0.8,
                label=f"DSMC ({d['replicas']} replicas x {d['kicks']} waves): {r['dsmc']:.5f} +- {r['dsmc_err']:.5f}")
    ax.plot(res["hydro"]["t"], res["hydro"]["amplitude"], "C0--", lw=1.5,
            label=f"Navier-Stokes solver: {r['hydro']:.5f}")
    ax.plot(res["linear"]["t"], res["linear"]["amplitude"], "k-", lw=0.8, label=f"linear mode: {r['linear']:.5f}")
    ax.axvspan(*res["fit_window"], color="0.92", zorder=0)
    ax.set_yscale("log")
    ax.set_xlabel(r"$t/\tau$")
    ax.set_ylabel(r"$A(t)/A(0)$, shear wave")
    ax.set_title(rf"shear wave, $\alpha$ = {res['alpha']:g}, d = 2, $k\ell$ = {res['k']:.4g} "
                 rf"($k\ell_{{mfp}}$ = {res['k_l_dsmc']:g}); decay rates in $1/\tau$", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)
