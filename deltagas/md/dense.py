"""The dense Delta-model measured by event-driven MD and set beside the Enskog and the dilute theories.

:func:`run_dense` runs one state (alpha, phi, d) and measures, from one trajectory:

* the steady state: T (and Delta*_st), a2, Z = p/(nT) from the collision virial, chi from the pressure;
* the shear viscosity by the **Einstein-Helfand** route with the collisional momentum transfer: the Helfand
  moment G_ab(t) = sum_i int m v_a v_b dt + sum_coll m dv_1,a r_12,b (kinetic plus collisional,
  :meth:`~deltagas.md.EventDrivenMD.transfer_sums`) grows diffusively, and

      eta = lim (1 / (2 V T)) d/dt <[G_xy(t0 + t) - G_xy(t0)]^2>,

  the slope taken over a window of lags in mean collision times (``eh_window``), averaged over the
  independent traceless components (xy, (xx - yy)/2 in d = 2; xy, xz, yz and the three normal-stress
  differences in d = 3); error bars from ``blocks`` blocks of the run;
* the shear viscosity from the transverse current of the same trajectory (``modes``: k = 2 pi m / L), with its
  k -> 0 extrapolation (:func:`deltagas.md.runs.transverse_fit`), and the transverse-velocity temperature
  T_perp(k) = m <|j(k)|^2>/N over T: 1 without long-range velocity correlations, the condition under which the
  Einstein-Helfand formula with the granular T and the current decay measure the same eta;
* for the elastic gas (alpha = 1) the heat conductivity by the energy Helfand moment
  G_a = sum_i int (m v^2/2) v_a dt + sum_coll (de_1 - de_2)/2 r_12,a,  kappa = slope / (2 V T^2)
  (the total momentum is zero, so the enthalpy term vanishes), and the bulk viscosity from the trace
  (mean pressure subtracted).  For alpha < 1 the energy is not conserved and these Helfand moments do not
  measure kappa or eta_b; they are not reported.

The result carries, beside each measurement, the Enskog theory at the state's packing fraction
(:class:`deltagas.theory.Enskog`) and the dilute first-Sonine theory.  ``deltagas md dense`` runs a list of
packing fractions; the full ``deltagas validate`` campaign has a section built from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import config
from .._results import ResultMixin
from .._validation import check_positive
from .._version import __version__
from ..stats import MeanErr, block_average
from . import observables as obs
from .runs import _check_state, _collision_time, _drive, _Runner, _start_engine, _state_point, enskog_mean_free_path


# ------------------------------------------------------------------------------ Helfand analysis
def mean_square_increment(x, max_lag):
    """<[x(s + l) - x(s)]^2> over all origins s, for lags l = 0..max_lag (columns separately; FFT)."""
    x = np.asarray(x, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    s = x.shape[0]
    max_lag = int(min(max_lag, s - 1))
    acf = obs.time_correlation(x, max_lag)  # (1/(S-l)) sum_s x(s+l) x(s)
    sq = np.concatenate([np.zeros((1, x.shape[1])), np.cumsum(x * x, axis=0)])
    lags = np.arange(max_lag + 1)
    head = (sq[s] - sq[lags]) / (s - lags)[:, None]  # mean of x(s+l)^2 over s
    tail = sq[s - lags] / (s - lags)[:, None]  # mean of x(s)^2 over s
    return head + tail - 2.0 * acf


def helfand_slope(series, dt, window, blocks):
    """Slope of the mean square increment of each column of ``series`` (samples every ``dt``) over the lag
    window (times), averaged over the columns: (whole-run value, per-block values)."""
    lo, hi = (int(round(w / dt)) for w in window)
    if lo < 1 or hi <= lo:
        raise ValueError(f"the Helfand window {window} is not resolved by the sampling interval {dt:g}")
    s = series.shape[0]
    m = s // blocks
    if hi > m // 4:
        raise ValueError(f"the Helfand window ends at {hi} samples, more than a quarter of a block ({m // 4}); "
                         "run longer or use fewer blocks")
    lags = np.arange(lo, hi + 1) * dt

    def slope(x):
        msd = mean_square_increment(x, hi)[lo:hi + 1].mean(axis=1)
        return float(np.polyfit(lags, msd, 1)[0])

    per = np.array([slope(series[b * m:(b + 1) * m]) for b in range(blocks)])
    return slope(series), per


def _traceless_components(G, dim):
    """The independent traceless shear components of (samples, d, d) symmetric Helfand moments."""
    S = 0.5 * (G + np.swapaxes(G, 1, 2))
    cols = [S[:, a, b] for a in range(dim) for b in range(a + 1, dim)]
    cols += [0.5 * (S[:, a, a] - S[:, (a + 1) % dim, (a + 1) % dim]) for a in range(dim if dim > 2 else 1)]
    return np.stack(cols, axis=1)


def _estimate(series, dt, window, blocks, scale):
    """MeanErr of scale * slope: the whole-run value, the error from the spread of the block values."""
    whole, per = helfand_slope(series, dt, window, blocks)
    return MeanErr(scale * whole, abs(scale) * float(per.std(ddof=1) / math.sqrt(blocks)), blocks)


# ------------------------------------------------------------------------------ result
@dataclass
class MDDenseResult(ResultMixin):
    """One dense state by event-driven MD beside the Enskog and the dilute theories.

    Measured (each a :class:`~deltagas.stats.MeanErr`): ``T``, ``delta_star``, ``a2``, ``Z``, ``chi_virial``,
    ``eta`` / ``eta_bar`` (Einstein-Helfand, eta_bar = eta/eta0(T) (2.32)), ``eta_kinetic_bar`` (the
    kinetic-kinetic part of the Helfand moment alone, for orientation), and for alpha = 1 ``kappa`` /
    ``kappa_bar`` (kappa0 (2.33)) and ``eta_bulk_bar``; ``None`` where not measured.
    ``theory``: {"enskog": {...}, "dilute": {...}} with delta_star, T, a2, z, eta, kappa, mu, zeta1, eta_bulk.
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
    Z: MeanErr
    chi_virial: MeanErr
    eta: MeanErr
    eta_bar: MeanErr
    eta_kinetic_bar: MeanErr
    kappa: MeanErr | None
    kappa_bar: MeanErr | None
    eta_bulk_bar: MeanErr | None
    eta_tc_bar: MeanErr | None
    eta_tc_k: list
    transverse_temperature: list
    theory: dict
    eh_window: list
    mean_free_path: float
    samples: int
    blocks: int
    sample_time: float
    collision_time: float
    collisions: int
    events: int
    wall_s: float
    events_per_s: float
    version: str = __version__
    _helfand: dict = field(default_factory=dict, repr=False)

    _table_keys = ("alpha", "dim", "n", "phi", "T", "delta_star", "a2", "Z", "chi_virial", "eta_bar", "kappa_bar",
                   "eta_bulk_bar", "samples", "collisions", "wall_s", "events_per_s")

    def helfand(self) -> dict:
        """``t`` (lags) and eta_EH(t) = <dG^2>/(2 V T t) / eta0 (and kappa_EH likewise): the running
        Einstein-Helfand ratio, whose plateau is the coefficient."""
        return self._helfand

    @property
    def eta_hydro_bar(self) -> MeanErr | None:
        """The Einstein-Helfand viscosity with the transverse-momentum temperature of the smallest k instead of
        the granular T: eta_EH T / T_perp(k_1).  For a transverse mode driven by white stress noise,
        stationarity gives m <|j(k)|^2>/N = int <J J> dt / (V eta) at small k, which would make this the
        viscosity that damps shear waves where T_perp != T.  In the driven steady state that argument fails:
        the decay of imposed waves (:func:`deltagas.md.run_shear_response`) lies 2-10 % below it at alpha < 1
        (docs/enskog.md, Dense results); kept as the fluctuating-hydrodynamics estimate it is."""
        if not self.eta_tc_k:
            return None
        tp, dtp = self.eta_tc_k[0]["t_perp"], self.eta_tc_k[0]["t_perp_err"]
        v = self.eta_bar.mean / tp
        return MeanErr(v, v * math.hypot(self.eta_bar.err / self.eta_bar.mean, dtp / tp), self.blocks)

    def comparison(self) -> list[dict]:
        """Rows (quantity, measured, err, enskog, dilute, deviation in sigma from Enskog)."""
        e, d = self.theory["enskog"], self.theory["dilute"]
        rows = []
        for q, m, key in (("Z", self.Z, "z"), ("T_st", self.T, "T"), ("Delta*_st", self.delta_star, "delta_star"),
                          ("a2", self.a2, "a2"), ("eta_bar", self.eta_bar, "eta"),
                          ("eta_bar (current)", self.eta_tc_bar, "eta"),
                          ("eta_bar (EH T/T_perp)", self.eta_hydro_bar, "eta"),
                          ("kappa_bar", self.kappa_bar, "kappa"), ("eta_bulk_bar", self.eta_bulk_bar, "eta_bulk")):
            if m is None or e.get(key) is None:
                continue
            sig = (m.mean - e[key]) / m.err if m.err > 0 else math.nan
            rows.append({"quantity": q, "measured": m.mean, "err": m.err, "enskog": e[key], "dilute": d.get(key),
                         "dev_enskog": m.mean / e[key] - 1 if e[key] else math.nan, "sigma_enskog": sig})
        return rows

    def table(self) -> str:
        lines = [f"dense Delta-model by event-driven MD: alpha = {self.alpha:g}, phi = {self.phi:g}, d = {self.dim}, "
                 f"N = {self.n}, {self.collisions} collisions, {self.wall_s:.0f} s ({self.events_per_s:.3g} events/s)",
                 f"{'quantity':<14} {'MD':>24} {'Enskog':>12} {'dilute':>12} {'MD/Enskog-1':>12} {'sigma':>7}"]
        for r in self.comparison():
            dil = "" if r["dilute"] is None else f"{r['dilute']:.6g}"
            lines.append(f"{r['quantity']:<14} {r['measured']:>14.7g} +- {r['err']:<8.2g}{r['enskog']:>12.6g} "
                         f"{dil:>12} {100 * r['dev_enskog']:>+11.3f}% {r['sigma_enskog']:>+7.1f}")
        lines.append(f"Einstein-Helfand window {self.eh_window[0]:g}-{self.eh_window[1]:g} collision times; "
                     f"kinetic part alone eta_bar = {self.eta_kinetic_bar.mean:.5g} +- {self.eta_kinetic_bar.err:.2g}")
        for r in self.eta_tc_k:
            lines.append(f"  transverse current k l = {r['k_l']:.3f}: eta_bar(k) = {r['eta_bar']:.5g} +- {r['err']:.2g}, "
                         f"T_perp/T = {r['t_perp']:.4f} +- {r['t_perp_err']:.1g}")
        return "\n".join(lines)


