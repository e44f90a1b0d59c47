"""The heat-flux transport coefficients kappa_bar and mu_bar of the steady state measured by the slab DSMC,
two independent ways, extrapolated to k, dx, dt -> 0.

Set-up
------
On the equilibrated homogeneous steady state, temperature waves (delta T / T = A cos kx) and density waves
(delta n / n = A cos kx) are imposed ``kicks`` times per replica (quiet starts: the mode's current content
of n, u_x and T is removed first; the sign of A alternates over the replicas).
:meth:`deltagas.dsmc.slab.SlabSamples.fields` gives the linearised Fourier amplitudes of the mode,
c = (delta n/n, delta u_x/v0, delta T/T), the heat flux (kinetic part in the local rest frame + collisional
transfer) and the energy source of the collisions, in the reduced units of :mod:`deltagas.hydro.modes`
(l = 1/(n sigma^(d-1)), rates n sigma^(d-1) v0(T)).  Everything is analysed from ``t_skip`` mean free times
after a wave (the heat flux needs a few mean free times to build up from the local-equilibrium start), over
``decays`` decay times of the heat mode, on the replica- and wave-averaged (sign-corrected) series.

(a) Hydrodynamic modes.  The amplitudes of both waves follow dc/dt = L(k) c with the linearised
    Navier-Stokes matrix of :func:`deltagas.hydro.modes.longitudinal_matrix` (continuity and the ideal-gas
    pressure are exact for the Boltzmann gas).  Its entries L_33 = -(D k^2 + z_T), L_31 = -M k^2 (z_n = 0
    exactly: zeta^(0) is proportional to n at fixed T and vanishes at T_st), L_22 = -nu_l k^2 and the
    pressure-work coefficient b of L_32 = -i k b are fitted, with the initial amplitudes, to both series: the
    heat mode and the two sound modes of L(k) are inverted for D and M.  (b is 2/d + zeta_1 at Navier-Stokes
    order; leaving it free absorbs its Burnett k^2 correction, which is 10-20 % at k l = 0.2 and would
    otherwise be forced onto L_33.)  The heat mode is gapped, L_33 -> -z_T as k -> 0, z_T the relaxation rate
    of a uniform temperature change, measured by k = 0 runs (:func:`gap_run`); the kappa information is the
    k^2 part: kappa_bar(k) = -(L_33 + z_T) / ((2/d) c_kappa k^2), mu_bar(k) = -L_31 / ((2/d) c_kappa k^2)
    (D = (2/d) c_kappa kappa_bar: (2.19) with (2.27)).
(b) Constitutive relation.  The measured heat flux against the measured gradients, (2.27):
    q / (n T v0) = -i k c_kappa (kappa_bar dT/T + mu_bar dn/n + beta_u i k du/v0), fitted by least squares
    over the samples of both waves (beta_u: the Burnett-order term q ~ grad div u, which the sound in the
    waves excites), from ``t_flux`` after a wave, with the kinetic transient c_w exp(-rate t) of the
    local-equilibrium start fitted beside it (:func:`regress_transient`; the normal flux builds up at the
    heat flux's kinetic rate nu_kappa, docs/dsmc.md); the plain regression from ``t_plain``, where the
    transient has died out, is the cross-check.  The energy source is fitted the same way, source = -(d/2) (z_T dT/T + z_n dn/n +
    zeta_1 i k du/v0) (zeta^(1) = zeta_1 div u, (3.1)): its z_T(k) against the k = 0 gap is the
    gradient (Burnett) part of the cooling rate, which the heat mode -- method (a) -- cannot tell from the
    heat flux (by the exact energy balance, kappa_bar_modes(k) - kappa_bar_flux(k) =
    (z_T,source(k) - z_T) / ((2/d) c_kappa k^2) up to the u couplings).

Each design point (k l, dx/l, dt/tau) gives kappa_bar and mu_bar by both methods and their combination
(minimum variance with the jackknife covariance); :func:`conductivity` extrapolates all of them to
k, dx, dt -> 0 with :func:`deltagas.dsmc.inhomogeneous.fit_design` and places them beside the theory with
both formula sets.  Error bars: jackknife over the replicas; the error of the gap z_T is propagated.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from .. import config
from .._results import ResultMixin
from .._threads import holds_blas_to_threads
from .._validation import check_alpha, check_dim, check_positive
from .._version import __version__
from ..stats import MeanErr
from ..theory import steady_state
from . import _kernels as K
from .homogeneous import check_int
from .inhomogeneous import _fit_decay, equilibration_time, fit_design, jackknife, kick_schedule, star_design
from .observables import frequency_constant, mean_free_path
from .slab import KERNEL_VERSION, SlabDSMC, Wave

#: Wave kinds of a heat run.
HEAT_WAVES = ("temperature", "density")
#: The layout of a HeatRun record: 2 = method (b) with the kinetic transient fitted (from ``t_flux``), the
#: plain regression from ``t_plain`` beside it.  Records of other layouts are refused (their method (b) is
#: another estimator); ``scripts/heat_window_scan.py`` re-analyses their stored series.
HEAT_LAYOUT = 2
#: Bounds of the transient's decay rate (1/tau) in method (b): above the hydrodynamic rates of the design
#: (the heat mode and the sound damping are below 0.25 / tau), below the time resolution of the samples.
TRANSIENT_RATES = (0.25, 3.0)


def check_kernel(kernel):
    """A job may name the slab kernel it was designed for (it is part of the job's id): refuse another."""
    if kernel is not None and kernel != KERNEL_VERSION:
        raise ValueError(f"kernel = {kernel!r}: this package runs the slab kernel {KERNEL_VERSION!r}")


def _reference(alpha, dim):
    from ..hydro.modes import reference_state

    return reference_state(alpha, dim)


def _units(dim):
    from ..theory import conductivity_unit, viscosity_unit

    return conductivity_unit(dim), viscosity_unit(dim)


def theory(alpha, dim) -> dict:
    """First-Sonine kappa_bar_st and mu_bar_st ((4.3), (4.4)) with the verified and the printed (seed) formula
    sets, eta_bar_st (4.2), and z_T of the linearised equations (:mod:`deltagas.hydro.modes`)."""
    if alpha == 1.0:
        return {"kappa_bar_theory_verified": 1.0, "kappa_bar_theory_seed": 1.0, "mu_bar_theory_verified": 0.0,
                "mu_bar_theory_seed": 0.0, "z_T_theory": 0.0, "eta_bar_theory": 1.0}
    ver = steady_state(alpha, dim, formulas="verified")
    seed = steady_state(alpha, dim, formulas="seed")
    return {"kappa_bar_theory_verified": ver.kappa, "kappa_bar_theory_seed": seed.kappa,
            "mu_bar_theory_verified": ver.mu, "mu_bar_theory_seed": seed.mu,
            "z_T_theory": _reference(alpha, dim).z_T, "eta_bar_theory": ver.eta}


def crossover_k_l(alpha, dim=2) -> float:
    """k l of the gap crossover, where the adiabatic sound frequency c_s k equals the gap z_T of the heat mode:
    k* = z_T / c_s in units of n sigma^(d-1) (first Sonine, :func:`deltagas.hydro.modes.reference_state`),
    times the mean free path.  0 for the elastic gas (no gap).

    Well above k* the sound is adiabatic and the temperature of a density wave is a small by-product of it;
    below k* the gap relaxes the compression heating faster than the sound oscillates, and the temperature of
    a density wave follows the compression, delta T/T ~ -(2/d) i k delta u / z_T.  Measured in the particles
    (docs/dsmc.md, "The gap crossover"): at the amplitude A = 0.2 the density waves' kappa_bar departs from the
    temperature waves' by more than 3 sigma at k / k* <= 1.2 in every star (d = 2 and 3), and the two agree at
    k / k* >= 1.48.  The departure is non-linear (it scales like A^2): there the linear signal that fixes kappa_bar
    in a density wave, its compression-slaved temperature, is small."""
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    if alpha == 1.0:
        return 0.0
    ref = _reference(alpha, dim)
    return float(ref.z_T / ref.c_adiabatic * mean_free_path(1.0, 1.0, dim))


def heat_k_arm(alpha, dim=2) -> tuple:
    """The k arm (k l values) of a heat star at ``alpha``: the first of config.DSMC_HEAT_K_ARMS whose smallest
    k l is at least config.DSMC_HEAT_CROSSOVER times :func:`crossover_k_l`.  ValueError where none is (then
    pass the k values yourself)."""
    kc = config.DSMC_HEAT_CROSSOVER * crossover_k_l(alpha, dim)
    for arm in config.DSMC_HEAT_K_ARMS:
        if min(arm) >= kc - 1e-12:
            return tuple(float(k) for k in arm)
    raise ValueError(f"alpha = {alpha:g}, d = {dim}: no k arm of config.DSMC_HEAT_K_ARMS starts above "
                     f"{config.DSMC_HEAT_CROSSOVER:g} k* = {kc:.3g} (the gap crossover); give the k values (k_ls, --k-l)")


def _sign(replicas):
    """The sign of the imposed amplitude in each replica (alternating waves: even +, odd -)."""
    return np.where(np.arange(replicas) % 2 == 0, 1.0, -1.0)


def _run_waves(box, wave, t_equil, t_seg, kicks, run_kw, kind):
    n_eq = box.steps(t_equil)
    n_seg = box.steps(t_seg)
    samples, status = box.run(n_eq + kicks * n_seg, kick_schedule(n_eq, n_seg, kicks, wave), kind=kind,
                              extra_parameters={"kicks": kicks, "n_eq": n_eq, "n_seg": n_seg}, **run_kw)
    done = max(0, min(kicks, (status.step - n_eq) // n_seg))
    segs = [samples.segment((n_eq + j * n_seg) // box.per, (n_eq + (j + 1) * n_seg) // box.per)
            for j in range(done)]
    return segs, status, samples


def _nan_fields(cls, **known):
    nan = MeanErr(math.nan, math.nan, 0)
    return {f.name: nan for f in dataclasses.fields(cls) if f.type == "MeanErr" and f.name not in known}


# ---------------------------------------------------------------------------------- the gap z_T
@dataclass
class GapRun(ResultMixin):
    """The k = 0 heat mode: relaxation of uniform temperature changes dT/T = +-A towards T_st.

    Replica pairs of opposite sign: ``(T+ - T-)/2`` cancels T_st and the O(A^2) terms.  ``z_T_decay``: its
    fitted decay rate; ``z_T_source``: the instantaneous energy source of the collisions against it,
    source = -(d/2) n T z_T dT/T; ``z_T``: the two combined (jackknife covariance).  Rates in
    n sigma^(d-1) v0(T) (the reduced rates of :mod:`deltagas.hydro.modes`); ``z_T_theory``: first Sonine.
    Window from ``t_skip`` mean free times over ``decays`` decay times; jackknife over replica pairs.
    """

    alpha: float
    delta: float
    dim: int
    dt: float
    cell: float
    n: int
    replicas: int
    kicks: int
    seed: int
    amplitude: float
    z_T: MeanErr
    z_T_decay: MeanErr
    z_T_source: MeanErr
    z_T_theory: float
    T: MeanErr
    T_ref: float
    fit_window: tuple
    t: np.ndarray
    decay: np.ndarray
    decay_err: np.ndarray
    collisions: int
    wall_s: float
    complete: bool
    parameters: dict
    version: str = __version__

    def table(self) -> str:
        return (f"gap run alpha={self.alpha:g} d={self.dim} dt={self.dt:g} N={self.n} x {self.replicas} x "
                f"{self.kicks} kicks: z_T = {self.z_T:.5f} (decay {self.z_T_decay:.5f}, source "
                f"{self.z_T_source:.5f}; first Sonine {self.z_T_theory:.5f}); T/T_ref = "
                f"{self.T.mean / self.T_ref:.5f}; {self.collisions:.3e} collisions, {self.wall_s:.1f} s")


@holds_blas_to_threads
def gap_run(alpha, dim=2, dt=None, *, delta=None, n=None, replicas=None, kicks=None, amplitude=None, seed=0,
            t_skip=None, decays=None, t_equil=None, density=1.0, sigma=1.0, mass=1.0, checkpoint=None, resume=False,
            max_chunks=None, progress=False, threads=None, chunk_steps=None, callback=None, kernel=None) -> GapRun:
    """Measure the gap z_T of the heat mode (k = 0) by the slab DSMC (see :class:`GapRun`): ``n`` particles per
    replica in 25 cells of l/4, ``replicas`` (even), ``kicks`` uniform changes +-``amplitude`` of T per replica
    (defaults config.DSMC_GAP_*); ``kernel``: the slab kernel version the caller expects (checked)."""
    check_kernel(kernel)
    alpha = check_alpha(alpha)
    if alpha == 1.0:
        raise ValueError("alpha = 1 has no gap (the elastic gas conserves energy: z_T = 0)")
    dim = check_dim(dim)
    n = check_int(config.DSMC_GAP_N if n is None else n, "n", 25 * config.DSMC_MIN_PER_CELL)
    replicas = check_int(config.DSMC_GAP_REPLICAS if replicas is None else replicas, "replicas", 4)
    if replicas % 2:
        raise ValueError(f"replicas must be even (pairs of opposite sign), got {replicas}")
    kicks = check_int(config.DSMC_GAP_KICKS if kicks is None else kicks, "kicks", 1)
    amplitude = check_positive(config.DSMC_GAP_AMPLITUDE if amplitude is None else amplitude, "amplitude")
    t_skip = float(config.DSMC_GAP_SKIP if t_skip is None else t_skip)
    decays = check_positive(config.DSMC_GAP_DECAYS if decays is None else decays, "decays")
    # a homogeneous problem: the box is immaterial; 25 cells of l/4
    box = SlabDSMC(alpha, delta, dim, k_l=1.0, cell=0.25, dt=dt, per_cell=n // 25, replicas=replicas, seed=seed,
                   modes=1, density=density, sigma=sigma, mass=mass, threads=threads)
    d = box.dim
    z_th = theory(alpha, d)["z_T_theory"]
    t_end = t_skip + decays * frequency_constant(d) / z_th  # mean free times
    t_equil = equilibration_time(alpha, d, False) if t_equil is None else float(t_equil)
    run_kw = dict(checkpoint=checkpoint, resume=resume, max_chunks=max_chunks, progress=progress, callback=callback,
                  chunk_steps=chunk_steps, desc=f"dsmc gap alpha={alpha:g} dt={box.dt:g}")
    segs, status, samples = _run_waves(box, Wave("temperature", amplitude, 0, True, True), t_equil, t_end, kicks,
                                       run_kw, "dsmc.gap")
    m_seg = box.steps(t_end) // box.per
    t = (np.arange(m_seg) + 1) * box.per * box.dt
    win = (t >= t_skip) & (t <= t_end + 1e-9)
    common = dict(alpha=box.alpha, delta=box.delta, dim=d, dt=box.dt, cell=box.cell, n=box.n, replicas=replicas,
                  kicks=len(segs), seed=box.seed, amplitude=amplitude, z_T_theory=z_th, T_ref=box.T_ref, t=t,
                  collisions=int(samples.scalar(K.SLAB_NCOLL).sum()), wall_s=status.wall_s,
                  complete=status.complete, parameters=dict(box.parameters(), kicks=kicks, amplitude=amplitude,
                                                            t_skip=t_skip, decays=decays, t_equil=t_equil))
    if not segs or np.count_nonzero(win) < 4:
        return GapRun(fit_window=(t_skip, t_end), decay=np.full(m_seg, np.nan), decay_err=np.full(m_seg, np.nan),
                      **_nan_fields(GapRun), **common)
    temp = np.stack([s.temperature() for s in segs], axis=1)  # (R, J, m)
    period = box.per * box.dt * box.tau
    # energy source per unit mass and time over the sample periods, centred on the samples
    src = np.stack([s.sums("src", 0).real for s in segs], axis=1) / period
    src[:, :, :-1] = 0.5 * (src[:, :, :-1] + src[:, :, 1:])
    pairs = replicas // 2
    cd = frequency_constant(d)
    tw = t[win]

    def est(sel):
        rows = np.concatenate([2 * sel, 2 * sel + 1])
        tm = float(temp[rows][:, :, win].mean())
        th = 0.5 * (temp[2 * sel] - temp[2 * sel + 1]).mean(axis=(0, 1)) / tm  # dT/T of the pairs
        sr = 0.5 * (src[2 * sel] - src[2 * sel + 1]).mean(axis=(0, 1))
        _, g = _fit_decay(tw, th[win])
        nu = density * sigma ** (d - 1) * math.sqrt(2.0 * tm / mass)  # n sigma^(d-1) v0(T)
        s_red = sr[win] / (box.n * tm / mass * nu)  # -(d/2) z_T dT/T
        z_src = float(np.sum(s_red * th[win]) / np.sum(th[win] ** 2)) / (-0.5 * d)
        return g * math.sqrt(box.T_ref / tm) * cd, z_src, tm  # 1/tau(T_ref) -> n sigma^(d-1) v0(T)

    full = np.array(est(np.arange(pairs)))
    loo = np.array([est(np.delete(np.arange(pairs), i)) for i in range(pairs)])
    z_dec = jackknife(full[0], loo[:, 0])
    z_src = jackknife(full[1], loo[:, 1])
    z = _combine(full[0], loo[:, 0], full[1], loo[:, 1])
    y = 0.5 * (temp[0::2] - temp[1::2]).mean(axis=1) / box.T_ref
    return GapRun(z_T=z, z_T_decay=z_dec, z_T_source=z_src, T=jackknife(full[2], loo[:, 2]),
                  fit_window=(float(tw[0]), float(tw[-1])), decay=y.mean(axis=0) / amplitude,
                  decay_err=y.std(axis=0, ddof=1) / math.sqrt(pairs) / amplitude, **common)


# ------------------------------------------------------------------------------- one design point
@dataclass
class HeatRun(ResultMixin):
    """kappa_bar and mu_bar at one design point (k l, dx/l, dt/tau) from temperature and density waves.

    Method (a), the modes: ``L33``, ``L31``, ``L22`` and ``b`` (the fitted entries of L(k) in reduced units,
    L32 = -i k b), the eigenvalues of the fitted matrix (``heat_rate``; ``sound_rate``, ``sound_frequency``),
    ``kappa_bar_modes`` (with the gap ``z_T``, whose error is included) and ``mu_bar_modes``,
    ``eta_bar_longitudinal`` (L22 = -2 (d-1)/d c_eta eta_bar k^2: the viscosity the sound damping implies).
    Method (b), the constitutive relation: ``kappa_bar_flux``, ``mu_bar_flux``, ``burnett_u``,
    ``kinetic_fraction`` (the kinetic part's share of kappa_bar_flux), and the same regression on the
    temperature waves and on the density waves alone (``kappa_bar_flux_temperature``, ``_density``: they agree
    where the constitutive relation holds, whatever the mix of heat and sound modes); the source regression
    ``z_T_source``, ``z_n_source``, ``zeta1_source``.  ``kappa_bar`` / ``mu_bar``: the two methods combined
    (minimum variance, jackknife covariance).  ``fit_rms``: rms residual of the mode fit in units of the
    noise of the averaged series.  MeanErr: jackknife over the replicas.  ``k`` in 1/l, l = 1/(n sigma^(d-1));
    ``series``: the averaged amplitudes of both waves (``t`` in mean free times after a wave) and the fit.
    """

    alpha: float
    delta: float
    dim: int
    k_l: float
    k: float
    cell: float
    dt: float
    per_cell: int
    n_cells: int
    n: int
    replicas: int
    kicks: int
    seed: int
    amplitude: float
    z_T: MeanErr
    L33: MeanErr
    L31: MeanErr
    L22: MeanErr
    b: MeanErr
    heat_rate: MeanErr
    sound_rate: MeanErr
    sound_frequency: MeanErr
    kappa_bar_modes: MeanErr
    mu_bar_modes: MeanErr
    eta_bar_longitudinal: MeanErr
    kappa_bar_flux: MeanErr
    mu_bar_flux: MeanErr
    burnett_u: MeanErr
    kinetic_fraction: MeanErr
    z_T_source: MeanErr
    z_n_source: MeanErr
    zeta1_source: MeanErr
    kappa_bar: MeanErr
    mu_bar: MeanErr
    kappa_bar_flux_temperature: MeanErr
    kappa_bar_flux_density: MeanErr
    T: MeanErr
    T_ref: float
    fit_rms: float
    fit_window: tuple
    theory: dict
    t: np.ndarray
    series: dict
    collisions: int
    wall_s: float
    complete: bool
    parameters: dict
    version: str = __version__
    loo: dict = dataclasses.field(default_factory=dict)  # leave-one-replica-out values (for apply_gap)
    # method (b) with the local fourth cumulant delta a2 as a fourth regressor (a test for a slow scalar
    # kinetic mode): both waves, and each alone; ``a2_coefficient``: its coefficient (both waves)
    kappa_bar_flux_a2: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    kappa_bar_flux_a2_temperature: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    kappa_bar_flux_a2_density: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    a2_coefficient: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    # method (b)'s kinetic transient: its decay rate (1/tau), and the plain regression (no transient) from
    # ``plain_window`` on (a cross-check: both estimate the same kappa_bar once the transient has died out)
    transient_rate: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    kappa_bar_flux_plain: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    mu_bar_flux_plain: MeanErr = dataclasses.field(default_factory=lambda: MeanErr(math.nan, math.nan, 0))
    flux_window: tuple = ()
    plain_window: tuple = ()
    layout: int = HEAT_LAYOUT

    @classmethod
    def from_dict(cls, d: dict):
        """As ``ResultMixin.from_dict``; a record of another layout (see :data:`HEAT_LAYOUT`) is refused
        with a ValueError that says what differs."""
        layout = d.get("layout", 1)
        if layout != HEAT_LAYOUT:
            raise ValueError(
                f"HeatRun.from_dict: a record of layout {layout} (package {d.get('version', '?')}), this package "
                f"reads layout {HEAT_LAYOUT}: its method (b) is the plain regression from t_skip without the "
                "kinetic transient, a different estimator; re-run the job (the job id now holds the window and the "
                "kernel), or re-analyse the record's series with scripts/heat_window_scan.py")
        return super().from_dict(d)

    def table(self) -> str:
        th = self.theory
        return "\n".join([
            f"heat run alpha={self.alpha:g} d={self.dim} k l={self.k_l:g} dx={self.cell:.4g} l dt={self.dt:g} tau "
            f"N={self.n} ({self.n_cells} cells) x {self.replicas} x {self.kicks} waves per kind",
            f"  modes:    L33 {self.L33:.5f}  L31 {self.L31:.5f}  L22 {self.L22:.5f}  b {self.b:.4f}  "
            f"(gap z_T {self.z_T:.5f}); fit rms {self.fit_rms:.2f}",
            f"            kappa_bar {self.kappa_bar_modes:.4f}  mu_bar {self.mu_bar_modes:.4f}  "
            f"eta_bar from the sound damping {self.eta_bar_longitudinal:.4f}",
            f"  flux:     kappa_bar {self.kappa_bar_flux:.4f}  mu_bar {self.mu_bar_flux:.4f}  Burnett u-term "
            f"{self.burnett_u:.3f}  kinetic share {self.kinetic_fraction.mean:.4f}  transient rate "
            f"{self.transient_rate:.3f} / tau",
            f"            plain (no transient, from {self.plain_window[0] if self.plain_window else math.nan:g} tau): "
            f"kappa_bar {self.kappa_bar_flux_plain:.4f}  mu_bar {self.mu_bar_flux_plain:.4f}",
            f"            temperature waves alone: kappa_bar {self.kappa_bar_flux_temperature:.4f}, density waves "
            f"alone: {self.kappa_bar_flux_density:.4f}",
            f"  source:   z_T {self.z_T_source:.5f}  z_n {self.z_n_source:.5f}  zeta1 {self.zeta1_source:.4f}",
            f"  combined: kappa_bar {self.kappa_bar:.4f}  mu_bar {self.mu_bar:.4f}   first Sonine, verified "
            f"{th['kappa_bar_theory_verified']:.4f} / {th['mu_bar_theory_verified']:.4f}, printed "
            f"{th['kappa_bar_theory_seed']:.4f} / {th['mu_bar_theory_seed']:.4f}",
            f"  {self.collisions:.3e} collisions, {self.wall_s:.1f} s"])


def _model_matrix(ref, k, L33, L31, L22, b=None):
    """The package's linearised matrix L(k) (:func:`deltagas.hydro.modes.longitudinal_matrix`) with the
    entries L33 = -(D k^2 + z_T), L31 = -(M k^2 + z_n), L22 = -nu_l k^2 (and, if given, the pressure-work
    coefficient b of L32 = -i k b) set to the given values."""
    from ..hydro.modes import longitudinal_matrix

    r = dataclasses.replace(ref, z_T=0.0, z_n=0.0, D=-L33 / k**2, M=-L31 / k**2, nu_l=-L22 / k**2,
                            b=ref.b if b is None else b)
    return longitudinal_matrix(k, r)


def _propagator(A, t):
    """The eigenvectors V of A and V exp(diag(w) t) at the times t, (m, 3, 3): what :func:`_propagate` needs
    of A (shared by the initial amplitudes of several series)."""
    w, V = np.linalg.eig(A)
    return V, V[None, :, :] * np.exp(np.outer(t, w))[:, None, :]


def _propagate(A, t, c0, propagator=None):
    """exp(A t) c0 at the times t, (m, 3); ``propagator``: :func:`_propagator` of (A, t) if already made."""
    V, VE = _propagator(A, t) if propagator is None else propagator
    coef = np.linalg.solve(V, c0)
    return VE @ coef


def fit_modes(ref, k, t, data, scale, guess):
    """Least-squares fit of the parameters ``guess`` of ``_model_matrix`` (L33, L31, L22[, b]) and the
    initial amplitudes of every series to c(t) = exp(L t) c(0).

    ``data``: complex arrays (m, 3) on the times ``t`` (reduced, from the window's start), one per wave;
    ``scale`` (3,): the noise of each field.  Returns (parameters, rms residual in units of the noise)."""
    from scipy.optimize import least_squares

    npar = len(guess)

    def resid(p):
        A = _model_matrix(ref, k, *p[:npar])
        prop = _propagator(A, t)
        out = []
        for j, c in enumerate(data):
            c0 = p[npar + 6 * j:npar + 6 * j + 3] + 1j * p[npar + 6 * j + 3:npar + 6 * j + 6]
            r = (_propagate(A, t, c0, prop) - c) / scale
            out += [r.real.ravel(), r.imag.ravel()]
        return np.concatenate(out)

    p0 = list(guess)
    for c in data:
        p0 += list(c[0].real) + list(c[0].imag)
    sol = least_squares(resid, np.array(p0, dtype=float), x_scale="jac", xtol=1e-12, ftol=1e-12, gtol=1e-12)
    return sol.x[:npar], float(np.sqrt(np.mean(sol.fun**2)))


def _regress(y, xs, residual=False):
    """Real coefficients beta of y = sum beta_j x_j for complex samples (least squares on Re and Im);
    with ``residual``: (beta, residual sum of squares)."""
    Y = np.concatenate([y.real, y.imag])
    X = np.stack([np.concatenate([x.real, x.imag]) for x in xs], axis=1)
    ok = np.isfinite(Y) & np.all(np.isfinite(X), axis=1)
    beta, *_ = np.linalg.lstsq(X[ok], Y[ok], rcond=None)
    if residual:
        return beta, float(np.sum((Y[ok] - X[ok] @ beta) ** 2))
    return beta


def regress_transient(ys, regs, ts, rate=None, bounds=TRANSIENT_RATES):
    """Method (b) with the kinetic transient: y_w(t) = sum_j beta_j x_wj(t) + c_w exp(-rate t) for the series
    of every wave w (``ys``: complex arrays; ``regs``: per wave the list of regressors; ``ts``: per wave the
    times after the wave), real beta shared, c_w complex per wave, one rate (the kinetic relaxation of the
    heat flux from the wave's local-equilibrium start, docs/dsmc.md).  ``rate``: fixed, else fitted within
    ``bounds`` (variable projection: beta and c_w are linear).  Returns (beta, rate)."""
    from scipy.optimize import minimize_scalar

    Y = np.concatenate(ys)
    X = [np.concatenate([r[j] for r in regs]) for j in range(len(regs[0]))]
    edges = np.cumsum([0] + [len(y) for y in ys])

    def design(lam):
        out = list(X)
        for w, t in enumerate(ts):
            e = np.zeros(Y.size, complex)
            e[edges[w]:edges[w + 1]] = np.exp(-lam * np.asarray(t, float))
            out += [e, 1j * e]
        return out

    if rate is None:
        rate = float(minimize_scalar(lambda lam: _regress(Y, design(lam), True)[1], bounds=bounds,
                                     method="bounded", options={"xatol": 1e-5}).x)
    return _regress(Y, design(rate))[:len(X)], rate


def fit_averaged(series, t, tw, k_red, ref, windows, scale, guess):
    """Methods (a) and (b) on replica- and wave-averaged series (what :func:`heat_point` does on the full
    sample and on every leave-one-out sample).

    ``series``: per wave kind (:data:`HEAT_WAVES`) the complex amplitudes "n", "u", "T" and the heat flux "q"
    (kinetic + transfer) on the times ``t`` (mean free times after a wave); ``tw``: the reduced times of the
    mode window from its start; ``windows``: the boolean masks of t for method (a), for method (b) (with the
    transient) and for the plain regression; ``scale``, ``guess``: as for :func:`fit_modes`.  Returns
    (L parameters, mode-fit rms, (kappa_bar, mu_bar, beta_u) with the transient, its rate in 1/tau, the plain
    (kappa_bar, mu_bar, beta_u), NaN where its window has < 4 samples, and method (b) on each wave kind alone at
    that rate: one (kappa_bar, mu_bar, beta_u) per kind of :data:`HEAT_WAVES`)."""
    from ..theory import conductivity_unit

    win, fwin, pwin = windows
    d = ref.dim
    ck = -1j * k_red * conductivity_unit(d)  # q/(n T v0) = -i k c_kappa (kappa_bar dT/T + ...)  (2.27), (2.33)
    data = [np.stack([series[w]["n"][win], series[w]["u"][win], series[w]["T"][win]], axis=1) for w in HEAT_WAVES]
    p, rms = fit_modes(ref, k_red, tw, data, scale, guess)
    regs = lambda w, m: [series[w]["T"][m], series[w]["n"][m], 1j * k_red * series[w]["u"][m]]  # noqa: E731
    fl, rate = regress_transient([series[w]["q"][fwin] / ck for w in HEAT_WAVES], [regs(w, fwin) for w in HEAT_WAVES],
                                 [t[fwin]] * len(HEAT_WAVES))
    single = [regress_transient([series[w]["q"][fwin] / ck], [regs(w, fwin)], [t[fwin]], rate=rate)[0]
              for w in HEAT_WAVES]
    if np.count_nonzero(pwin) >= 4:
        cat = lambda q: np.concatenate([series[w][q][pwin] for w in HEAT_WAVES])  # noqa: E731
        plain = _regress(cat("q") / ck, [cat("T"), cat("n"), 1j * k_red * cat("u")])
    else:
        plain = np.full(3, math.nan)
    return p, rms, fl, rate, plain, single


def estimate_averaged(alpha, dim, k_red, t, series, z_T=0.0, t_skip=None, decays=None, t_flux=None, t_plain=None,
                      temperature_ratio=1.0) -> dict:
    """kappa_bar and mu_bar of method (a) and (b) (and the plain regression) from averaged series without noise
    estimates (e.g. synthetic fields, :mod:`deltagas.dsmc.kinetic_model`), with the windows of
    :func:`heat_point` (defaults from config) and the mode fit's noise scale taken from the series themselves.
    ``temperature_ratio``: T/T_ref of the series (it sets the reduced times).  Returns a dict of floats:
    kappa_bar_modes, mu_bar_modes, kappa_bar_flux, mu_bar_flux, burnett_u, transient_rate (1/tau),
    kappa_bar_flux_plain, mu_bar_flux_plain, and method (b) on each wave kind alone, kappa_bar_flux_temperature,
    mu_bar_flux_temperature, kappa_bar_flux_density, mu_bar_flux_density."""
    from ..theory import conductivity_unit

    d = check_dim(dim)
    t = np.asarray(t, float)
    t_skip = float(config.DSMC_HEAT_SKIP if t_skip is None else t_skip)
    decays = float(config.DSMC_HEAT_DECAYS if decays is None else decays)
    t_flux = float(config.DSMC_HEAT_FLUX_SKIP if t_flux is None else t_flux)
    t_plain = float(config.DSMC_HEAT_PLAIN_SKIP if t_plain is None else t_plain)
    t_lo, t_hi = heat_window(alpha, d, k_red, t_skip, decays)
    sel = lambda a: (t >= a - 1e-9) & (t <= t_hi + 1e-9)  # noqa: E731
    win = sel(t_lo)
    t_red = t / frequency_constant(d) * math.sqrt(temperature_ratio)
    tw = t_red[win] - t_red[win][0]
    ref = _reference(alpha, d)
    scale = np.array([np.std(np.concatenate([series[w][q][win] for w in HEAT_WAVES]).view(float))
                      for q in ("n", "u", "T")]) + 1e-300
    guess = [-(ref.D * k_red**2 + z_T), -ref.M * k_red**2, -ref.nu_l * k_red**2, ref.b]
    p, _, fl, rate, plain, single = fit_averaged(series, t, tw, k_red, ref, (win, sel(t_flux), sel(t_plain)), scale,
                                                 guess)
    unit = 2.0 / d * conductivity_unit(d) * k_red**2
    return {"kappa_bar_modes": float(-(p[0] + z_T) / unit), "mu_bar_modes": float(-p[1] / unit),
            "kappa_bar_flux": float(fl[0]), "mu_bar_flux": float(fl[1]), "burnett_u": float(fl[2]),
            "transient_rate": float(rate), "kappa_bar_flux_plain": float(plain[0]),
            "mu_bar_flux_plain": float(plain[1]),
            **{f"{q}_flux_{w}": float(b[i]) for w, b in zip(HEAT_WAVES, single)
               for i, q in enumerate(("kappa_bar", "mu_bar"))}}


def _combine(a_full, a_loo, b_full, b_loo, extra_var_a=0.0):
    """The minimum-variance combination w a + (1 - w) b (0 <= w <= 1) of two estimates from the same replicas,
    with their jackknife covariance (``extra_var_a``: an independent variance of a, e.g. from the gap)."""
    a_loo = np.asarray(a_loo, dtype=float)
    b_loo = np.asarray(b_loo, dtype=float)
    f = (a_loo.size - 1) / a_loo.size
    va = f * np.sum((a_loo - a_loo.mean()) ** 2) + extra_var_a
    vb = f * np.sum((b_loo - b_loo.mean()) ** 2)
    cab = f * np.sum((a_loo - a_loo.mean()) * (b_loo - b_loo.mean()))
    den = va + vb - 2.0 * cab
    w = min(max((vb - cab) / den, 0.0), 1.0) if den > 0 else 0.5
    c = jackknife(w * a_full + (1 - w) * b_full, w * a_loo + (1 - w) * b_loo)
    return MeanErr(c.mean, math.sqrt(c.err**2 + w * w * extra_var_a), c.n)


def heat_window(alpha, dim, k_red, t_skip, decays):
    """The analysis window after a wave, in mean free times: from ``t_skip`` over ``decays`` decay times of
    the theory's heat mode (the eigenvalue of L(k) closest to the real axis)."""
    from ..hydro.modes import longitudinal_matrix

    lam = np.linalg.eigvals(longitudinal_matrix(k_red, _reference(alpha, dim)))
    heat = float(-lam[np.argmin(np.abs(lam.imag))].real)
    return t_skip, t_skip + decays * frequency_constant(dim) / heat


def _wave_settings(replicas, kicks, amplitude):
    """The checked (replicas, kicks, amplitude) of :func:`heat_point` (defaults from config)."""
    replicas = check_int(config.DSMC_HEAT_REPLICAS if replicas is None else replicas, "replicas", 4)
    if replicas % 2:
        raise ValueError(f"replicas must be even (amplitudes of alternating sign), got {replicas}")
    kicks = check_int(config.DSMC_HEAT_KICKS if kicks is None else kicks, "kicks", 1)
    amplitude = check_positive(config.DSMC_HEAT_AMPLITUDE if amplitude is None else amplitude, "amplitude")
    if amplitude > 0.3:
        raise ValueError(f"amplitude = {amplitude:g} is not a small perturbation (at most 0.3)")
    return replicas, kicks, amplitude


@holds_blas_to_threads
def heat_point(alpha, dim=2, k_l=0.2, cell=None, dt=None, *, delta=None, per_cell=None, replicas=None, kicks=None,
               amplitude=None, seed=0, t_skip=None, decays=None, t_flux=None, t_plain=None, t_equil=None, z_T=None,
               density=1.0, sigma=1.0, mass=1.0, progress=False, threads=None, checkpoint=None, resume=False,
               max_chunks=None, chunk_steps=None, callback=None, kernel=None) -> HeatRun:
    """kappa_bar(k) and mu_bar(k) at one design point by methods (a) and (b) (see the module docstring).

    Parameters
    ----------
    alpha, dim, k_l, cell, dt, delta, per_cell, seed
        The slab DSMC (:class:`deltagas.dsmc.slab.SlabDSMC`); the two wave kinds run in boxes of their own
        (seeds ``seed`` and ``seed + 104729``).
    replicas, kicks, amplitude
        Replicas (even: alternating signs), waves per replica and kind, their amplitude A (delta T/T and
        delta n/n); defaults config.DSMC_HEAT_REPLICAS, _KICKS, _AMPLITUDE.
    t_skip, decays, t_equil
        The window (:func:`heat_window`; defaults config.DSMC_HEAT_SKIP, config.DSMC_HEAT_DECAYS) and the
        equilibration before the first wave (default as for the shear wave).  The window of method (a) and
        of the source regression; it sets the runs' length (``t_skip`` + ``decays`` decay times).
    t_flux, t_plain
        Starts of method (b) (the constitutive relation with the kinetic transient, default
        config.DSMC_HEAT_FLUX_SKIP) and of the plain regression without it (default config.DSMC_HEAT_PLAIN_SKIP);
        both end where the window ends.
    kernel
        The slab kernel version a job was designed for (part of its id); another is refused.
    z_T : MeanErr, optional
        The gap (:func:`gap_run` at the same dt); default the first-Sonine value without error (then method (a)
        leans on the theory; :func:`conductivity` measures it).  0 for the elastic gas.
    checkpoint : path, optional
        Base path of the two runs' checkpoints (``PATH.temperature.npz``, ``PATH.density.npz``).
    """
    check_kernel(kernel)
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    replicas, kicks, amplitude = _wave_settings(replicas, kicks, amplitude)
    t_skip = float(config.DSMC_HEAT_SKIP if t_skip is None else t_skip)
    t_flux = float(config.DSMC_HEAT_FLUX_SKIP if t_flux is None else t_flux)
    t_plain = float(config.DSMC_HEAT_PLAIN_SKIP if t_plain is None else t_plain)
    for name, val in (("t_skip", t_skip), ("t_flux", t_flux), ("t_plain", t_plain)):
        if not val >= 0:
            raise ValueError(f"{name} must be >= 0, got {val:g}")
    decays = check_positive(config.DSMC_HEAT_DECAYS if decays is None else decays, "decays")
    boxes = [SlabDSMC(alpha, delta, dim, k_l=k_l, cell=cell, dt=dt, per_cell=per_cell, replicas=replicas,
                      seed=seed + 104729 * i, modes=2, density=density, sigma=sigma, mass=mass, threads=threads)
             for i in range(len(HEAT_WAVES))]
    box = boxes[0]
    d = box.dim
    th = theory(box.alpha, d)
    ref = _reference(box.alpha, d)
    c_kappa, c_eta = _units(d)
    k_red = box.k / (density * sigma ** (d - 1))
    if box.elastic:
        z_T = MeanErr(0.0, 0.0, 0)
    elif z_T is None:
        z_T = MeanErr(th["z_T_theory"], 0.0, 0)
    t_lo, t_hi = heat_window(box.alpha, d, k_red, t_skip, decays)
    t_equil = equilibration_time(box.alpha, d, box.elastic) if t_equil is None else float(t_equil)
    segs, statuses, collisions = {}, [], 0
    for name, b in zip(HEAT_WAVES, boxes):
        ck = None if checkpoint is None else f"{checkpoint}.{name}.npz"
        run_kw = dict(checkpoint=ck, resume=bool(resume and ck is not None), max_chunks=max_chunks,
                      progress=progress, callback=callback, chunk_steps=chunk_steps,
                      desc=f"dsmc {name} waves alpha={box.alpha:g} kl={box.k_l:g}")
        segs[name], status, samples = _run_waves(b, Wave(name, amplitude, 1, True, True), t_equil, t_hi, kicks,
                                                 run_kw, f"dsmc.heat.{name}")
        statuses.append(status)
        collisions += int(samples.scalar(K.SLAB_NCOLL).sum())
    m_seg = box.steps(t_hi) // box.per
    t = (np.arange(m_seg) + 1) * box.per * box.dt
    win = (t >= t_lo) & (t <= t_hi + 1e-9)
    done = min(len(s) for s in segs.values())
    common = dict(alpha=box.alpha, delta=box.delta, dim=d, k_l=box.k_l, k=k_red, cell=box.cell, dt=box.dt,
                  per_cell=box.per_cell, n_cells=box.n_cells, n=box.n, replicas=replicas, kicks=done, seed=box.seed,
                  amplitude=amplitude, z_T=z_T, T_ref=box.T_ref, theory=th, t=t, collisions=collisions,
                  wall_s=sum(s.wall_s for s in statuses), complete=all(s.complete for s in statuses),
                  parameters=dict(box.parameters(), kicks=kicks, amplitude=amplitude, t_skip=t_skip, decays=decays,
                                  t_flux=t_flux, t_plain=t_plain, t_equil=t_equil))
    fwin = (t >= t_flux - 1e-9) & (t <= t_hi + 1e-9)
    pwin = (t >= t_plain - 1e-9) & (t <= t_hi + 1e-9)
    if done == 0 or np.count_nonzero(win) < 6 or np.count_nonzero(fwin) < 6:
        return HeatRun(fit_rms=math.nan, fit_window=(t_lo, t_hi), series={}, **_nan_fields(HeatRun, z_T=1),
                       **common)
    sign = _sign(replicas)[:, None, None]
    F = {}
    for name in HEAT_WAVES:
        fs = [s.fields(1) for s in segs[name][:done]]
        F[name] = {q: np.stack([f[q] for f in fs], axis=1) * sign
                   for q in ("n", "T", "q_kin", "q_col", "source", "a2")}
        F[name]["u"] = np.stack([f["u"][0] for f in fs], axis=1) * sign
        F[name]["T0"] = np.stack([f["T0"] for f in fs], axis=1)
    T_meas = float(np.mean([F[w]["T0"][:, :, win].mean() for w in HEAT_WAVES]))
    # reduced time, units 1/(n sigma^(d-1) v0(T)) at the measured temperature
    t_red = t / frequency_constant(d) * math.sqrt(T_meas / box.T_ref)
    tw = t_red[win] - t_red[win][0]
    scale = np.array([np.std(np.concatenate([F[w][q][:, :, win].mean(axis=1).ravel() for w in HEAT_WAVES]))
                      for q in ("n", "u", "T")]) / math.sqrt(replicas) + 1e-300
    guess = [-(ref.D * k_red**2 + z_T.mean), -ref.M * k_red**2, -ref.nu_l * k_red**2, ref.b]
    ck = -1j * k_red * c_kappa

    def estimates(sel):
        full_avg = {w: {q: F[w][q][sel].mean(axis=(0, 1))
                        for q in ("n", "u", "T", "q_kin", "q_col", "source", "a2")} for w in HEAT_WAVES}
        avg = {w: {q: v[win] for q, v in a.items()} for w, a in full_avg.items()}
        for a in full_avg.values():
            a["q"] = a["q_kin"] + a["q_col"]
        # (a) the modes, (b) with the transient and the plain regression: the regressions are on the ensemble
        # averages (per replica the flux noise is correlated with the temperature fluctuation it has just caused,
        # a bias that would not shrink with more replicas)
        p, rms, fl, lam, plain, single = fit_averaged(full_avg, t, tw, k_red, ref, (win, fwin, pwin), scale, guess)
        eig = np.linalg.eigvals(_model_matrix(ref, k_red, *p))
        order = np.argsort(np.abs(eig.imag))
        heat, snd = eig[order[0]], eig[order[-1]]
        cat = lambda q: np.concatenate([avg[w][q] for w in HEAT_WAVES])  # noqa: E731
        regs = [cat("T"), cat("n"), 1j * k_red * cat("u")]
        fa = {w: {q: v[fwin] for q, v in a.items()} for w, a in full_avg.items()}
        fregs = {w: [fa[w]["T"], fa[w]["n"], 1j * k_red * fa[w]["u"]] for w in HEAT_WAVES}
        tf = [t[fwin]] * len(HEAT_WAVES)
        kin, _ = regress_transient([fa[w]["q_kin"] / ck for w in HEAT_WAVES], [fregs[w] for w in HEAT_WAVES], tf,
                                   rate=lam)
        src = _regress(cat("source") / (-0.5 * d), regs)
        fl4 = _regress((cat("q_kin") + cat("q_col")) / ck, regs + [cat("a2")])
        single4 = [_regress((avg[w]["q_kin"] + avg[w]["q_col"]) / ck,
                            [avg[w]["T"], avg[w]["n"], 1j * k_red * avg[w]["u"], avg[w]["a2"]])[0] for w in HEAT_WAVES]
        return np.array([*p, -heat.real, -snd.real, abs(snd.imag), fl[0], fl[1], fl[2], kin[0] / fl[0],
                         src[0], src[1], src[2], *(b[0] for b in single), fl4[0], *single4, fl4[3], lam, plain[0],
                         plain[1]]), rms

    allr = np.arange(replicas)
    full, rms = estimates(allr)
    loo = np.array([estimates(np.delete(allr, r))[0] for r in range(replicas)])
    je = [jackknife(full[i], loo[:, i]) for i in range(full.size)]
    (L33, L31, L22, b, heat, srate, sfreq, kf, mf, bu, share, zs, zns, z1s, kf_T, kf_n, k4, k4_T, k4_n, ca2, lam,
     kp, mp) = je
    eta_unit = 2.0 * (d - 1) / d * c_eta * k_red**2
    eta_l = jackknife(-full[2] / eta_unit, -loo[:, 2] / eta_unit)
    jk = {"L33": [full[0], *loo[:, 0]], "L31": [full[1], *loo[:, 1]], "kappa_bar_flux": [full[7], *loo[:, 7]],
          "mu_bar_flux": [full[8], *loo[:, 8]], "kappa_bar_flux_plain": [full[-2], *loo[:, -2]],
          "mu_bar_flux_plain": [full[-1], *loo[:, -1]]}
    ka, ma, kappa, mu = _method_a(jk, z_T, k_red, d)
    # the averaged series and the fitted model, for figures
    A = _model_matrix(ref, k_red, *full[:4])
    prop = _propagator(A, tw)
    series = {}
    for w in HEAT_WAVES:
        f = F[w]
        ser = {q: f[q].mean(axis=(0, 1)) for q in ("n", "u", "T")}
        ser.update({f"{q}_err": f[q].mean(axis=1).std(axis=0) / math.sqrt(replicas) for q in ("n", "u", "T")})
        c = np.stack([ser["n"], ser["u"], ser["T"]], axis=1)[win]
        P = np.stack([_propagate(A, tw, e, prop) for e in np.eye(3)], axis=2)
        c0, *_ = np.linalg.lstsq(P.reshape(-1, 3), c.reshape(-1), rcond=None)
        ser["model"] = _propagate(A, tw, c0, prop)
        ser["q"] = (f["q_kin"] + f["q_col"]).mean(axis=(0, 1))
        series[w] = {key: ({"re": val.real, "im": val.imag} if np.iscomplexobj(val) else val)
                     for key, val in ser.items()}
    series["model_t"] = t[win]
    return HeatRun(L33=L33, L31=L31, L22=L22, b=b, heat_rate=heat, sound_rate=srate, sound_frequency=sfreq,
                   kappa_bar_modes=ka, mu_bar_modes=ma, eta_bar_longitudinal=eta_l, kappa_bar_flux=kf,
                   mu_bar_flux=mf, burnett_u=bu, kinetic_fraction=share, z_T_source=zs, z_n_source=zns,
                   zeta1_source=z1s, kappa_bar=kappa, mu_bar=mu, kappa_bar_flux_temperature=kf_T,
                   kappa_bar_flux_density=kf_n, kappa_bar_flux_a2=k4, kappa_bar_flux_a2_temperature=k4_T,
                   kappa_bar_flux_a2_density=k4_n, a2_coefficient=ca2, transient_rate=lam, kappa_bar_flux_plain=kp,
                   mu_bar_flux_plain=mp, flux_window=(float(t[fwin][0]), float(t[fwin][-1])),
                   plain_window=(float(t[pwin][0]), float(t[pwin][-1])) if pwin.any() else (), T=MeanErr(T_meas, float(np.std([F[w]["T0"][:, :, win].mean() for w in HEAT_WAVES])), 2),
                   fit_rms=rms, fit_window=(float(t[win][0]), float(t[win][-1])), series=series, loo=jk, **common)


def _method_a(jk, z_T, k_red, d):
    """kappa_bar_modes, mu_bar_modes and the combinations with method (b) from the jackknife values of L33,
    L31 and the flux estimates (``jk[name]`` = [full sample, leave-one-out ...]) and the gap z_T."""
    c_kappa, _ = _units(d)
    unit = 2.0 / d * c_kappa * k_red**2
    L33, L31 = np.asarray(jk["L33"], float), np.asarray(jk["L31"], float)
    kb, mb = np.asarray(jk["kappa_bar_flux"], float), np.asarray(jk["mu_bar_flux"], float)
    ka_all = -(L33 + z_T.mean) / unit
    ma_all = -L31 / unit
    ka = jackknife(ka_all[0], ka_all[1:])
    ka = MeanErr(ka.mean, math.hypot(ka.err, z_T.err / unit), ka.n)
    ma = jackknife(ma_all[0], ma_all[1:])
    kappa = _combine(ka_all[0], ka_all[1:], kb[0], kb[1:], extra_var_a=(z_T.err / unit) ** 2)
    mu = _combine(ma_all[0], ma_all[1:], mb[0], mb[1:])
    return ka, ma, kappa, mu


def apply_gap(run: HeatRun, z_T: MeanErr) -> HeatRun:
    """The HeatRun with method (a) and the combinations recomputed for another gap z_T (e.g. a run made with
    the theory's z_T, combined afterwards with a measured one: :func:`gap_run`)."""
    if not run.loo:
        raise ValueError("the run has no leave-one-out values (an incomplete run?)")
    ka, ma, kappa, mu = _method_a(run.loo, z_T, run.k, run.dim)
    return dataclasses.replace(run, z_T=z_T, kappa_bar_modes=ka, mu_bar_modes=ma, kappa_bar=kappa, mu_bar=mu)


# ------------------------------------------------------------------------------- extrapolation
#: The measured coefficients of a HeatRun that are extrapolated to k, dx, dt -> 0, by result key.
EXTRAPOLATED = {"kappa_bar_modes": "kappa_bar_modes", "kappa_bar_flux": "kappa_bar_flux", "kappa_bar": "kappa_bar",
                "mu_bar_modes": "mu_bar_modes", "mu_bar_flux": "mu_bar_flux", "mu_bar": "mu_bar"}


@dataclass
class ConductivityResult(ResultMixin):
    """kappa_bar_st and mu_bar_st of the steady state, extrapolated to k, dx, dt -> 0, by the two methods and
    combined, beside the first-Sonine theory with both formula sets.

    ``kappa_bar_modes`` / ``mu_bar_modes``: method (a), the hydrodynamic modes; ``kappa_bar_flux`` /
    ``mu_bar_flux``: method (b), the constitutive relation; ``kappa_bar`` / ``mu_bar``: combined at every
    design point (jackknife covariance), then extrapolated.  Each is a MeanErr whose error includes the fit's
    (scaled by sqrt(chi2/dof) when that exceeds 1) and, for method (a) and the combination, the error of the
    gap z_T (the shift of the intercept when z_T moves by its error).  ``theory``: the first-Sonine values
    (``kappa_bar_theory_verified``, ``kappa_bar_theory_seed``, ``mu_bar_theory_*``); ``sigmas``: (measured -
    theory) / err for each; ``slopes`` and ``chi2`` of every fit; ``agreement``: (a) - (b) in units of the
    combined error of the difference (from the design points' jackknife covariance); ``burnett``: the
    finite-k behaviour of the heat mode (z_T,source(k) = z_T0 + c k^2 against the gap; b(k); beta_u);
    ``wave_split``: method (b) on the temperature and on the density waves alone, extrapolated likewise (the
    constitutive relation is one relation only where they agree);
    ``gaps``: the k = 0 runs; ``runs``: the design points.
    """

    alpha: float
    delta: float
    dim: int
    kappa_bar: MeanErr
    kappa_bar_modes: MeanErr
    kappa_bar_flux: MeanErr
    mu_bar: MeanErr
    mu_bar_modes: MeanErr
    mu_bar_flux: MeanErr
    kappa_bar_theory_verified: float
    kappa_bar_theory_seed: float
    mu_bar_theory_verified: float
    mu_bar_theory_seed: float
    z_T: MeanErr
    sigmas: dict
    slopes: dict
    chi2: dict
    agreement: dict
    burnett: dict
    wave_split: dict
    gaps: list
    runs: list
    wall_s: float
    version: str = __version__
    #: the cross-check of method (b): the plain regression (no transient) from the late window, extrapolated
    #: likewise (``kappa_bar``, ``mu_bar``), and the transient's mean decay rate (1/tau) over the design
    plain: dict = dataclasses.field(default_factory=dict)

    def table(self) -> str:
        lines = [f"kappa_bar and mu_bar of the steady state, alpha = {self.alpha:g}, d = {self.dim}, extrapolated to "
                 f"k, dx, dt -> 0 ({len(self.runs)} design points; gap z_T = {self.z_T:.5f}):",
                 f"  {'':<22}{'DSMC':>18}   {'verified':>9} {'(sigma)':>8}   {'printed':>9} {'(sigma)':>8}"]
        for name, me, tv, ts in (
                ("kappa_bar (modes)", self.kappa_bar_modes, self.kappa_bar_theory_verified, self.kappa_bar_theory_seed),
                ("kappa_bar (flux)", self.kappa_bar_flux, self.kappa_bar_theory_verified, self.kappa_bar_theory_seed),
                ("kappa_bar (combined)", self.kappa_bar, self.kappa_bar_theory_verified, self.kappa_bar_theory_seed),
                ("mu_bar (modes)", self.mu_bar_modes, self.mu_bar_theory_verified, self.mu_bar_theory_seed),
                ("mu_bar (flux)", self.mu_bar_flux, self.mu_bar_theory_verified, self.mu_bar_theory_seed),
                ("mu_bar (combined)", self.mu_bar, self.mu_bar_theory_verified, self.mu_bar_theory_seed)):
            sv = (me.mean - tv) / me.err if me.err > 0 else math.nan
            ss = (me.mean - ts) / me.err if me.err > 0 else math.nan
            lines.append(f"  {name:<22}{me.mean:>10.4f} +- {me.err:<6.4f} {tv:>9.4f} {sv:>+8.1f}   {ts:>9.4f} {ss:>+8.1f}")
        ag = self.agreement
        lines.append(f"  modes - flux: kappa_bar {ag['kappa_bar']:+.2f} sigma, mu_bar {ag['mu_bar']:+.2f} sigma")
        bn = self.burnett
        if bn.get("z_T_source_0") is not None:
            lines.append(f"  heat mode at finite k: z_T,source(k) = {bn['z_T_source_0']:.4f} + ({bn['z_T_source_k2']:+.4f}) "
                         f"k^2 (gap {self.z_T.mean:.4f}); b(k) = {bn['b_0']:.4f} + ({bn['b_k2']:+.4f}) k^2; "
                         f"beta_u = {bn['beta_u']:.3f}")
        ws = self.wave_split
        if ws.get("temperature") and ws.get("density"):
            kt, kn = ws["temperature"]["kappa_bar"], ws["density"]["kappa_bar"]
            lines.append(f"  flux method on one wave kind alone: temperature waves {kt['mean']:.4f} +- {kt['err']:.4f}, "
                         f"density waves {kn['mean']:.4f} +- {kn['err']:.4f}")
        pl = self.plain
        if pl.get("kappa_bar") and pl.get("mu_bar"):
            lines.append(f"  method (b) cross-check, the plain regression from the late window: kappa_bar "
                         f"{pl['kappa_bar']['mean']:.4f} +- {pl['kappa_bar']['err']:.4f}, mu_bar {pl['mu_bar']['mean']:.4f} "
                         f"+- {pl['mu_bar']['err']:.4f}; transient rate {pl['transient_rate']:.3f} / tau")
        lines.append("  design points:")
        for r in self.runs:
            lines.append(f"    k l={r.k_l:<5g} dx={r.cell:<6.4g} dt={r.dt:<5g} kappa_bar modes {r.kappa_bar_modes:.4f} "
                         f"flux {r.kappa_bar_flux:.4f}  mu_bar modes {r.mu_bar_modes:.4f} flux {r.mu_bar_flux:.4f}")
        return "\n".join(lines)


def _points(runs, attr, z_shift=0.0, d=2):
    """Design points of an attribute; ``z_shift``: move the gap by this much (method (a): kappa_bar_modes
    changes by -z_shift / ((2/d) c_kappa k^2), the combination by its weight on (a))."""
    from .inhomogeneous import design_points

    pts = design_points(runs, attr)
    if z_shift == 0.0 or attr not in ("kappa_bar_modes", "kappa_bar"):
        return pts
    c_kappa, _ = _units(d)
    out = []
    for (k_l, ca, c, dt, me), r in zip(pts, runs):
        shift = -z_shift / (2.0 / d * c_kappa * r.k**2)
        if attr == "kappa_bar":  # the combination's weight on method (a), recovered from its values
            da = r.kappa_bar_modes.mean - r.kappa_bar_flux.mean
            w = (r.kappa_bar.mean - r.kappa_bar_flux.mean) / da if da != 0 else 0.0
            shift *= w
        out.append((k_l, ca, c, dt, MeanErr(me.mean + shift, me.err, me.n)))
    return out


def extrapolate_conductivity(runs, gaps=(), quartic=False) -> ConductivityResult:
    """Extrapolate HeatRuns of one (alpha, dim) to k, dx, dt -> 0 (:func:`fit_design`); ``gaps``: the
    GapRuns whose z_T the runs used (their error is propagated)."""
    runs = list(runs)
    if not runs or len({(r.alpha, r.delta, r.dim) for r in runs}) != 1:
        raise ValueError("extrapolate_conductivity needs runs of one (alpha, delta, dim)")
    r0 = runs[0]
    d = r0.dim
    z_err = max([r.z_T.err for r in runs] + [0.0])
    out, slopes, chi2 = {}, {}, {}
    for key, attr in EXTRAPOLATED.items():
        me, sl, c2 = fit_design(_points(runs, attr, 0.0, d), quartic)
        if z_err > 0 and attr in ("kappa_bar_modes", "kappa_bar"):
            up, _, _ = fit_design(_points(runs, attr, z_err, d), quartic)
            me = MeanErr(me.mean, math.hypot(me.err, up.mean - me.mean), me.n)
        out[key], slopes[key], chi2[key] = me, sl, c2
    th = r0.theory
    sig = {}
    for q in ("kappa_bar", "mu_bar"):
        for m in ("", "_modes", "_flux"):
            me = out[q + m]
            for f in ("verified", "seed"):
                sig[f"{q}{m}_{f}"] = (me.mean - th[f"{q}_theory_{f}"]) / me.err if me.err > 0 else math.nan
    # agreement of the methods: the difference at every point (jackknife errors of each; conservative: the
    # errors added in quadrature) extrapolated like the values
    agree = {}
    for q in ("kappa_bar", "mu_bar"):
        pts = [(kl, ca, c, dt, MeanErr(a.mean - b.mean, math.hypot(a.err, b.err), a.n)) for
               (kl, ca, c, dt, a), (_, _, _, _, b) in zip(_points(runs, q + "_modes", 0.0, d),
                                                          _points(runs, q + "_flux", 0.0, d))]
        diff, _, _ = fit_design(pts, quartic)
        agree[q] = diff.mean / diff.err if diff.err > 0 else math.nan
        agree[q + "_difference"] = diff.as_dict()
    # the heat mode at finite k: the k arm at the base cell and dt
    burnett = _burnett(runs)
    split = {}
    for w in HEAT_WAVES:
        try:
            me, sl, c2 = fit_design(_points(runs, f"kappa_bar_flux_{w}", 0.0, d), quartic)
            split[w] = {"kappa_bar": me.as_dict(), "slopes": sl, "chi2": c2}
        except (ValueError, AttributeError):
            split[w] = None
    plain = {}
    for q in ("kappa_bar", "mu_bar"):
        try:
            me, sl, c2 = fit_design(_points(runs, f"{q}_flux_plain", 0.0, d), quartic)
            plain[q] = dict(me.as_dict(), slopes=sl, chi2=c2)
        except (ValueError, AttributeError):
            plain[q] = None
    rates = [r.transient_rate.mean for r in runs if math.isfinite(r.transient_rate.mean)]
    plain["transient_rate"] = float(np.mean(rates)) if rates else math.nan
    z = MeanErr(r0.z_T.mean, z_err, r0.z_T.n)
    return ConductivityResult(alpha=r0.alpha, delta=r0.delta, dim=d, **out,
                              **{k: th[k] for k in ("kappa_bar_theory_verified", "kappa_bar_theory_seed",
                                                    "mu_bar_theory_verified", "mu_bar_theory_seed")},
                              z_T=z, sigmas=sig, slopes=slopes, chi2=chi2, agreement=agree, burnett=burnett,
                              wave_split=split, plain=plain,
                              gaps=list(gaps), runs=runs,
                              wall_s=float(sum(r.wall_s for r in runs) + sum(g.wall_s for g in gaps)))


def _burnett(runs):
    """Linear fits in (k l)^2 ... in k^2 (k in 1/l) of the source's z_T, of b and the mean beta_u, over the runs at
    the most common (cell, dt)."""
    from collections import Counter

    base = Counter((round(r.cell, 2), r.dt) for r in runs).most_common(1)[0][0]
    arm = [r for r in runs if (round(r.cell, 2), r.dt) == base]
    out = {"cell": base[0], "dt": base[1], "k": [r.k for r in arm],
           "z_T_source": [r.z_T_source.as_dict() for r in arm], "b": [r.b.as_dict() for r in arm],
           "beta_u": None, "z_T_source_0": None, "z_T_source_k2": None, "b_0": None, "b_k2": None}
    if len({r.k for r in arm}) >= 2:
        for name, attr in (("z_T_source", "z_T_source"), ("b", "b")):
            k2 = np.array([r.k**2 for r in arm])
            y = np.array([getattr(r, attr).mean for r in arm])
            e = np.array([getattr(r, attr).err for r in arm])
            w = 1.0 / np.maximum(e, 1e-12)
            A = np.stack([np.ones_like(k2), k2], axis=1) * w[:, None]
            coef, *_ = np.linalg.lstsq(A, y * w, rcond=None)
            cov = np.linalg.inv(A.T @ A)
            out[f"{name}_0"], out[f"{name}_k2"] = float(coef[0]), float(coef[1])
            out[f"{name}_0_err"], out[f"{name}_k2_err"] = float(math.sqrt(cov[0, 0])), float(math.sqrt(cov[1, 1]))
    bu = [r.burnett_u for r in arm if math.isfinite(r.burnett_u.err) and r.burnett_u.err > 0]
    if bu:
        w = np.array([1.0 / b.err**2 for b in bu])
        out["beta_u"] = float(np.sum(w * np.array([b.mean for b in bu])) / w.sum())
        out["beta_u_err"] = float(1.0 / math.sqrt(w.sum()))
    return out


@holds_blas_to_threads
def conductivity(alpha, dim=2, k_ls=None, cells=None, dts=None, base=None, *, replicas=None, kicks=None,
                 amplitude=None, seed=0, delta=None, per_cell=None, gap=None, quartic=False, progress=False,
                 threads=None) -> ConductivityResult:
    """kappa_bar_st and mu_bar_st by :func:`heat_point` on a star design around ``base`` (k l, dx/l, dt/tau)
    (default: the middle k, the smallest cell and dt; defaults :func:`heat_k_arm`, config.DSMC_HEAT_CELLS, _DTS), the gap
    measured by :func:`gap_run` at every dt (``gap``: its keywords), extrapolated to k, dx, dt -> 0.
    Design point i gets seed + 7919 i, the gap at dt j seed + 1000003 + j."""
    start = time.perf_counter()
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    replicas, kicks, amplitude = _wave_settings(replicas, kicks, amplitude)  # refused before any run
    k_ls = heat_k_arm(alpha, dim) if k_ls is None else tuple(k_ls)
    cells = config.DSMC_HEAT_CELLS if cells is None else tuple(cells)
    dts = config.DSMC_HEAT_DTS if dts is None else tuple(dts)
    design = star_design(k_ls, cells, dts, base)
    gaps = {}
    if alpha < 1.0:
        for j, dt in enumerate(sorted({p[2] for p in design})):
            gaps[dt] = gap_run(alpha, dim, dt, delta=delta, seed=seed + 1000003 + j, progress=progress,
                               threads=threads, **(gap or {}))
    runs = []
    for i, (kk, c, dt) in enumerate(design):
        z = gaps[dt].z_T if dt in gaps else None
        runs.append(heat_point(alpha, dim, kk, c, dt, delta=delta, per_cell=per_cell, replicas=replicas, kicks=kicks,
                               amplitude=amplitude, seed=seed + 7919 * i, z_T=z, progress=progress, threads=threads))
    res = extrapolate_conductivity(runs, list(gaps.values()), quartic)
    res.wall_s = time.perf_counter() - start
    return res
