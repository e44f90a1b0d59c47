"""Measurement runs of the event-driven MD: the homogeneous steady state and the shear viscosity from the
transverse current, with checkpoints and bit-identical resumption.

A run is a sequence of *steps* of equal duration dt: the first ``n_equil`` equilibrate, the rest sample.
Time is measured in expected collision times tau_c = 1/nu_E(T0) (Enskog collision frequency at the
starting temperature T0, which is the dilute theory's T_st for the Delta-model), so that the same
arguments describe equivalent runs at any density.  After every ``checkpoint_every`` steps the whole engine
state and every sample so far are saved (:mod:`deltagas.checkpoint`); ``resume=True`` continues from the
file, and because the engine state is restored bit for bit and the step grid is the same, the result is
bit-identical to that of an uninterrupted run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import config
from .._results import ResultMixin
from .._validation import check_alpha, check_delta, check_dim, check_positive
from .._version import __version__
from ..particles import observers as _observers
from ..runner import run
from ..stats import MeanErr, block_average
from . import observables as obs
from .engine import EventDrivenMD
from .initial import _check_n, _check_phi, random_configuration


#: random pairs per sample behind the mean relative speed G (its statistical error is negligible)
_PAIRS_PER_SAMPLE = 20000


# ------------------------------------------------------------------------------------ set-up
def _state_point(alpha, delta, dim, mass, theory=None):
    """(Delta, T0, theory dict): Delta defaults to the value whose steady temperature in ``theory`` (default:
    the dilute first Sonine) is 1."""
    from ..theory import resolve_theory

    th = resolve_theory(theory)
    if alpha == 1.0:
        if delta not in (None, 0.0):
            raise ValueError("delta must be 0 for alpha = 1: elastic collisions with Delta > 0 heat the gas without "
                             "bound (no steady state)")
        return 0.0, 1.0, {"delta_star": 0.0, "T": 1.0, "a2": 0.0, "eta": 1.0, "theory": th.describe()}
    if delta is not None and delta == 0.0:
        raise ValueError("delta must be > 0 for alpha < 1: with Delta = 0 the gas cools forever (homogeneous "
                         "cooling state, no steady state)")
    st = th.steady_state(alpha, dim)
    if delta is None:
        delta = st.delta_star * math.sqrt(2.0 / mass)  # T_st = 1
    t0 = st.temperature(delta, mass)
    return float(delta), float(t0), {"delta_star": st.delta_star, "T": t0, "a2": st.a2, "eta": st.eta,
                                     "theory": th.describe()}


def _collision_time(phi, dim, t0, mass, sigma):
    from .initial import particle_volume

    n = phi / particle_volume(dim, sigma)
    return 1.0 / float(obs.chi_eos(phi, dim) * obs.boltzmann_collision_frequency(n, t0, mass, sigma, dim))


def _check_state(alpha, phi, n, dim, mass, sigma, delta):
    """The checked state parameters of a run (ValueError naming a bad one); ``delta`` may be None."""
    return (check_alpha(alpha), _check_phi(phi), _check_n(n), check_dim(dim), check_positive(mass, "mass"),
            check_positive(sigma, "sigma"), None if delta is None else check_delta(delta))


def _check_modes(dim, modes):
    """Distinct positive mode numbers m (k = 2 pi m / L) as a tuple; ValueError naming ``modes``."""
    modes = tuple(int(m) for m in modes)
    obs.transverse_modes(dim, modes)
    if len(set(modes)) != len(modes):
        raise ValueError(f"modes must be distinct, got {modes}")
    return modes


def enskog_mean_free_path(density, sigma, dim, chi) -> float:
    """Enskog mean free path <v> / nu_E = 2^(1/2) Gamma((d+1)/2) / (2 pi^((d-1)/2) n sigma^(d-1) chi), the
    length unit of k l in the viscosity runs (``chi``: contact value of the pair correlation)."""
    return (math.sqrt(2) * math.gamma((dim + 1) / 2)
            / (2 * math.pi ** ((dim - 1) / 2) * density * sigma ** (dim - 1) * chi))


class _Runner:
    """The MD measurement as a stepper of :func:`deltagas.runner.run`: a chunk is one step of duration dt
    (equilibration, then sampling); the snapshot is the engine state and every sample so far."""

    kind = "md.run"

    def __init__(self, engine, dt, n_equil, n_samples, params, checkpoint, checkpoint_every, progress, desc):
        self.engine = engine
        self.dt = dt
        self.n_equil = n_equil
        self.n_samples = n_samples
        self.total = n_equil + n_samples
        self.parameters = self.params = params
        self.checkpoint = checkpoint
        self.checkpoint_every = checkpoint_every
        self.progress = progress
        self.desc = desc
        self.position = 0
        self.wall = 0.0
        self.events0 = engine.n_events
        self.coll0 = engine.n_collisions
        self.observers = []  # deltagas.particles.observers: they see the engine after every step
        self._begun = False

    # subclasses: start_sampling(), sample(k), arrays() -> dict (the sample arrays, written row by row, and
    # copies of anything changed in place), load_arrays(dict)
    def done(self):
        return self.position >= self.total

    def advance_chunk(self):
        k = self.position
        if not self._begun:  # the first step of this call: observers learn where the run starts
            self._begun = True
            for ob in self.observers:
                ob.begin(self.engine, k)
        if k == self.n_equil:
            self.start_sampling()
        self.before_step(k)
        self.engine.run(self.dt)
        if k >= self.n_equil:
            self.sample(k - self.n_equil)
        self.position += 1
        for ob in self.observers:
            ob.observe(self.engine, self.position, k >= self.n_equil)

    def snapshot(self):
        st = {f"engine_{k}": v for k, v in self.engine.state().items()}  # copies
        st.update(self.arrays())
        st.update(_observers.checkpoint_arrays(self.observers))
        st.update(step=np.int64(self.position), events0=np.int64(self.events0), coll0=np.int64(self.coll0))
        return lambda: st

    def restore(self, state):
        eng = {k[len("engine_"):]: v for k, v in state.items() if k.startswith("engine_")}
        self.engine = EventDrivenMD.from_state(eng)
        self.load_arrays({k: v for k, v in state.items() if not k.startswith("engine_")})
        _observers.restore(self.observers, state)
        self.position = int(state["step"])
        self.events0 = int(state["events0"])
        self.coll0 = int(state["coll0"])

    def loop(self, stop_after=None, resume=False):
        """Run to the end (or ``stop_after`` steps of this call, without a final checkpoint: tests); True if
        complete."""
        status = run(self, checkpoint=self.checkpoint, resume=resume, every_chunks=self.checkpoint_every,
                     kill_after=stop_after, progress=self.progress, desc=self.desc)
        self.wall = status.wall_s
        return status.complete

    def before_step(self, k):
        pass


# ------------------------------------------------------------------------------------ steady state
@dataclass
class MDSteadyResult(ResultMixin):
    """Homogeneous (steady or equilibrium) state measured by event-driven MD.

    Each measured quantity is a :class:`deltagas.stats.MeanErr` (block average over ``blocks`` blocks of
    the samples).  ``T`` is the granular temperature, ``delta_star`` = Delta (m / 2T)^(1/2), ``a2`` the
    fourth cumulant, ``g_ratio`` the mean relative speed of pairs over its Maxwellian value (G),
    ``pressure`` the virial pressure, ``Z`` = P / (n T), ``collision_frequency`` the collisions per particle
    and unit time, ``chi`` the pair correlation at contact from the collision frequency (nu / nu_B with the
    measured G) and ``chi_virial`` from the pressure (Enskog form with the Delta term and the measured G).
    ``theory`` holds the dilute first-Sonine steady state of the seed (``delta_star``, ``T``, ``a2``, ``eta``)
    and the equation-of-state references (``chi_eos``, ``Z_eos`` elastic; ``Z_enskog`` with the Delta term).
    """

    alpha: float
    delta: float
    dim: int
    n: int
    phi: float
    seed: int
    T: MeanErr
    delta_star: MeanErr
    a2: MeanErr
    g_ratio: MeanErr
    pressure: MeanErr
    Z: MeanErr
    chi: MeanErr
    chi_virial: MeanErr
    collision_frequency: MeanErr
    energy_per_collision: MeanErr
    theory: dict
    diffusion: dict | None
    samples: int
    blocks: int
    sample_time: float
    equilibration_time: float
    collisions: int
    events: int
    wall_s: float
    events_per_s: float
    version: str = __version__
    _series: dict = field(default_factory=dict, repr=False)

    _table_keys = ("alpha", "delta", "dim", "n", "phi", "T", "delta_star", "a2", "g_ratio", "pressure", "Z", "chi",
                   "chi_virial", "collision_frequency", "samples", "collisions", "wall_s", "events_per_s")

    def series(self) -> dict:
        """Time series of the samples: ``t``, ``T``, ``a2``, ``nu``, ``P``."""
        return self._series

    def table(self) -> str:
        lines = []
        for k in self._table_keys:
            v = getattr(self, k)
            if isinstance(v, MeanErr):
                s = f"{v.mean: .8g}  +- {v.err:.2g}"
            elif isinstance(v, float):
                s = f"{v: .6g}"
            else:
                s = f" {v}"
            lines.append(f"{k:<20} {s}")
        th = self.theory
        lines.append("theory (dilute first Sonine): " + ", ".join(f"{k}={v:.6g}" for k, v in th.items()
                                                                 if isinstance(v, float)))
        if self.diffusion:
            lines.append("self-diffusion: " + ", ".join(f"{k}={v:.6g}" for k, v in self.diffusion.items()
                                                        if isinstance(v, float)))
        return "\n".join(lines)


class _SteadyRunner(_Runner):
    kind = "md.steady"

    def __init__(self, *a, blocks, msd_lag, **kw):
        super().__init__(*a, **kw)
        n = self.n_samples
        self.blocks = blocks
        self.rec = {k: np.zeros(n) for k in ("t", "T", "a2", "G", "ncoll", "virial", "dE")}
        self.T_prev = np.zeros(1)
        self.msd_lag = msd_lag
        self.msd = (obs.MeanSquareDisplacement(msd_lag, max(1, msd_lag // 8), self.engine.n, self.engine.dim)
                    if msd_lag else None)

    def start_sampling(self):
        self.T_prev[0] = self.engine.temperature()

    def before_step(self, k):
        e = self.engine
        self._c0 = e.n_collisions
        self._w0 = float(np.trace(e.virial()))
        self._e0 = e.energy_change
        if k == self.n_equil and self.msd is not None:
            self.msd.add(e.unwrapped_positions())

    def sample(self, s):
        e = self.engine
        r = self.rec
        r["t"][s] = e.time
        r["T"][s] = e.temperature()
        v = e.velocities
        r["a2"][s] = obs.a2(v)
        r["G"][s] = obs.relative_speed_ratio(v, _PAIRS_PER_SAMPLE, np.random.default_rng((self.params["seed"], 7, s)))
        r["ncoll"][s] = e.n_collisions - self._c0
        r["virial"][s] = float(np.trace(e.virial())) - self._w0
        r["dE"][s] = e.energy_change - self._e0
        if self.msd is not None:
            self.msd.add(e.unwrapped_positions())

    def arrays(self):
        d = {f"rec_{k}": v for k, v in self.rec.items()}
        d["T_prev"] = self.T_prev.copy()
        if self.msd is not None:
            d.update({k: np.array(v) for k, v in self.msd.state().items()})  # changed in place: copies
        return d

    def load_arrays(self, d):
        for k in self.rec:
            self.rec[k] = np.array(d[f"rec_{k}"])
        self.T_prev = np.array(d["T_prev"])
        if self.msd is not None:
            self.msd = obs.MeanSquareDisplacement(self.msd_lag, max(1, self.msd_lag // 8), state=d)


def run_steady(alpha, phi, n, dim=2, delta=None, *, seed=0, mass=1.0, sigma=1.0, equilibration=None,
               samples=None, sample_every=None, blocks=None, msd=False, progress=False, checkpoint=None,
               checkpoint_every=None, resume=False, configuration=None, theory=None, observers=(),
               _stop_after=None) -> MDSteadyResult | None:
    """Measure the homogeneous state of the Delta-model (steady for alpha < 1, Delta > 0; equilibrium for
    alpha = 1, Delta = 0) by event-driven MD.

    Parameters
    ----------
    alpha, delta : float
        Restitution coefficient and the model's speed Delta.  ``delta=None`` picks the Delta whose dilute
        steady temperature is T = 1 (for alpha < 1; 0 for alpha = 1).  Delta* does not depend on Delta (the
        dynamics at fixed alpha is invariant under scaling velocities and Delta together).
    phi, n, dim : packing fraction, number of particles, dimension.
    seed : int
        Key of the initial configuration (lattice vacancies, velocities).
    equilibration, samples, sample_every, blocks
        Equilibration in collision times tau_c, number of samples, collision times between samples, blocks
        of the error analysis (defaults ``config.MD_EQUIL_COLLISIONS``, ``MD_SAMPLES``,
        ``MD_SAMPLE_COLLISIONS``, ``MD_BLOCKS``).
    msd : bool
        Also measure the mean-square displacement (lags up to 1/4 of the samples) and D.
    checkpoint : path, optional
        Checkpoint file, written every ``checkpoint_every`` steps (default: every ~5 % of the run).
    resume : bool
        Continue from ``checkpoint`` (which must exist and match every parameter).
    configuration : Configuration, optional
        Starting configuration (else :func:`deltagas.md.initial.random_configuration` at T0).
    theory : Theory or str, optional
        The theory the result is compared with and whose steady temperature fixes the default Delta
        (default: the dilute first Sonine).
    observers : sequence of :class:`deltagas.particles.Observer`
        They see the engine after every step (trajectory, structure, velocity distribution) and keep their
        state in the checkpoint; they do not change the run.
    """
    alpha, phi, n, dim, mass, sigma, delta = _check_state(alpha, phi, n, dim, mass, sigma, delta)
    delta, t0, theory = _state_point(alpha, delta, dim, mass, theory)
    equilibration = float(config.MD_EQUIL_COLLISIONS if equilibration is None else equilibration)
    samples = int(config.MD_SAMPLES if samples is None else samples)
    sample_every = float(config.MD_SAMPLE_COLLISIONS if sample_every is None else sample_every)
    blocks = int(config.MD_BLOCKS if blocks is None else blocks)
    check_positive(sample_every, "sample_every")
    if equilibration < 0:
        raise ValueError(f"equilibration must be >= 0, got {equilibration:g}")
    if samples < 2 * blocks or blocks < 2:
        raise ValueError(f"samples must be >= 2 blocks and blocks >= 2, got samples={samples}, blocks={blocks}")
    tau = _collision_time(phi, dim, t0, mass, sigma)
    dt = sample_every * tau
    n_equil = int(math.ceil(equilibration / sample_every))
    params = {"alpha": alpha, "delta": delta, "phi": phi, "n": n, "dim": dim, "seed": int(seed), "mass": mass,
              "sigma": sigma, "equilibration": equilibration, "samples": samples, "sample_every": sample_every,
              "blocks": blocks, "msd": bool(msd), "configuration": configuration is not None}
    every = int(checkpoint_every or max(1, (n_equil + samples) // 20))
    msd_lag = max(1, samples // 4) if msd else 0
    eng = _start_engine(resume, checkpoint, configuration, n, phi, dim, t0, sigma, mass, seed, alpha, delta)
    runner = _SteadyRunner(eng, dt, n_equil, samples, params, checkpoint,
                           every, progress, f"md steady alpha={alpha:g} phi={phi:g}", blocks=blocks, msd_lag=msd_lag)
    if not _drive(runner, resume, _stop_after, observers, tau):
        return None
    return _steady_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, theory, tau, dt, n_equil)


def _drive(runner, resume, stop_after, observers=(), tau=None):
    """Attach the ``observers`` (see :mod:`deltagas.particles.observers`), resume the runner from its
    checkpoint if asked, and run it; False if it stopped early."""
    runner.observers = _observers.attach(observers, runner, tau)
    return runner.loop(stop_after, resume)


def _start_engine(resume, checkpoint, configuration, n, phi, dim, t0, sigma, mass, seed, alpha, delta):
    """The engine a run starts from: a placeholder when it resumes from ``checkpoint`` (replaced by
    :meth:`_Runner.resume`), else a new one from ``configuration`` or a random configuration at T0."""
    if resume:
        if checkpoint is None:
            raise ValueError("resume needs a checkpoint path")
        return _placeholder_engine(n, dim, phi, sigma)
    conf = configuration or random_configuration(n, phi, dim, t0, sigma, mass, seed)
    if conf.n != n or conf.dim != dim:
        raise ValueError(f"configuration has n={conf.n}, dim={conf.dim}; the run asks n={n}, dim={dim}")
    return EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta)


def _placeholder_engine(n, dim, phi, sigma):
    """A minimal engine object standing in until :meth:`_Runner.restore` replaces it."""

    class _P:
        pass

    p = _P()
    p.n, p.dim, p.n_events, p.n_collisions = n, dim, 0, 0
    return p


def _steady_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, theory, tau, dt, n_equil):
    e = runner.engine
    r = runner.rec
    blocks = runner.blocks
    dens = n / e.volume
    T_end = r["T"]
    T_start = np.concatenate([runner.T_prev, T_end[:-1]])
    T_mid = 0.5 * (T_start + T_end)  # trapezoidal time average of T over each sampling interval
    nu = 2.0 * r["ncoll"] / (n * dt)
    P = dens * T_mid + r["virial"] / (dim * e.volume * dt)  # the collision virial
    Z = P / (dens * T_mid)
    dstar = delta * np.sqrt(mass / (2.0 * T_mid))
    chi_nu = obs.chi_from_collision_frequency(nu, dens, T_mid, mass, sigma, dim, g_ratio=r["G"])
    chi_p = obs.chi_from_pressure(Z, phi, dim, alpha, dstar, g_ratio=r["G"])
    Tm = block_average(T_end, blocks)
    ds = delta * math.sqrt(mass / (2.0 * Tm.mean))
    ncoll = np.maximum(r["ncoll"], 1)
    th = dict(theory)
    th.update({"chi_eos": float(obs.chi_eos(phi, dim)), "Z_eos": float(obs.z_eos(phi, dim)),
               "Z_enskog": float(obs.enskog_z(phi, dim, None, alpha, theory["delta_star"], theory["a2"])),
               "collision_frequency_enskog": float(obs.chi_eos(phi, dim) * obs.boltzmann_collision_frequency(
                   dens, Tm.mean, mass, sigma, dim, theory["a2"]))})
    diff = None
    if runner.msd is not None:
        D = runner.msd.diffusion(dt, dim)
        DE = obs.enskog_self_diffusion(dens, Tm.mean, mass, sigma, dim, float(obs.chi_eos(phi, dim)))
        lags, m = runner.msd.msd()
        diff = {"D": D, "D_enskog": DE, "ratio": D / DE, "t": (lags * dt).tolist(), "msd": m.tolist()}
    ev = e.n_events - runner.events0
    return MDSteadyResult(
        alpha=alpha, delta=delta, dim=dim, n=n, phi=phi, seed=int(seed),
        T=Tm, delta_star=MeanErr(ds, ds * Tm.err / (2 * Tm.mean), Tm.n), a2=block_average(r["a2"], blocks),
        g_ratio=block_average(r["G"], blocks),
        pressure=block_average(P, blocks), Z=block_average(Z, blocks), chi=block_average(chi_nu, blocks),
        chi_virial=block_average(chi_p, blocks), collision_frequency=block_average(nu, blocks),
        energy_per_collision=block_average(r["dE"] / ncoll / T_mid, blocks), theory=th, diffusion=diff,
        samples=runner.n_samples, blocks=blocks, sample_time=dt, equilibration_time=n_equil * dt,
        collisions=int(e.n_collisions - runner.coll0), events=int(ev), wall_s=runner.wall,
        events_per_s=ev / runner.wall if runner.wall > 0 else float("nan"),
        _series={"t": r["t"], "T": T_end, "a2": r["a2"], "nu": nu, "P": P})


# ------------------------------------------------------------------------------------ viscosity
@dataclass
class MDViscosityResult(ResultMixin):
    """Shear viscosity from the decay of the transverse current (Soto, Risso & Brito).

    ``k`` are the wave numbers 2 pi m / L, ``rate`` the fitted decay rates Gamma(k) of C(k, t), ``eta_k`` =
    rho Gamma / k^2 with their error bars (blocks), ``eta`` the k -> 0 extrapolation (linear in k^2;
    with one mode, eta(k_1)), ``eta_bar`` = eta / eta_0(T) (2.32) beside ``theory['eta']`` = eta_bar_st
    (4.2) of the dilute theory and ``theory['eta_enskog']`` = eta_bar_st times the elastic Enskog factor.
    """

    alpha: float
    delta: float
    dim: int
    n: int
    phi: float
    seed: int
    T: MeanErr
    delta_star: MeanErr
    k: list
    rate: list
    rate_err: list
    eta_k: list
    eta_k_err: list
    eta: MeanErr
    eta_bar: MeanErr
    eta_bar_k: list
    theory: dict
    mean_free_path: float
    samples: int
    blocks: int
    sample_time: float
    fit_window: list
    collisions: int
    wall_s: float
    version: str = __version__
    _correlation: dict = field(default_factory=dict, repr=False)

    _table_keys = ("alpha", "delta", "dim", "n", "phi", "T", "delta_star", "eta", "eta_bar", "samples",
                   "collisions", "wall_s")

    def correlation(self) -> dict:
        """``t`` and the normalised C(k, t)/C(k, 0) per wave number (rows)."""
        return self._correlation

    def table(self) -> str:
        lines = []
        for k in self._table_keys:
            v = getattr(self, k)
            s = f"{v.mean: .8g}  +- {v.err:.2g}" if isinstance(v, MeanErr) else (f"{v: .6g}" if isinstance(v, float)
                                                                                  else f" {v}")
            lines.append(f"{k:<14} {s}")
        for kk, e, de, eb in zip(self.k, self.eta_k, self.eta_k_err, self.eta_bar_k):
            lines.append(f"  k = {kk:.5g} (k lambda = {kk * self.mean_free_path:.3g}): eta(k) = {e:.6g} +- {de:.2g}"
                         f"  eta_bar(k) = {eb:.5g}")
        lines.append(f"theory: eta_bar_st (dilute) = {self.theory['eta']:.6g}, with the elastic Enskog factor "
                     f"{self.theory['eta_enskog']:.6g}")
        return "\n".join(lines)


class _ViscosityRunner(_Runner):
    kind = "md.viscosity"

    def __init__(self, *a, modes, **kw):
        super().__init__(*a, **kw)
        self.modes = tuple(modes)
        self.nq = len(obs.transverse_modes(self.engine.dim, self.modes))
        self.J = np.zeros((self.n_samples, self.nq), dtype=complex)
        self.T = np.zeros(self.n_samples)
        self.ncoll = np.zeros(self.n_samples)

    def start_sampling(self):
        pass

    def before_step(self, k):
        self._c0 = self.engine.n_collisions

    def sample(self, s):
        e = self.engine
        self.J[s] = obs.transverse_currents(e.positions, e.velocities, e.box, self.modes)
        self.T[s] = e.temperature()
        self.ncoll[s] = e.n_collisions - self._c0

    def arrays(self):
        return {"J": self.J, "T": self.T, "ncoll": self.ncoll}

    def load_arrays(self, d):
        self.J = np.array(d["J"])
        self.T = np.array(d["T"])
        self.ncoll = np.array(d["ncoll"])


def run_viscosity(alpha, phi, n, dim=2, delta=None, *, modes=None, seed=0, mass=1.0, sigma=1.0,
                  equilibration=None, decays=None, samples_per_decay=None, blocks=None, progress=False,
                  checkpoint=None, checkpoint_every=None, resume=False, configuration=None, theory=None,
                  observers=(), _stop_after=None) -> MDViscosityResult | None:
    """Shear viscosity of the homogeneous state from the transverse current autocorrelation.

    The run lasts ``decays`` decay times 1/Gamma(k_1) of the slowest mode (estimated from the dilute theory
    and the Enskog factor), sampled ``samples_per_decay`` times per decay time; C(k, t) is averaged over
    time origins, axes and transverse components, fitted to A exp(-Gamma t) between two collision times
    and the time where the whole-run C/C(0) falls to ``config.MD_VISC_FIT_LEVEL``; the error bars are the
    scatter of the same fit over ``blocks`` blocks of the run.  ``observers``: as in :func:`run_steady`.
    """
    alpha, phi, n, dim, mass, sigma, delta = _check_state(alpha, phi, n, dim, mass, sigma, delta)
    modes = _check_modes(dim, config.MD_VISC_MODES if modes is None else modes)
    delta, t0, theory = _state_point(alpha, delta, dim, mass, theory)
    equilibration = float(config.MD_EQUIL_COLLISIONS if equilibration is None else equilibration)
    decays = float(config.MD_VISC_DECAYS if decays is None else decays)
    spd = int(config.MD_VISC_SAMPLES_PER_DECAY if samples_per_decay is None else samples_per_decay)
    blocks = int(config.MD_VISC_BLOCKS if blocks is None else blocks)
    check_positive(decays, "decays")
    if spd < 4:
        raise ValueError(f"samples_per_decay must be >= 4, got {spd}")
    from ..theory import eta0
    from .initial import box_side, particle_volume

    L = box_side(n, phi, dim, sigma)
    dens = phi / particle_volume(dim, sigma)
    tau = _collision_time(phi, dim, t0, mass, sigma)
    eta_guess = float(eta0(t0, mass, sigma, dim)) * theory["eta"] * float(obs.enskog_viscosity_ratio(phi, dim))
    # sampling resolves the fastest mode, the run length counts decay times of the slowest
    kmin, kmax = (2 * math.pi * m / L for m in (min(modes), max(modes)))
    t_decay = mass * dens / (eta_guess * kmin**2)
    dt = mass * dens / (eta_guess * kmax**2) / spd
    samples = int(math.ceil(decays * t_decay / dt))
    if samples < 2 * blocks or blocks < 2:
        raise ValueError(f"the run has {samples} samples: too few for {blocks} blocks; raise decays")
    if decays / blocks < 8:
        raise ValueError(f"decays={decays:g} over blocks={blocks}: each block must span >= 8 decay times")
    n_equil = int(math.ceil(equilibration * tau / dt))
    params = {"alpha": alpha, "delta": delta, "phi": phi, "n": n, "dim": dim, "seed": int(seed), "mass": mass,
              "sigma": sigma, "equilibration": equilibration, "decays": decays, "samples_per_decay": spd,
              "blocks": blocks, "modes": list(modes), "configuration": configuration is not None}
    every = int(checkpoint_every or max(1, (n_equil + samples) // 20))
    eng = _start_engine(resume, checkpoint, configuration, n, phi, dim, t0, sigma, mass, seed, alpha, delta)
    runner = _ViscosityRunner(eng, dt, n_equil, samples, params, checkpoint, every, progress,
                              f"md viscosity alpha={alpha:g} phi={phi:g}", modes=modes)
    if not _drive(runner, resume, _stop_after, observers, tau):
        return None
    return _viscosity_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, theory, tau, dt, blocks, L, dens)


def _corr_by_mode(J, triples, modes, n, max_lag):
    """C_m(tau) averaged over the (axis, component) pairs of each mode m (rows follow ``modes``)."""
    C = obs.time_correlation(J, max_lag) / n
    return np.array([C[:, [q for q, (_, _, mm) in enumerate(triples) if mm == m]].mean(axis=1) for m in modes])


def _viscosity_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, theory, tau, dt, blocks, L, dens):
    from ..theory import eta0

    modes = runner.modes
    k = np.array([2 * math.pi * m / L for m in modes])
    Tm = block_average(runner.T, blocks)
    rho = mass * dens
    eta_guess = float(eta0(theory["T"], mass, sigma, dim)) * theory["eta"] * float(obs.enskog_viscosity_ratio(phi, dim))
    t, Cw, windows, rate_whole, rates, eta_k, eta_k_err, eta = transverse_fit(
        runner.J, dim, modes, k, n, rho, dt, tau, blocks, eta_guess)
    e0 = float(eta0(Tm.mean, mass, sigma, dim))
    ds = delta * math.sqrt(mass / (2 * Tm.mean))
    lam = enskog_mean_free_path(dens, sigma, dim, float(obs.chi_eos(phi, dim)))
    th = dict(theory)
    th["enskog_factor"] = float(obs.enskog_viscosity_ratio(phi, dim))
    th["eta_enskog"] = theory["eta"] * th["enskog_factor"]
    return MDViscosityResult(
        alpha=alpha, delta=delta, dim=dim, n=n, phi=phi, seed=int(seed), T=Tm,
        delta_star=MeanErr(ds, ds * Tm.err / (2 * Tm.mean), Tm.n), k=k.tolist(), rate=rate_whole.tolist(),
        rate_err=(rates.std(axis=0, ddof=1) / math.sqrt(blocks)).tolist(), eta_k=eta_k.tolist(),
        eta_k_err=eta_k_err.tolist(), eta=eta, eta_bar=MeanErr(eta.mean / e0, eta.err / e0, eta.n),
        eta_bar_k=(eta_k / e0).tolist(), theory=th, mean_free_path=lam, samples=runner.n_samples, blocks=blocks,
        sample_time=dt, fit_window=[list(w) for w in windows],
        collisions=int(runner.engine.n_collisions - runner.coll0), wall_s=runner.wall,
        _correlation={"t": t, "C": Cw / Cw[:, :1]})


def transverse_fit(J, dim, modes, k, n, rho, dt, tau, blocks, eta_guess):
    """The transverse-current analysis of a series J (samples x the triples of
    :func:`observables.transverse_modes`) sampled every ``dt``: C(k, t) per mode of the whole run and of
    ``blocks`` blocks, fitted by :func:`decay_fit`.  ``eta_guess`` sets the longest lag.  Returns (t, C,
    windows, rates of the whole run, rates per block, eta_k, eta_k_err, eta)."""
    triples = obs.transverse_modes(dim, modes)
    S = J.shape[0]
    max_lag = min(S // blocks - 1, int(math.ceil(4.0 * rho / (eta_guess * k.min() ** 2) / dt)))
    Cw = _corr_by_mode(J, triples, modes, n, max_lag)
    t = np.arange(max_lag + 1) * dt
    m_blk = S // blocks
    Cb = np.array([_corr_by_mode(J[b * m_blk:(b + 1) * m_blk], triples, modes, n, max_lag) for b in range(blocks)])
    windows, rate_whole, rates, eta_k, eta_k_err, eta = decay_fit(t, Cw, Cb, k, rho, tau)
    return t, Cw, windows, rate_whole, rates, eta_k, eta_k_err, eta


def decay_fit(t, Cw, Cb, k, rho, tau):
    """Shear-mode decay rates and the viscosity from decaying curves, one per wave number.

    ``Cw`` (modes x lags): the curve of the whole data set, ``Cb`` (blocks x modes x lags): the same from
    independent blocks (of a run, or groups of replicas), on the lags ``t``.  Each curve, normalised by its
    value at t = 0, is fitted to A exp(-Gamma t) between min(2 ``tau``, t_max/4) and the time t_max where the
    whole-set curve first drops below ``config.MD_VISC_FIT_LEVEL`` (the windows come from the whole set and
    are used for every block).  Then eta(k) = rho Gamma / k^2 (the transverse mode of Navier-Stokes,
    d u_y/dt = (eta/rho) d^2 u_y/dx^2), errors from the block scatter, and its k -> 0 extrapolation
    (weighted linear fit in k^2; with one k, eta(k_1)).  Returns (windows, rates of the whole set, rates per
    block, eta_k, eta_k_err, eta as MeanErr)."""
    Cw = np.asarray(Cw, dtype=float)
    Cb = np.asarray(Cb, dtype=float)
    k = np.asarray(k, dtype=float)
    blocks = Cb.shape[0]
    level = config.MD_VISC_FIT_LEVEL
    windows = []
    for row in Cw:
        r = row / row[0]
        below = np.nonzero(r < level)[0]
        t_max = t[below[0]] if below.size else t[-1]
        windows.append((min(2.0 * tau, 0.25 * t_max), t_max))
    rates = np.zeros((blocks, len(k)))
    for b in range(blocks):
        for q, row in enumerate(Cb[b]):
            rates[b, q] = obs.fit_decay(t, row / row[0], *windows[q])[0]
    rate_whole = np.array([obs.fit_decay(t, row / row[0], *windows[q])[0] for q, row in enumerate(Cw)])
    eta_blk = rho * rates / k**2
    eta_k = rho * rate_whole / k**2
    eta_k_err = eta_blk.std(axis=0, ddof=1) / math.sqrt(blocks)
    if len(k) >= 2:
        A = np.vstack([np.ones_like(k), k**2]).T
        w = 1.0 / np.maximum(eta_k_err, 1e-300)
        coef = np.linalg.lstsq(A * w[:, None], eta_k * w, rcond=None)[0]
        per_block = np.array([np.linalg.lstsq(A * w[:, None], eb * w, rcond=None)[0][0] for eb in eta_blk])
        eta = MeanErr(float(coef[0]), float(per_block.std(ddof=1) / math.sqrt(blocks)), blocks)
    else:
        eta = MeanErr(float(eta_k[0]), float(eta_k_err[0]), blocks)
    return windows, rate_whole, rates, eta_k, eta_k_err, eta
