"""Homogeneous DSMC of the Delta-model Boltzmann equation (2.1)-(2.2): steady state, homogeneous
hydrodynamics (relaxation onto the normal solution) and the homogeneous cooling state.

The solver (:mod:`deltagas.dsmc._kernels`) simulates the N-particle Kac process of the spatially
homogeneous equation exactly (majorant thinning of the hard-sphere kernel Theta(-g.s)|g.s|, collision rule
(2.7)-(2.8)); its only approximations are the finite N (corrections O(1/N)) and statistics.  Time advances
in steps of ``dtau`` mean free times at the current temperature (the record interval; it is not a
discretisation of the collision process).  Several independent replicas run in parallel, one per thread.

Units: mass ``m``, diameter ``sigma``, density ``n`` as given (default 1); temperatures in units of
m * (velocity unit)^2; the steady state has T_st = m Delta^2 / (2 Delta*_st^2) (ap1.9).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral

import numpy as np

from .. import config
from ..runner import run_arrays
from .._results import ResultMixin
from .._validation import check_alpha, check_delta, check_dim, check_positive
from .._version import __version__
from ..stats import MeanErr
from ..theory import FirstSonine, resolve_theory
from . import _kernels as K
from .observables import (beta, energy_change_sum, frequency_constant, g_moment_maxwell, g_moment_sonine,
                          sonine_coefficients)

KERNEL_VERSION = "homogeneous-1"
#: the default theory of the comparisons (every function takes ``theory=``)
THEORY = FirstSonine()
INITIAL_STATES = {"maxwell": 0, "shell": 1}


# ----------------------------------------------------------------------------------- validation
def check_int(value, name, minimum):
    if isinstance(value, bool) or not isinstance(value, (Integral, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return value


def check_seed(seed):
    seed = check_int(seed, "seed", 0)
    if seed >= 2**63:
        raise ValueError(f"seed must be < 2**63, got {seed}")
    return seed


def check_n(n, name="n"):
    n = check_int(n, name, 2)
    if n < config.DSMC_MIN_N:
        raise ValueError(f"{name} (particles) must be >= {config.DSMC_MIN_N} for a Boltzmann-limit DSMC, got {n}")
    return n


def check_dtau(dtau, name="dtau"):
    dtau = check_positive(dtau, name)
    if dtau > config.DSMC_MAX_DTAU:
        raise ValueError(f"{name} = {dtau:g} mean free times is too large for the collision rate: each step "
                         f"would hold {dtau:g} collisions per particle (at most {config.DSMC_MAX_DTAU:g})")
    return dtau


def check_memory(nbytes, name="n"):
    if nbytes > config.DSMC_MAX_MEMORY:
        raise ValueError(f"{name} too large: the run would need {nbytes / 2**30:.1f} GiB "
                         f"(limit config.DSMC_MAX_MEMORY = {config.DSMC_MAX_MEMORY / 2**30:.1f} GiB)")


def set_threads(threads):
    """Set numba's thread count (results never depend on it)."""
    if threads is None:
        return
    import numba

    threads = check_int(threads, "threads", 1)
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


# ------------------------------------------------------------------------------------ trajectory
@dataclass
class Trajectory(ResultMixin):
    """Time series of a homogeneous DSMC run (R replicas, S steps, S + 1 samples).

    Arrays with a replica axis first.  Samples (R, S + 1): ``t`` (time), ``temperature``, ``delta_star``,
    ``a2``, ``a3``, ``momentum`` (R, S + 1, d: mean velocity); the clock ``s`` (S + 1,) = k dtau counts
    mean free times at the current temperature.  Per step (R, S): ``dt``, ``n_coll``, ``n_cand``,
    ``sum_gn`` (sum of |g.s| over the collisions), ``sum_gn2`` (sum of (g.s)^2), ``n_raise`` (majorant
    raises), ``energy`` (sum of (m/2)|v|^2 at the samples, R x (S + 1)).
    """

    parameters: dict
    complete: bool
    steps: int
    wall_s: float
    collisions: int
    s: np.ndarray
    t: np.ndarray
    temperature: np.ndarray
    delta_star: np.ndarray
    a2: np.ndarray
    a3: np.ndarray
    momentum: np.ndarray
    energy: np.ndarray
    dt: np.ndarray
    n_coll: np.ndarray
    n_cand: np.ndarray
    sum_gn: np.ndarray
    sum_gn2: np.ndarray
    n_raise: np.ndarray
    version: str = __version__

    _table_keys = ("complete", "steps", "wall_s", "collisions")

    # parameters as attributes
    def __getattr__(self, name):
        params = self.__dict__.get("parameters")
        if params is not None and name in params:
            return params[name]
        raise AttributeError(name)

    @property
    def n_particles(self) -> int:
        return self.parameters["n"]

    def reduced_unit(self, temperature):
        """n sigma^(d-1) v0(T): the unit of the reduced rates (2.34)."""
        p = self.parameters
        return p["density"] * p["sigma"] ** (p["dim"] - 1) * np.sqrt(2.0 * np.asarray(temperature) / p["mass"])

    def energy_change(self):
        """Kinetic-energy change of every step from its collisions, (2.9) summed; shape (R, S)."""
        p = self.parameters
        return energy_change_sum(self.n_coll, self.sum_gn, self.sum_gn2, p["alpha"], p["delta"], p["mass"])

    def zeta_bar_collisions(self):
        """Reduced cooling rate of every step measured from the collisions' energy changes (2.9):
        zeta = -(2 / (d N T)) dE/dt (2.19), T at mid-step, divided by n sigma^(d-1) v0(T) (2.34)."""
        p = self.parameters
        t_mid = 0.5 * (self.temperature[:, 1:] + self.temperature[:, :-1])
        zeta = -2.0 * self.energy_change() / (p["dim"] * p["n"] * t_mid * self.dt)
        return zeta / self.reduced_unit(t_mid)

    def zeta_bar_dlnT(self):
        """Reduced -(1/T) dT/dt of every step from the temperature series: -ln(T_{k+1}/T_k)/dt_k, reduced at
        the mid-step temperature."""
        t_mid = np.sqrt(self.temperature[:, 1:] * self.temperature[:, :-1])
        rate = -np.log(self.temperature[:, 1:] / self.temperature[:, :-1]) / self.dt
        return rate / self.reduced_unit(t_mid)

    def zeta_bar_theory(self):
        """First-Sonine zeta0_bar(Delta*, a2) (ap1.13) at every sample, with the measured Delta* and a2."""
        p = self.parameters
        return THEORY.zeta0_bar(p["alpha"], self.delta_star, {"a2": self.a2}, p["dim"])

    def collision_frequency_ratio(self):
        """Measured collisions per particle and unit time over nu_E(T) (mid-step T), per step."""
        p = self.parameters
        t_mid = 0.5 * (self.temperature[:, 1:] + self.temperature[:, :-1])
        nu = 2.0 * self.n_coll / (p["n"] * self.dt)
        return nu / (frequency_constant(p["dim"]) * self.reduced_unit(t_mid))

    def g_moment_ratios(self):
        """<g>, <g^2>, <g^3> over their Maxwellian values, per step, measured from the collision sums
        (rates Gamma_p = n sigma^(d-1) B_{d,p} <g^(p+1)>, see :mod:`deltagas.dsmc.observables`).
        Returns an array (3, R, S)."""
        p = self.parameters
        d = p["dim"]
        t_mid = 0.5 * (self.temperature[:, 1:] + self.temperature[:, :-1])
        unit = p["density"] * p["sigma"] ** (d - 1)
        w0 = np.sqrt(2.0 * t_mid / p["mass"])
        out = []
        for q, sums in ((1, self.n_coll), (2, self.sum_gn), (3, self.sum_gn2)):
            rate = 2.0 * sums / (p["n"] * self.dt)  # per particle
            g_q = rate / (unit * beta(d, q - 1))
            out.append(g_q / (g_moment_maxwell(q, d) * w0**q))
        return np.array(out)