def theory_values(alpha, phi, dim, chi=None, delta=None, mass=1.0) -> dict:
    """The Enskog (at ``phi``) and dilute steady states as dicts (delta_star, a2, z, eta, kappa, mu, zeta1,
    eta_bulk, and T: the steady temperature T_st = (m/2) (Delta/Delta*_st)^2 for the model's ``delta``, or 1
    (the dilute T_st of the default Delta) when ``delta`` is None or alpha = 1)."""
    from ..theory import Enskog, FirstSonine

    out = {}
    for key, th in (("enskog", Enskog(phi, chi)), ("dilute", FirstSonine())):
        st = th.steady_state(alpha, dim, "normal")
        out[key] = {k: float(getattr(st, k)) for k in ("delta_star", "a2", "z", "eta", "kappa", "mu", "zeta1",
                                                        "eta_bulk")}
        ds = out[key]["delta_star"]
        out[key]["T"] = 0.5 * mass * (delta / ds) ** 2 if delta is not None and ds > 0 else 1.0
        out[key]["theory"] = th.describe()
    return out


# ------------------------------------------------------------------------------ the run
class _DenseRunner(_Runner):
    kind = "md.dense"

    def __init__(self, *a, modes=(), **kw):
        super().__init__(*a, **kw)
        n, d = self.n_samples, self.engine.dim
        self.modes = tuple(modes)
        self.J = np.zeros((n, len(obs.transverse_modes(d, self.modes))), dtype=complex)
        self.rec = {k: np.zeros(n) for k in ("t", "T", "a2", "ncoll", "virial")}
        self.G = np.zeros((n, d, d))
        self.GK = np.zeros((n, d, d))
        self.Q = np.zeros((n, d))

    def start_sampling(self):
        if not self.engine.all_collided:
            raise ValueError("some particles have not collided by the end of the equilibration: equilibrate "
                             "longer (the Helfand moments need every free flight)")

    def before_step(self, k):
        self._c0 = self.engine.n_collisions
        self._w0 = float(np.trace(self.engine.virial()))

    def sample(self, s):
        e = self.engine
        r = self.rec
        r["t"][s] = e.time
        r["T"][s] = e.temperature()
        r["a2"][s] = obs.a2(e.velocities)
        r["ncoll"][s] = e.n_collisions - self._c0
        r["virial"][s] = float(np.trace(e.virial())) - self._w0
        ts = e.transfer_sums()
        self.GK[s] = ts["kinetic_stress"]
        self.G[s] = ts["kinetic_stress"] + ts["collisional_stress"]
        self.Q[s] = ts["kinetic_heat"] + ts["collisional_heat"]
        if self.modes:
            self.J[s] = obs.transverse_currents(e.positions, e.velocities, e.box, self.modes)

    def arrays(self):
        d = {f"rec_{k}": v for k, v in self.rec.items()}
        d.update({"G": self.G, "GK": self.GK, "Q": self.Q, "J": self.J})
        return d

    def load_arrays(self, d):
        for k in self.rec:
            self.rec[k] = np.array(d[f"rec_{k}"])
        self.G, self.GK, self.Q, self.J = (np.array(d[k]) for k in ("G", "GK", "Q", "J"))


