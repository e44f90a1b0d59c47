"""Fourier probes of hydrodynamic (or particle) fields, mode projections and decay-rate fits with error bars.

A *probe* is a wave vector k = 2 pi (m_x/L_x, m_y/L_y) of a periodic box.  Its Fourier coefficients

    c_n = < (n/n_H - 1) e^{-i k.r} >,  c_par = < u.k_hat e^{-i k.r} >/v0,  c_perp = < u.k_perp e^{-i k.r} >/v0,
    c_T = < (T/T_st - 1) e^{-i k.r} >

(averages over the box) are what the linear theory (:mod:`deltagas.hydro.modes`) evolves:
c_perp(t) = c_perp(0) exp(-nu_s k^2 t) and (c_n, c_par, c_T)(t) = exp(L(k) t) (c_n, c_par, c_T)(0).
Projections on the left eigenvectors of L(k) give the amplitude of each longitudinal mode, whose
logarithm is linear in t with slope lambda.  :func:`fit_exponential` fits it (rate and frequency, with
standard errors from the residuals); :func:`fit_replicas` does the same for noisy particle data given
as independent replicas (error bars from the replica spread, jackknife).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._results import ResultMixin
from .modes import LONGITUDINAL, ReferenceState, linear_modes, longitudinal_matrix


@dataclass(frozen=True)
class Probe:
    """A wave vector of the box: integer mode numbers, |k| in 1/l, unit vectors along and across k."""

    mode: tuple
    k: float
    k_hat: tuple
    k_perp: tuple

    @classmethod
    def from_mode(cls, mode, lengths):
        m = np.zeros(2)
        m[: len(mode)] = mode
        L = np.ones(2)
        L[: len(lengths)] = lengths
        kv = 2.0 * math.pi * m / L
        k = float(np.hypot(*kv))
        if k == 0.0:
            raise ValueError("a probe needs a nonzero mode vector")
        kh = kv / k
        return cls(tuple(int(v) for v in mode), k, (float(kh[0]), float(kh[1])), (float(-kh[1]), float(kh[0])))

    def kvec(self):
        return self.k * np.array(self.k_hat)

    def phase(self, coords):
        """exp(-i k.r) on the grid (coords: tuple of broadcastable coordinate arrays)."""
        kv = self.kvec()
        arg = kv[0] * coords[0]
        if len(coords) > 1:
            arg = arg + kv[1] * coords[1]
        return np.exp(-1j * arg)

    def coefficients(self, phase, dn, ux, uy, dT) -> np.ndarray:
        """(c_n, c_par, c_perp, c_T) of fields given as relative density/temperature deviations and
        velocities in v0."""
        kx, ky = self.k_hat
        upar = ux * kx + uy * ky
        uperp = -ux * ky + uy * kx
        return np.array([np.mean(f * phase) for f in (dn, upar, uperp, dT)])


# ---------------------------------------------------------------------------------- fits
@dataclass
class Fit(ResultMixin):
    """Fit of a complex (or real) amplitude a(t) ~ A exp(lambda t): rate = Re lambda, frequency =
    Im lambda, with standard errors; ``n`` points, ``rms`` residual of ln|a|."""

    rate: float
    rate_err: float
    frequency: float
    frequency_err: float
    n: int
    rms: float
    method: str = "loglinear"


def _linfit(t, y):
    A = np.vstack([np.ones_like(t), t]).T
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    dof = max(t.size - 2, 1)
    s2 = float(res @ res) / dof
    cov = s2 * np.linalg.inv(A.T @ A)
    return float(coef[1]), math.sqrt(max(cov[1, 1], 0.0)), math.sqrt(s2)


def fit_exponential(t, a, t_min: float | None = None, t_max: float | None = None, floor: float = 0.0) -> Fit:
    """Fit ln|a(t)| and arg a(t) (unwrapped) linearly in t on [t_min, t_max], where |a| > floor."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a)
    m = np.ones(t.size, dtype=bool)
    if t_min is not None:
        m &= t >= t_min
    if t_max is not None:
        m &= t <= t_max
    m &= np.abs(a) > floor
    if np.count_nonzero(m) < 3:
        raise ValueError("need at least 3 points with |a| above the floor to fit a decay rate")
    tt, aa = t[m], a[m]
    rate, rate_err, rms = _linfit(tt, np.log(np.abs(aa)))
    if np.iscomplexobj(aa):
        freq, freq_err, _ = _linfit(tt, np.unwrap(np.angle(aa)))
    else:
        freq, freq_err = 0.0, 0.0
    return Fit(rate, rate_err, freq, freq_err, int(tt.size), rms)