def _records_to_trajectory(params, rec, final, steps, status_complete, wall_s):
    """Assemble a Trajectory from the records (R, S, N_REC) of the first ``steps`` steps and the final moments."""
    n = params["n"]
    d = params["dim"]
    m = params["mass"]
    samples = np.concatenate([rec[:, :steps], final[:, None, :]], axis=1)  # (R, steps + 1, N_REC)
    u = samples[:, :, K.REC_UX:K.REC_UX + d]
    mean_v2 = samples[:, :, K.REC_SUM_V2] / n - np.sum(u * u, axis=-1)
    temperature = m * mean_v2 / d
    a2, a3 = sonine_coefficients(mean_v2, samples[:, :, K.REC_SUM_V4] / n, samples[:, :, K.REC_SUM_V6] / n, d)
    dt = rec[:, :steps, K.REC_DT].copy()
    t = np.zeros((rec.shape[0], steps + 1))
    t[:, 1:] = np.cumsum(dt, axis=1)
    with np.errstate(divide="ignore"):
        delta_star = params["delta"] / np.sqrt(2.0 * temperature / m)
    n_coll = rec[:, :steps, K.REC_NCOLL].copy()
    return Trajectory(
        parameters=dict(params), complete=status_complete, steps=steps, wall_s=wall_s,
        collisions=int(n_coll.sum()), s=np.arange(steps + 1) * params["dtau"], t=t, temperature=temperature,
        delta_star=delta_star, a2=a2, a3=a3, momentum=u.copy(), energy=0.5 * m * samples[:, :, K.REC_SUM_V2],
        dt=dt, n_coll=n_coll, n_cand=rec[:, :steps, K.REC_NCAND].copy(),
        sum_gn=rec[:, :steps, K.REC_SUM_GN].copy(), sum_gn2=rec[:, :steps, K.REC_SUM_GN2].copy(),
        n_raise=rec[:, :steps, K.REC_NRAISE].copy(),
    )


def simulate(alpha, delta=0.0, dim=2, n=None, replicas=1, seed=0, temperature=1.0, initial="maxwell",
             dtau=None, t_max=100.0, density=1.0, sigma=1.0, mass=1.0, *, checkpoint=None, resume=False,
             max_chunks=None, progress=False, threads=None, batch=None, chunk_steps=None, callback=None,
             kind="dsmc.homogeneous", desc="dsmc") -> Trajectory:
    """Run the homogeneous DSMC of the Delta-model and return its time series.

    Parameters
    ----------
    alpha : float
        Restitution coefficient, 0 < alpha <= 1.
    delta : float
        The speed Delta of the collision rule (2.7)-(2.8), >= 0 (velocity units).
    dim : int
        2 (disks) or 3 (spheres).
    n : int
        Particles per replica (>= config.DSMC_MIN_N; default config.DSMC_N).
    replicas : int
        Independent copies with their own random streams, run in parallel.
    seed : int
        Key of every random number; equal seeds give bit-identical runs.
    temperature : float
        Initial temperature T0 (units m v^2).
    initial : {"maxwell", "shell"}
        Initial velocity distribution at T0: Maxwellian (a2 = 0) or all speeds equal (a2 = -2/(d+2)).
    dtau : float
        Step (and sampling interval) in mean free times at the current temperature
        (default config.DSMC_DTAU, at most config.DSMC_MAX_DTAU).
    t_max : float
        Length of the run on the clock s (mean free times at the current temperature): ceil(t_max/dtau) steps.
    density, sigma, mass : float
        n, sigma, m (only n sigma^(d-1) matters for the homogeneous equation).
    checkpoint, resume, max_chunks, progress, callback
        See :func:`deltagas.runner.run`.
    threads : int, optional
        numba threads (results do not depend on it).
    batch, chunk_steps : int, optional
        Prefetch batch and steps per chunk (speed and progress granularity only).
    """
    alpha = check_alpha(alpha)
    delta = check_delta(delta)
    dim = check_dim(dim)
    n = check_n(config.DSMC_N if n is None else n)
    replicas = check_int(replicas, "replicas", 1)
    seed = check_seed(seed)
    temperature = check_positive(temperature, "temperature")
    if initial not in INITIAL_STATES:
        raise ValueError(f"initial must be one of {tuple(INITIAL_STATES)}, got {initial!r}")
    dtau = check_dtau(config.DSMC_DTAU if dtau is None else dtau)
    t_max = check_positive(t_max, "t_max")
    density = check_positive(density, "density")
    sigma = check_positive(sigma, "sigma")
    mass = check_positive(mass, "mass")
    batch = check_int(config.DSMC_BATCH if batch is None else batch, "batch", 1)
    n_steps = int(math.ceil(t_max / dtau - 1e-9))
    check_memory(2 * replicas * n * dim * 8 + replicas * n_steps * K.N_REC * 8, "n")
    set_threads(threads)
    if chunk_steps is None:
        chunk_steps = max(1, int(config.DSMC_CHUNK_COLLISIONS / (0.5 * n * dtau)))
    chunk_steps = check_int(chunk_steps, "chunk_steps", 1)

    params = {"kernel": KERNEL_VERSION, "alpha": alpha, "delta": delta, "dim": dim, "n": n,
              "replicas": replicas, "seed": seed, "temperature": temperature, "initial": initial,
              "dtau": dtau, "n_steps": n_steps, "density": density, "sigma": sigma, "mass": mass}
    sigma_t = beta(dim) * sigma ** (dim - 1)
    pair_rate = density * sigma_t / (n - 1)  # Kac: each particle collides at rate n sigma_T <g>
    nu_unit = frequency_constant(dim) * density * sigma ** (dim - 1) * math.sqrt(2.0 / mass)

    def init():
        v = np.empty((replicas, n, dim))
        K.init_velocities(v, seed, INITIAL_STATES[initial], 0)
        v *= math.sqrt(temperature / mass)
        return {"v": v, "rec": np.zeros((replicas, n_steps, K.N_REC))}

    def advance(arrays, step0, nst):
        K.homogeneous_chunk(arrays["v"], seed, step0, nst, 0, alpha, delta, mass, pair_rate, nu_unit, dtau, 0.0,
                            batch, arrays["rec"][:, step0:step0 + nst], config.DSMC_IN_CACHE_BYTES)

    arrays, status = run_arrays(kind, params, n_steps, chunk_steps, init, advance, ("v",), checkpoint=checkpoint,
                                resume=resume, every_s=config.DSMC_CHECKPOINT_SECONDS, max_chunks=max_chunks,
                                progress=progress, desc=desc, callback=callback)
    final = np.zeros((replicas, K.N_REC))
    K.measure(arrays["v"], final)
    traj = _records_to_trajectory(params, arrays["rec"], final, status.step, status.complete, status.wall_s)
    traj._final_velocities = arrays["v"]
    return traj