def run_dense(alpha, phi, n, dim=2, delta=None, *, seed=0, mass=1.0, sigma=1.0, equilibration=None,
              duration=None, sample_every=None, blocks=None, eh_window=None, modes=None, chi=None, progress=False,
              checkpoint=None, checkpoint_every=None, resume=False, configuration=None,
              _stop_after=None) -> MDDenseResult | None:
    """Measure a dense homogeneous state of the Delta-model by event-driven MD (module docstring).

    Parameters
    ----------
    alpha, phi, n, dim, delta, seed, mass, sigma
        As :func:`deltagas.md.run_steady` (Delta defaults to the value whose dilute T_st is 1).
    equilibration, duration, sample_every : float
        In mean collision times tau_c (Enskog collision frequency at T0): equilibration, length of the
        sampled run, sampling interval (defaults ``config.MD_DENSE_EQUIL``, ``MD_DENSE_DURATION``,
        ``MD_DENSE_SAMPLE``).
    blocks : int
        Blocks of the error analysis (default ``config.MD_DENSE_BLOCKS``).
    eh_window : (float, float)
        Lags (collision times) over which the Helfand slope is taken (default ``config.MD_DENSE_EH_WINDOW``).
    modes : sequence of int
        Transverse-current wave numbers k = 2 pi m / L sampled in the same run (default
        ``config.MD_DENSE_MODES``; ``()`` for none).
    chi : optional
        Contact value of the Enskog theory the result is set beside (default: the equation of state's).
    checkpoint, checkpoint_every, resume
        As :func:`deltagas.md.run_steady` (bit-identical resumption).
    """
    alpha, phi, n, dim, mass, sigma, delta = _check_state(alpha, phi, n, dim, mass, sigma, delta)
    delta, t0, _ = _state_point(alpha, delta, dim, mass)
    equilibration = float(config.MD_DENSE_EQUIL if equilibration is None else equilibration)
    duration = check_positive(config.MD_DENSE_DURATION if duration is None else duration, "duration")
    sample_every = check_positive(config.MD_DENSE_SAMPLE if sample_every is None else sample_every, "sample_every")
    blocks = int(config.MD_DENSE_BLOCKS if blocks is None else blocks)
    window = tuple(float(w) for w in (config.MD_DENSE_EH_WINDOW if eh_window is None else eh_window))
    modes = tuple(int(m) for m in (config.MD_DENSE_MODES if modes is None else modes))
    obs.transverse_modes(dim, modes)
    if equilibration < 0:
        raise ValueError(f"equilibration must be >= 0, got {equilibration:g}")
    if blocks < 2:
        raise ValueError(f"blocks must be >= 2, got {blocks}")
    if len(window) != 2 or not 0 < window[0] < window[1]:
        raise ValueError(f"eh_window must be two lags 0 < t1 < t2 (collision times), got {eh_window!r}")
    if window[1] * 4 * blocks > duration:
        raise ValueError(f"duration = {duration:g} collision times is too short for {blocks} blocks of at least "
                         f"4 x the Helfand window end {window[1]:g}")
    tau = _collision_time(phi, dim, t0, mass, sigma)
    dt = sample_every * tau
    n_equil = int(math.ceil(equilibration / sample_every))
    samples = int(math.ceil(duration / sample_every))
    params = {"alpha": alpha, "delta": delta, "phi": phi, "n": n, "dim": dim, "seed": int(seed), "mass": mass,
              "sigma": sigma, "equilibration": equilibration, "duration": duration, "sample_every": sample_every,
              "blocks": blocks, "modes": list(modes), "configuration": configuration is not None}
    every = int(checkpoint_every or max(1, (n_equil + samples) // 20))
    eng = _start_engine(resume, checkpoint, configuration, n, phi, dim, t0, sigma, mass, seed, alpha, delta)
    runner = _DenseRunner(eng, dt, n_equil, samples, params, checkpoint, every, progress,
                          f"md dense alpha={alpha:g} phi={phi:g}", modes=modes)
    if not _drive(runner, resume, _stop_after):
        return None
    return _dense_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, chi, tau, dt, blocks, window)


def _dense_result(runner, alpha, delta, phi, n, dim, seed, mass, sigma, chi, tau, dt, blocks, window):
    from ..theory import eta0, kappa0
    from ..theory.gas import chi_from_pressure

    e = runner.engine
    r = runner.rec
    V = e.volume
    dens = n / V
    Tm = block_average(r["T"], blocks)
    T = Tm.mean
    ds = delta * math.sqrt(mass / (2.0 * T))
    P = dens * r["T"] + r["virial"] / (dim * V * dt)
    Z = P / (dens * r["T"])
    a2 = block_average(r["a2"], blocks)
    # Einstein-Helfand: eta = slope / (2 V T); the window in collision times
    win = (window[0] * tau, window[1] * tau)
    e0 = float(eta0(T, mass, sigma, dim))
    eta = _estimate(_traceless_components(runner.G, dim), dt, win, blocks, 1.0 / (2.0 * V * T))
    eta_k = _estimate(_traceless_components(runner.GK, dim), dt, win, blocks, 1.0 / (2.0 * V * T))
    kappa = kappa_bar = eta_bulk_bar = None
    hel = {}
    max_lag = int(round(2 * win[1] / dt))
    lags = np.arange(1, max_lag + 1) * dt
    m_eta = mean_square_increment(_traceless_components(runner.G, dim), max_lag).mean(axis=1)[1:]
    hel["t"] = (lags / tau).tolist()
    hel["eta_bar"] = (m_eta / (2 * V * T * lags) / e0).tolist()
    if alpha == 1.0:
        k0 = float(kappa0(T, mass, sigma, dim))
        kappa = _estimate(runner.Q, dt, win, blocks, 1.0 / (2.0 * V * T * T))
        kappa_bar = MeanErr(kappa.mean / k0, kappa.err / k0, blocks)
        m_k = mean_square_increment(runner.Q, max_lag).mean(axis=1)[1:]
        hel["kappa_bar"] = (m_k / (2 * V * T * T * lags) / k0).tolist()
        # bulk viscosity: the trace of the Helfand moment less the mean pressure work p V t
        tr = np.trace(runner.G, axis1=1, axis2=2) / dim
        t = np.arange(tr.size) * dt
        tr = tr - np.polyval(np.polyfit(t, tr, 1), t)
        eb = _estimate(tr[:, None], dt, win, blocks, 1.0 / (2.0 * V * T))
        eta_bulk_bar = MeanErr(eb.mean / e0, eb.err / e0, blocks)
    chi_p = chi_from_pressure(Z, phi, dim, alpha, delta * np.sqrt(mass / (2.0 * r["T"])), r["a2"])
    th = theory_values(alpha, phi, dim, chi, delta, mass)
    chi_e = float(obs.chi_eos(phi, dim)) if chi is None else float(chi)
    lam = enskog_mean_free_path(dens, sigma, dim, chi_e)
    eta_tc = None
    tc_k, t_perp = [], []
    if runner.modes:
        from .runs import transverse_fit

        L = float(e.box[0])
        k = np.array([2 * math.pi * m / L for m in runner.modes])
        guess = th["enskog"]["eta"] * e0
        *_, tc_eta, tc_err, eta_tc = transverse_fit(runner.J, dim, runner.modes, k, n, mass * dens, dt, tau,
                                                    blocks, guess)
        eta_tc = MeanErr(eta_tc.mean / e0, eta_tc.err / e0, blocks)
        triples = obs.transverse_modes(dim, runner.modes)
        for q, m in enumerate(runner.modes):
            cols = [i for i, (_, _, mm) in enumerate(triples) if mm == m]
            tp = block_average(mass * np.mean(np.abs(runner.J[:, cols]) ** 2, axis=1) / (n * r["T"]), blocks)
            t_perp.append(tp)
            tc_k.append({"m": m, "k_l": float(k[q] * lam), "eta_bar": float(tc_eta[q] / e0),
                         "err": float(tc_err[q] / e0), "t_perp": tp.mean, "t_perp_err": tp.err})
    ev = e.n_events - runner.events0
    return MDDenseResult(
        alpha=alpha, delta=delta, dim=dim, n=n, phi=phi, seed=int(seed), T=Tm,
        delta_star=MeanErr(ds, ds * Tm.err / (2 * T), Tm.n), a2=a2, Z=block_average(Z, blocks),
        chi_virial=block_average(chi_p, blocks), eta=eta, eta_bar=MeanErr(eta.mean / e0, eta.err / e0, blocks),
        eta_kinetic_bar=MeanErr(eta_k.mean / e0, eta_k.err / e0, blocks), kappa=kappa, kappa_bar=kappa_bar,
        eta_bulk_bar=eta_bulk_bar, eta_tc_bar=eta_tc, eta_tc_k=tc_k, transverse_temperature=t_perp, theory=th,
        eh_window=list(window), mean_free_path=lam,
        samples=runner.n_samples, blocks=blocks, sample_time=dt, collision_time=tau,
        collisions=int(e.n_collisions - runner.coll0), events=int(ev), wall_s=runner.wall,
        events_per_s=ev / runner.wall if runner.wall > 0 else float("nan"), _helfand=hel)


# ------------------------------------------------------------------------------ figures
_FIG_QUANTITIES = {"Z": ("z", r"$Z = p/(nT)$"), "T_st": ("T", r"$T_{st}$ (dilute theory: 1)"),
                   "a2": ("a2", r"$a_{2,st}$"), "eta_bar": ("eta", r"$\bar\eta_{st} = \eta/\eta_0$"),
                   "kappa_bar": ("kappa", r"$\bar\kappa = \kappa/\kappa_0$")}


def dense_figures(rows, out_dir, formats=("png", "pdf")) -> list:
    """One figure per quantity against phi: the MD points (rows of :meth:`MDDenseResult.comparison` with
    ``alpha``, ``phi``, ``dim``), the Enskog theory (lines, d = 2 solid, d = 3 dashed) and the dilute theory
    (dotted).  Returns the files written."""
    from pathlib import Path

    from ..io import pyplot, save_figure, write_csv

    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    states = sorted({(r["alpha"], r["dim"]) for r in rows})
    grid = np.linspace(0.0, 0.42, 43)
    for q, (key, label) in _FIG_QUANTITIES.items():
        sel = [r for r in rows if r["quantity"] == q]
        if not sel:
            continue
        fig, ax = plt.subplots(figsize=(5.6, 4.0))
        csv = []
        for i, (alpha, dim) in enumerate(states):
            pts = sorted((r for r in sel if r["alpha"] == alpha and r["dim"] == dim), key=lambda r: r["phi"])
            if not pts:
                continue
            color = f"C{i}"
            ax.errorbar([r["phi"] for r in pts], [r["measured"] for r in pts], [r["err"] for r in pts], fmt="o",
                        color=color, ms=4, capsize=2, label=f"MD, α = {alpha:g}, d = {dim}")
            th = [theory_values(alpha, float(p), dim)["enskog"][key] if p > 0 else
                  theory_values(alpha, 1e-12, dim)["dilute"][key] for p in grid] if key != "T" else [1.0] * grid.size
            ax.plot(grid, th, "-" if dim == 2 else "--", color=color, lw=1)
            ax.axhline(pts[0]["dilute"], color=color, ls=":", lw=0.8)
            csv += [[alpha, dim, r["phi"], r["measured"], r["err"], r["enskog"], r["dilute"]] for r in pts]
        ax.set_xlabel(r"packing fraction $\phi$")
        ax.set_ylabel(label)
        ax.set_title(f"{q}: MD (points), Enskog (lines), dilute (dotted)", fontsize=9)
        ax.legend(fontsize=7)
        fig.tight_layout()
        files += save_figure(fig, out / f"dense_{q}", formats)
        files.append(write_csv(out / f"dense_{q}.csv", ["alpha", "dim", "phi", "md", "err", "enskog", "dilute"], csv))
    files += _viscosity_methods_figure(rows, out, formats, plt)
    return files


#: the shear-viscosity estimates of the method figure: quantity of the rows -> (marker, label)
_ETA_METHODS = {"eta_bar": ("o", "Einstein-Helfand (T)"), "eta_bar (current)": ("s", "transverse current"),
                "eta_bar (EH T/T_perp)": ("^", r"EH $T/T_\perp(k_1)$"),
                "eta_bar (response)": ("D", "response (imposed waves)")}


def _viscosity_methods_figure(rows, out, formats, plt):
    """eta_bar / eta_bar_Enskog against phi, one panel per (alpha, d), for every viscosity estimate in
    ``rows`` (:data:`_ETA_METHODS`); nothing when the rows hold only one estimate."""
    from ..io import save_figure, write_csv

    sel = [r for r in rows if r["quantity"] in _ETA_METHODS]
    if len({r["quantity"] for r in sel}) < 2:
        return []
    states = sorted({(r["alpha"], r["dim"]) for r in sel})
    fig, axes = plt.subplots(1, len(states), figsize=(3.2 * len(states), 3.4), sharey=True, squeeze=False)
    csv = []
    for ax, (alpha, dim) in zip(axes[0], states):
        for j, (q, (marker, label)) in enumerate(_ETA_METHODS.items()):
            pts = sorted((r for r in sel if r["quantity"] == q and r["alpha"] == alpha and r["dim"] == dim),
                         key=lambda r: r["phi"])
            if not pts:
                continue
            x = np.array([r["phi"] for r in pts]) + 0.004 * (j - 1.5)  # side by side
            ax.errorbar(x, [r["measured"] / r["enskog"] for r in pts], [r["err"] / r["enskog"] for r in pts],
                        fmt=marker, ms=4, capsize=2, color=f"C{j}", label=label)
            csv += [[alpha, dim, q, r["phi"], r["measured"], r["err"], r["enskog"]] for r in pts]
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhspan(0.95, 1.05, color="0.9", zorder=0)
        ax.set_title(f"α = {alpha:g}, d = {dim}", fontsize=9)
        ax.set_xlabel(r"packing fraction $\phi$")
    axes[0][0].set_ylabel(r"$\bar\eta_{MD} / \bar\eta_{Enskog}$")
    axes[0][-1].legend(fontsize=6)
    fig.tight_layout()
    files = save_figure(fig, out / "dense_eta_methods", formats)
    files.append(write_csv(out / "dense_eta_methods.csv", ["alpha", "dim", "estimate", "phi", "md", "err", "enskog"],
                           csv))
    return files
