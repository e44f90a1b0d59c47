"""The shear viscosity as a response coefficient: decay of an imposed transverse velocity wave in the MD
steady state (the MD analogue of the DSMC shear wave of :func:`deltagas.dsmc.viscosity`).

The Einstein-Helfand (Green-Kubo) formula eta = (1/(V T)) int <P_xy(t) P_xy(0)> dt rests on the equilibrium
fluctuation-dissipation theorem; the transverse-current method measures the decay of the *fluctuation*
<j(k, t) j(k, 0)*>, which equals the decay of an imposed perturbation (Onsager's regression) when the slow
transverse mode is the only one left.  The Chapman-Enskog (and Enskog) eta is neither: it is the coefficient
of the macroscopic response, d u_y/dt = (eta/rho) d^2 u_y/dx^2.  :func:`run_shear_response` measures that
response directly, without any fluctuation-dissipation assumption:

1. one base trajectory is equilibrated into the steady state and advanced by ``spacing`` collision times
   between replica starts;
2. at each start the state is copied twice; to both copies the macroscopic wave
   u_b(x) = A sin(k x_a + theta_w) is added, with the opposite sign in the second copy (an antithetic pair:
   the fluctuation already present, j(k, 0) of the base state, cancels exactly in the difference), for every
   (axis a, component b, m) of :func:`deltagas.md.observables.transverse_modes` at once (k = 2 pi m / L_a,
   random phases theta_w keyed by the seed and the replica; the mean of the added field is removed so
   the total momentum is unchanged);
3. the half difference D_w(t) = [j_w^+(t) - j_w^-(t)] / 2 of the currents j_w = sum_i v_i,b exp(-i k x_i,a)
   is followed for ``decays`` decay times of the slowest mode, and the response of mode m is

       R_m(t) = sum_{replicas, w of m} Re[D_w(t) D_w(0)*] / sum |D_w(0)|^2,     R_m(0) = 1,

   odd in A, so the O(A^2) effects (viscous heating, mode coupling) enter only at O(A^3);
4. R_m(t) is fitted to A_m exp(-Gamma_m t) by :func:`deltagas.md.runs.decay_fit` (the fit of the
   transverse-current method: window from 2 collision times to R = ``config.MD_VISC_FIT_LEVEL``), eta(k) =
   rho Gamma / k^2 and its k -> 0 extrapolation, errors from ``blocks`` groups of replicas.

The temperature that scales eta_bar = eta / eta0(T) (2.32) is the thermal one, T(t) less the kinetic
energy of the imposed waves, averaged over the replicas and the fit window of the slowest mode (at
alpha = 1 the decaying waves heat the gas by at most the energy put in, ``len(waves) m A^2 / 4`` per
particle; at alpha < 1 the steady state takes it away within a few collision times).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import config
from .._results import ResultMixin
from .._validation import check_positive
from .._version import __version__
from ..stats import MeanErr
from . import observables as obs
from .engine import EventDrivenMD
from .initial import box_side, particle_volume
from .runs import (_check_modes, _check_state, _collision_time, _drive, _Runner, _start_engine, _state_point,
                   decay_fit, enskog_mean_free_path)


@dataclass
class MDShearResponseResult(ResultMixin):
    """Shear viscosity from the decay of imposed transverse waves (module docstring).

    ``k`` the wave numbers 2 pi m / L, ``rate`` the fitted decay rates Gamma(k) of R(k, t) (1/time),
    ``eta_k`` = rho Gamma / k^2 with errors (groups of replicas), ``eta`` the k -> 0 extrapolation (linear in
    k^2), ``eta_bar`` = eta / eta0(T) and ``eta_bar_k`` likewise, T the thermal temperature of the fit window;
    ``k_l`` = k times the Enskog mean free path; ``theory``: {"enskog": ..., "dilute": ...} as
    :func:`deltagas.md.dense.theory_values`; ``amplitude`` A in units of (T0/m)^(1/2).
    """

    alpha: float
    delta: float
    dim: int
    n: int
    phi: float
    seed: int
    amplitude: float
    modes: list
    T: MeanErr
    k: list
    k_l: list
    rate: list
    rate_err: list
    eta_k: list
    eta_k_err: list
    eta: MeanErr
    eta_bar: MeanErr
    eta_bar_k: list
    eta_bar_k_err: list
    theory: dict
    mean_free_path: float
    replicas: int
    blocks: int
    sample_time: float
    spacing_time: float
    collision_time: float
    fit_window: list
    heating: float
    collisions: int
    wall_s: float
    version: str = __version__
    _response: dict = field(default_factory=dict, repr=False)

    _table_keys = ("alpha", "dim", "n", "phi", "amplitude", "T", "eta_bar", "replicas", "collisions", "wall_s")

    def response(self) -> dict:
        """``t`` (lags, collision times) and ``R`` (modes x lags): the averaged response R_m(t)."""
        return self._response

    def table(self) -> str:
        e = self.theory["enskog"]["eta"]
        lines = [f"shear response (imposed waves) by event-driven MD: alpha = {self.alpha:g}, phi = {self.phi:g}, "
                 f"d = {self.dim}, N = {self.n}, A = {self.amplitude:g}, {self.replicas} replica pairs, "
                 f"{self.collisions} collisions, {self.wall_s:.0f} s",
                 f"eta_bar (k -> 0) = {self.eta_bar.mean:.5g} +- {self.eta_bar.err:.2g}   Enskog {e:.6g} "
                 f"({100 * (self.eta_bar.mean / e - 1):+.2f} %), dilute {self.theory['dilute']['eta']:.6g}; "
                 f"T = {self.T.mean:.5g}, heating by the waves <= {100 * self.heating:.2g} % of T"]
        for m, kl, eb, de in zip(self.modes, self.k_l, self.eta_bar_k, self.eta_bar_k_err):
            lines.append(f"  m = {m}: k l = {kl:.3f}, eta_bar(k) = {eb:.5g} +- {de:.2g}")
        return "\n".join(lines)


class _ResponseRunner(_Runner):
    """Chunks of the base trajectory of ``spacing`` collision times; after each sampling chunk one antithetic
    replica pair runs from the base state (the base trajectory itself is not changed by it)."""

    kind = "md.shear_response"

    def __init__(self, *a, modes, amplitude, lag_dt, n_lags, seed, **kw):
        super().__init__(*a, **kw)
        e = self.engine
        self.modes = tuple(modes)
        self.waves = obs.transverse_modes(e.dim, self.modes)
        self.amplitude = amplitude
        self.lag_dt = lag_dt
        self.n_lags = n_lags
        self.seed = seed
        nw, r = len(self.waves), self.n_samples
        self.num = np.zeros((r, n_lags + 1, nw))
        self.den = np.zeros((r, nw))
        self.temp = np.zeros((r, n_lags + 1))
        self.rep_coll = np.zeros(r, dtype=np.int64)

    def start_sampling(self):
        pass

    def wave_field(self, positions, box, replica):
        """The added velocity field (n, d): sum over the waves of A sin(k x_a + theta), mean removed; the
        phases are keyed by (seed, replica)."""
        rng = np.random.default_rng((self.seed, 0x5E4, replica))
        theta = rng.uniform(0.0, 2.0 * math.pi, len(self.waves))
        du = np.zeros_like(positions)
        for (a, b, m), th in zip(self.waves, theta):
            du[:, b] += self.amplitude * np.sin(2.0 * math.pi * m * positions[:, a] / box[a] + th)
        return du - du.mean(axis=0)

    def sample(self, s):
        base = self.engine
        state = base.state()
        pos, box = base.positions, np.broadcast_to(base.box, (base.dim,))
        du = self.wave_field(pos, box, s)
        v0 = base.velocities
        n, d, m = base.n, base.dim, base.mass
        J = np.zeros((2, self.n_lags + 1, len(self.waves)), dtype=complex)
        T = np.zeros((2, self.n_lags + 1))
        for i, sign in enumerate((1.0, -1.0)):
            rep = EventDrivenMD.from_state(state)
            rep.set_velocities(v0 + sign * du)
            c0 = rep.n_collisions
            for lag in range(self.n_lags + 1):
                if lag:
                    rep.run(self.lag_dt)
                J[i, lag] = obs.transverse_currents(rep.positions, rep.velocities, rep.box, self.modes)
                # thermal temperature: less the kinetic energy m |j|^2 / N of each wave, per particle and d / 2
                T[i, lag] = rep.temperature() - 2.0 * m * float(np.sum(np.abs(J[i, lag]) ** 2)) / (d * n * n)
            self.rep_coll[s] += rep.n_collisions - c0
        D = 0.5 * (J[0] - J[1])
        self.num[s] = (D * np.conj(D[0])).real
        self.den[s] = np.abs(D[0]) ** 2
        self.temp[s] = T.mean(axis=0)

    def arrays(self):
        return {"num": self.num, "den": self.den, "temp": self.temp, "rep_coll": self.rep_coll}

    def load_arrays(self, d):
        self.num, self.den, self.temp = (np.array(d[k]) for k in ("num", "den", "temp"))
        self.rep_coll = np.array(d["rep_coll"], dtype=np.int64)


def _mode_response(num, den, waves, modes):
    """R_m(t) (modes x lags) from the per-replica sums of ``num`` (replicas x lags x waves) and ``den``."""
    out = []
    for m in modes:
        cols = [i for i, (_, _, mm) in enumerate(waves) if mm == m]
        out.append(num[:, :, cols].sum(axis=(0, 2)) / den[:, cols].sum())
    return np.array(out)


def run_shear_response(alpha, phi, n, dim=2, delta=None, *, seed=0, mass=1.0, sigma=1.0, amplitude=None,
                       modes=None, replicas=None, decays=None, samples_per_decay=None, spacing=None,
                       equilibration=None, blocks=None, chi=None, progress=False, checkpoint=None,
                       checkpoint_every=None, resume=False, configuration=None,
                       _stop_after=None) -> MDShearResponseResult | None:
    """Shear viscosity of a (dense) homogeneous state from the decay of imposed transverse waves
    (antithetic replica pairs started from the MD steady state; module docstring).

    Parameters
    ----------
    alpha, phi, n, dim, delta, seed, mass, sigma
        As :func:`deltagas.md.run_dense` (Delta defaults to the value whose dilute T_st is 1; ``seed`` keys
        the initial configuration and the phases of the waves).
    amplitude : float
        A, the amplitude of each wave in units of the thermal speed (T0/m)^(1/2), 0 < A <= 0.5 (default
        ``config.MD_RESPONSE_AMPLITUDE``).
    modes : sequence of int
        Wave numbers k = 2 pi m / L (default ``config.MD_RESPONSE_MODES``); all are imposed at once.
    replicas : int
        Antithetic pairs (default ``config.MD_RESPONSE_REPLICAS``).
    decays : float
        Length of each replica in decay times rho / (eta k_1^2) of the slowest mode, eta from the Enskog
        theory (default ``config.MD_RESPONSE_DECAYS``; the fit needs R to fall below
        ``config.MD_VISC_FIT_LEVEL``, i.e. decays > 1.6).
    samples_per_decay : int
        Samples per decay time of the fastest mode (default ``config.MD_VISC_SAMPLES_PER_DECAY``).
    spacing, equilibration : float
        Collision times between replica starts on the base trajectory and before the first
        (defaults ``config.MD_RESPONSE_SPACING``, ``config.MD_DENSE_EQUIL``).
    blocks : int
        Groups of consecutive replicas of the error analysis (default ``config.MD_RESPONSE_BLOCKS``).
    chi : optional
        Contact value of the Enskog theory the result is set beside.
    checkpoint, checkpoint_every, resume
        As :func:`deltagas.md.run_steady` (a checkpoint after whole replica pairs; bit-identical resumption).
    """
    alpha, phi, n, dim, mass, sigma, delta = _check_state(alpha, phi, n, dim, mass, sigma, delta)
    amplitude = float(config.MD_RESPONSE_AMPLITUDE if amplitude is None else amplitude)
    if not 0.0 < amplitude <= 0.5:
        raise ValueError(f"amplitude must be in (0, 0.5] (thermal speeds), got {amplitude!r}")
    modes = _check_modes(dim, config.MD_RESPONSE_MODES if modes is None else modes)
    replicas = int(config.MD_RESPONSE_REPLICAS if replicas is None else replicas)
    blocks = int(config.MD_RESPONSE_BLOCKS if blocks is None else blocks)
    if blocks < 2 or replicas < 2 * blocks:
        raise ValueError(f"replicas must be >= 2 blocks and blocks >= 2, got replicas={replicas}, blocks={blocks}")
    decays = check_positive(config.MD_RESPONSE_DECAYS if decays is None else decays, "decays")
    spd = int(config.MD_VISC_SAMPLES_PER_DECAY if samples_per_decay is None else samples_per_decay)
    if spd < 4:
        raise ValueError(f"samples_per_decay must be >= 4, got {spd}")
    spacing = check_positive(config.MD_RESPONSE_SPACING if spacing is None else spacing, "spacing")
    equilibration = float(config.MD_DENSE_EQUIL if equilibration is None else equilibration)
    if equilibration < 0:
        raise ValueError(f"equilibration must be >= 0, got {equilibration:g}")
    from ..theory import eta0
    from .dense import theory_values

    delta, t0, _ = _state_point(alpha, delta, dim, mass)
    th = theory_values(alpha, phi, dim, chi, delta, mass)
    tau = _collision_time(phi, dim, t0, mass, sigma)
    L = box_side(n, phi, dim, sigma)
    rho = mass * phi / particle_volume(dim, sigma)
    eta_guess = th["enskog"]["eta"] * float(eta0(t0, mass, sigma, dim))
    kmin, kmax = (2 * math.pi * m / L for m in (min(modes), max(modes)))
    lag_dt = rho / (eta_guess * kmax**2) / spd
    n_lags = int(math.ceil(decays * rho / (eta_guess * kmin**2) / lag_dt))
    dt = spacing * tau
    n_equil = int(math.ceil(equilibration / spacing))
    params = {"alpha": alpha, "delta": delta, "phi": phi, "n": n, "dim": dim, "seed": int(seed), "mass": mass,
              "sigma": sigma, "amplitude": amplitude, "modes": list(modes), "replicas": replicas, "decays": decays,
              "samples_per_decay": spd, "spacing": spacing, "equilibration": equilibration, "blocks": blocks,
              "configuration": configuration is not None}
    every = int(checkpoint_every or max(1, (n_equil + replicas) // 20))
    eng = _start_engine(resume, checkpoint, configuration, n, phi, dim, t0, sigma, mass, seed, alpha, delta)
    a_dim = amplitude * math.sqrt(t0 / mass)
    runner = _ResponseRunner(eng, dt, n_equil, replicas, params, checkpoint, every, progress,
                             f"md shear response alpha={alpha:g} phi={phi:g}", modes=modes, amplitude=a_dim,
                             lag_dt=lag_dt, n_lags=n_lags, seed=int(seed))
    if not _drive(runner, resume, _stop_after):
        return None
    return _response_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, amplitude, th, tau, L, rho,
                            blocks, chi)


def _response_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, amplitude, th, tau, L, rho, blocks,
                     chi):
    from ..theory import eta0

    modes, waves = runner.modes, runner.waves
    k = np.array([2 * math.pi * m / L for m in modes])
    t = np.arange(runner.n_lags + 1) * runner.lag_dt
    Rw = _mode_response(runner.num, runner.den, waves, modes)
    g = runner.n_samples // blocks
    Rb = np.array([_mode_response(runner.num[b * g:(b + 1) * g], runner.den[b * g:(b + 1) * g], waves, modes)
                   for b in range(blocks)])
    windows, rate, rates, eta_k, eta_k_err, eta = decay_fit(t, Rw, Rb, k, rho, tau)
    # the thermal temperature over the fit window of the slowest mode, per group of replicas
    sel = (t >= windows[int(np.argmin(k))][0]) & (t <= windows[int(np.argmin(k))][1])
    Tb = np.array([runner.temp[b * g:(b + 1) * g][:, sel].mean() for b in range(blocks)])
    T = MeanErr(float(runner.temp[:, sel].mean()), float(Tb.std(ddof=1) / math.sqrt(blocks)), blocks)
    e0 = float(eta0(T.mean, mass, sigma, dim))
    chi_e = float(obs.chi_eos(phi, dim)) if chi is None else float(chi)
    lam = enskog_mean_free_path(rho / mass, sigma, dim, chi_e)
    heating = len(waves) * (runner.amplitude**2 * mass / 4.0) / (0.5 * dim * T.mean)
    e = runner.engine
    return MDShearResponseResult(
        alpha=alpha, delta=delta, dim=dim, n=n, phi=phi, seed=int(seed), amplitude=amplitude, modes=list(modes),
        T=T, k=k.tolist(), k_l=(k * lam).tolist(), rate=rate.tolist(),
        rate_err=(rates.std(axis=0, ddof=1) / math.sqrt(blocks)).tolist(), eta_k=eta_k.tolist(),
        eta_k_err=eta_k_err.tolist(), eta=eta, eta_bar=MeanErr(eta.mean / e0, eta.err / e0, eta.n),
        eta_bar_k=(eta_k / e0).tolist(), eta_bar_k_err=(eta_k_err / e0).tolist(), theory=th, mean_free_path=lam,
        replicas=runner.n_samples, blocks=blocks, sample_time=runner.lag_dt, spacing_time=runner.dt,
        collision_time=tau, fit_window=[list(w) for w in windows], heating=heating,
        collisions=int(e.n_collisions - runner.coll0 + runner.rep_coll.sum()), wall_s=runner.wall,
        _response={"t": (t / tau).tolist(), "R": Rw.tolist()})