# --------------------------------------------------------------------------------- steady state
def temperature_relaxation_time(alpha, dim, theory=None):
    """Theoretical relaxation time of T towards T_st, in mean free times: 1/lambda_T with
    lambda_T = -(n sigma^(d-1) v0 / 2) d zeta0_bar / d ln Delta* at the steady state ((ap1.13), moments fixed)."""
    th = resolve_theory(theory)
    st = th.steady_state(alpha, dim)
    if st.delta_star == 0.0:
        return math.inf
    slope = float(th.zeta0_bar_partials(alpha, st.delta_star, st.moments, dim)[0])
    return 2.0 * frequency_constant(dim) / (-slope)


def _block_stats(series, n_blocks):
    """Mean and standard error of a stationary series (R replicas x K samples).

    Every replica is cut into ``n_blocks`` equal contiguous blocks (a remainder at the start is dropped);
    the R * n_blocks block means are pooled with equal weights (inverse-variance weights from noisy error
    estimates would bias the error low), and the error is their scatter / sqrt(R * n_blocks).  If the replica
    means disagree by more than that error allows (chi^2 per dof > 1), the error is inflated by sqrt(chi^2).
    """
    x = np.atleast_2d(np.asarray(series, dtype=float))
    R, K_ = x.shape
    if K_ < n_blocks:
        raise ValueError(f"need at least n_blocks={n_blocks} samples, got {K_}")
    m = K_ // n_blocks
    blocks = x[:, K_ - m * n_blocks:].reshape(R, n_blocks, m).mean(axis=2)
    pooled = blocks.ravel()
    mean = float(pooled.mean())
    err = float(pooled.std(ddof=1) / math.sqrt(pooled.size))
    if R > 1 and err > 0:
        rep = blocks.mean(axis=1)
        rep_err = err * math.sqrt(R)  # error of one replica's mean
        chi2 = float(np.sum(((rep - mean) / rep_err) ** 2)) / (R - 1)
        if chi2 > 1.0:
            err *= math.sqrt(chi2)
    return MeanErr(mean, err, pooled.size)


@dataclass
class SteadyResult(ResultMixin):
    """The homogeneous steady state measured by DSMC, beside the first-Sonine theory.

    ``delta_star``, ``a2``, ``a3``, ``T`` (temperature), ``zeta_bar`` (reduced cooling rate from the
    collisions (2.9): zero within error in a steady state), ``nu_ratio`` (collision frequency / nu_E(T)),
    ``g1``, ``g2``, ``g3`` (<g^q> / <g^q>_M from the collision sums) are MeanErr (mean, err = one standard
    error from block averages over time, combined over replicas).  ``theory`` holds the first-Sonine values
    (``deltagas.steady_state``: Delta*_st, a2,st (4.5) and from the normal solution, T_st, eta_bar_st) and the
    first-Sonine predictions of the measured ratios (1 - a2/16, 1, 1 + 3 a2/16 with the measured a2), and
    ``delta_star_with_dsmc_a2``: the zero of (ap1.13) with the measured a2 (separates the error of the a2
    equation (ap1.14) from that of the cooling-rate formula).
    """

    alpha: float
    dim: int
    delta: float
    n: int
    replicas: int
    seed: int
    delta_star: MeanErr
    a2: MeanErr
    a3: MeanErr
    T: MeanErr
    zeta_bar: MeanErr
    nu_ratio: MeanErr
    g1: MeanErr
    g2: MeanErr
    g3: MeanErr
    theory: dict
    delta_star_deviation: float  # (measured - theory) / theory
    delta_star_sigmas: float
    a2_difference: float  # measured - theory (closed form (4.5))
    a2_sigmas: float
    energy_drift: float  # max |T/T0 - 1| (meaningful for the elastic gas)
    collisions: int
    wall_s: float
    t_equil: float
    t_run: float
    dtau: float
    complete: bool
    parameters: dict
    version: str = __version__

    def table(self) -> str:
        th = self.theory
        lines = [f"DSMC steady state: alpha={self.alpha:g} d={self.dim} Delta={self.delta:g} N={self.n} x "
                 f"{self.replicas} replicas, seed {self.seed}" + ("" if self.complete else "  (INCOMPLETE)")]

        def row(name, me, ref=None, note=""):
            s = f"  {name:<11} {me.mean: .6g} +- {me.err:.2g}"
            if ref is not None:
                s += f"   theory {ref: .6g}"
            return s + note

        lines.append(row("Delta*_st", self.delta_star, th["delta_star"],
                         f"   ({100 * self.delta_star_deviation:+.3f} %, {self.delta_star_sigmas:+.1f} sigma)"))
        lines.append(row("a2,st", self.a2, th["a2"], f"   (normal sol. {th['a2_normal']:.6g})"))
        if "delta_star_with_dsmc_a2" in th and th["delta_star"] > 0:
            lines.append(f"  zeta0_bar (ap1.13) with the DSMC a2 vanishes at Delta* = {th['delta_star_with_dsmc_a2']:.6g}")
        lines.append(row("a3,st", self.a3))
        lines.append(row("T_st", self.T, th["T"]))
        lines.append(row("zeta_bar", self.zeta_bar, 0.0))
        lines.append(row("nu/nu_E", self.nu_ratio, th["g1_sonine"], "   (1 - a2/16)"))
        lines.append(row("<g>/M", self.g1, th["g1_sonine"]))
        lines.append(row("<g^2>/M", self.g2, 1.0))
        lines.append(row("<g^3>/M", self.g3, th["g3_sonine"], "   (1 + 3 a2/16)"))
        lines.append(f"  eta_bar_st (theory) {th['eta']:.6g};  {self.collisions:.3e} collisions in "
                     f"{self.wall_s:.1f} s; equilibration {self.t_equil:g}, production {self.t_run:g} mean free times")
        return "\n".join(lines)


