"""Inhomogeneous DSMC (periodic box, cells along x, d = 2 velocities): the shear viscosity from the decay
of a transverse velocity wave in the homogeneous steady state.

Method
------
Particles have a position x in [0, L) (the system is homogeneous in y, so y is not tracked) and a 2-d
velocity.  A step of length dt is Bird's scheme: free streaming x += v_x dt (periodic), sorting into
``n_cells`` slabs of width dx = L / n_cells, and the collisions of each cell during dt by the exact-majorant
pair process of :mod:`deltagas.dsmc._kernels` with Bird's pair rate n sigma_T / <N_cell> (so a particle
collides at the local Boltzmann rate).  Collision partners are any two particles of a cell, so the
transport coefficients carry the known O(dx^2) and O(dt^2) errors of DSMC; they are measured and removed by
extrapolation (:func:`viscosity`).

The steady state maintains itself: for alpha < 1 and Delta > 0 the collisions of the Delta-model hold the
temperature at T_st (no thermostat is needed or used); for alpha = 1, Delta = 0 the gas is elastic.  After an
equilibration the wave u_y = u0 sin(kx), k = 2 pi / L, is added to every v_y.  Linearised hydrodynamics
(2.18) with (2.26) gives, for the transverse mode (decoupled from n and T at linear order),

    d u_y / dt = (eta / (m n)) d^2 u_y / dx^2   =>   A(t) = A(0) exp(-gamma t),  gamma = eta k^2 / (m n),

and the kinetic pressure tensor (2.20) obeys P_xy = -eta d u_y / dx.  Two estimates are therefore made in the
hydrodynamic regime (after ``t_skip`` mean free times, over ``decays`` decay times): eta from the fitted decay
rate of the amplitude A_s(t) = (2/N) sum v_y sin(kx), and eta from the flux, the least-squares ratio of the
cos(kx) projection of P_xy to -k A_s.  Both are reported as eta_bar = eta / eta0(T) with eta0 from (2.32) at the
measured temperature (peculiar to the local flow).  Viscous heating is second order in u0 (small u0 keeps it
negligible: for alpha < 1 the collisions remove it, for the elastic gas T rises by (u0/v0)^2 / 2 T at most,
and the measured T is used).  Error bars: jackknife over independent replicas.

Lengths are in mean free paths l = 1/(2^(3/2) n sigma) and times in mean free times tau = 1/nu_E(T_ref)
(:mod:`deltagas.dsmc.observables`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import config
from .._results import ResultMixin
from .._validation import check_alpha, check_delta, check_positive
from .._version import __version__
from ..theory import eta0 as eta0_elastic
from ..stats import MeanErr
from ..theory import steady_state
from . import _kernels as K
from ..runner import run_arrays
from .homogeneous import check_int, check_memory, check_seed, set_threads, temperature_relaxation_time
from .observables import beta, frequency_constant, mean_free_path

KERNEL_VERSION = "shear-1"
DIM = 2


@dataclass
class ShearWaveRun(ResultMixin):
    """One shear-wave measurement (fixed k, cell size, time step), ``kicks`` decays per replica.

    ``eta_bar`` is eta / eta0(T) from the fitted decay rate of the replica- and kick-averaged amplitude;
    ``eta_bar_flux`` from the momentum flux: the least-squares ratio of the cos(kx) projection of P_xy to
    -k A_s, P_xy = kinetic part (2.20) (time-averaged over the streaming by the trapezoid rule) + the
    collisional transfer of the DSMC collisions between particles at different x of a cell;
    ``kinetic_fraction`` the share of the kinetic part (-> 1 as dx -> 0).  MeanErr: jackknife over the
    replicas.  ``T``: temperature in the fit windows (peculiar to the flow); ``gamma``: fitted decay rate per
    mean free time at T_ref; ``gamma_theory``: its value for eta_bar = theory; ``fit_rms``: rms residual of
    the exponential fit over the standard error of the averaged amplitude (the samples are correlated in
    time, so this is a shape check, not a chi^2).  Series after a kick: ``t`` (mean free times),
    ``amplitude`` (A_s / u0, averaged over replicas and kicks) and ``amplitude_err``; ``T_series``.
    """

    alpha: float
    delta: float
    k_l: float
    cell: float
    dt: float
    per_cell: int
    n_cells: int
    n: int
    replicas: int
    kicks: int
    seed: int
    u0: float
    eta_bar: MeanErr
    eta_bar_flux: MeanErr
    kinetic_fraction: MeanErr
    eta_bar_theory: float
    T: MeanErr
    T_ref: float
    gamma: MeanErr
    gamma_theory: float
    fit_rms: float
    fit_window: tuple
    t: np.ndarray
    amplitude: np.ndarray
    amplitude_err: np.ndarray
    T_series: np.ndarray
    collisions: int
    wall_s: float
    complete: bool
    parameters: dict
    version: str = __version__

    def table(self) -> str:
        return (f"shear wave alpha={self.alpha:g} k l={self.k_l:g} dx={self.cell:.4g} l dt={self.dt:g} tau "
                f"N={self.n} ({self.n_cells} cells) x {self.replicas} x {self.kicks} kicks: eta_bar = "
                f"{self.eta_bar:.5f} (decay), {self.eta_bar_flux:.5f} (flux, kinetic share "
                f"{self.kinetic_fraction.mean:.3f}); first Sonine {self.eta_bar_theory:.5f}; T = {self.T:.6g}; "
                f"{self.collisions:.3e} collisions, {self.wall_s:.1f} s")


def _kick(x, v, k, amp, quiet):
    """Add u0 sin(kx) to v_y; with ``quiet``, first remove the current sin(kx), cos(kx) modes of v_y (the
    thermal fluctuation, and what is left of an earlier wave), so that the amplitude starts at exactly u0."""
    sn = np.sin(k * x)
    cs = np.cos(k * x)
    if quiet:
        for r in range(x.shape[0]):
            m = np.stack([sn[r], cs[r]], axis=1)
            coef, *_ = np.linalg.lstsq(m, v[r, :, 1] - v[r, :, 1].mean(), rcond=None)
            v[r, :, 1] -= m @ coef
    v[:, :, 1] += amp * sn


def _fit_decay(t, amp):
    """Least-squares fit of amp = A0 exp(-gamma t) (log-linear start, Gauss-Newton refinement)."""
    pos = amp > 0
    if np.count_nonzero(pos) >= 2:
        c = np.polyfit(t[pos], np.log(amp[pos]), 1)
        g, a0 = -c[0], math.exp(c[1])
    else:
        g, a0 = 0.0, float(np.mean(amp))
    for _ in range(30):
        e = np.exp(-g * t)
        r = amp - a0 * e
        jac = np.stack([e, -a0 * t * e], axis=1)
        step, *_ = np.linalg.lstsq(jac, r, rcond=None)
        a0 += step[0]
        g += step[1]
        if abs(step[1]) <= 1e-12 * max(abs(g), 1e-300):
            break
    return a0, g


def _jackknife(full, loo):
    """Bias-corrected jackknife estimate and standard error."""
    loo = np.asarray(loo, dtype=float)
    r = loo.size
    m = loo.mean()
    return MeanErr(float(r * full - (r - 1) * m), float(math.sqrt((r - 1) / r * np.sum((loo - m) ** 2))), r)


def shear_wave(alpha, k_l=0.2, cell=None, dt=None, per_cell=None, u0=None, replicas=None, seed=0, delta=1.0,
               temperature=1.0, kicks=None, t_equil=None, t_skip=None, decays=None, sample_interval=1.0,
               quiet=True, density=1.0, sigma=1.0, mass=1.0, *, checkpoint=None, resume=False, max_chunks=None,
               progress=False, threads=None, batch=None, chunk_steps=None, callback=None) -> ShearWaveRun:
    """Measure the shear viscosity from the decay of u_y = u0 sin(kx) (d = 2, periodic box L = 2 pi / k).

    Parameters
    ----------
    alpha : float
        Restitution coefficient.  alpha < 1 needs delta > 0 (the steady state at T_st); alpha = 1 needs
        delta = 0 (the elastic gas at ``temperature``).
    k_l : float
        Wave number times the mean free path l (hydrodynamic regime: k l << 1; at most 1).
    cell : float
        Cell width in mean free paths (default config.DSMC_SHEAR_CELL; at most config.DSMC_MAX_CELL).
    dt : float
        Time step in mean free times at T_ref (default config.DSMC_SHEAR_DT; at most config.DSMC_MAX_DT).
    per_cell : int
        Mean particles per cell (default config.DSMC_SHEAR_PER_CELL; at least config.DSMC_MIN_PER_CELL).
    u0 : float
        Wave amplitude in units of v0(T_ref) (default config.DSMC_SHEAR_U0; at most 0.5).
    replicas : int
        Independent replicas (default config.DSMC_SHEAR_REPLICAS; >= 3 for the jackknife).
    kicks : int
        Waves imposed one after the other in each replica, every t_skip + decays / gamma_theory mean free
        times (default config.DSMC_SHEAR_KICKS); the equilibration is paid once.
    t_equil, t_skip, decays : float
        Equilibration before the first kick (mean free times; default 5 for the elastic gas, else the larger
        of 10 and 3 theoretical relaxation times of T), start of the fit window after a kick (default
        config.DSMC_SHEAR_SKIP) and its length in theoretical decay times (default config.DSMC_SHEAR_DECAYS).
    sample_interval : float
        Time between records, mean free times (a whole number of steps).
    quiet : bool
        Remove the sin(kx), cos(kx) modes of v_y before each kick (variance reduction: the amplitude then starts
        at exactly u0; the decay law is unchanged).
    checkpoint, resume, max_chunks, progress, callback, threads, batch, chunk_steps
        As for :func:`deltagas.dsmc.homogeneous.simulate` (chunk_steps is rounded up to whole sampling
        intervals).
    """
    alpha = check_alpha(alpha)
    delta = check_delta(delta)
    if alpha < 1.0 and delta == 0.0:
        raise ValueError("alpha < 1 needs delta > 0 for a steady state (the shear wave is measured in it)")
    if alpha == 1.0 and delta > 0.0:
        raise ValueError("alpha = 1 with delta > 0 has no steady state (use delta = 0 for the elastic gas)")
    k_l = check_positive(k_l, "k_l")
    if k_l > 1.0:
        raise ValueError(f"k_l = {k_l:g} is outside the hydrodynamic regime (need k l <= 1)")
    cell = check_positive(config.DSMC_SHEAR_CELL if cell is None else cell, "cell")
    if cell > config.DSMC_MAX_CELL:
        raise ValueError(f"cell = {cell:g} mean free paths is too large (at most {config.DSMC_MAX_CELL:g})")
    dt = check_positive(config.DSMC_SHEAR_DT if dt is None else dt, "dt")
    if dt > config.DSMC_MAX_DT:
        raise ValueError(f"dt = {dt:g} mean free times is too large for the collision rate "
                         f"(at most {config.DSMC_MAX_DT:g})")
    per_cell = check_int(config.DSMC_SHEAR_PER_CELL if per_cell is None else per_cell, "per_cell",
                         config.DSMC_MIN_PER_CELL)
    u0 = check_positive(config.DSMC_SHEAR_U0 if u0 is None else u0, "u0")
    if u0 > 0.5:
        raise ValueError(f"u0 = {u0:g} v0 is not a small perturbation (at most 0.5)")
    replicas = check_int(config.DSMC_SHEAR_REPLICAS if replicas is None else replicas, "replicas", 3)
    kicks = check_int(config.DSMC_SHEAR_KICKS if kicks is None else kicks, "kicks", 1)
    seed = check_seed(seed)
    temperature = check_positive(temperature, "temperature")
    density = check_positive(density, "density")
    sigma = check_positive(sigma, "sigma")
    mass = check_positive(mass, "mass")
    t_skip = float(config.DSMC_SHEAR_SKIP if t_skip is None else t_skip)
    if t_skip < 0:
        raise ValueError(f"t_skip must be >= 0, got {t_skip:g}")
    decays = check_positive(config.DSMC_SHEAR_DECAYS if decays is None else decays, "decays")
    sample_interval = check_positive(sample_interval, "sample_interval")
    batch = check_int(config.DSMC_BATCH if batch is None else batch, "batch", 1)
    set_threads(threads)

    st = steady_state(alpha, DIM)
    elastic = delta == 0.0
    t_ref = temperature if elastic else st.temperature(delta, mass)
    ell = mean_free_path(density, sigma, DIM)
    tau = 1.0 / (frequency_constant(DIM) * density * sigma * math.sqrt(2.0 * t_ref / mass))
    length = 2.0 * math.pi / k_l * ell
    k = 2.0 * math.pi / length
    n_cells = max(1, int(round(length / (cell * ell))))
    cell_asked, cell = cell, length / n_cells / ell  # the cell actually used
    n = n_cells * per_cell
    eta_th = 1.0 if elastic else st.eta
    gamma_th = eta_th * eta0_elastic(t_ref, mass, sigma, DIM) * k * k / (mass * density) * tau  # per tau
    if t_equil is None:
        t_equil = 5.0 if elastic else max(10.0, 3.0 * temperature_relaxation_time(alpha, DIM))
    t_equil = float(t_equil)
    if t_equil < 0:
        raise ValueError(f"t_equil must be >= 0, got {t_equil:g}")
    per = max(1, int(round(sample_interval / dt)))
    n_eq = per * int(math.ceil(t_equil / (dt * per) - 1e-9))
    t_end = t_skip + decays / gamma_th
    n_seg = per * int(math.ceil(t_end / (dt * per) - 1e-9))
    n_steps = n_eq + kicks * n_seg
    n_samples = n_steps // per
    check_memory(replicas * (n * 8 * 8 + n_samples * K.N_SREC * 8), "replicas")
    dt_phys = dt * tau
    pair_rate = density * beta(DIM) * sigma / per_cell  # Bird: n sigma_T / <N_cell>
    amp = u0 * math.sqrt(2.0 * t_ref / mass)
    if chunk_steps is None:
        chunk = per * max(1, int(config.DSMC_CHUNK_COLLISIONS / (0.5 * n * replicas * dt * per)))
    else:  # a whole number of sampling intervals
        chunk = per * max(1, -(-check_int(chunk_steps, "chunk_steps", 1) // per))
    kick_steps = [n_eq + j * n_seg for j in range(kicks)]

    params = {"kernel": KERNEL_VERSION, "alpha": alpha, "delta": delta, "k_l": k_l, "cell": cell, "cell_asked": cell_asked,
              "dt": dt, "per_cell": per_cell, "n_cells": n_cells, "u0": u0, "replicas": replicas, "kicks": kicks,
              "seed": seed, "temperature": t_ref, "quiet": bool(quiet), "n_eq": n_eq, "n_seg": n_seg,
              "n_steps": n_steps, "sample_every": per, "density": density, "sigma": sigma, "mass": mass}

    def init():
        x = np.empty((replicas, n))
        v = np.empty((replicas, n, DIM))
        K.init_positions(x, seed, length, 0)
        K.init_velocities(v, seed, 0, 0)
        v *= math.sqrt(t_ref / mass)
        return {"x": x, "v": v, "rec": np.zeros((replicas, n_samples, K.N_SREC))}

    xb = np.empty((replicas, n))
    vb = np.empty((replicas, n, DIM))
    counts = np.zeros((replicas, n_cells + 1), np.int64)
    offsets = np.zeros((replicas, n_cells + 1), np.int64)

    def run(arrays, s0, ns):
        if ns > 0:
            K.shear_chunk(arrays["x"], arrays["v"], xb, vb, counts, offsets, seed, s0, ns, per, 0, alpha, delta,
                          length, n_cells, pair_rate, dt_phys, k, batch,
                          arrays["rec"][:, s0 // per:(s0 + ns) // per], config.DSMC_IN_CACHE_BYTES)

    def advance(arrays, s0, ns):
        end_step = s0 + ns
        while s0 < end_step:
            if s0 in kick_steps:  # the kick happens at the start of its step
                _kick(arrays["x"], arrays["v"], k, amp, quiet)
            nxt = min([ks for ks in kick_steps if ks > s0] + [end_step])
            run(arrays, s0, nxt - s0)
            s0 = nxt

    arrays, status = run_arrays("dsmc.shear", params, n_steps, chunk, init, advance, ("x", "v"),
                                checkpoint=checkpoint, resume=resume, every_s=config.DSMC_CHECKPOINT_SECONDS,
                                max_chunks=max_chunks, progress=progress,
                                desc=f"dsmc shear alpha={alpha:g} kl={k_l:g}", callback=callback)
    return _analyse(arrays["rec"], params, status, eta_th, gamma_th, t_skip, t_end, tau, k, amp)


def _analyse(rec, params, status, eta_th, gamma_th, t_skip, t_end, tau, k, amp):
    p = params
    per, n_eq, n_seg, dt = p["sample_every"], p["n_eq"], p["n_seg"], p["dt"]
    n = p["n_cells"] * p["per_cell"]
    mass, density, R = p["mass"], p["density"], p["replicas"]
    done_kicks = max(0, min(p["kicks"], (status.step - n_eq) // n_seg))
    m_seg = n_seg // per
    t = (np.arange(m_seg) + 1) * per * dt  # mean free times since the kick
    win = (t >= t_skip) & (t <= t_end + 1e-9)
    # segments (R, kicks, m_seg, N_SREC): the records after each kick
    segs = np.stack([rec[:, (n_eq + j * n_seg) // per:(n_eq + (j + 1) * n_seg) // per] for j in range(done_kicks)],
                    axis=1) if done_kicks else np.zeros((R, 0, m_seg, K.N_SREC))
    a_s = segs[..., K.SREC_AS]
    ux, uy = segs[..., K.SREC_UX], segs[..., K.SREC_UY]
    s2 = segs[..., K.SREC_SUM_V2] - n * (ux**2 + uy**2) - 0.5 * n * (segs[..., K.SREC_AS] ** 2 + segs[..., K.SREC_AC] ** 2)
    temp = mass * s2 / (DIM * n)
    # cos-projection of P_xy / (m n): kinetic (peculiar, trapezoid over the streaming) + collisional transfer
    flow = segs[..., K.SREC_AS] * segs[..., K.SREC_VXSC] + segs[..., K.SREC_AC] * segs[..., K.SREC_VXCC]
    p_kin = 0.5 * (segs[..., K.SREC_PXYC] + segs[..., K.SREC_PXYC_PRE]) - flow
    p_col = segs[..., K.SREC_XFER] / (per * dt * tau)
    nan = MeanErr(math.nan, math.nan, 0)
    common = dict(alpha=p["alpha"], delta=p["delta"], k_l=p["k_l"], cell=p["cell"], dt=dt, per_cell=p["per_cell"],
                  n_cells=p["n_cells"], n=n, replicas=R, kicks=done_kicks, seed=p["seed"], u0=p["u0"],
                  eta_bar_theory=eta_th, T_ref=p["temperature"], gamma_theory=gamma_th, t=t,
                  collisions=int(rec[:, :status.step // per, K.SREC_NCOLL].sum()), wall_s=status.wall_s,
                  complete=status.complete, parameters=p)
    if done_kicks == 0 or np.count_nonzero(win) < 4:
        return ShearWaveRun(eta_bar=nan, eta_bar_flux=nan, kinetic_fraction=nan, T=nan, gamma=nan, fit_rms=math.nan,
                            fit_window=(t_skip, t_end), amplitude=np.full(m_seg, np.nan),
                            amplitude_err=np.full(m_seg, np.nan), T_series=np.full(m_seg, np.nan), **common)
    amp_r = a_s.mean(axis=1) / amp  # (R, m_seg): each replica's kick-averaged amplitude
    tw = t[win]
    sigma = p["sigma"]

    def estimates(sel):
        a_mean = amp_r[sel][:, win].mean(axis=0)
        _, g = _fit_decay(tw, a_mean)
        t_mean = float(temp[sel][:, :, win].mean())
        eta0_t = eta0_elastic(t_mean, mass, sigma, DIM)
        eta_decay = (g / tau) * mass * density / k**2 / eta0_t
        a_abs = a_s[sel][:, :, win].mean(axis=(0, 1))
        pk = p_kin[sel][:, :, win].mean(axis=(0, 1))
        pc = p_col[sel][:, :, win].mean(axis=(0, 1))
        denom = k * float(np.sum(a_abs * a_abs))
        eta_flux = -mass * density * float(np.sum((pk + pc) * a_abs)) / denom / eta0_t
        share = float(np.sum(pk * a_abs)) / float(np.sum((pk + pc) * a_abs))
        return g, t_mean, eta_decay, eta_flux, share

    full = estimates(np.arange(R))
    loo = [estimates(np.delete(np.arange(R), r)) for r in range(R)]
    est = [_jackknife(full[i], [e[i] for e in loo]) for i in range(5)]
    a_mean = amp_r.mean(axis=0)
    a_err = amp_r.std(axis=0, ddof=1) / math.sqrt(R)
    a0, g = _fit_decay(tw, a_mean[win])
    with np.errstate(divide="ignore", invalid="ignore"):
        rms = float(np.sqrt(np.mean(((a_mean[win] - a0 * np.exp(-g * tw)) / a_err[win]) ** 2)))
    return ShearWaveRun(eta_bar=est[2], eta_bar_flux=est[3], kinetic_fraction=est[4], T=est[1], gamma=est[0],
                        fit_rms=rms, fit_window=(float(tw[0]), float(tw[-1])), amplitude=a_mean, amplitude_err=a_err,
                        T_series=temp.mean(axis=(0, 1)), **common)


# ----------------------------------------------------------------------------------- extrapolation
@dataclass
class ViscosityResult(ResultMixin):
    """Shear viscosity extrapolated to k -> 0, dx -> 0, dt -> 0.

    ``runs``: the ShearWaveRun of every design point; the model
    eta_bar(k, dx, dt) = eta_bar + c_k (k l)^2 + c_x (dx/l)^2 + c_t (dt/tau)^2 is fitted by weighted least
    squares, separately to the decay and to the flux estimates; ``eta_bar`` / ``eta_bar_flux`` are the
    intercepts with their standard errors (scaled by sqrt(chi2/dof) when that exceeds 1), ``coefficients``
    the slopes.  ``eta_bar_theory``: first-Sonine eta_bar_st (4.2) (1 for the elastic gas).
    """

    alpha: float
    delta: float
    eta_bar: MeanErr
    eta_bar_flux: MeanErr
    eta_bar_theory: float
    coefficients: dict
    chi2: dict
    runs: list
    wall_s: float
    version: str = __version__

    def table(self) -> str:
        lines = [f"shear viscosity alpha={self.alpha:g} (d = 2), extrapolated to k, dx, dt -> 0:",
                 f"  eta_bar (decay) {self.eta_bar:.5f}   eta_bar (flux) {self.eta_bar_flux:.5f}   "
                 f"first Sonine {self.eta_bar_theory:.5f}"]
        c = self.coefficients
        lines.append("  slopes (decay): " + ", ".join(f"{k} {v[0]:+.4f} +- {v[1]:.2g}" for k, v in c["decay"].items()))
        lines.append("  slopes (flux):  " + ", ".join(f"{k} {v[0]:+.4f} +- {v[1]:.2g}" for k, v in c["flux"].items()))
        lines.append("  runs:")
        for r in self.runs:
            lines.append(f"    k l={r.k_l:<5g} dx={r.cell:<6.4g} dt={r.dt:<5g} eta_bar {r.eta_bar:.5f}  flux "
                         f"{r.eta_bar_flux:.5f}  (kinetic share {r.kinetic_fraction.mean:.3f})")
        return "\n".join(lines)


def _extrapolate(runs, attr):
    X, y, w, asked = [], [], [], []
    for r in runs:
        me = getattr(r, attr)
        if not (math.isfinite(me.mean) and math.isfinite(me.err) and me.err > 0):
            continue
        X.append([1.0, r.k_l**2, r.cell**2, r.dt**2])
        y.append(me.mean)
        w.append(1.0 / me.err)
        asked.append([r.k_l, r.parameters.get("cell_asked", r.cell), r.dt])
    X, y, w, asked = np.array(X), np.array(y), np.array(w), np.array(asked)
    if len(y) == 0:
        raise ValueError(f"no run has a finite {attr} with an error bar to extrapolate")
    # a variable is fitted only where the design varies it.  The cell used is L / n_cells (a whole number of
    # cells), so runs at different k asked for the same width differ by up to ~1 %: the design, not those
    # differences, decides (their effect, c_x times a 2 % change of dx^2, is far below the error bars).
    # (records without "cell_asked": widths within 5 % count as one)
    cols = [0] + [j for j in (1, 2, 3) if np.ptp(asked[:, j - 1]) > 0.05 * np.max(np.abs(asked[:, j - 1]))]
    if len(y) < len(cols):
        names = {1: "k_l", 2: "cell", 3: "dt"}
        raise ValueError(f"{len(y)} runs cannot fix the intercept and the slopes in "
                         f"{', '.join(names[j] for j in cols[1:])}: add design points")
    Xw = X[:, cols] * w[:, None]
    coef, *_ = np.linalg.lstsq(Xw, y * w, rcond=None)
    cov = np.linalg.inv(Xw.T @ Xw)
    dof = len(y) - len(cols)
    resid = (y - X[:, cols] @ coef) * w
    chi2 = float(resid @ resid) / dof if dof > 0 else math.nan
    scale = math.sqrt(chi2) if dof > 0 and chi2 > 1 else 1.0
    errs = np.sqrt(np.diag(cov)) * scale
    names = {1: "k_l^2", 2: "cell^2", 3: "dt^2"}
    slopes = {names[j]: (float(coef[i]), float(errs[i])) for i, j in enumerate(cols) if j}
    return MeanErr(float(coef[0]), float(errs[0]), len(y)), slopes, chi2


def viscosity(alpha, k_ls=(0.15, 0.2, 0.3), cells=(0.25, 0.5, 1.0), dts=(0.05, 0.1, 0.2), base=None,
              replicas=None, seed=0, delta=1.0, per_cell=None, u0=None, progress=False, **kw) -> ViscosityResult:
    """Shear viscosity by :func:`shear_wave` on a star design around ``base`` = (k l, dx/l, dt/tau)
    (default: the smallest cell and time step and the middle k), extrapolated to k, dx, dt -> 0."""
    import time

    start = time.perf_counter()
    k_ls, cells, dts = tuple(k_ls), tuple(cells), tuple(dts)
    if not (k_ls and cells and dts):
        raise ValueError("k_ls, cells and dts must each hold at least one value")
    if base is None:
        base = (sorted(k_ls)[len(k_ls) // 2], min(cells), min(dts))
    design = []
    for kk in k_ls:
        design.append((kk, base[1], base[2]))
    for c in cells:
        design.append((base[0], c, base[2]))
    for d in dts:
        design.append((base[0], base[1], d))
    design = list(dict.fromkeys(design))
    runs = []
    for i, (kk, c, d) in enumerate(design):
        runs.append(shear_wave(alpha, kk, c, d, per_cell, u0, replicas, seed + 7919 * i, delta, progress=progress,
                               **kw))
    res = extrapolate(runs)
    res.wall_s = time.perf_counter() - start
    return res


def extrapolate(runs) -> ViscosityResult:
    """Fit eta_bar(k, dx, dt) = eta_bar + c_k (k l)^2 + c_x (dx/l)^2 + c_t (dt/tau)^2 to ShearWaveRuns of one
    alpha (terms whose variable does not vary are left out) and return the intercepts."""
    runs = list(runs)
    if not runs or len({(r.alpha, r.delta) for r in runs}) != 1:
        raise ValueError("extrapolate needs runs of one (alpha, delta)")
    eta, c_dec, chi_dec = _extrapolate(runs, "eta_bar")
    eta_f, c_flux, chi_flux = _extrapolate(runs, "eta_bar_flux")
    return ViscosityResult(alpha=runs[0].alpha, delta=runs[0].delta, eta_bar=eta, eta_bar_flux=eta_f,
                           eta_bar_theory=runs[0].eta_bar_theory, coefficients={"decay": c_dec, "flux": c_flux},
                           chi2={"decay": chi_dec, "flux": chi_flux}, runs=runs,
                           wall_s=float(sum(r.wall_s for r in runs)))
