"""The inhomogeneous DSMC as a steppable object: a periodic box with the positions resolved along x (slabs),
d = 2 or 3 velocities, waves of density, temperature and velocity on the homogeneous steady state, and probes
of the Fourier coefficients of n, u, T and of the momentum and heat fluxes (kinetic part and collisional
transfer) and of the energy source.

Method
------
Particles have a position x in [0, L) (the box is homogeneous across x, so the other coordinates are not
tracked) and a d-dimensional velocity.  A step of length dt is Bird's splitting: free streaming x += v_x dt
(periodic), a stable counting sort into ``n_cells`` slabs of width dx = L / n_cells, and the collisions of
each cell during dt by the exact-majorant pair process of :mod:`deltagas.dsmc._kernels` (rule (2.7)-(2.8),
keyed random numbers: group key = the cell) with Bird's pair rate n sigma_T / <N_cell>.  Partners are any
two particles of a cell, so transport coefficients carry the known O(dx^2) and O(dt^2) errors of DSMC; they
are measured and removed by extrapolation.  For alpha < 1, Delta > 0 the collisions hold the temperature at
T_st (no thermostat); alpha = 1, Delta = 0 is the elastic gas.

Probes.  Every ``sample_every`` mean free times the kernel records, for the modes m = 0 .. ``modes`` of the
base wave number k = 2 pi / L, the sums F[psi](m) = sum_i psi_i exp(-i m k x_i) of psi = 1, v, |v|^2/2,
v_x v, |v|^2 v_x / 2 (after the step's collisions; the fluxes also before them, at the same positions: their
mean is the streaming flux centred on the sample time to O(dt^2)), and over each sample period the exact
Fourier book-keeping of the collisions: the collisional transfer of momentum and energy and the energy
source (:func:`deltagas.dsmc._kernels.transfer`).  :class:`SlabSamples` turns them into the linearised
fields of the wave's mode: delta n / n, delta u / v0, delta T / T, the heat flux q (2.21) and the stress
(2.20) in the local rest frame (kinetic part with the peculiar-velocity correction, collisional transfer),
and the energy source (the Fourier coefficient of -(d/2) n T zeta, (2.19), (2.22)).

Units: lengths in mean free paths l (:func:`deltagas.dsmc.observables.mean_free_path`), times in mean free
times tau = 1/nu_E(T_ref); amplitudes of velocity waves in v0(T_ref) = (2 T_ref/m)^(1/2) (ap1.6).

Extension points: the geometry is one function of the kernel (streaming and the cell index,
``_stream_sort_periodic``); walls or a second resolved direction replace it and the cell-centre phases,
the collision and probe stages are unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import config
from .._validation import check_alpha, check_delta, check_dim, check_positive
from ..runner import run_arrays
from ..theory import steady_state
from . import _kernels as K
from .homogeneous import check_int, check_memory, check_seed, set_threads
from .observables import beta, frequency_constant, mean_free_path

KERNEL_VERSION = "slab-2"
#: Wave kinds of :meth:`SlabDSMC.perturb`.
WAVE_KINDS = ("density", "temperature", "longitudinal", "transverse")
#: Names of the complex per-mode sums of a slab record, in order (``v``, ``fp``, ``pre_fp``, ``tp``:
#: d components).
_SUMS = ("n", "p", "e", "fp", "fe", "pre_fp", "pre_fe", "tp", "te", "src", "e2")


def _check_steady_pair(alpha, delta):
    if alpha < 1.0 and delta == 0.0:
        raise ValueError("alpha < 1 needs delta > 0 for a steady state (the waves are measured in it)")
    if alpha == 1.0 and delta > 0.0:
        raise ValueError("alpha = 1 with delta > 0 has no steady state (use delta = 0 for the elastic gas)")


@dataclass(frozen=True)
class Wave:
    """A perturbation imposed by :meth:`SlabDSMC.perturb`.

    ``kind``: ``density`` (delta n / n = A cos(m k x), by displacing particles), ``temperature``
    (delta T / T = A cos(m k x), by scaling peculiar velocities), ``longitudinal`` (u_x = A v0 cos(m k x)),
    ``transverse`` (u_y = A v0 sin(m k x)), v0 = v0(T_ref); ``mode`` m (m = 0 with ``temperature``: a uniform
    change of T by the factor 1 + A).
    ``quiet``: set the mode's content of the perturbed field exactly to the wave, and (longitudinal kinds)
    remove that of the other longitudinal fields (the thermal fluctuation, and what is left of an earlier
    wave), so that the wave starts exactly at its amplitude; the linear evolution is unchanged.  ``alternate``: the odd replicas get -amplitude (the
    replica average then has no O(A^2) part: e.g. no drift of the box temperature).
    """

    kind: str
    amplitude: float
    mode: int = 1
    quiet: bool = True
    alternate: bool = False

    def __post_init__(self):
        if self.kind not in WAVE_KINDS:
            raise ValueError(f"wave kind must be one of {WAVE_KINDS}, got {self.kind!r}")
        a = float(self.amplitude)
        if not math.isfinite(a) or abs(a) > 0.5:
            raise ValueError(f"amplitude = {self.amplitude!r} is not a small perturbation (|amplitude| <= 0.5)")
        if isinstance(self.mode, bool) or int(self.mode) != self.mode or self.mode < 0:
            raise ValueError(f"mode must be an integer >= 0, got {self.mode!r}")
        if self.mode == 0 and self.kind != "temperature":
            raise ValueError("mode 0 (a uniform change) exists for the temperature only")


# ------------------------------------------------------------------------------ perturbations
def _perturb_replica(x, v, wave, k, length, v_ref):
    """Impose ``wave`` on one replica (x (N,), v (N, d)) in place."""
    kind, a, m = wave.kind, float(wave.amplitude), int(wave.mode)
    km = m * k
    n, d = v.shape
    if kind == "transverse":  # u_y = A v0 sin(km x)
        if wave.quiet:
            _set_velocity_mode(x, v, 1, km, -1j * a * v_ref)
        else:
            v[:, 1] += a * v_ref * np.sin(km * x)
        return
    if m == 0:  # uniform temperature change about the mean velocity
        w = K.row_mean(v)
        v[:] = w + (v - w) * math.sqrt(1.0 + a)
        return
    if wave.quiet:
        # set the mode-m content of all three longitudinal fields; each step disturbs the others only at
        # second order (products of the changes and the thermal fluctuations), so three sweeps make them exact
        # to ~1e-6 of the fluctuations
        for _ in range(3):
            # density: displace particles, x -> x + (b0 cos - b1 sin)/km, until (2/N) F[1](m) = target (Newton)
            _set_density_mode(x, km, length, a if kind == "density" else 0.0)
            # temperature: scale peculiar velocities by (1 + c cos + s sin)^(1/2) (the mode-m energy content at
            # fixed density is linear in c, s); the positions stay, so both velocity steps share their phases
            cs, sn = np.cos(km * x), np.sin(km * x)
            _set_temperature_mode(x, v, km, a if kind == "temperature" else 0.0, (cs, sn))
            # longitudinal velocity: set its mode-m content
            _set_velocity_mode(x, v, 0, km, a * v_ref if kind == "longitudinal" else 0.0, (cs, sn))
        return
    if kind == "density":
        x[:] = np.mod(x - (a / km) * np.sin(km * x), length)
    elif kind == "temperature":
        w = K.row_mean(v)
        v[:] = w + (v - w) * np.sqrt(1.0 + a * np.cos(km * x))[:, None]
    else:
        v[:, 0] += a * v_ref * np.cos(km * x)


def _set_density_mode(x, km, length, target):
    """Displace the particles so that (2/N) sum exp(-i km x) = target (real): delta n / n = target cos(km x)."""
    n = x.size
    b = np.zeros(2)  # displacement xi(x) = (b0 cos(km x) - b1 sin(km x)) / km
    x0 = x.copy()
    c0, s0 = np.cos(km * x0), np.sin(km * x0)  # fixed over the iterations
    # derivative of (2/N) sum exp(-i km (x0 + xi)) with respect to b0, b1: (2/N) sum d_b exp(...) below
    d0 = -1j * km * (c0 / km)
    d1 = -1j * km * (-s0 / km)
    for _ in range(8):
        xi = (b[0] * c0 - b[1] * s0) / km
        xx = x0 + xi
        ph = np.exp(-1j * km * xx)
        f = 2.0 * ph.sum() / n - target
        if abs(f) < 1e-14:
            break
        g0 = 2.0 * np.sum(d0 * ph) / n
        g1 = 2.0 * np.sum(d1 * ph) / n
        jac = np.array([[g0.real, g1.real], [g0.imag, g1.imag]])
        b -= np.linalg.solve(jac, np.array([f.real, f.imag]))
    x[:] = np.mod(x0 + (b[0] * c0 - b[1] * s0) / km, length)


def _set_velocity_mode(x, v, comp, km, target, phases=None):
    """Add c cos(km x) + s sin(km x) to v[:, comp] so that (2/N) sum v_comp exp(-i km x) = target (complex):
    the flow u = Re(target) cos(km x) - Im(target) sin(km x) (exact: the change is linear in c, s).
    ``phases``: (cos(km x), sin(km x)) if already computed."""
    n = x.size
    cs, sn = (np.cos(km * x), np.sin(km * x)) if phases is None else phases
    ph = cs - 1j * sn
    f0 = 2.0 * np.sum(v[:, comp] * ph) / n
    fc = 2.0 * np.sum(cs * ph) / n
    fs = 2.0 * np.sum(sn * ph) / n
    target = complex(target)
    c, s = np.linalg.solve(np.array([[fc.real, fs.real], [fc.imag, fs.imag]]),
                           np.array([target.real - f0.real, target.imag - f0.imag]))
    v[:, comp] += c * cs + s * sn


def _set_temperature_mode(x, v, km, target, phases=None):
    """Scale peculiar velocities, V -> V (1 + c cos(km x) + s sin(km x))^(1/2), so that the mode-km part of
    sum |V|^2 over N <|V|^2> is target / 2 (real): delta T / T = target cos(km x) at uniform density.
    ``phases``: (cos(km x), sin(km x)) if already computed."""
    w = K.row_mean(v)
    pv = v - w
    e = pv[:, 0] * pv[:, 0] + pv[:, 1] * pv[:, 1]  # np.sum(pv * pv, axis=1), in its order
    if pv.shape[1] == 3:
        e += pv[:, 2] * pv[:, 2]
    cs, sn = (np.cos(km * x), np.sin(km * x)) if phases is None else phases
    ph = cs - 1j * sn
    # F(c, s) = sum e (1 + c cos + s sin) exp(-i km x) / sum e  (exactly linear in c, s); the density mode
    # is removed by the displacement, so the temperature mode is F - F[1] = F - (1/N) sum exp(-i km x)
    tot = e.sum()
    f0 = np.sum(e * ph) / tot - ph.mean()
    fc = np.sum(e * cs * ph) / tot
    fs = np.sum(e * sn * ph) / tot
    jac = np.array([[fc.real, fs.real], [fc.imag, fs.imag]])
    rhs = np.array([target / 2.0 - f0.real, -f0.imag])
    c, s = np.linalg.solve(jac, rhs)
    v[:] = w + pv * np.sqrt(1.0 + c * cs + s * sn)[:, None]
    v -= K.row_mean(v) - w  # the scaling must not move the centre of mass


# ------------------------------------------------------------------------------------- samples
class SlabSamples:
    """The records of a slab run: time series of the Fourier sums, and the fields made from them.

    ``rec`` (R, S, W) as written by the kernel (layout ``slab_layout`` of ``deltagas.dsmc._kernels``); ``t``
    (S,) sample times in mean free times (from the start of the run).
    """

    def __init__(self, rec, dim, modes, n, tau, dt, sample_every, k, mass=1.0, density=1.0, sigma=1.0, t0=0.0):
        self.rec = rec
        self.k = float(k)  # base wave number (physical units)
        self.dim = int(dim)
        self.modes = int(modes)
        self.n = int(n)
        self.tau = float(tau)
        self.dt = float(dt)  # steps in mean free times
        self.sample_every = int(sample_every)
        self.mass = float(mass)
        self.density = float(density)
        self.sigma = float(sigma)
        self.t = t0 + np.arange(1, rec.shape[1] + 1) * self.sample_every * self.dt
        self._lay = K.slab_layout(self.dim)

    def __len__(self):
        return self.rec.shape[1]

    def segment(self, start, stop):
        """Samples start:stop as a new SlabSamples (times kept)."""
        out = SlabSamples(self.rec[:, start:stop], self.dim, self.modes, self.n, self.tau, self.dt,
                          self.sample_every, self.k, self.mass, self.density, self.sigma)
        out.t = self.t[start:stop].copy()
        return out

    def scalar(self, col):
        return self.rec[:, :, col]

    def sums(self, name, mode, comp=0):
        """Complex Fourier sum F[psi](mode) of the record, shape (R, S); ``comp``: the velocity component
        of a vector quantity (``p``, ``fp``, ``pre_fp``, ``tp``)."""
        if not 0 <= mode <= self.modes:
            raise ValueError(f"mode must be in 0 .. {self.modes}, got {mode}")
        q = self._lay[name] + comp
        o = K.SLAB_NSCALAR + 2 * (self._lay["per_mode"] * mode + q)
        return self.rec[:, :, o] + 1j * self.rec[:, :, o + 1]

    # ------------------------------------------------------------------ box averages
    def temperature(self):
        """Box temperature (R, S), peculiar to the flow: m / (d N) [sum |v|^2 - N |u_box|^2 - the energy of
        the mean flow in the recorded modes 1 .. M (Parseval)].  The mean flow is the replica average (the
        flow of the ensemble's one-particle distribution: thermal fluctuations of the flow stay thermal)."""
        d, n = self.dim, self.n
        s2 = 2.0 * self.sums("e", 0).real
        for a in range(d):
            s2 = s2 - np.abs(self.sums("p", 0, a)) ** 2 / n
            for m in range(1, self.modes + 1):
                s2 = s2 - 2.0 * np.abs(self.sums("p", m, a).mean(axis=0)) ** 2 / n
        return self.mass * s2 / (d * n)

    def collision_rate(self):
        """Collisions per particle and unit time (1/tau) over each sample period, (R, S)."""
        return 2.0 * self.scalar(K.SLAB_NCOLL) / (self.n * self.sample_every * self.dt)

    # ----------------------------------------------------------------------- fields
    def fields(self, mode=1, temperature=None):
        """Linearised Fourier amplitudes of mode ``mode`` (complex, (R, S)), in the reduced units of
        :mod:`deltagas.hydro.modes` (lengths l_n = 1/(n sigma^(d-1)), velocities v0 = (2 T/m)^(1/2), rates
        n sigma^(d-1) v0) at the box temperature T (per sample, or ``temperature``):

        * ``n`` = delta n / n, ``u`` (d, R, S) = delta u / v0, ``T`` = delta T / T (the coefficient c of
          a field f = f0 (1 + c e^{ikx} + c.c.));
        * ``q_kin``, ``q_col``: the heat flux q / (n T v0), kinetic part (2.21) in the local rest frame
          (the peculiar-velocity correction with the recorded modes m +- 1) and collisional transfer
          (the period's transfer centred on the sample: the mean of the two periods around it);
        * ``P_kin`` (d, ...), ``P_col`` (d, ...): the stress P_xa / (n T), kinetic (2.20) and transfer;
        * ``source``: the energy source (collisions) per unit time, -(d/2) n T zeta, over n T v0 / l_n;
        * ``a2``: delta a2, the local fourth cumulant (ap1.11) (from the fourth moment, to first order);
        * ``k``: the mode's wave number in 1/l_n; ``t`` (S,) in 1/(n sigma^(d-1) v0(T_ref)) units; ``T0`` (R, S).

        The last sample's transfer is that of its own period (no later one to centre it with).
        """
        d, n, m = self.dim, self.n, int(mode)
        if not 1 <= m <= self.modes:
            raise ValueError(f"fields need a mode in 1 .. {self.modes}, got {mode}")
        T0 = self.temperature() if temperature is None else np.broadcast_to(float(temperature), self.rec.shape[:2])
        w0 = np.sqrt(2.0 * T0 / self.mass)  # v0 per sample
        ln = 1.0 / (self.density * self.sigma ** (d - 1))
        length = 2.0 * math.pi / self.k
        k_red = m * self.k * ln

        def F(name, mm, comp=0):
            if mm < 0:
                return np.conj(self.sums(name, -mm, comp))
            if mm > self.modes:
                return np.zeros(self.rec.shape[:2], complex)
            return self.sums(name, mm, comp)

        cn = F("n", m) / n
        U = {(a, s): F("p", s * m, a) / n for a in range(d) for s in (-1, 1)}  # flow u_a at modes +-m

        def conv(a, name, comp=0):
            # sum_i u_a(x_i) g_i exp(-i m k x_i) with u_a from its modes +-m (exact to first order in u when
            # the record holds the mode 2m, else the 2m term is dropped)
            return U[(a, 1)] * F(name, 0, comp) + U[(a, -1)] * F(name, 2 * m, comp)

        cu = np.array([U[(a, 1)] / w0 for a in range(d)])
        ce = F("e", m)
        cT = 2.0 * self.mass * ce / (d * n * T0) - cn
        # kinetic fluxes: streaming flux centred on the sample = mean of pre and post collision sums
        fe = 0.5 * (F("fe", m) + F("pre_fe", m))
        fp = [0.5 * (F("fp", m, a) + F("pre_fp", m, a)) for a in range(d)]
        # peculiar (local rest frame), to first order in u: q = Q - u . P - e u_x
        q = fe - sum(conv(a, "fp", a) for a in range(d)) - conv(0, "e")
        P = [fp[a] - conv(a, "p", 0) - conv(0, "p", a) for a in range(d)]
        period = self.sample_every * self.dt * self.tau  # physical time of a sample period
        scale_q = n * T0 * w0 / self.mass  # sums per unit mass -> n T v0 per particle
        q_kin = q / scale_q
        P_kin = np.array([p / (n * T0 / self.mass) for p in P])

        def centred(x):
            out = x.copy()
            out[:, :-1] = 0.5 * (x[:, :-1] + x[:, 1:])
            return out

        # transfers: time integrals over the period of -(i k) J_col  ->  J_col = i X / (k_phys period)
        k_phys = m * self.k
        te = centred(F("te", m)) / period
        tp = [centred(F("tp", m, a)) / period for a in range(d)]
        q_col = 1j * te / k_phys / scale_q
        P_col = np.array([1j * t / k_phys / (n * T0 / self.mass) for t in tp])
        src = centred(F("src", m)) / period  # energy per unit mass and time, summed over particles
        nu = self.density * self.sigma ** (d - 1) * w0
        source = src / (n * T0 / self.mass * nu)
        # n <|V|^4>/4 = d (d+2)/4 n (T/m)^2 (1 + a2): its linear part at mode m
        tm = T0 / self.mass
        a2_0 = 4.0 * F("e2", 0).real / (d * (d + 2) * n * tm**2) - 1.0
        ca2 = 4.0 * F("e2", m) / (d * (d + 2) * n * tm**2) - (1.0 + a2_0) * (cn + 2.0 * cT)
        t_red = self.t / frequency_constant(d)  # tau = 1/(c_d n sigma^(d-1) v0(T_ref)) -> 1/(n sigma^(d-1) v0)
        return {"n": cn, "u": cu, "T": cT, "q_kin": q_kin, "q_col": q_col, "P_kin": P_kin, "P_col": P_col,
                "source": source, "a2": ca2, "k": k_red, "t": t_red, "T0": T0, "length": length}


# ------------------------------------------------------------------------------------- observers
@dataclass(frozen=True)
class SlabState:
    """What an observer of :meth:`SlabDSMC.run` sees (``engine`` of :mod:`deltagas.particles.observers`): the
    positions ``x`` (R, N) in [0, L), the velocities ``v`` (R, N, d) after ``step`` steps (the run's arrays:
    copy what you keep), and the run's ``box`` (its :class:`SlabDSMC`: ``length``, ``dim``, ``mass``,
    ``sigma``, ...).  ``time``: step times the step, mean free times."""

    box: "SlabDSMC"
    x: np.ndarray
    v: np.ndarray
    step: int

    @property
    def dim(self) -> int:
        return self.box.dim

    @property
    def time(self) -> float:
        return self.step * self.box.dt


@dataclass
class _RunView:
    """The run as observers see it in ``bind`` (:mod:`deltagas.particles.observers`): the step ``dt`` in mean
    free times (the unit of ``every`` is then tau = 1), no equilibration of its own (it is part of the
    schedule), the sampling interval ``sample_steps``."""

    kind: str
    params: dict
    dt: float
    n_samples: int
    sample_steps: int
    n_equil: int = 0


# ------------------------------------------------------------------------------------- solver
class SlabDSMC:
    """Inhomogeneous DSMC of the Delta-model in a periodic box resolved along x (see the module docstring).

    Parameters
    ----------
    alpha, delta : float
        Restitution coefficient and the model's speed (default delta = 1; 0 for alpha = 1, the elastic gas).
        alpha < 1 needs delta > 0 (the steady state), alpha = 1 needs delta = 0.
    dim : int
        2 (disks) or 3 (spheres): the velocity space; positions are resolved along x only.
    k_l : float
        Base wave number times the mean free path: the box is L = 2 pi / k (at most 1).
    cell : float
        Cell width in mean free paths (default config.DSMC_SHEAR_CELL, at most config.DSMC_MAX_CELL); the
        width used is L / n_cells (a whole number of cells, at least 8).
    dt : float
        Time step in mean free times at T_ref (default config.DSMC_SHEAR_DT, at most config.DSMC_MAX_DT).
    per_cell, replicas : int
        Mean particles per cell, independent replicas (run in parallel).
    seed : int
        Key of every random number.
    modes : int
        Probed modes m = 1 .. ``modes`` of k (mode 0, the box totals, always).
    sample_every : float
        Mean free times between records (a whole number of steps).
    temperature : float
        Initial temperature (default: the theory's T_st; the elastic gas: 1).
    """

    def __init__(self, alpha, delta=None, dim=2, *, k_l=0.2, cell=None, dt=None, per_cell=None, replicas=None,
                 seed=0, modes=2, sample_every=1.0, temperature=None, density=1.0, sigma=1.0, mass=1.0,
                 batch=None, threads=None):
        self.alpha = check_alpha(alpha)
        self.delta = check_delta((0.0 if self.alpha == 1.0 else 1.0) if delta is None else delta)
        _check_steady_pair(self.alpha, self.delta)
        self.dim = check_dim(dim)
        self.k_l = check_positive(k_l, "k_l")
        if self.k_l > 1.0:
            raise ValueError(f"k_l = {self.k_l:g} is outside the hydrodynamic regime (need k l <= 1)")
        cell = check_positive(config.DSMC_SHEAR_CELL if cell is None else cell, "cell")
        if cell > config.DSMC_MAX_CELL:
            raise ValueError(f"cell = {cell:g} mean free paths is too large (at most {config.DSMC_MAX_CELL:g})")
        self.dt = check_positive(config.DSMC_SHEAR_DT if dt is None else dt, "dt")
        if self.dt > config.DSMC_MAX_DT:
            raise ValueError(f"dt = {self.dt:g} mean free times is too large for the collision rate "
                             f"(at most {config.DSMC_MAX_DT:g})")
        self.per_cell = check_int(config.DSMC_SHEAR_PER_CELL if per_cell is None else per_cell, "per_cell",
                                  config.DSMC_MIN_PER_CELL)
        self.replicas = check_int(config.DSMC_SHEAR_REPLICAS if replicas is None else replicas, "replicas", 1)
        self.seed = check_seed(seed)
        self.modes = check_int(modes, "modes", 1)
        self.density = check_positive(density, "density")
        self.sigma = check_positive(sigma, "sigma")
        self.mass = check_positive(mass, "mass")
        self.batch = check_int(config.DSMC_BATCH if batch is None else batch, "batch", 1)
        set_threads(threads)
        self.elastic = self.delta == 0.0
        if temperature is None:
            temperature = 1.0 if self.elastic else steady_state(self.alpha, self.dim).temperature(self.delta,
                                                                                                   self.mass)
        self.T_ref = check_positive(temperature, "temperature")
        d = self.dim
        self.ell = mean_free_path(self.density, self.sigma, d)
        self.tau = 1.0 / (frequency_constant(d) * self.density * self.sigma ** (d - 1)
                          * math.sqrt(2.0 * self.T_ref / self.mass))
        self.length = 2.0 * math.pi / self.k_l * self.ell
        self.k = 2.0 * math.pi / self.length
        self.n_cells = max(1, int(round(self.length / (cell * self.ell))))
        if self.n_cells < 8:
            raise ValueError(f"cell = {cell:g} gives {self.n_cells} cells across the box; at least 8 are needed "
                             f"(smaller cell or k_l)")
        if self.modes > self.n_cells // 4:
            raise ValueError(f"modes = {self.modes} is not resolved by {self.n_cells} cells (at most n_cells/4)")
        self.cell_asked = cell
        self.cell = self.length / self.n_cells / self.ell
        self.n = self.n_cells * self.per_cell
        self.per = max(1, int(round(check_positive(sample_every, "sample_every") / self.dt)))
        self.pair_rate = self.density * beta(d) * self.sigma ** (d - 1) / self.per_cell  # Bird: n sigma_T/<N_c>
        self.dt_phys = self.dt * self.tau
        self.v_ref = math.sqrt(2.0 * self.T_ref / self.mass)
        self._width = K.slab_record_width(d, self.modes)
        check_memory(2 * self.replicas * self.n * (d + 1) * 8 * 2, "replicas")
        self._xb = np.empty((self.replicas, self.n))
        self._vb = np.empty((self.replicas, self.n, d))
        st = self.initial_state()
        self.x, self.v = st["x"], st["v"]
        self.step = 0

    # ----------------------------------------------------------------------- description
    def parameters(self) -> dict:
        """What defines the run (checked on resume)."""
        return {"kernel": KERNEL_VERSION, "alpha": self.alpha, "delta": self.delta, "dim": self.dim,
                "k_l": self.k_l, "cell": self.cell, "cell_asked": self.cell_asked, "dt": self.dt,
                "per_cell": self.per_cell, "n_cells": self.n_cells, "replicas": self.replicas, "seed": self.seed,
                "modes": self.modes, "sample_every": self.per, "temperature": self.T_ref,
                "density": self.density, "sigma": self.sigma, "mass": self.mass}

    def __repr__(self):
        return (f"SlabDSMC(alpha={self.alpha:g}, delta={self.delta:g}, dim={self.dim}, k_l={self.k_l:g}, "
                f"cell={self.cell:.4g}, dt={self.dt:g}, N={self.n} ({self.n_cells} cells) x {self.replicas}, "
                f"step={self.step})")

    def initial_state(self) -> dict:
        """Uniform positions, a Maxwellian at T_ref (zero mean), keyed by the seed."""
        x = np.empty((self.replicas, self.n))
        v = np.empty((self.replicas, self.n, self.dim))
        K.init_positions(x, self.seed, self.length, 0)
        K.init_velocities(v, self.seed, 0, 0)
        v *= math.sqrt(self.T_ref / self.mass)
        return {"x": x, "v": v}

    def steps(self, mean_free_times: float) -> int:
        """The whole number of sampling intervals covering ``mean_free_times`` (in steps)."""
        return self.per * int(math.ceil(float(mean_free_times) / (self.dt * self.per) - 1e-9))

    # -------------------------------------------------------------------------- dynamics
    def advance_arrays(self, x, v, step0, n_steps, rec=None):
        """Advance the state arrays (x, v) in place by ``n_steps`` (a multiple of the sampling interval) from
        step ``step0``; records into ``rec`` (R, n_steps // sample_every, W) if given."""
        if n_steps <= 0:
            return
        if n_steps % self.per or step0 % self.per:
            raise ValueError(f"steps must be multiples of the sampling interval ({self.per} steps)")
        if rec is None:
            rec = np.empty((self.replicas, n_steps // self.per, self._width))
        K.slab_chunk(x, v, self._xb, self._vb, self.seed, step0, n_steps, self.per, 0, self.alpha, self.delta,
                     self.length, self.n_cells, self.pair_rate, self.dt_phys, self.k, self.modes, self.batch,
                     rec, config.DSMC_IN_CACHE_BYTES)

    def advance(self, n_steps) -> SlabSamples:
        """Advance the held state by ``n_steps`` steps (a multiple of the sampling interval); returns the
        records of those steps."""
        n_steps = check_int(n_steps, "n_steps", 0)
        rec = np.zeros((self.replicas, n_steps // self.per, self._width))
        t0 = self.step * self.dt
        self.advance_arrays(self.x, self.v, self.step, n_steps, rec)
        self.step += n_steps
        return self.samples(rec, t0)

    def perturb(self, wave, amplitude=None, mode=1, quiet=True, x=None, v=None):
        """Impose a :class:`Wave` (or ``kind, amplitude, mode, quiet``) on every replica of the held state (or
        of the arrays ``x``, ``v``; replica r of them is replica r of the run)."""
        if not isinstance(wave, Wave):
            wave = Wave(wave, amplitude, mode, quiet)
        if wave.mode > self.modes and wave.mode > 0:
            raise ValueError(f"mode {wave.mode} is not probed (modes = {self.modes})")
        x = self.x if x is None else x
        v = self.v if v is None else v
        flipped = Wave(wave.kind, -wave.amplitude, wave.mode, wave.quiet)
        for r in range(x.shape[0]):
            _perturb_replica(x[r], v[r], flipped if wave.alternate and r % 2 else wave, self.k, self.length,
                             self.v_ref)

    def probe(self) -> SlabSamples:
        """The slab record of the held state now (one sample; pre- and post-collision sums coincide, the
        collision entries are zero)."""
        rec = np.zeros((self.replicas, 1, self._width))
        cs = np.empty(self.n)
        sn = np.empty(self.n)
        pp = np.empty((K.PROBE_ROWS, 2 * K.PROBE_BLOCK))
        for r in range(self.replicas):
            K._phases(self.x[r], self.k, cs, sn, 0, self.n)
            K._probe(self.v[r], cs, sn, rec[r, 0], self.modes, True, 0, self.n, pp)
            K._probe(self.v[r], cs, sn, rec[r, 0], self.modes, False, 0, self.n, pp)
        return self.samples(rec, self.step * self.dt - self.per * self.dt)

    def samples(self, rec, t0=0.0) -> SlabSamples:
        return SlabSamples(rec, self.dim, self.modes, self.n, self.tau, self.dt, self.per, self.k, self.mass,
                           self.density, self.sigma, t0)

    # -------------------------------------------------------------------------- protocol
    def run(self, n_steps, schedule=(), *, kind="dsmc.slab", extra_parameters=None, checkpoint=None,
            resume=False, max_chunks=None, progress=False, callback=None, chunk_steps=None, desc=None,
            observers=()):
        """Run ``n_steps`` steps from the *initial state* with the waves of ``schedule`` ((step, Wave or
        [Waves]) pairs, imposed at the start of that step) through :func:`deltagas.runner.run`:
        checkpoints, bit-identical resume, progress.  Returns (SlabSamples of the whole run, RunStatus); the
        held state becomes the final one.

        ``observers``: :class:`deltagas.particles.Observer` objects (e.g.
        :class:`deltagas.particles.trajectory.SlabTrajectory`), bound with ``tau`` = 1 (their ``every`` in mean
        free times) and shown a :class:`SlabState` after every multiple of their ``stride`` (the run stops
        there; its numbers do not change); they keep no arrays in the checkpoint."""
        n_steps = self.steps(check_int(n_steps, "n_steps", 1) * self.dt)
        events = {}
        for step, waves in schedule:
            step = check_int(step, "schedule step", 0)
            if step % self.per:
                raise ValueError(f"schedule step {step} is not a multiple of the sampling interval ({self.per})")
            events.setdefault(step, []).extend(waves if isinstance(waves, (list, tuple)) else [waves])
        n_samples = n_steps // self.per
        check_memory(self.replicas * n_samples * self._width * 8 + 4 * self.replicas * self.n * (self.dim + 1) * 8,
                     "replicas")
        if chunk_steps is None:
            chunk = self.per * max(1, int(config.DSMC_CHUNK_COLLISIONS / (0.5 * self.n * self.replicas * self.dt
                                                                          * self.per)))
        else:
            chunk = self.per * max(1, -(-check_int(chunk_steps, "chunk_steps", 1) // self.per))
        params = dict(self.parameters(), n_steps=n_steps,
                      schedule=[[s, [[w.kind, w.amplitude, w.mode, w.quiet, w.alternate] for w in ws]]
                                for s, ws in sorted(events.items())], **(extra_parameters or {}))
        ev_steps = sorted(events)
        from ..particles import observers as _observers

        obs = _observers.attach(observers, _RunView(kind, params, self.dt, n_steps, self.per), 1.0)
        for o in obs:
            if o.stride % self.per:
                raise ValueError(f"observer {o.name}: stride {o.stride} is not a multiple of the sampling "
                                 f"interval ({self.per} steps)")
        begun = []

        def init():
            st = self.initial_state()
            st["rec"] = np.zeros((self.replicas, n_samples, self._width))
            return st

        def advance(arrays, s0, ns):
            end = s0 + ns
            if not begun:  # the first step of this call (0, or the checkpoint's)
                begun.append(s0)
                for o in obs:
                    o.begin(SlabState(self, arrays["x"], arrays["v"], s0), s0)
            while s0 < end:
                for w in events.get(s0, ()):
                    self.perturb(w, x=arrays["x"], v=arrays["v"])
                nxt = min([e for e in ev_steps if e > s0] + [(s0 // o.stride + 1) * o.stride for o in obs] + [end])
                self.advance_arrays(arrays["x"], arrays["v"], s0, nxt - s0,
                                    arrays["rec"][:, s0 // self.per:nxt // self.per])
                s0 = nxt
                for o in obs:
                    if s0 % o.stride == 0:
                        o.observe(SlabState(self, arrays["x"], arrays["v"], s0), s0, True)

        try:
            arrays, status = run_arrays(kind, params, n_steps, chunk, init, advance, ("x", "v"),
                                        checkpoint=checkpoint, resume=resume, every_s=config.DSMC_CHECKPOINT_SECONDS,
                                        max_chunks=max_chunks, progress=progress,
                                        desc=desc or f"dsmc slab alpha={self.alpha:g}", callback=callback)
        finally:
            for o in obs:
                o.close()
        self.x, self.v = arrays["x"].copy(), arrays["v"].copy()
        self.step = status.step
        return self.samples(arrays["rec"][:, :status.step // self.per]), status