def steady(alpha, dim=2, n=None, replicas=None, seed=0, delta=1.0, dtau=None, t_equil=None, t_run=None,
           n_blocks=None, temperature=1.0, density=1.0, sigma=1.0, mass=1.0, theory=None, **run_kw) -> SteadyResult:
    """Run the homogeneous DSMC to the steady state and measure Delta*_st, a2,st, T_st with error bars.

    The run starts from a Maxwellian at the theory's T_st (for the elastic gas, alpha = 1 and delta = 0,
    at ``temperature``), equilibrates for ``t_equil`` and measures over ``t_run`` mean free times (defaults:
    the larger of config.DSMC_EQUIL_MFT / DSMC_RUN_MFT mean free times and config.DSMC_EQUIL_RELAX /
    DSMC_RUN_RELAX theoretical relaxation times of T, :func:`temperature_relaxation_time`).  Errors:
    ``n_blocks`` block averages per replica, pooled over the replicas (the error inflated if the replica
    means disagree; see :func:`_block_stats`).  ``theory``: the theory of the comparison and of T_st
    (default: first Sonine).

    Other keywords (checkpoint, resume, progress, threads, max_chunks, ...) go to :func:`simulate`.
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    delta = check_delta(delta)
    if alpha == 1.0 and delta > 0.0:
        raise ValueError("alpha = 1 with delta > 0 has no steady state (every collision heats the gas)")
    if alpha < 1.0 and delta == 0.0:
        raise ValueError("delta = 0 with alpha < 1 has no steady state (homogeneous cooling; see dsmc.cooling)")
    replicas = config.DSMC_REPLICAS if replicas is None else replicas
    n_blocks = check_int(config.DSMC_BLOCKS if n_blocks is None else n_blocks, "n_blocks", 2)
    dtau = check_dtau(config.DSMC_DTAU if dtau is None else dtau)
    mass = check_positive(mass, "mass")
    th = resolve_theory(theory)
    st = th.steady_state(alpha, dim)
    st_normal = th.steady_state(alpha, dim, method="normal")
    elastic = delta == 0.0
    t_rel = 0.0 if elastic else temperature_relaxation_time(alpha, dim, th)
    if t_equil is None:
        t_equil = max(config.DSMC_EQUIL_MFT, config.DSMC_EQUIL_RELAX * t_rel)
    if t_run is None:
        t_run = max(config.DSMC_RUN_MFT, config.DSMC_RUN_RELAX * t_rel)
    t_equil = float(t_equil)
    if t_equil < 0:
        raise ValueError(f"t_equil must be >= 0, got {t_equil:g}")
    t_run = check_positive(t_run, "t_run")
    n_eq = int(round(t_equil / dtau))
    n_run = int(math.ceil(t_run / dtau - 1e-9))
    if n_run < 2 * n_blocks:
        raise ValueError(f"t_run = {t_run:g} gives {n_run} samples, fewer than 2 n_blocks = {2 * n_blocks}")
    t0 = temperature if elastic else st.temperature(delta, mass)
    traj = simulate(alpha, delta, dim, n, replicas, seed, t0, "maxwell", dtau, (n_eq + n_run) * dtau, density,
                    sigma, mass, kind="dsmc.steady", desc=f"dsmc steady alpha={alpha:g}", **run_kw)
    return analyse_steady(traj, n_eq, n_blocks, st, st_normal, t_equil, t_run, th)


def _zeta_root(theory, alpha, moments, dim):
    """Delta* at which the theory's zeta0_bar ((ap1.13) in first Sonine) vanishes for given moments."""
    return float(theory.steady_delta_star(alpha, dim, lambda x: moments))