def fit_complex_exponential(t, a, t_min: float | None = None, t_max: float | None = None) -> Fit:
    """Nonlinear least squares of a complex amplitude a(t) = A exp(lambda t) (real and imaginary parts,
    equal weights), started from :func:`fit_exponential`.  Unlike the log-linear fit it is unbiased where
    |a| approaches the noise (the log of a noisy number is not).  Errors from the Jacobian scaled by the
    residuals (use :func:`fit_replicas` for honest error bars on correlated data)."""
    from scipy.optimize import least_squares

    t = np.asarray(t, dtype=float)
    a = np.asarray(a, dtype=complex)
    m = np.ones(t.size, dtype=bool)
    if t_min is not None:
        m &= t >= t_min
    if t_max is not None:
        m &= t <= t_max
    if np.count_nonzero(m) < 4:
        raise ValueError("need at least 4 points to fit a complex exponential")
    tt, aa = t[m], a[m]
    g = fit_exponential(tt, aa)
    A0 = aa[0] * np.exp(-(g.rate + 1j * g.frequency) * tt[0])

    def res(p):
        z = (p[0] + 1j * p[1]) * np.exp((p[2] + 1j * p[3]) * tt) - aa
        return np.concatenate([z.real, z.imag])

    sol = least_squares(res, [A0.real, A0.imag, g.rate, g.frequency], x_scale="jac")
    J = sol.jac
    dof = max(2 * tt.size - 4, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    try:
        cov = np.linalg.inv(J.T @ J) * s2
        err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    except np.linalg.LinAlgError:
        err = np.full(4, math.nan)
    return Fit(float(sol.x[2]), float(err[2]), float(sol.x[3]), float(err[3]), int(tt.size), math.sqrt(s2),
               "complex_nls")


def fit_damped_cosine(t, y, sigma=None, guess=None) -> Fit:
    """Least-squares fit of a real signal y = A exp(r t) cos(w t + phi) (+ nothing else) with
    ``scipy.optimize.curve_fit``; errors from the covariance (scaled by the residuals unless
    ``sigma`` is given)."""
    from scipy.optimize import curve_fit

    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)

    def f(tt, A, r, w, phi):
        return A * np.exp(r * tt) * np.cos(w * tt + phi)

    p0 = guess if guess is not None else (float(y[0]) or 1.0, -1.0 / max(t[-1], 1e-300), 0.0, 0.0)
    popt, pcov = curve_fit(f, t, y, p0=p0, sigma=sigma, absolute_sigma=sigma is not None, maxfev=20000)
    err = np.sqrt(np.clip(np.diag(pcov), 0.0, None))
    res = y - f(t, *popt)
    return Fit(float(popt[1]), float(err[1]), abs(float(popt[2])), float(err[2]), int(t.size),
               float(np.sqrt(np.mean(res**2))), "damped_cosine")


def fit_replicas(t, a, fitter=fit_exponential, **kw) -> Fit:
    """Decay rate of the replica mean of a(t) (shape (n_rep, nt)), with jackknife error bars over
    the replicas (the honest error for noisy, time-correlated particle data)."""
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[0] < 2:
        raise ValueError("a must have shape (n_replicas >= 2, n_times)")
    n = a.shape[0]
    full = fitter(t, a.mean(axis=0), **kw)
    jk = [fitter(t, np.delete(a, i, axis=0).mean(axis=0), **kw) for i in range(n)]
    r = np.array([f.rate for f in jk])
    w = np.array([f.frequency for f in jk])
    fac = (n - 1) / n
    return Fit(full.rate, math.sqrt(fac * np.sum((r - r.mean()) ** 2)), full.frequency,
               math.sqrt(fac * np.sum((w - w.mean()) ** 2)), full.n, full.rms, full.method + "+jackknife")


