"""Observables of the event-driven MD and the references they are compared with.

Velocity moments: :func:`temperature` (2.16), :func:`a2` (the fourth cumulant, the first Sonine coefficient).

Collisional quantities (from the engine's counters over an interval t): the collision frequency per
particle nu = 2 N_coll / (N t) and the pressure from the collision virial,

    P = n T + (1 / (d V t)) sum_coll m dv_1 . r_12,                                    (virial)

where dv_1 is the velocity change of particle 1 and r_12 = sigma sigma_hat its position relative to 2 at
contact: the momentum carried across contact.  With (2.7), m dv_1 . r_12 = m sigma [(1 + alpha)/2 |g_n| +
Delta]: the Delta kick transfers momentum too, and no energy argument (elastic: m g_n^2 ...) may be used.

Enskog references (collision frequency nu = chi nu_B, P/(nT) with the Delta term, chi and Z of the
Henderson and Carnahan-Starling equations of state) are kinetic theory and live in :mod:`deltagas.theory.gas`;
they are re-exported here for the MD code.  The runs measure G = <g>/<g>_M directly
(:func:`relative_speed_ratio`).

Transverse current (Soto, Risso & Brito): for k = 2 pi m / L_a along axis a and a velocity component b != a,

    j(k, t) = sum_i v_i,b exp(-i k x_i,a),    C(k, t) = Re <j(k, t) j(k, 0)*> / N  ~  C(k, 0) exp(-eta k^2 t / rho),

so each wave number gives eta(k) = rho Gamma(k) / k^2 (rho = m n) and eta = lim eta(k) for k -> 0.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_dim
from ..theory.gas import (  # noqa: F401  (re-exported: the references of the MD observables)
    boltzmann_collision_frequency,
    chi_carnahan_starling,
    chi_eos,
    chi_from_collision_frequency,
    chi_from_pressure,
    chi_henderson,
    enskog_self_diffusion,
    enskog_viscosity_ratio,
    enskog_z,
    pressure_factor,
    z_carnahan_starling,
    z_eos,
    z_henderson,
)


# ------------------------------------------------------------------------------ velocity moments
def temperature(velocities, mass=1.0) -> float:
    """Granular temperature T = m <V^2> / d with V = v - <v> (2.16)."""
    v = np.asarray(velocities, dtype=float)
    V = v - v.mean(axis=0)
    return mass * float(np.mean(np.sum(V * V, axis=1))) / v.shape[1]


def relative_speed_ratio(velocities, n_pairs=20000, rng=None) -> float:
    """G = <|v_i - v_j|> over pairs of distinct particles divided by its Maxwellian value at the same
    temperature, (4 T / m)^(1/2) Gamma((d+1)/2) / Gamma(d/2): the factor by which the actual velocity
    distribution changes the Boltzmann collision frequency (1 - a2/16 in the first Sonine approximation).
    Estimated from ``n_pairs`` random pairs (all pairs if there are fewer)."""
    v = np.asarray(velocities, dtype=float)
    n, d = v.shape
    V = v - v.mean(axis=0)
    t_over_m = float(np.mean(np.sum(V * V, axis=1))) / d
    if n * (n - 1) // 2 <= n_pairs:
        i, j = np.triu_indices(n, k=1)
    else:
        rng = np.random.default_rng(0) if rng is None else rng
        i = rng.integers(0, n, n_pairs)
        j = (i + rng.integers(1, n, n_pairs)) % n  # j != i
    g = float(np.mean(np.linalg.norm(v[i] - v[j], axis=1)))
    return g / (math.sqrt(4 * t_over_m) * math.gamma((d + 1) / 2) / math.gamma(d / 2))


def a2(velocities) -> float:
    """First Sonine coefficient a2 = d/(d+2) <V^4>/<V^2>^2 - 1 (zero for a Maxwellian)."""
    v = np.asarray(velocities, dtype=float)
    d = v.shape[1]
    V2 = np.sum((v - v.mean(axis=0)) ** 2, axis=1)
    return d / (d + 2) * float(np.mean(V2 * V2)) / float(np.mean(V2)) ** 2 - 1.0


# ------------------------------------------------------------------------------ transverse current
def transverse_modes(dim, modes):
    """The (axis a, component b, m) triples of the transverse currents: k = 2 pi m / L_a along a, velocity
    component b != a; d (d - 1) triples per m."""
    d = check_dim(dim)
    out = []
    for m in modes:
        if int(m) != m or m < 1:
            raise ValueError(f"modes must be positive integers, got {m!r}")
        for a in range(d):
            for b in range(d):
                if b != a:
                    out.append((a, b, int(m)))
    return out


def transverse_currents(positions, velocities, box, modes):
    """j(k, t) = sum_i v_i,b exp(-i k x_i,a) for every (a, b, m) of :func:`transverse_modes` (complex)."""
    pos = np.asarray(positions, dtype=float)
    vel = np.asarray(velocities, dtype=float)
    d = pos.shape[1]
    box = np.broadcast_to(np.asarray(box, dtype=float), (d,))
    ms = sorted({int(m) for m in modes})
    mmax = ms[-1]
    out = []
    phases = {}
    for a in range(d):
        e1 = np.exp(-2j * np.pi * pos[:, a] / box[a])
        p = np.ones_like(e1)
        for m in range(1, mmax + 1):
            p = p * e1
            if m in ms:
                phases[a, m] = p
    for a, b, m in transverse_modes(d, modes):
        out.append(np.dot(vel[:, b], phases[a, m]))
    return np.array(out)


def time_correlation(series, max_lag):
    """C(tau) = Re <x(s + tau) x(s)*> averaged over all time origins s, for tau = 0..max_lag samples, each
    column separately (FFT, zero-padded: no wrap-around)."""
    x = np.asarray(series)
    if x.ndim == 1:
        x = x[:, None]
    s = x.shape[0]
    max_lag = int(min(max_lag, s - 1))
    nfft = 1 << int(math.ceil(math.log2(2 * s)))
    f = np.fft.fft(x, n=nfft, axis=0)
    acf = np.fft.ifft(f * np.conj(f), axis=0)[:max_lag + 1].real
    return acf / (s - np.arange(max_lag + 1))[:, None]


def fit_decay(t, c, t_min, t_max):
    """Least-squares fit of c(t) = A exp(-Gamma t) on t_min <= t <= t_max; returns (Gamma, A)."""
    from scipy.optimize import curve_fit

    t = np.asarray(t, dtype=float)
    c = np.asarray(c, dtype=float)
    sel = (t >= t_min) & (t <= t_max)
    if sel.sum() < 3:
        raise ValueError("fewer than 3 points in the fit window; sample more often")
    ts, cs = t[sel], c[sel]
    pos = cs > 0
    g0 = 1.0 / max(t_max, 1e-300)
    if pos.sum() >= 2:
        p = np.polyfit(ts[pos], np.log(cs[pos]), 1)
        g0, a0 = max(-p[0], 1e-12), math.exp(p[1])
    else:
        a0 = max(cs[0], 1e-12)
    try:
        (a, g), _ = curve_fit(lambda tt, a, g: a * np.exp(-g * tt), ts, cs, p0=(a0, g0), maxfev=10000)
    except RuntimeError:  # pragma: no cover - noisy block
        g, a = g0, a0
    return float(g), float(a)


# ------------------------------------------------------------------------------ mean-square displacement
class MeanSquareDisplacement:
    """Mean-square displacement <|r(t0 + tau) - r(t0)|^2> on a grid of sampling instants, averaged over
    time origins (one every ``origin_every`` samples) and particles.  Feed it unwrapped positions at equal
    time steps with :meth:`add`; its state is a dict of arrays (checkpointable)."""

    def __init__(self, max_lag, origin_every=1, n=None, dim=None, state=None):
        self.max_lag = int(max_lag)
        self.origin_every = int(origin_every)
        if self.max_lag < 1 or self.origin_every < 1:
            raise ValueError("max_lag and origin_every must be >= 1")
        self.n_orig = self.max_lag // self.origin_every + 1
        if state is not None:
            self.sum = np.array(state["msd_sum"])
            self.count = np.array(state["msd_count"])
            self.origins = np.array(state["msd_origins"])
            self.start = np.array(state["msd_start"])
            self.step = int(state["msd_step"])
        else:
            self.sum = np.zeros(self.max_lag + 1)
            self.count = np.zeros(self.max_lag + 1, dtype=np.int64)
            self.origins = np.zeros((self.n_orig, n, dim))
            self.start = np.full(self.n_orig, -1, dtype=np.int64)
            self.step = 0

    def add(self, unwrapped):
        r = np.asarray(unwrapped, dtype=float)
        s = self.step
        if s % self.origin_every == 0:
            slot = (s // self.origin_every) % self.n_orig
            self.origins[slot] = r
            self.start[slot] = s
        for k in range(self.n_orig):
            st = self.start[k]
            if st < 0:
                continue
            lag = s - st
            if lag <= self.max_lag:
                self.sum[lag] += float(np.mean(np.sum((r - self.origins[k]) ** 2, axis=1)))
                self.count[lag] += 1
        self.step += 1

    def state(self):
        return {"msd_sum": self.sum, "msd_count": self.count, "msd_origins": self.origins, "msd_start": self.start,
                "msd_step": np.array(self.step)}

    def msd(self):
        """(lags in samples, MSD) where measured."""
        ok = self.count > 0
        lags = np.arange(self.max_lag + 1)[ok]
        return lags, self.sum[ok] / self.count[ok]

    def diffusion(self, dt, dim):
        """D from the slope of MSD(t) over the second half of the lags, MSD ~ 2 d D t."""
        lags, m = self.msd()
        sel = lags >= lags.max() / 2
        if sel.sum() < 2:
            return float("nan")
        slope = np.polyfit(lags[sel] * dt, m[sel], 1)[0]
        return float(slope / (2 * dim))