def analyse_steady(traj: Trajectory, n_eq: int, n_blocks: int, st=None, st_normal=None, t_equil=None,
                   t_run=None, theory=None) -> SteadyResult:
    """Steady-state estimates from a trajectory, using the samples from step ``n_eq`` on."""
    p = traj.parameters
    alpha, dim = p["alpha"], p["dim"]
    th = resolve_theory(theory)
    st = st or th.steady_state(alpha, dim)
    st_normal = st_normal or th.steady_state(alpha, dim, method="normal")
    k = min(n_eq, traj.steps - 2 * n_blocks)
    samples = slice(k, None)
    steps = slice(k, None)
    ds = _block_stats(traj.delta_star[:, samples], n_blocks)
    a2 = _block_stats(traj.a2[:, samples], n_blocks)
    a3 = _block_stats(traj.a3[:, samples], n_blocks)
    temp = _block_stats(traj.temperature[:, samples], n_blocks)
    zeta = _block_stats(traj.zeta_bar_collisions()[:, steps], n_blocks)
    nu = _block_stats(traj.collision_frequency_ratio()[:, steps], n_blocks)
    g = traj.g_moment_ratios()
    g1, g2, g3 = (_block_stats(g[i][:, steps], n_blocks) for i in range(3))
    elastic = p["delta"] == 0.0
    measured = {"a2": a2.mean, "a3": a3.mean}  # the moments the theory's cooling rate is evaluated with
    th_x = 0.0 if elastic else st.delta_star
    theory = {
        "delta_star": th_x,
        "a2": 0.0 if elastic else st.a2,
        "a2_normal": 0.0 if elastic else st_normal.a2,
        "T": p["temperature"] if elastic else st.temperature(p["delta"], p["mass"]),
        "eta": st.eta,
        "g1_sonine": float(g_moment_sonine(1, a2.mean)),
        "g3_sonine": float(g_moment_sonine(3, a2.mean)),
        "zeta_bar_sonine": float(th.zeta0_bar(alpha, ds.mean, measured, dim)),
        "delta_star_with_dsmc_a2": 0.0 if elastic else _zeta_root(th, alpha, measured, dim),
        "theory": th.describe(),
    }
    if elastic:
        dev, sig = 0.0, 0.0
    else:
        dev = (ds.mean - th_x) / th_x
        sig = (ds.mean - th_x) / ds.err if ds.err > 0 else math.inf
    a2_diff = a2.mean - theory["a2"]
    drift = float(np.max(np.abs(traj.temperature / traj.temperature[:, :1] - 1.0)))
    return SteadyResult(
        alpha=alpha, dim=dim, delta=p["delta"], n=p["n"], replicas=p["replicas"], seed=p["seed"],
        delta_star=ds, a2=a2, a3=a3, T=temp, zeta_bar=zeta, nu_ratio=nu, g1=g1, g2=g2, g3=g3, theory=theory,
        delta_star_deviation=float(dev), delta_star_sigmas=float(sig), a2_difference=float(a2_diff),
        a2_sigmas=float(a2_diff / a2.err) if a2.err > 0 else math.inf, energy_drift=drift,
        collisions=traj.collisions, wall_s=traj.wall_s,
        t_equil=float(t_equil if t_equil is not None else n_eq * p["dtau"]),
        t_run=float(t_run if t_run is not None else (traj.steps - n_eq) * p["dtau"]), dtau=p["dtau"],
        complete=traj.complete, parameters=p,
    )


# --------------------------------------------------------------------- homogeneous hydrodynamics
def _replica_mean(x):
    x = np.atleast_2d(x)
    m = x.mean(axis=0)
    err = x.std(axis=0, ddof=1) / math.sqrt(x.shape[0]) if x.shape[0] > 1 else np.full(m.shape, np.nan)
    return m, err


@dataclass
class RelaxResult(ResultMixin):
    """Relaxation of a homogeneous Delta-model gas from T0 = t0_ratio * T_st to the steady state.

    Series on the common clock ``s`` (mean free times at the current temperature; S + 1 samples), averaged
    over the replicas, with standard errors (``*_err``): ``t_st`` (time in mean free times at T_st),
    ``T_ratio`` (T / T_st), ``delta_star``, ``a2``, ``a3``, ``a2_normal`` (the theory's normal solution
    a2(Delta*) at the measured Delta*), ``zeta_coll`` (reduced cooling rate from the collisions (2.9)),
    ``zeta_dlnT`` (from -(1/T) dT/dt), ``zeta_theory`` (zeta0_bar(Delta*, a2) (ap1.13) with the measured
    Delta*, a2); the three zeta series are per step (S values, at mid-step ``s_mid``).  ``transient``: the
    part of the clock excluded from comparisons; the summary numbers compare the rest.
    """

    alpha: float
    dim: int
    t0_ratio: float
    initial: str
    n: int
    replicas: int
    seed: int
    transient: float
    delta_star_st: float
    s: np.ndarray
    t_st: np.ndarray
    T_ratio: np.ndarray
    T_ratio_err: np.ndarray
    delta_star: np.ndarray
    delta_star_err: np.ndarray
    a2: np.ndarray
    a2_err: np.ndarray
    a3: np.ndarray
    a3_err: np.ndarray
    a2_normal: np.ndarray
    delta_star_replicas: np.ndarray
    a2_replicas: np.ndarray
    s_mid: np.ndarray
    zeta_coll: np.ndarray
    zeta_coll_err: np.ndarray
    zeta_dlnT: np.ndarray
    zeta_theory: np.ndarray
    a2_deviation_max: float  # max |a2 - a2_normal| after the transient
    a2_deviation_rms_sigma: float  # rms of (a2 - a2_normal)/err after the transient
    zeta_identity_max: float  # max |zeta_coll - zeta_dlnT| (the energy bookkeeping, per step)
    collisions: int
    wall_s: float
    complete: bool
    parameters: dict
    version: str = __version__

    _table_keys = ("alpha", "dim", "t0_ratio", "initial", "n", "replicas", "seed", "transient",
                   "delta_star_st", "a2_deviation_max", "a2_deviation_rms_sigma", "zeta_identity_max",
                   "collisions", "wall_s", "complete")

    def csv_rows(self):
        header = ["s", "t_st", "T_ratio", "T_ratio_err", "delta_star", "delta_star_err", "a2", "a2_err", "a3",
                  "a3_err", "a2_normal", "zeta_coll", "zeta_coll_err", "zeta_dlnT", "zeta_theory"]
        rows = []
        pad = lambda arr, i: float(arr[i]) if i < len(arr) else float("nan")  # noqa: E731
        for i in range(len(self.s)):
            rows.append([float(self.s[i]), float(self.t_st[i]), float(self.T_ratio[i]), float(self.T_ratio_err[i]),
                         float(self.delta_star[i]), float(self.delta_star_err[i]), float(self.a2[i]),
                         float(self.a2_err[i]), float(self.a3[i]), float(self.a3_err[i]), float(self.a2_normal[i]),
                         pad(self.zeta_coll, i), pad(self.zeta_coll_err, i), pad(self.zeta_dlnT, i),
                         pad(self.zeta_theory, i)])
        return header, rows

    def summary(self) -> dict:
        d = {k: getattr(self, k) for k in self._table_keys}
        d["parameters"] = self.parameters
        d["version"] = self.version
        return d


