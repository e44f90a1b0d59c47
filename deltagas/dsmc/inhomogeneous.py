"""Shear viscosity from the decay of a transverse velocity wave in the homogeneous steady state, a use of
the slab DSMC :class:`deltagas.dsmc.slab.SlabDSMC` (d = 2 or 3).

Method
------
After an equilibration the wave u_y = u0 sin(kx), k = 2 pi / L, is imposed (``kicks`` times per replica, each
after removing the current sin/cos modes of v_y: a "quiet" start at exactly u0).  Linearised hydrodynamics
(2.18) with (2.26) gives, for the transverse mode (decoupled from n and T at linear order),

    d u_y / dt = (eta / (m n)) d^2 u_y / dx^2   =>   A(t) = A(0) exp(-gamma t),  gamma = eta k^2 / (m n),

and P_xy = -eta d u_y / dx.  Two estimates are made in the hydrodynamic regime (after ``t_skip`` mean free
times, over ``decays`` decay times): eta from the fitted decay rate of the amplitude A_s(t) = (2/N) sum v_y
sin(kx), and eta from the flux, the least-squares ratio of the cos(kx) projection of P_xy (kinetic part in
the local rest frame + collisional transfer, :meth:`SlabSamples.fields`) to -k A_s.  Both are reported as
eta_bar = eta / eta0(T) with eta0 from (2.32) at the measured temperature (peculiar to the flow).  Viscous
heating is second order in u0 (for alpha < 1 the collisions remove it, for the elastic gas T rises by
(u0/v0)^2 / 2 T at most, and the measured T is used).  Error bars: jackknife over independent replicas.

Lengths are in mean free paths l (:func:`deltagas.dsmc.observables.mean_free_path`) and times in mean free
times tau = 1/nu_E(T_ref).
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
from .homogeneous import check_int, temperature_relaxation_time
from .slab import KERNEL_VERSION, SlabDSMC, Wave


@dataclass
class ShearWaveRun(ResultMixin):
    """One shear-wave measurement (fixed k, cell size, time step), ``kicks`` decays per replica.

    ``eta_bar`` is eta / eta0(T) from the fitted decay rate of the replica- and kick-averaged amplitude;
    ``eta_bar_flux`` from the momentum flux: the least-squares ratio of the cos(kx) projection of P_xy to
    -k A_s, P_xy = kinetic part (2.20) in the local rest frame (time-centred over the streaming) + the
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
    dim: int = 2

    def table(self) -> str:
        return (f"shear wave alpha={self.alpha:g} d={self.dim} k l={self.k_l:g} dx={self.cell:.4g} l dt={self.dt:g} "
                f"tau N={self.n} ({self.n_cells} cells) x {self.replicas} x {self.kicks} kicks: eta_bar = "
                f"{self.eta_bar:.5f} (decay), {self.eta_bar_flux:.5f} (flux, kinetic share "
                f"{self.kinetic_fraction.mean:.3f}); first Sonine {self.eta_bar_theory:.5f}; T = {self.T:.6g}; "
                f"{self.collisions:.3e} collisions, {self.wall_s:.1f} s")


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


def jackknife(full, loo):
    """Bias-corrected jackknife estimate and standard error from the full-sample value and the
    leave-one-out values."""
    loo = np.asarray(loo, dtype=float)
    r = loo.size
    m = loo.mean()
    return MeanErr(float(r * full - (r - 1) * m), float(math.sqrt((r - 1) / r * np.sum((loo - m) ** 2))), r)


def kick_schedule(n_eq, n_seg, kicks, wave):
    """Waves imposed at steps n_eq + j n_seg, j < kicks."""
    return [(n_eq + j * n_seg, wave) for j in range(kicks)]


def equilibration_time(alpha, dim, elastic):
    """Default equilibration before the first wave (mean free times): 5 for the elastic gas, else the larger
    of 10 and 3 theoretical relaxation times of T."""
    return 5.0 if elastic else max(10.0, 3.0 * temperature_relaxation_time(alpha, dim))


