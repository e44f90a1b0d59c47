"""A linear kinetic model of the waves of :mod:`deltagas.dsmc.heat`: synthetic fields with known transport
coefficients and the whole (Burnett, super-Burnett, kinetic) dependence on k and on the frequency, to check
what the estimators and the k -> 0 extrapolation make of them (docs/dsmc.md, "The k curvature of the
estimates").

The model is the linearised two-rate BGK (Shakhov-type) equation for one Fourier mode e^{ikx} of
f = f_M (1 + phi), velocities c = v/v0 (v0 = (2T/m)^(1/2), (ap1.6)), times in 1/(n sigma^(d-1) v0) and lengths
in l = 1/(n sigma^(d-1)) (the reduced units of :mod:`deltagas.hydro.modes`):

    d phi/dt = -i k c_x phi - nu_eta (phi - P5 phi - (1 - nu_kappa/nu_eta) Pq phi) - z_T E theta[phi],

P5 the projection on the collision invariants 1, c_x, E = c^2 - d/2 (the linearised local Maxwellian: density,
momentum and energy are conserved), Pq the projection on the heat-flux direction c_x (c^2 - (d+2)/2) (so the
heat flux relaxes at nu_kappa and every other moment at nu_eta), and the last term a sink of the temperature
theta = (2/d)<c^2 phi> - <phi> at the rate z_T (the gap of the heat mode, z_T = d(T zeta^(0))/dT at the steady
state, docs/dsmc.md; 0 for the elastic gas).  phi = g0(c_x) + g1(c_x)(c_perp^2 - (d-1)/2) stays in this
two-function form (the streaming and both projections map it into itself), so a Gauss-Hermite grid in c_x
carries it exactly up to the quadrature.

Optionally (``mu_bar``) a source of heat flux driven by the density gradient,

    - i k G delta n[phi] Q(c) / <Q q>,    Q = c_x (c^2 - (d+2)/2),    G = c_kappa nu_kappa mu_bar,

which conserves mass, momentum and energy (<Q> = <c_x Q> = <c^2 Q> = 0) and feeds the heat-flux moment
dq/dt = -nu_kappa q - i k G delta n + ...: the diffusive conductivity of the Delta-model (2.30), relaxing at
nu_kappa like the rest of the flux.

Its Navier-Stokes coefficients (docs/dsmc.md, with the check that proves them): eta_bar = 1/(2 c_eta nu_eta)
(for P_xx/(n T) = -(4(d-1)/d) c_eta eta_bar i k u/v0), mu_bar as given (0 by default: then no term couples the
heat flux to the density; for a density gradient that decays at the rate s it is mu_bar nu_kappa/(nu_kappa - s),
and the density mode at k -> 0 does not decay), and for a temperature gradient that decays at the rate s (the
heat mode at k -> 0 decays at z_T) kappa_bar = (d+2) / (4 c_kappa (nu_kappa - s)), i.e. kappa_bar_st =
(d+2)/(4 c_kappa (nu_kappa - z_T)) -- the structure of (2.29) at the steady state (zeta^(0) = 0), whose extra term
is -z_T.
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_dim, check_positive
from .observables import frequency_constant

WAVES = ("temperature", "density")


def _units(dim):
    from ..theory import conductivity_unit, viscosity_unit

    return conductivity_unit(dim), viscosity_unit(dim)


def model_operator(k, dim, nu_kappa, nu_eta, z_T=0.0, nodes=48, mu_bar=0.0):
    """The model's generator on phi = (g0, g1) at the ``nodes`` Gauss-Hermite points of c_x (module
    docstring; ``mu_bar`` the diffusive conductivity of the density-driven heat-flux source), with the row vectors of the moments: returns (M, moments, E) where ``moments`` maps
    "n", "u", "theta", "q" to the functionals delta n/n, u_x/v0, delta T/T and q/(n T v0) (q the heat flux in
    the local rest frame, (2.21)) and E is the state of a unit temperature perturbation (c^2 - d/2)."""
    d = check_dim(dim)
    nu_kappa, nu_eta = check_positive(nu_kappa, "nu_kappa"), check_positive(nu_eta, "nu_eta")
    if nu_kappa > nu_eta:
        raise ValueError(f"nu_kappa = {nu_kappa:g} must not exceed nu_eta = {nu_eta:g} (Prandtl number <= 1)")
    x, w = np.polynomial.hermite.hermgauss(int(nodes))
    w = w / math.sqrt(math.pi)  # weights of exp(-c_x^2)/sqrt(pi)
    h = (d - 1) / 2.0  # <c_perp^2> = Var(c_perp^2) = (d-1)/2
    W = np.concatenate([w, h * w])  # <e phi> = sum(e * W * phi) for e, phi in the (g0, g1) form
    one, zero = np.ones_like(x), np.zeros_like(x)
    vec = {"n": np.concatenate([one, zero]), "u": np.concatenate([x, zero]),
           "E": np.concatenate([x**2 - 0.5, one]),  # c^2 - d/2 = (c_x^2 - 1/2) + (c_perp^2 - h)
           "q": np.concatenate([x * (x**2 - 1.5), x])}  # c_x (c^2 - (d+2)/2)

    def proj(names):
        B = np.stack([vec[n] for n in names], axis=1)
        return B @ np.linalg.solve(B.T @ (W[:, None] * B), B.T * W[None, :])

    c2 = np.concatenate([x**2 + h, one])  # c^2 = c_x^2 + h + (c_perp^2 - h)
    c2cx = np.concatenate([x**3 + h * x, x])
    n_row, u_row = vec["n"] * W, vec["u"] * W
    theta_row = (2.0 / d) * c2 * W - n_row  # delta T/T = delta(nT)/(nT) - delta n/n
    q_row = c2cx * W - (d + 2) / 2.0 * u_row  # q/(n T v0) = <c^2 c_x phi> - (d+2)/2 u/v0  (m v0^2 = 2T)
    eye = np.eye(2 * x.size)
    M = (-1j * float(k) * np.diag(np.concatenate([x, x]))
         - nu_eta * (eye - proj(["n", "u", "E"]) - (1.0 - nu_kappa / nu_eta) * proj(["q"]))
         - z_T * np.outer(vec["E"], theta_row))
    if mu_bar:
        G = _units(d)[0] * nu_kappa * float(mu_bar)
        M = M - 1j * float(k) * G * np.outer(vec["q"] / (q_row @ vec["q"]), n_row)
    return M, {"n": n_row, "u": u_row, "theta": theta_row, "q": q_row}, vec["E"]


def model_waves(k, dim, t, nu_kappa, nu_eta, z_T=0.0, amplitude=0.2, nodes=48, mu_bar=0.0) -> dict:
    """The averaged fields of a temperature wave (delta T/T = A) and a density wave (delta n/n = A) with quiet
    starts (local equilibrium, q = 0), at the times ``t`` (mean free times after the wave): per wave kind the
    complex amplitudes "n", "u", "T", "q" in the units of :meth:`deltagas.dsmc.slab.SlabSamples.fields`."""
    d = check_dim(dim)
    M, mom, E = model_operator(k, d, nu_kappa, nu_eta, z_T, nodes, mu_bar)
    lam, V = np.linalg.eig(M)
    t_red = np.asarray(t, float) / frequency_constant(d)
    out = {}
    half = E.size // 2
    density = np.concatenate([np.ones(half), np.zeros(half)])  # phi = 1: a unit density perturbation
    for name, start in zip(WAVES, (amplitude * E, amplitude * density)):
        coef = np.linalg.solve(V, start.astype(complex))
        phi = (V[None] * np.exp(np.outer(t_red, lam))[:, None, :]) @ coef
        out[name] = {"n": phi @ mom["n"], "u": phi @ mom["u"], "T": phi @ mom["theta"], "q": phi @ mom["q"]}
    return out


def model_coefficients(dim, nu_kappa, nu_eta, z_T=0.0, mu_bar=0.0) -> dict:
    """The model's Navier-Stokes coefficients (module docstring): kappa_bar_st (the heat flux's response to a
    gradient decaying at the gap z_T), mu_bar (its response to the density gradient of the undamped density mode),
    eta_bar."""
    d = check_dim(dim)
    c_kappa, c_eta = _units(d)
    return {"kappa_bar": (d + 2) / (4.0 * c_kappa * (nu_kappa - z_T)), "mu_bar": float(mu_bar),
            "eta_bar": 1.0 / (2.0 * c_eta * nu_eta)}