def relax(alpha, t0_ratio, dim=2, n=None, replicas=None, seed=0, delta=1.0, initial="maxwell", dtau=None,
          t_max=None, transient=None, density=1.0, sigma=1.0, mass=1.0, normal=None, theory=None,
          **run_kw) -> RelaxResult:
    """Homogeneous hydrodynamics: relax from T0 = t0_ratio * T_st and compare a2(t) with the normal solution.

    Parameters
    ----------
    t0_ratio : float
        T0 / T_st (T_st of the first-Sonine theory for the given Delta).
    initial : {"maxwell", "shell"}
        Initial distribution at T0.
    t_max, transient : float
        Run length and excluded transient on the clock s (mean free times at the current temperature;
        defaults config.DSMC_RELAX_MFT, config.DSMC_TRANSIENT_MFT).
    normal : NormalSolutions, optional
        The normal solutions to compare with (default: those of ``theory``, first Sonine by default); their
        theory also gives T_st.
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    delta = check_positive(delta, "delta")
    if alpha == 1.0:
        raise ValueError("alpha = 1 has no steady state to relax to (use alpha < 1)")
    t0_ratio = check_positive(t0_ratio, "t0_ratio")
    replicas = config.DSMC_REPLICAS if replicas is None else replicas
    t_max = check_positive(config.DSMC_RELAX_MFT if t_max is None else t_max, "t_max")
    transient = float(config.DSMC_TRANSIENT_MFT if transient is None else transient)
    if not 0 <= transient < t_max:
        raise ValueError(f"transient must lie in [0, t_max = {t_max:g}), got {transient:g}")
    mass = check_positive(mass, "mass")
    th = normal.theory if normal is not None else resolve_theory(theory)
    st = th.steady_state(alpha, dim)
    t_st = st.temperature(delta, mass)
    traj = simulate(alpha, delta, dim, n, replicas, seed, t0_ratio * t_st, initial, dtau, t_max, density, sigma,
                    mass, kind="dsmc.relax", desc=f"dsmc relax T0/Tst={t0_ratio:g}", **run_kw)
    sols = normal if normal is not None else th.normal_solutions(alpha, dim)
    return analyse_relax(traj, t0_ratio, transient, st, sols)


def analyse_relax(traj: Trajectory, t0_ratio, transient, st, sols) -> RelaxResult:
    p = traj.parameters
    t_st = st.temperature(p["delta"], p["mass"])
    tau_st = 1.0 / (frequency_constant(p["dim"]) * p["density"] * p["sigma"] ** (p["dim"] - 1)
                    * math.sqrt(2.0 * t_st / p["mass"]))
    T, T_err = _replica_mean(traj.temperature / t_st)
    x, x_err = _replica_mean(traj.delta_star)
    a2, a2_err = _replica_mean(traj.a2)
    a3, a3_err = _replica_mean(traj.a3)
    t_mean = traj.t.mean(axis=0) / tau_st
    x_max = getattr(sols.a2, "x_max", np.inf)
    a2n = np.asarray(sols.a2(np.clip(x, 0.0, x_max)), dtype=float)
    zc, zc_err = _replica_mean(traj.zeta_bar_collisions())
    zl, _ = _replica_mean(traj.zeta_bar_dlnT())
    zt_samples = traj.zeta_bar_theory()
    zt, _ = _replica_mean(0.5 * (zt_samples[:, 1:] + zt_samples[:, :-1]))
    keep = traj.s >= transient
    dev = a2[keep] - a2n[keep]
    with np.errstate(invalid="ignore", divide="ignore"):
        rms_sigma = float(np.sqrt(np.nanmean((dev / a2_err[keep]) ** 2))) if np.any(keep) else math.nan
    return RelaxResult(
        alpha=p["alpha"], dim=p["dim"], t0_ratio=float(t0_ratio), initial=p["initial"], n=p["n"],
        replicas=p["replicas"], seed=p["seed"], transient=float(transient), delta_star_st=st.delta_star,
        s=traj.s, t_st=t_mean, T_ratio=T, T_ratio_err=T_err, delta_star=x, delta_star_err=x_err, a2=a2,
        a2_err=a2_err, a3=a3, a3_err=a3_err, a2_normal=a2n, delta_star_replicas=traj.delta_star.copy(),
        a2_replicas=traj.a2.copy(), s_mid=0.5 * (traj.s[1:] + traj.s[:-1]),
        zeta_coll=zc, zeta_coll_err=zc_err, zeta_dlnT=zl, zeta_theory=zt,
        a2_deviation_max=float(np.max(np.abs(dev))) if dev.size else math.nan, a2_deviation_rms_sigma=rms_sigma,
        zeta_identity_max=float(np.max(np.abs(traj.zeta_bar_collisions() - traj.zeta_bar_dlnT()))),
        collisions=traj.collisions, wall_s=traj.wall_s, complete=traj.complete, parameters=p,
    )


@dataclass
class CollapseResult(ResultMixin):
    """Several relaxation runs (different T0 and initial distributions) on the a2(Delta*) plane.

    ``bins``: Delta* bin centres; ``a2``, ``a2_err``: the DSMC a2 in each bin after the transients, combined
    over runs (inverse variance of the replica-scatter errors); ``n_runs``: runs contributing; ``a2_normal``:
    the theory's normal solution at the bin centre.  ``collapse_chi2``: chi^2 per degree of freedom of the
    runs' binned a2 about the combined curve (about 1 if all runs collapse onto one curve);
    ``theory_chi2``: the same for the combined curve about the theory; ``transient_chi2``: the runs'
    chi^2 including the transients (large: before the transient the runs are not on the curve).
    """

    alpha: float
    dim: int
    runs: list
    bins: np.ndarray
    a2: np.ndarray
    a2_err: np.ndarray
    n_runs: np.ndarray
    a2_normal: np.ndarray
    collapse_chi2: float
    collapse_dof: int
    theory_chi2: float
    theory_dof: int
    transient_chi2: float
    max_deviation: float  # max |a2 - a2_normal| over bins with >= 1 run
    wall_s: float
    version: str = __version__

    _table_keys = ("alpha", "dim", "collapse_chi2", "collapse_dof", "theory_chi2", "theory_dof",
                   "transient_chi2", "max_deviation", "wall_s")

    def summary(self) -> dict:
        """Everything but the runs' series (JSON-sized)."""
        d = {k: getattr(self, k) for k in self._table_keys}
        d["runs"] = [r.summary() for r in self.runs]
        header, rows = self.csv_rows()
        d["bins"] = [dict(zip(header, row)) for row in rows]
        d["version"] = self.version
        return d

    def csv_rows(self):
        header = ["delta_star", "a2_dsmc", "a2_dsmc_err", "n_runs", "a2_normal"]
        rows = [[float(b), float(a), float(e), int(k), float(t)] for b, a, e, k, t in
                zip(self.bins, self.a2, self.a2_err, self.n_runs, self.a2_normal) if k > 0]
        return header, rows