def shear_wave(alpha, k_l=0.2, cell=None, dt=None, per_cell=None, u0=None, replicas=None, seed=0, delta=1.0,
               temperature=1.0, kicks=None, t_equil=None, t_skip=None, decays=None, sample_interval=1.0,
               quiet=True, density=1.0, sigma=1.0, mass=1.0, dim=2, *, checkpoint=None, resume=False,
               max_chunks=None, progress=False, threads=None, batch=None, chunk_steps=None,
               callback=None, observers=()) -> ShearWaveRun:
    """Measure the shear viscosity from the decay of u_y = u0 sin(kx) (periodic box L = 2 pi / k).

    Parameters
    ----------
    alpha : float
        Restitution coefficient.  alpha < 1 needs delta > 0 (the steady state at T_st); alpha = 1 needs
        delta = 0 (the elastic gas at ``temperature``).
    k_l : float
        Wave number times the mean free path l (hydrodynamic regime: k l << 1; at most 1).
    cell, dt, per_cell
        Cell width (mean free paths), time step (mean free times at T_ref), mean particles per cell:
        see :class:`deltagas.dsmc.slab.SlabDSMC` (defaults config.DSMC_SHEAR_CELL, _DT, _PER_CELL).
    u0 : float
        Wave amplitude in units of v0(T_ref) (default config.DSMC_SHEAR_U0; at most 0.5).
    replicas : int
        Independent replicas (default config.DSMC_SHEAR_REPLICAS; >= 3 for the jackknife).
    kicks : int
        Waves imposed one after the other in each replica, every t_skip + decays / gamma_theory mean free
        times (default config.DSMC_SHEAR_KICKS); the equilibration is paid once.
    t_equil, t_skip, decays : float
        Equilibration before the first kick (mean free times; default :func:`equilibration_time`), start of
        the fit window after a kick (default config.DSMC_SHEAR_SKIP) and its length in theoretical decay times
        (default config.DSMC_SHEAR_DECAYS).
    sample_interval : float
        Time between records, mean free times (a whole number of steps).
    quiet : bool
        Remove the sin(kx), cos(kx) modes of v_y before each kick (variance reduction: the amplitude then starts
        at exactly u0; the decay law is unchanged).
    dim : int
        2 (disks) or 3 (spheres).
    checkpoint, resume, max_chunks, progress, callback, threads, batch, chunk_steps, observers
        As for :meth:`deltagas.dsmc.slab.SlabDSMC.run` (chunk_steps is rounded up to whole sampling intervals;
        observers, e.g. :class:`deltagas.particles.trajectory.SlabTrajectory`, see the run of kind
        ``dsmc.shear``).
    """
    alpha = check_alpha(alpha)
    delta = check_delta(delta)
    u0 = check_positive(config.DSMC_SHEAR_U0 if u0 is None else u0, "u0")
    if u0 > 0.5:
        raise ValueError(f"u0 = {u0:g} v0 is not a small perturbation (at most 0.5)")
    replicas = check_int(config.DSMC_SHEAR_REPLICAS if replicas is None else replicas, "replicas", 3)
    kicks = check_int(config.DSMC_SHEAR_KICKS if kicks is None else kicks, "kicks", 1)
    t_skip = float(config.DSMC_SHEAR_SKIP if t_skip is None else t_skip)
    if t_skip < 0:
        raise ValueError(f"t_skip must be >= 0, got {t_skip:g}")
    decays = check_positive(config.DSMC_SHEAR_DECAYS if decays is None else decays, "decays")
    elastic = delta == 0.0
    box = SlabDSMC(alpha, delta, dim, k_l=k_l, cell=cell, dt=dt, per_cell=per_cell, replicas=replicas, seed=seed,
                   modes=2, sample_every=sample_interval, temperature=temperature if elastic else None,
                   density=density, sigma=sigma, mass=mass, batch=batch, threads=threads)
    d = box.dim
    st = steady_state(alpha, d)
    eta_th = 1.0 if elastic else st.eta
    k, tau = box.k, box.tau
    gamma_th = eta_th * eta0_elastic(box.T_ref, mass, sigma, d) * k * k / (mass * density) * tau  # per tau
    t_equil = equilibration_time(alpha, d, elastic) if t_equil is None else float(t_equil)
    if t_equil < 0:
        raise ValueError(f"t_equil must be >= 0, got {t_equil:g}")
    n_eq = box.steps(t_equil)
    t_end = t_skip + decays / gamma_th
    n_seg = box.steps(t_end)
    n_steps = n_eq + kicks * n_seg
    params = dict(box.parameters(), kernel=KERNEL_VERSION, u0=u0, kicks=kicks, quiet=bool(quiet), n_eq=n_eq,
                  n_seg=n_seg, n_steps=n_steps, sample_every=box.per)
    schedule = kick_schedule(n_eq, n_seg, kicks, Wave("transverse", u0, 1, bool(quiet)))
    samples, status = box.run(n_steps, schedule, kind="dsmc.shear", extra_parameters={"u0": u0, "kicks": kicks},
                              checkpoint=checkpoint, resume=resume, max_chunks=max_chunks, progress=progress,
                              callback=callback, chunk_steps=chunk_steps, observers=observers,
                              desc=f"dsmc shear alpha={alpha:g} kl={k_l:g}")
    return _analyse(samples, box, params, status, eta_th, gamma_th, t_skip, t_end, u0 * box.v_ref)