# ------------------------------------------------------------------------- mode projections
def mode_amplitudes(ref: ReferenceState, k: float, c) -> dict:
    """Amplitudes of the shear and the three longitudinal modes in probe coefficients c (nt, 4)
    ordered (c_n, c_par, c_perp, c_T): w_mode^H (c_n, c_par, c_T) and c_perp."""
    c = np.atleast_2d(np.asarray(c, dtype=complex))
    lm = linear_modes(ref.alpha, ref.dim, np.geomspace(min(1e-4, k / 2), k, 60), reference=ref)
    out = {"shear": c[:, 2]}
    lon = c[:, [0, 1, 3]]
    for name in LONGITUDINAL:
        w = lm.left[name][-1]
        out[name] = lon @ np.conj(w)
    return out


def linear_prediction(ref: ReferenceState, k: float, c0, t) -> np.ndarray:
    """The probe coefficients (nt, 4) that the linear theory predicts from c0 = c(t=0)."""
    import scipy.linalg

    c0 = np.asarray(c0, dtype=complex)
    t = np.asarray(t, dtype=float)
    A = longitudinal_matrix(k, ref)
    w, V = np.linalg.eig(A)
    Vi = np.linalg.inv(V)
    lon0 = c0[[0, 1, 3]]
    out = np.empty((t.size, 4), dtype=complex)
    coeff = Vi @ lon0
    for i, ti in enumerate(t):
        out[i, [0, 1, 3]] = V @ (np.exp(w * ti) * coeff)
    out[:, 2] = c0[2] * np.exp(-ref.nu_s * k * k * t)
    # guard against an ill-conditioned eigenbasis (exceptional points): fall back to expm
    if np.linalg.cond(V) > 1e8:
        for i, ti in enumerate(t):
            out[i, [0, 1, 3]] = scipy.linalg.expm(A * ti) @ lon0
    return out


def _window_end(t, a, window, scale=None):
    """The first time at which |a| has dropped below ``window`` times ``scale`` (default |a(0)|): the end
    of the fit window (at least 5 points)."""
    ref = abs(a[0]) if scale is None else scale
    below = np.nonzero(np.abs(a) < window * ref)[0]
    if not below.size:
        return None
    return float(t[max(int(below[0]), min(5, t.size - 1))])


def mode_fits(ref: ReferenceState, probe: Probe, t, c, rel_floor: float = 1e-3, window: float = 1e-2) -> dict:
    """Fit each mode present in the probe history (weight above ``rel_floor`` of the largest) and set
    it beside the linear eigenvalue.  Each mode is fitted while its amplitude exceeds ``window`` times
    the largest initial mode amplitude (two decades by default): below that, the leakage of the other
    modes into its projection (O(A^2) nonlinear couplings, O(h^2) discretisation differences of the
    eigenvectors), not the mode itself, would be fitted.
    Returns {mode: {fit, linear, rel_err_rate, rel_err_frequency, ...}}."""
    amps = mode_amplitudes(ref, probe.k, c)
    w0 = {n: abs(a[0]) for n, a in amps.items()}
    top = max(w0.values()) or 1.0
    lm = linear_modes(ref.alpha, ref.dim, np.geomspace(min(1e-4, probe.k / 2), probe.k, 60), reference=ref)
    out = {}
    for name, a in amps.items():
        if w0[name] < rel_floor * top:
            continue
        lam = complex(lm.eigenvalues[name][-1])
        try:
            f = fit_exponential(t, a, t_max=_window_end(t, a, window, top), floor=1e-14 * top)
        except ValueError:
            continue
        out[name] = {
            "fit": f.as_dict(),
            "linear": {"rate": lam.real, "frequency": lam.imag},
            "rel_err_rate": (f.rate - lam.real) / abs(lam.real) if lam.real else math.nan,
            "rel_err_frequency": ((f.frequency - lam.imag) / abs(lam.imag))
            if abs(lam.imag) > 1e-9 * abs(lam) else None,
            "abs_err_frequency": f.frequency - lam.imag,
            "initial_amplitude": float(w0[name]),
        }
    return out