def _bin_run(res: RelaxResult, edges, after_transient=True):
    """Per-bin a2 of one run: every replica is binned by its own Delta*(t) (mean of its samples in the bin);
    the bin value is the mean over the replicas that visit it and its error their scatter / sqrt(count)
    (replicas are independent, so time correlations do not enter).  Bins visited by fewer than 3 replicas
    are left empty."""
    keep = res.s >= (res.transient if after_transient else 0.0)
    nb = len(edges) - 1
    per = np.full((res.a2_replicas.shape[0], nb), np.nan)
    for r in range(res.a2_replicas.shape[0]):
        x = res.delta_star_replicas[r, keep]
        a = res.a2_replicas[r, keep]
        idx = np.digitize(x, edges) - 1
        for b in np.unique(idx):
            if 0 <= b < nb:
                per[r, b] = a[idx == b].mean()
    count = np.sum(np.isfinite(per), axis=0)
    mean = np.full(nb, np.nan)
    err = np.full(nb, np.nan)
    for b in range(nb):
        if count[b] >= 3:
            vals = per[np.isfinite(per[:, b]), b]
            mean[b] = vals.mean()
            err[b] = vals.std(ddof=1) / math.sqrt(vals.size)
    return mean, err


def relax_collapse(alpha, runs=((10.0, "maxwell"), (10.0, "shell"), (3.0, "maxwell"), (0.3, "maxwell"),
                                (0.1, "maxwell"), (0.1, "shell")), dim=2, n=None, replicas=8, seed=0,
                   delta=1.0, dtau=None, t_max=None, transient=None, n_bins=24, progress=False, theory=None,
                   **run_kw) -> CollapseResult:
    """Homogeneous hydrodynamics: relaxation runs from several (T0/T_st, initial distribution), seeds
    ``seed + 1000 i``, and their collapse onto one a2(Delta*) curve (:func:`collapse`), compared with the
    normal solution of ``theory`` (default: first Sonine)."""
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    sols = resolve_theory(theory).normal_solutions(alpha, dim)
    results = []
    for i, (ratio, initial) in enumerate(runs):
        results.append(relax(alpha, ratio, dim, n, replicas, seed + 1000 * i, delta, initial, dtau, t_max,
                             transient, normal=sols, progress=progress, **run_kw))
    return collapse(results, n_bins, sols.theory)


def _combine_bins(results, edges, after_transient):
    per_run = [_bin_run(r, edges, after_transient) for r in results]
    means = np.array([m for m, _ in per_run])
    errs = np.array([e for _, e in per_run])
    ok = np.isfinite(means) & np.isfinite(errs) & (errs > 0)
    w = np.where(ok, 1.0 / np.where(ok, errs, 1.0) ** 2, 0.0)
    n_runs = ok.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        comb = np.where(n_runs > 0, np.sum(w * np.where(ok, means, 0.0), axis=0) / w.sum(axis=0), np.nan)
        comb_err = np.where(n_runs > 0, 1.0 / np.sqrt(w.sum(axis=0)), np.nan)
    chi2 = float(np.sum(np.where(ok, ((means - np.where(ok, comb, 0.0)) / np.where(ok, errs, 1.0)) ** 2, 0.0)))
    dof = int(np.sum(np.maximum(n_runs - 1, 0)))
    return comb, comb_err, n_runs, chi2, dof


def collapse(results, n_bins=24, theory=None) -> CollapseResult:
    """Bin the a2(Delta*) of several RelaxResults (same alpha, dim) after their transients and test the
    collapse: chi^2 of the runs about their combined curve (and, for contrast, with the transients kept),
    and of the combined curve about the normal solution of ``theory`` (default: first Sonine)."""
    import time

    start = time.perf_counter()
    n_bins = check_int(n_bins, "n_bins", 2)
    if not results:
        raise ValueError("collapse needs at least one relaxation run")
    alpha, dim = results[0].alpha, results[0].dim
    sols = resolve_theory(theory).normal_solutions(alpha, dim)
    x_all = np.concatenate([r.delta_star[r.s >= r.transient] for r in results])
    edges = np.geomspace(x_all.min() * 0.999, x_all.max() * 1.001, n_bins + 1)
    centres = np.sqrt(edges[1:] * edges[:-1])
    comb, comb_err, n_runs, chi2, dof = _combine_bins(results, edges, True)
    _, _, _, chi2_t, dof_t = _combine_bins(results, edges, False)
    a2n = np.asarray(sols.a2(np.clip(centres, 0.0, getattr(sols.a2, "x_max", np.inf))), dtype=float)
    good = n_runs > 0
    th_chi2 = float(np.sum(((comb[good] - a2n[good]) / comb_err[good]) ** 2))
    return CollapseResult(
        alpha=alpha, dim=dim, runs=list(results), bins=centres, a2=comb, a2_err=comb_err, n_runs=n_runs,
        a2_normal=a2n, collapse_chi2=chi2 / max(dof, 1), collapse_dof=dof,
        theory_chi2=th_chi2 / max(int(good.sum()), 1), theory_dof=int(good.sum()),
        transient_chi2=chi2_t / max(dof_t, 1),
        max_deviation=float(np.nanmax(np.abs(comb[good] - a2n[good]))) if good.any() else math.nan,
        wall_s=time.perf_counter() - start + sum(r.wall_s for r in results),
    )