def _analyse(samples, box, params, status, eta_th, gamma_th, t_skip, t_end, amp):
    p = params
    per, n_eq, n_seg, dt = box.per, p["n_eq"], p["n_seg"], box.dt
    n, R, d = box.n, box.replicas, box.dim
    mass, density, k, tau = box.mass, box.density, box.k, box.tau
    done_kicks = max(0, min(p["kicks"], (status.step - n_eq) // n_seg))
    m_seg = n_seg // per
    t = (np.arange(m_seg) + 1) * per * dt  # mean free times since the kick
    win = (t >= t_skip) & (t <= t_end + 1e-9)
    common = dict(alpha=box.alpha, delta=box.delta, k_l=box.k_l, cell=box.cell, dt=dt, per_cell=box.per_cell,
                  n_cells=box.n_cells, n=n, replicas=R, kicks=done_kicks, seed=box.seed, u0=p["u0"],
                  eta_bar_theory=eta_th, T_ref=box.T_ref, gamma_theory=gamma_th, t=t,
                  collisions=int(samples.scalar(K.SLAB_NCOLL).sum()), wall_s=status.wall_s, complete=status.complete,
                  parameters=p, dim=d)
    nan = MeanErr(math.nan, math.nan, 0)
    if done_kicks == 0 or np.count_nonzero(win) < 4:
        return ShearWaveRun(eta_bar=nan, eta_bar_flux=nan, kinetic_fraction=nan, T=nan, gamma=nan, fit_rms=math.nan,
                            fit_window=(t_skip, t_end), amplitude=np.full(m_seg, np.nan),
                            amplitude_err=np.full(m_seg, np.nan), T_series=np.full(m_seg, np.nan), **common)
    # per kick segment (R, kicks, m_seg): amplitude, temperature, cos-projections of P_xy / (m n)
    a_s, temp, p_kin, p_col = [], [], [], []
    for j in range(done_kicks):
        seg = samples.segment((n_eq + j * n_seg) // per, (n_eq + (j + 1) * n_seg) // per)
        f = seg.fields(1)
        T0 = f["T0"]
        a_s.append(-2.0 * seg.sums("p", 1, 1).imag / n)
        temp.append(T0)
        p_kin.append(2.0 * T0 / mass * f["P_kin"][1].real)
        p_col.append(2.0 * T0 / mass * f["P_col"][1].real)
    a_s, temp, p_kin, p_col = (np.stack(q, axis=1) for q in (a_s, temp, p_kin, p_col))
    amp_r = a_s.mean(axis=1) / amp  # (R, m_seg): each replica's kick-averaged amplitude
    tw = t[win]
    sigma = box.sigma

    def estimates(sel):
        a_mean = amp_r[sel][:, win].mean(axis=0)
        _, g = _fit_decay(tw, a_mean)
        t_mean = float(temp[sel][:, :, win].mean())
        eta0_t = eta0_elastic(t_mean, mass, sigma, d)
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
    est = [jackknife(full[i], [e[i] for e in loo]) for i in range(5)]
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
    dim: int = 2

    def table(self) -> str:
        lines = [f"shear viscosity alpha={self.alpha:g}, d = {self.dim}, extrapolated to k, dx, dt -> 0:",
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


def fit_design(points, quartic=False):
    """Weighted least-squares fit of value(k, dx, dt) = value_0 + c_k (k l)^2 [+ c_k4 (k l)^4] + c_x (dx/l)^2
    + c_t (dt/tau)^2 to design points, the package's extrapolation to k, dx, dt -> 0.

    ``points``: (k_l, cell asked, cell used, dt, MeanErr) tuples; points without a finite value and error are
    skipped.  A variable is fitted only where the design varies it (the cell used is L / n_cells, a whole
    number of cells, so runs at different k asked for the same width differ by up to ~1 %: the design, not
    those differences, decides; widths within 5 % count as one).  ``quartic`` adds the (k l)^4 term when the
    design has at least 4 distinct k.  Returns (intercept MeanErr, {slope name: (value, err)}, chi2/dof); the
    errors are scaled by sqrt(chi2/dof) when that exceeds 1.
    """
    X, y, w, asked = [], [], [], []
    for k_l, cell_asked, cell, dt, me in points:
        if not (math.isfinite(me.mean) and math.isfinite(me.err) and me.err > 0):
            continue
        X.append([1.0, k_l**2, cell**2, dt**2, k_l**4])
        y.append(me.mean)
        w.append(1.0 / me.err)
        asked.append([k_l, cell_asked, dt])
    X, y, w, asked = np.array(X), np.array(y), np.array(w), np.array(asked)
    if len(y) == 0:
        raise ValueError("no design point has a finite value with an error bar to extrapolate")
    cols = [0] + [j for j in (1, 2, 3) if np.ptp(asked[:, j - 1]) > 0.05 * np.max(np.abs(asked[:, j - 1]))]
    if quartic and 1 in cols and len(np.unique(np.round(asked[:, 0], 12))) >= 4:
        cols.append(4)
    if len(y) < len(cols):
        names = {1: "k_l", 2: "cell", 3: "dt", 4: "k_l^4"}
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
    names = {1: "k_l^2", 2: "cell^2", 3: "dt^2", 4: "k_l^4"}
    slopes = {names[j]: (float(coef[i]), float(errs[i])) for i, j in enumerate(cols) if j}
    return MeanErr(float(coef[0]), float(errs[0]), len(y)), slopes, chi2


def design_points(runs, attr):
    """(k_l, cell asked, cell, dt, value) of every run for :func:`fit_design` (records without
    ``cell_asked`` use the cell)."""
    return [(r.k_l, r.parameters.get("cell_asked", r.cell), r.cell, r.dt, getattr(r, attr)) for r in runs]


def _extrapolate(runs, attr):
    return fit_design(design_points(runs, attr))


def star_design(k_ls, cells, dts, base=None):
    """The (k l, dx/l, dt/tau) points of a star around ``base`` (default: the middle k, the smallest cell
    and time step): each variable varied alone."""
    k_ls, cells, dts = tuple(k_ls), tuple(cells), tuple(dts)
    if not (k_ls and cells and dts):
        raise ValueError("k_ls, cells and dts must each hold at least one value")
    if base is None:
        base = (sorted(k_ls)[len(k_ls) // 2], min(cells), min(dts))
    design = [(kk, base[1], base[2]) for kk in k_ls]
    design += [(base[0], c, base[2]) for c in cells]
    design += [(base[0], base[1], d) for d in dts]
    return list(dict.fromkeys(design))


def viscosity(alpha, k_ls=(0.15, 0.2, 0.3), cells=(0.25, 0.5, 1.0), dts=(0.05, 0.1, 0.2), base=None,
              replicas=None, seed=0, delta=1.0, per_cell=None, u0=None, progress=False, **kw) -> ViscosityResult:
    """Shear viscosity by :func:`shear_wave` on a star design around ``base`` = (k l, dx/l, dt/tau)
    (default: the smallest cell and time step and the middle k), extrapolated to k, dx, dt -> 0."""
    import time

    start = time.perf_counter()
    design = star_design(k_ls, cells, dts, base)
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
    if len({r.dim for r in runs}) != 1:
        raise ValueError("extrapolate needs runs of one dimension")
    return ViscosityResult(alpha=runs[0].alpha, delta=runs[0].delta, dim=runs[0].dim, eta_bar=eta, eta_bar_flux=eta_f,
                           eta_bar_theory=runs[0].eta_bar_theory, coefficients={"decay": c_dec, "flux": c_flux},
                           chi2={"decay": chi_dec, "flux": chi_flux}, runs=runs,
                           wall_s=float(sum(r.wall_s for r in runs)))
