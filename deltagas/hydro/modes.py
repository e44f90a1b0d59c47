"""Linear hydrodynamics of the homogeneous steady state: Fourier modes, eigenvectors, stability.

Linearising (2.17)-(2.19) with (2.26), (2.27) and (3.1) about n = n_H, u = 0, T = T_st
(zeta^(0)(n_H, T_st) = 0, (4.1)) and writing every perturbation as exp(i k.r + lambda t):

* units: lengths in l = 1/(n_H sigma^(d-1)), rates in nu = n_H sigma^(d-1) v0(T_st) (the frequency unit of
  (2.34)), velocities in v0 = (2 T_st/m)^(1/2) = l nu;  fields delta n/n_H, delta u/v0, delta T/T_st;
* the reduced transport coefficients at Delta*_st (c_eta, c_kappa: :mod:`deltagas.hydro.closure`)

  ========  ======================================================  ===================================================
  nu_s      c_eta eta_bar                                           kinematic shear viscosity eta/(m n_H l v0)
  nu_l      2 (d-1)/d nu_s + nu_b                                   longitudinal viscosity, from (2.26)
  D         (2/d) c_kappa kappa_bar                                 heat diffusion, (2/(n d)) kappa k^2 in (2.19)
  M         (2/d) c_kappa mu_bar                                    density -> temperature coupling, (2/(n d)) mu k^2
  b         2 Z/d + zeta_1                                          pressure work plus the Euler term (3.1)
  z_T       (T/nu) d zeta^(0)/dT = -(Delta*/2) d zeta0_bar/dDelta*  total derivative, reading R3
  z_n       (n/nu) d zeta^(0)/dn = e_n zeta0_bar(Delta*_st) = 0     e_n = n dln zeta^(0)/dn, 1 when dilute
  p_n, p_T  (1/T) dp/dn, (1/n) dp/dT                                of the theory's equation of state (1, 1 for p = nT)
  nu_b      c_eta eta_b_bar                                         kinematic bulk viscosity (0 in the dilute theory)
  ========  ======================================================  ===================================================

* transverse (shear) modes, d-1 of them: lambda = -nu_s k^2, i.e. -eta k^2/(m n_H) exactly;
* longitudinal modes (delta n, delta u_par, delta T), lambda v = L(k) v with

      L(k) = [[ 0,          -i k,              0                 ],
              [ -i k p_n/2, -nu_l k^2,         -i k p_T/2        ],
              [ -M k^2-z_n, -i k b,            -D k^2 - z_T      ]]

  (the 1/2 is T/(m v0^2); z_n = 0 at the steady state and is kept only for the bookkeeping), with
  nu_l = 2 (d-1)/d nu_s + nu_b and b = 2 Z/d + zeta_1 (Z = p/(nT)): a dense theory (docs/enskog.md) enters
  through its equation of state, its bulk viscosity and its coefficients, nothing else changes.

Two sound modes and a heat mode.  Because the temperature of the steady state is restored at the rate
z_T > 0, the heat mode is gapped (lambda -> -z_T at k -> 0) and, for k << z_T, sound is *isothermal*
(c = (T/m)^(1/2)) with attenuation Gamma_T = [nu_l + b/(2 z_T)]/2; for k >> z_T it is adiabatic,
c^2 = (1 + b) T/m = (d+2) T/(d m) + zeta_1 T/m.  The elastic limit alpha -> 1 sends Delta*_st and z_T to 0:
at any fixed k the modes tend to the sound and heat modes of the elastic hard-disk/sphere gas,
lambda = +-i c_s k - Gamma k^2 and -chi k^2, but the limits k -> 0 and alpha -> 1 do not commute.
alpha = 1 itself is the elastic gas (Delta = 0, any T): z_T = zeta_1 = mu = 0.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .. import config
from .._results import ResultMixin
from .._validation import check_alpha, check_dim, check_positive
from .._version import __version__
from ..theory import conductivity_unit, resolve_theory, viscosity_unit
from .closure import mean_free_path_ratio

REFERENCE_METHODS = ("normal", "closed")
LONGITUDINAL = ("sound+", "sound-", "heat")
MODE_NAMES = ("shear",) + LONGITUDINAL


# ------------------------------------------------------------------------ reference state
@dataclass
class ReferenceState(ResultMixin):
    """Reduced coefficients of the linearised equations at the homogeneous steady state.

    ``delta_star``, ``a2``, ``eta_bar``, ``kappa_bar``, ``mu_bar``, ``zeta1`` at Delta*_st;
    ``zeta0_bar`` the residual of (4.1); ``z_n`` = (n/nu) d zeta^(0)/dn, ``z_T`` = (T/nu) d zeta^(0)/dT;
    ``nu_s``, ``nu_l``, ``D``, ``M``, ``b`` the entries of L(k) (module docstring); ``c_isothermal`` and
    ``c_adiabatic`` the sound speeds in v0 units.  ``method``: ``"normal"`` (the normal solutions, as the
    nonlinear solver's closure) or ``"closed"`` (the seed's Sec. 4, a2 from (4.5)).
    """

    alpha: float
    dim: int
    delta_star: float
    a2: float
    eta_bar: float
    kappa_bar: float
    mu_bar: float
    zeta1: float
    zeta0_bar: float
    z_n: float
    z_T: float
    nu_s: float
    nu_l: float
    D: float
    M: float
    b: float
    c_isothermal: float
    c_adiabatic: float
    method: str
    formulas: str
    mean_free_path: float = 0.0  # elastic Boltzmann mean free path in units of l
    theory: dict = field(default_factory=dict)
    z: float = 1.0  # p / (n T)
    p_n: float = 1.0  # (1/T) dp/dn at fixed T
    p_T: float = 1.0  # (1/n) dp/dT at fixed n
    eta_bulk: float = 0.0  # bulk viscosity in eta0 units
    nu_b: float = 0.0  # c_eta eta_bulk
    phi: float = 0.0
    version: str = __version__

    _table_keys = ("alpha", "dim", "delta_star", "a2", "eta_bar", "kappa_bar", "mu_bar", "zeta1", "zeta0_bar",
                   "z_n", "z_T", "nu_s", "nu_l", "D", "M", "b", "c_isothermal", "c_adiabatic", "method",
                   "formulas")

    # small-k asymptotics (tested against the exact eigenvalues)
    def small_k(self) -> dict:
        """Leading small-k behaviour of the modes.

        alpha < 1 (k << z_T): sound +-i k c_T - Gamma_T k^2, Gamma_T = [nu_l + b/(2 z_T)]/2;
        heat -z_T - (D - b/(2 z_T)) k^2.  alpha = 1: sound +-i c_s k - Gamma k^2 with
        Gamma = [nu_l + D b/(1+b)]/2, heat -D k^2/(1+b)  (= -chi k^2, chi = kappa/(n c_p)).
        """
        pb = self.p_T * self.b
        if self.z_T > 0:
            g = 0.5 * (self.nu_l + pb / (2.0 * self.z_T))
            return {"sound_speed": self.c_isothermal, "sound_damping": g, "heat_gap": self.z_T,
                    "heat_k2": self.D - pb / (2.0 * self.z_T), "shear_k2": self.nu_s}
        g = 0.5 * (self.nu_l + self.D * pb / (self.p_n + pb))
        return {"sound_speed": self.c_adiabatic, "sound_damping": g, "heat_gap": 0.0,
                "heat_k2": self.D * self.p_n / (self.p_n + pb), "shear_k2": self.nu_s}


def _steady_values(theory, alpha, dim, method, sols=None):
    """Delta*_st, the moments and their slopes Delta* da_k/dDelta* there, and the reduced coefficients."""
    if method == "normal":
        sols = theory.normal_solutions(alpha, dim) if sols is None else sols
        x = sols.delta_star_st
        mom = {k: float(v) for k, v in sols.moments_at(x).items()}
        slopes = ({k: float(v) for k, v in sols.moment_slopes_at(x).items()} if x > 0
                  else {k: 0.0 for k in mom})
        vals = dict(eta=float(sols.eta(x)), kappa=float(sols.kappa(x)), mu=float(sols.mu(x)),
                    zeta1=float(sols.zeta1(x)), eta_bulk=float(sols.eta_bulk(x)))
        return x, mom, slopes, vals
    st = theory.steady_state(alpha, dim, "closed")
    x = st.delta_star
    slopes = {k: v * x for k, v in st.moment_slopes.items()}
    return x, dict(st.moments), slopes, dict(eta=st.eta, kappa=st.kappa, mu=st.mu, zeta1=st.zeta1,
                                             eta_bulk=st.eta_bulk)


def reference_state(alpha, dim: int = 2, formulas: str | None = None, method: str = "normal",
                    solutions=None, theory=None) -> ReferenceState:
    """The coefficients of the linearised equations at the homogeneous steady state of ``alpha``.

    alpha = 1 gives the elastic gas (Delta*_st = 0: z_T = zeta_1 = mu = 0, eta_bar = kappa_bar = 1).
    ``solutions``: the :class:`~deltagas.theory.NormalSolutions` to use with ``method="normal"``
    (default: the robust ones of the theory), e.g. those of a solver's closure.  ``theory``: the theory
    (default ``FirstSonine(formulas)``).
    """
    alpha = check_alpha(alpha)
    dim = check_dim(dim)
    th = resolve_theory(theory, formulas)
    if method not in REFERENCE_METHODS:
        raise ValueError(f"method must be one of {REFERENCE_METHODS}, got {method!r}")
    if solutions is not None and (solutions.theory, solutions.alpha, solutions.dim) != (th, alpha, dim):
        raise ValueError("solutions were built for another (theory, alpha, dim)")
    x, mom, slopes, v = _steady_values(th, alpha, dim, method, solutions)
    z0 = float(th.zeta0_bar(alpha, x, mom, dim))
    z0s = float(th.zeta0_bar_slope(alpha, x, mom, slopes, dim))  # total slope, reading R3
    eos = {k: float(w) for k, w in th.equation_of_state(alpha, x, mom, slopes, dim).items()}
    ce, ck = viscosity_unit(dim), conductivity_unit(dim)
    nu_s = ce * v["eta"]
    nu_b = ce * v["eta_bulk"]
    b = 2.0 * eos["z"] / dim + v["zeta1"]  # pressure work p div u / (n T) and the Euler term (3.1)
    pn, pT = eos["p_n"], eos["p_T"]
    return ReferenceState(
        alpha=alpha, dim=dim, delta_star=float(x), a2=mom["a2"], eta_bar=v["eta"], kappa_bar=v["kappa"],
        mu_bar=v["mu"], zeta1=v["zeta1"], zeta0_bar=z0,
        z_n=eos["zeta0_n"] * z0,  # n d zeta^(0)/dn: zeta^(0) is proportional to n (2.34) (times chi(n) if dense)
        z_T=0.5 * z0 - 0.5 * z0s,  # T d/dT of n sigma^(d-1) v0(T) zeta0_bar(Delta*(T)), Delta* ~ T^(-1/2)
        nu_s=nu_s, nu_l=2.0 * (dim - 1) / dim * nu_s + nu_b,  # (2.26): div of the traceless stress, bulk
        D=2.0 / dim * ck * v["kappa"], M=2.0 / dim * ck * v["mu"], b=b,  # (2.19) with (2.27), (3.1)
        c_isothermal=math.sqrt(0.5 * pn), c_adiabatic=math.sqrt(0.5 * (pn + pT * b)),
        method=method, formulas=th.formulas, mean_free_path=mean_free_path_ratio(dim), theory=th.describe(),
        z=eos["z"], p_n=pn, p_T=pT, eta_bulk=v["eta_bulk"], nu_b=nu_b,
        phi=float(th.dense_values(alpha, x, mom, dim).get("phi", 0.0)),
    )


# ---------------------------------------------------------------------------- the matrices
def longitudinal_matrix(k: float, ref: ReferenceState) -> np.ndarray:
    """L(k) acting on (delta n/n, delta u_par/v0, delta T/T) (module docstring)."""
    k = float(k)
    ik = 1j * k
    return np.array([
        [0.0, -ik, 0.0],  # (2.17)
        [-0.5 * ik * ref.p_n, -ref.nu_l * k * k, -0.5 * ik * ref.p_T],  # (2.18) with (2.26), p(n, T)
        [-ref.M * k * k - ref.z_n, -ik * ref.b, -ref.D * k * k - ref.z_T],  # (2.19), (2.27), (3.1)
    ], dtype=complex)


def full_matrix(kvec, ref: ReferenceState) -> np.ndarray:
    """The linearised operator on (delta n/n, delta u_1..u_d / v0, delta T/T) for a wave vector ``kvec``
    (length <= d, padded with zeros), assembled component by component from (2.17)-(2.19) with (2.26),
    (2.27), (3.1) without splitting into longitudinal and transverse parts."""
    d = ref.dim
    kv = np.zeros(d)
    kv[: len(kvec)] = np.asarray(kvec, dtype=float)
    k2 = float(kv @ kv)
    A = np.zeros((d + 2, d + 2), dtype=complex)
    iu = slice(1, d + 1)
    # continuity: lambda dn = -i k.du
    A[0, iu] = -1j * kv
    # momentum: lambda du_a = -(i k_a/2)(p_n dn + p_T dT) - nu_s [k^2 du_a + (1 - 2/d) k_a (k.du)] - nu_b k_a (k.du)
    A[iu, 0] = -0.5j * kv * ref.p_n
    A[iu, d + 1] = -0.5j * kv * ref.p_T
    A[iu, iu] = -ref.nu_s * (k2 * np.eye(d) + (1.0 - 2.0 / d) * np.outer(kv, kv)) - ref.nu_b * np.outer(kv, kv)
    # temperature: lambda dT = -i b k.du - D k^2 dT - M k^2 dn - z_T dT - z_n dn
    A[d + 1, iu] = -1j * ref.b * kv
    A[d + 1, d + 1] = -ref.D * k2 - ref.z_T
    A[d + 1, 0] = -ref.M * k2 - ref.z_n
    return A


def _eig(A):
    w, vl, vr = scipy.linalg.eig(A, left=True, right=True)
    # normalise: right eigenvectors to unit norm with the largest component real positive; left so
    # that w_i^H v_i = 1
    for i in range(w.size):
        v = vr[:, i]
        j = int(np.argmax(np.abs(v)))
        v = v / np.linalg.norm(v) * (abs(v[j]) / v[j])
        vr[:, i] = v
        vl[:, i] = vl[:, i] / np.conj(np.vdot(vl[:, i], v))
    return w, vr, vl


def _initial_labels(w):
    """At the smallest k: heat = the most nearly real eigenvalue, sound+/- by the sign of Im."""
    order = np.argsort(np.abs(w.imag))
    h = int(order[0])
    rest = [i for i in range(3) if i != h]
    sp, sm = sorted(rest, key=lambda i: -w[i].imag)
    return {"sound+": sp, "sound-": sm, "heat": h}


# --------------------------------------------------------------------------------- results
@dataclass
class LinearModes(ResultMixin):
    """Eigenvalues (reduced rates lambda/nu) and eigenvectors of the linear modes on a grid of k (in 1/l).

    ``eigenvalues[name]`` (nk,) complex for name in ``shear``, ``sound+``, ``sound-``, ``heat``;
    ``eigenvectors[name]`` (nk, 3) right eigenvectors on (dn/n, du_par/v0, dT/T) (unit norm) and
    ``left[name]`` the left ones (w^H v = 1); the labels follow each mode continuously from the smallest k.
    """

    reference: ReferenceState
    k: np.ndarray
    eigenvalues: dict
    eigenvectors: dict
    left: dict
    version: str = __version__

    def as_dict(self) -> dict:
        from .._results import jsonable

        ev = {n: {"re": self.eigenvalues[n].real, "im": self.eigenvalues[n].imag} for n in MODE_NAMES}
        vec = {n: {"re": self.eigenvectors[n].real, "im": self.eigenvectors[n].imag} for n in LONGITUDINAL}
        return jsonable({"reference": self.reference, "k": self.k, "eigenvalues": ev, "eigenvectors": vec,
                         "verdict": self.verdict(), "version": self.version})

    def at(self, k: float) -> dict:
        """Eigenvalues at one k (computed exactly, labelled by continuity with the grid)."""
        k = check_positive(k, "k")
        i = int(np.argmin(np.abs(self.k - k)))
        w, vr, vl = _eig(longitudinal_matrix(k, self.reference))
        out = {"shear": complex(-self.reference.nu_s * k * k)}
        used = set()
        for name in LONGITUDINAL:
            ref = self.eigenvectors[name][i]
            j = max((j for j in range(3) if j not in used), key=lambda j: abs(np.vdot(ref, vr[:, j])))
            used.add(j)
            out[name] = complex(w[j])
        return out

    def verdict(self) -> dict:
        """Linear stability on the k grid: the largest Re lambda of each mode and overall."""
        per = {}
        for n in MODE_NAMES:
            r = self.eigenvalues[n].real
            i = int(np.argmax(r))
            per[n] = {"max_re": float(r[i]), "at_k": float(self.k[i]),
                      "max_re_over_k2": float(np.max(r / self.k**2))}
        # every mode but the gapped heat mode vanishes like k^2 at k -> 0, so the least stable mode is the
        # one with the largest Re lambda / k^2 (the slowest damping per k^2)
        worst = max(per, key=lambda n: per[n]["max_re_over_k2"])
        top = max(per, key=lambda n: per[n]["max_re"])
        return {"stable": all(v["max_re"] < 0 for v in per.values()), "least_stable_mode": worst,
                "max_re_over_k2": per[worst]["max_re_over_k2"], "max_re": per[top]["max_re"],
                "max_re_mode": top, "at_k": per[top]["at_k"], "modes": per,
                "k_range": [float(self.k[0]), float(self.k[-1])], "small_k": self.reference.small_k()}

    def dimensional(self, density: float, temperature: float, sigma: float = 1.0, mass: float = 1.0):
        """(k, {name: lambda}) in physical units for a reference state (n_H, T_st, sigma, m):
        k / l and lambda nu with l = 1/(n sigma^(d-1)), nu = n sigma^(d-1) (2T/m)^(1/2)."""
        n = check_positive(density, "density")
        T = check_positive(temperature, "temperature")
        sigma = check_positive(sigma, "sigma")
        mass = check_positive(mass, "mass")
        ell = 1.0 / (n * sigma ** (self.reference.dim - 1))
        nu = math.sqrt(2.0 * T / mass) / ell
        return self.k / ell, {n_: v * nu for n_, v in self.eigenvalues.items()}

    def table(self) -> str:
        r = self.reference
        lines = [f"linear modes of the homogeneous steady state: alpha = {r.alpha:g}, d = {r.dim}, "
                 f"{r.formulas} formulas, {r.method} coefficients",
                 "units: k in 1/l (l = 1/(n sigma^(d-1)); mean free path = %.4f l), rates in n sigma^(d-1) v0"
                 % r.mean_free_path, ""]
        lines += [ResultMixin.table(r), ""]
        sk = r.small_k()
        lines.append("small k: sound speed %.6g v0, sound damping %.6g k^2, heat gap %.6g, heat k^2 coef %.6g, "
                     "shear %.6g k^2" % (sk["sound_speed"], sk["sound_damping"], sk["heat_gap"], sk["heat_k2"],
                                         sk["shear_k2"]))
        lines.append("")
        lines.append(f"{'k':>10} " + " ".join(f"{n:>27}" for n in MODE_NAMES))
        idx = np.unique(np.linspace(0, self.k.size - 1, min(12, self.k.size)).astype(int))
        for i in idx:
            cells = [f"{self.eigenvalues[n][i].real:+.6e}{self.eigenvalues[n][i].imag:+.6e}j" for n in MODE_NAMES]
            lines.append(f"{self.k[i]:10.4g} " + " ".join(f"{c:>27}" for c in cells))
        v = self.verdict()
        lines += ["", "verdict: " + ("linearly STABLE" if v["stable"] else "linearly UNSTABLE")
                  + f" on k in [{v['k_range'][0]:.3g}, {v['k_range'][1]:.3g}]: max Re lambda = {v['max_re']:.4g} "
                  f"({v['max_re_mode']} at k = {v['at_k']:.4g}); least stable mode {v['least_stable_mode']} "
                  f"(max Re lambda/k^2 = {v['max_re_over_k2']:.4g})"]
        return "\n".join(lines)


def default_k_grid(k_max: float | None = None, nk: int | None = None) -> np.ndarray:
    """``nk`` wave numbers from 1e-4 to ``k_max`` (1/l), evenly spaced in log k (defaults
    ``config.HYDRO_MODES_K_MAX``, ``config.HYDRO_MODES_NK``)."""
    k_max = check_positive(config.HYDRO_MODES_K_MAX if k_max is None else k_max, "k_max")
    if k_max <= 1e-4:
        raise ValueError(f"k_max must exceed 1e-4 (the smallest k of the grid), got {k_max:g}")
    nk = config.HYDRO_MODES_NK if nk is None else nk
    if isinstance(nk, bool) or int(nk) != nk or nk < 2:
        raise ValueError(f"nk (grid points) must be an integer >= 2, got {nk!r}")
    return np.geomspace(1e-4, k_max, int(nk))


def linear_modes(alpha, dim: int = 2, k=None, formulas: str | None = None, method: str = "normal",
                 reference: ReferenceState | None = None, theory=None) -> LinearModes:
    """Eigenvalues and eigenvectors of the linearised hydrodynamic equations on a k grid (reduced units).

    Parameters
    ----------
    alpha, dim, formulas, method, theory
        The steady state (see :func:`reference_state`); ignored if ``reference`` is given.
    k : array, optional
        Increasing positive wave numbers in 1/l; default :func:`default_k_grid` (1e-4 ... 1).
    """
    ref = reference if reference is not None else reference_state(alpha, dim, formulas, method, theory=theory)
    ks = default_k_grid() if k is None else np.asarray(k, dtype=float).ravel()
    if ks.size == 0 or np.any(ks <= 0) or np.any(~np.isfinite(ks)):
        raise ValueError("k must be finite and > 0")
    if np.any(np.diff(ks) <= 0):
        raise ValueError("k must be strictly increasing")
    nk = ks.size
    vals = {n: np.empty(nk, dtype=complex) for n in MODE_NAMES}
    vecs = {n: np.empty((nk, 3), dtype=complex) for n in LONGITUDINAL}
    lefts = {n: np.empty((nk, 3), dtype=complex) for n in LONGITUDINAL}
    prev = None
    for i, k in enumerate(ks):
        w, vr, vl = _eig(longitudinal_matrix(k, ref))
        if prev is None:
            lab = _initial_labels(w)
        else:  # continuity: the permutation maximising the overlaps with the previous eigenvectors
            best, lab = -1.0, None
            for perm in itertools.permutations(range(3)):
                s = sum(abs(np.vdot(prev[n], vr[:, j])) for n, j in zip(LONGITUDINAL, perm))
                if s > best:
                    best, lab = s, dict(zip(LONGITUDINAL, perm))
        for n, j in lab.items():
            vals[n][i] = w[j]
            vecs[n][i] = vr[:, j]
            lefts[n][i] = vl[:, j]
        prev = {n: vecs[n][i] for n in LONGITUDINAL}
        vals["shear"][i] = -ref.nu_s * k * k  # -eta k^2/(m n): see full_matrix and the tests
    return LinearModes(ref, ks, vals, vecs, lefts)


# ------------------------------------------------------------------------ linear response
def propagate(ref: ReferenceState, k: float, c0, t) -> np.ndarray:
    """Linear evolution exp(L(k) t) c0 of a longitudinal Fourier amplitude c0 = (dn/n, du/v0, dT/T) at the
    reduced times ``t``; returns (nt, 3)."""
    A = longitudinal_matrix(k, ref)
    c0 = np.asarray(c0, dtype=complex)
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.array([scipy.linalg.expm(A * ti) @ c0 for ti in t])


# -------------------------------------------------------------------------- stability verdict
@dataclass
class StabilityRow(ResultMixin):
    alpha: float
    dim: int
    delta_star: float
    z_T: float
    mu_bar: float
    zeta1: float
    sound_damping_small_k: float
    stable: bool
    least_stable_mode: str
    max_re: float
    at_k: float
    max_re_over_k2: float
    formulas: str
    method: str


def stability_scan(dim: int = 2, alphas=None, k=None, formulas: str | None = None,
                   method: str = "normal", theory=None) -> list[StabilityRow]:
    """Linear stability of the homogeneous steady state over a grid of alpha (default
    :data:`deltagas.config.HYDRO_STABILITY_ALPHAS`): for each alpha, the largest Re lambda over k > 0 and
    all modes, the mode attaining it, and the small-k coefficients."""
    dim = check_dim(dim)
    alphas = config.HYDRO_STABILITY_ALPHAS if alphas is None else alphas
    rows = []
    for a in alphas:
        lm = linear_modes(a, dim, k, formulas, method, theory=theory)
        v = lm.verdict()
        r = lm.reference
        rows.append(StabilityRow(
            alpha=float(a), dim=dim, delta_star=r.delta_star, z_T=r.z_T, mu_bar=r.mu_bar, zeta1=r.zeta1,
            sound_damping_small_k=r.small_k()["sound_damping"], stable=v["stable"],
            least_stable_mode=v["least_stable_mode"], max_re=v["max_re"], at_k=v["at_k"],
            max_re_over_k2=v["max_re_over_k2"],
            formulas=r.formulas, method=r.method))
    return rows


def stability_table(rows: list[StabilityRow]) -> str:
    cols = ("alpha", "delta_star", "z_T", "mu_bar", "zeta1", "sound_damping_small_k", "stable",
            "least_stable_mode", "max_re", "at_k", "max_re_over_k2")
    out = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for r in rows:
        d = r.as_dict()
        out.append("| " + " | ".join(f"{d[c]:.5g}" if isinstance(d[c], float) else str(d[c]) for c in cols) + " |")
    return "\n".join(out)


# ------------------------------------------------------------------------------------ figure
def dispersion_figure(modes: LinearModes, path=None, elastic: LinearModes | None = None):
    """Re and Im of the four modes against k (log k), with the elastic gas for comparison (dashed)."""
    from ..io import pyplot, save_figure

    plt = pyplot()

    r = modes.reference
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    colors = {"shear": "C0", "sound+": "C1", "sound-": "C1", "heat": "C3"}
    for n in MODE_NAMES:
        if n == "sound-":
            continue
        ax1.loglog(modes.k, -modes.eigenvalues[n].real, color=colors[n], label=n.rstrip("+"))
        if elastic is not None:
            ax1.loglog(elastic.k, -elastic.eigenvalues[n].real, color=colors[n], ls="--", lw=0.8)
    ax1.set_xlabel(r"$k\,\ell$")
    ax1.set_ylabel(r"$-\mathrm{Re}\,\lambda / \nu$")
    ax1.legend(title="dashed: elastic gas" if elastic is not None else None)
    ax2.semilogx(modes.k, modes.eigenvalues["sound+"].imag / modes.k, color="C1", label="sound")
    if elastic is not None:
        ax2.semilogx(elastic.k, elastic.eigenvalues["sound+"].imag / elastic.k, "C1--", lw=0.8)
    ax2.axhline(r.c_isothermal, color="gray", ls=":", lw=0.8)
    ax2.axhline(r.c_adiabatic, color="gray", ls="-.", lw=0.8)
    ax2.text(modes.k[0], r.c_isothermal, " isothermal", va="bottom", fontsize=8)
    ax2.text(modes.k[0], r.c_adiabatic, " adiabatic", va="bottom", fontsize=8)
    ax2.set_xlabel(r"$k\,\ell$")
    ax2.set_ylabel(r"$\mathrm{Im}\,\lambda_{\rm sound} / (k v_0)$")
    fig.suptitle(rf"Linear modes of the homogeneous steady state, $\alpha$ = {r.alpha:g}, d = {r.dim} "
                 rf"($\Delta^*_{{st}}$ = {r.delta_star:.4g}, $z_T$ = {r.z_T:.4g})", fontsize=10)
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path, dpi=130)
    return fig