# ------------------------------------------------------------------------- homogeneous cooling
@dataclass
class CoolingResult(ResultMixin):
    """Homogeneous cooling state (Delta = 0) by DSMC: Haff's law and the HCS a2.

    ``a2``, ``a3``: plateau values after the transient (MeanErr); ``a2_sonine``: van Noije-Ernst first
    Sonine value; ``zeta_bar``: measured reduced cooling rate zeta / (n sigma^(d-1) v0) from the collisions
    (2.9); ``zeta_bar_sonine``: zeta0_bar(alpha, 0, a2_sonine) (ap1.13); ``zeta_bar_haff``: from the slope of
    T^(-1/2) against t (Haff's law T = T0 / (1 + zeta0 t / 2)^2 <=> T^(-1/2) linear in t);
    ``haff_max_residual``: max |T/T_fit - 1| of the linear fit; ``nu_ratio``: collision frequency / nu_E.
    """

    alpha: float
    dim: int
    n: int
    replicas: int
    seed: int
    a2: MeanErr
    a3: MeanErr
    a2_sonine: float
    a2_deviation: float  # (a2 - a2_sonine)
    zeta_bar: MeanErr
    zeta_bar_sonine: float
    zeta_bar_haff: MeanErr
    haff_max_residual: float
    nu_ratio: MeanErr
    g1: MeanErr
    g3: MeanErr
    transient: float
    t_max: float
    temperature_decrease: float  # T_end / T_0
    collisions: int
    wall_s: float
    complete: bool
    parameters: dict
    version: str = __version__

    def table(self) -> str:
        lines = [f"DSMC homogeneous cooling: alpha={self.alpha:g} d={self.dim} N={self.n} x {self.replicas}"]
        lines.append(f"  a2        {self.a2:.5f}   first Sonine {self.a2_sonine:.5f}  (diff {self.a2_deviation:+.5f})")
        lines.append(f"  a3        {self.a3:.5f}")
        lines.append(f"  zeta_bar  {self.zeta_bar:.5f}   Sonine {self.zeta_bar_sonine:.5f}   Haff fit {self.zeta_bar_haff:.5f}")
        lines.append(f"  Haff residual max |T/T_fit - 1| = {self.haff_max_residual:.2e}; T_end/T_0 = {self.temperature_decrease:.3e}")
        lines.append(f"  nu/nu_E   {self.nu_ratio:.5f}   (1 - a2/16 = {1 - self.a2.mean / 16:.5f})")
        lines.append(f"  {self.collisions:.3e} collisions in {self.wall_s:.1f} s")
        return "\n".join(lines)


def cooling(alpha, dim=2, n=None, replicas=None, seed=0, dtau=None, t_max=None, transient=None, n_blocks=None,
            temperature=1.0, density=1.0, sigma=1.0, mass=1.0, theory=None, **run_kw) -> CoolingResult:
    """Homogeneous cooling state of inelastic hard disks/spheres (Delta = 0): Haff's law and a2 against
    the value of ``theory`` at Delta* = 0 (default first Sonine: the van Noije-Ernst value).  ``t_max``, ``transient`` in mean free times at the current temperature
    (defaults config.DSMC_HCS_MFT, config.DSMC_HCS_TRANSIENT)."""
    alpha = check_alpha(alpha)
    if alpha == 1.0:
        raise ValueError("alpha = 1 does not cool (use dsmc.steady with delta = 0 for the elastic gas)")
    dim = check_dim(dim)
    replicas = config.DSMC_REPLICAS if replicas is None else replicas
    n_blocks = check_int(config.DSMC_BLOCKS if n_blocks is None else n_blocks, "n_blocks", 2)
    t_max = check_positive(config.DSMC_HCS_MFT if t_max is None else t_max, "t_max")
    transient = float(config.DSMC_HCS_TRANSIENT if transient is None else transient)
    if not 0 <= transient < t_max:
        raise ValueError(f"transient must lie in [0, t_max = {t_max:g}), got {transient:g}")
    traj = simulate(alpha, 0.0, dim, n, replicas, seed, temperature, "maxwell", dtau, t_max, density, sigma, mass,
                    kind="dsmc.cooling", desc=f"dsmc cooling alpha={alpha:g}", **run_kw)
    p = traj.parameters
    k0 = int(np.searchsorted(traj.s, transient))
    if traj.steps - k0 < 2 * n_blocks:
        raise ValueError("t_max - transient too short for the error analysis")
    a2 = _block_stats(traj.a2[:, k0:], n_blocks)
    a3 = _block_stats(traj.a3[:, k0:], n_blocks)
    zeta = _block_stats(traj.zeta_bar_collisions()[:, k0:], n_blocks)
    nu = _block_stats(traj.collision_frequency_ratio()[:, k0:], n_blocks)
    g = traj.g_moment_ratios()
    g1 = _block_stats(g[0][:, k0:], n_blocks)
    g3 = _block_stats(g[2][:, k0:], n_blocks)
    # Haff: T^(-1/2) = T_k0^(-1/2) + (zeta_bar n sigma^(d-1) (2/m)^(1/2) / 2) (t - t_k0)
    unit = p["density"] * p["sigma"] ** (dim - 1) * math.sqrt(2.0 / p["mass"])
    slopes, resid = [], 0.0
    for r in range(traj.t.shape[0]):
        t = traj.t[r, k0:]
        y = traj.temperature[r, k0:] ** -0.5
        c = np.polyfit(t, y, 1, w=1.0 / y)  # relative residuals
        slopes.append(2.0 * c[0] / unit)
        resid = max(resid, float(np.max(np.abs(np.polyval(c, t) ** -2 / traj.temperature[r, k0:] - 1.0))))
    slopes = np.array(slopes)
    haff = MeanErr(float(slopes.mean()), float(slopes.std(ddof=1) / math.sqrt(len(slopes))) if len(slopes) > 1
                   else float("nan"), len(slopes))
    th = resolve_theory(theory)
    hcs = {k: float(v) for k, v in th.quasi_steady_moments(alpha, 0.0, dim).items()}  # exact at Delta* = 0
    a2s = hcs["a2"]
    return CoolingResult(
        alpha=alpha, dim=dim, n=p["n"], replicas=p["replicas"], seed=p["seed"], a2=a2, a3=a3, a2_sonine=a2s,
        a2_deviation=a2.mean - a2s, zeta_bar=zeta, zeta_bar_sonine=float(th.zeta0_bar(alpha, 0.0, hcs, dim)),
        zeta_bar_haff=haff, haff_max_residual=resid, nu_ratio=nu, g1=g1, g3=g3, transient=transient, t_max=t_max,
        temperature_decrease=float(np.mean(traj.temperature[:, -1] / traj.temperature[:, 0])),
        collisions=traj.collisions, wall_s=traj.wall_s, complete=traj.complete, parameters=p,
    )
