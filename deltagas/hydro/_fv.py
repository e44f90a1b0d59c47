"""Finite-volume kernels of the hydrodynamic solver (periodic, uniform grid, 1 or 2 spatial axes).

Internal units (see :mod:`deltagas.hydro.solver`): density rho = n/n_H, velocity u in v_ref = v0(T_ref),
theta = T/(m v_ref^2) (theta = 1/2 at T = T_ref), lengths in l = 1/(n_H sigma^(d-1)), times in l/v_ref.
In these units the balance equations (2.17)-(2.19) in conservation form are the Navier-Stokes equations of
an ideal gas with p = rho theta, gamma = (d+2)/d:

    d rho/dt + div(rho u)                                   = 0                      (2.17)
    d(rho u)/dt + div(rho u u + p I - tau)                  = 0                      (2.18), (2.26)
    dE/dt + div((E + p) u - tau.u + q)                      = -(d/2) rho theta zeta   (2.19), (3.1)

with E = (d/2) rho theta + rho |u|^2/2, tau = eta [grad u + grad u^T - (2/d) div u I], q = -kappa grad theta
- mu grad rho and zeta = zeta^(0) + zeta_1 div u.  State arrays U have shape (4, *grid): rho, rho u_x,
rho u_y, E (velocity components out of the plane of the grid stay zero, also for d = 3).

A dense gas (the Enskog theory, docs/enskog.md) keeps E = (d/2) rho theta + rho |u|^2/2 (hard particles have
no potential energy) but has p = rho theta Z(rho, theta), a bulk viscosity in tau and the sound speed
c^2 = theta [p_n + (2/d) Z p_T]: :func:`inviscid_divergence` then takes an ``eos`` and reconstructs theta
instead of p.

Spatial discretisation: cell averages; MUSCL reconstruction of (rho, u_n, u_t, p) with a slope limiter
(positivity fallback to first order in a cell whose reconstruction would make rho or p <= 0), HLLC
(default) or Rusanov interface fluxes for the inviscid part, compact central differences (second order) for
the viscous and heat fluxes on the faces, face coefficients the mean of the two cells; sources at cell
centres.  Flux differences telescope, so mass and momentum are conserved to round-off.
"""

from __future__ import annotations

import numpy as np

LIMITERS = ("none", "minmod", "vanleer", "mc")
RIEMANN_SOLVERS = ("hllc", "rusanov")


def primitives(U, dim):
    """rho, u_x, u_y, theta from the conserved variables."""
    rho = U[0]
    ux = U[1] / rho
    uy = U[2] / rho
    theta = (U[3] - 0.5 * rho * (ux * ux + uy * uy)) * (2.0 / (dim * rho))
    return rho, ux, uy, theta


def conserved(rho, ux, uy, theta, dim):
    return np.stack([rho, rho * ux, rho * uy, 0.5 * dim * rho * theta + 0.5 * rho * (ux * ux + uy * uy)])


# ----------------------------------------------------------------------------- reconstruction
def _slope(dl, dr, limiter):
    if limiter == "none":
        return 0.5 * (dl + dr)
    if limiter == "minmod":
        return np.where(dl * dr > 0, np.where(np.abs(dl) < np.abs(dr), dl, dr), 0.0)
    if limiter == "vanleer":
        prod = dl * dr
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(prod > 0, 2.0 * prod / (dl + dr), 0.0)
        return s
    if limiter == "mc":
        c = 0.5 * (dl + dr)
        m = np.minimum(np.minimum(2.0 * np.abs(dl), 2.0 * np.abs(dr)), np.abs(c))
        return np.where(dl * dr > 0, np.sign(c) * m, 0.0)
    raise ValueError(f"limiter must be one of {LIMITERS}, got {limiter!r}")


def reconstruct(qs, axis, limiter):
    """Left and right states at the faces i+1/2 (stored at index i) of the variables ``qs`` along ``axis``.

    qs[0] is rho and qs[-1] is p: where the reconstruction would make either non-positive inside a cell,
    that cell falls back to first order (all its slopes zero)."""
    slopes = []
    for q in qs:
        dl = q - np.roll(q, 1, axis)
        dr = np.roll(q, -1, axis) - q
        slopes.append(_slope(dl, dr, limiter))
    bad = (qs[0] - 0.5 * np.abs(slopes[0]) <= 0) | (qs[-1] - 0.5 * np.abs(slopes[-1]) <= 0)
    if np.any(bad):
        slopes = [np.where(bad, 0.0, s) for s in slopes]
    left = [q + 0.5 * s for q, s in zip(qs, slopes)]
    right = [np.roll(q - 0.5 * s, -1, axis) for q, s in zip(qs, slopes)]
    return left, right


# ----------------------------------------------------------------------------- Riemann solvers
def _euler_flux(rho, un, ut, p, E):
    m = rho * un
    return m, m * un + p, m * ut, (E + p) * un


def _ideal(L, R, gamma):
    """(rho, u_n, u_t, p, E, c) of both states of an ideal gas p = (gamma - 1) (E - rho u^2/2)."""
    rl, ul, vl, pl = L
    rr, ur, vr, pr = R
    el = pl / (gamma - 1.0) + 0.5 * rl * (ul * ul + vl * vl)
    er = pr / (gamma - 1.0) + 0.5 * rr * (ur * ur + vr * vr)
    return (rl, ul, vl, pl, el, np.sqrt(gamma * pl / rl)), (rr, ur, vr, pr, er, np.sqrt(gamma * pr / rr))


def hllc(L, R, gamma):
    """HLLC flux (Toro) for ideal-gas states (rho, u_n, u_t, p); see :func:`hllc_states`."""
    return hllc_states(*_ideal(L, R, gamma))


def hllc_states(L, R):
    """HLLC flux (Toro) for full states (rho, u_n, u_t, p, E, c) of any equation of state; returns (mass,
    normal momentum, tangential momentum, energy).  Wave speeds: Davis estimates S_L = min(u_L - c_L,
    u_R - c_R), S_R = max(...)."""
    rl, ul, vl, pl, el, cl = L
    rr, ur, vr, pr, er, cr = R
    sl = np.minimum(ul - cl, ur - cr)
    sr = np.maximum(ul + cl, ur + cr)
    ml = rl * (sl - ul)
    mr = rr * (sr - ur)
    ss = (pr - pl + ul * ml - ur * mr) / (ml - mr)
    fl = _euler_flux(rl, ul, vl, pl, el)
    fr = _euler_flux(rr, ur, vr, pr, er)

    def star(r, u, v, p, e, s, mk):
        fac = mk / (s - ss)  # rho_K (S_K - u_K)/(S_K - S*)
        return (fac, fac * ss, fac * v, fac * (e / r + (ss - u) * (ss + p / mk)))

    usl = star(rl, ul, vl, pl, el, sl, ml)
    usr = star(rr, ur, vr, pr, er, sr, mr)
    ul_c = (rl, rl * ul, rl * vl, el)
    ur_c = (rr, rr * ur, rr * vr, er)
    out = []
    for k in range(4):
        f_sl = fl[k] + sl * (usl[k] - ul_c[k])
        f_sr = fr[k] + sr * (usr[k] - ur_c[k])
        f = np.where(sl >= 0, fl[k], np.where(ss >= 0, f_sl, np.where(sr > 0, f_sr, fr[k])))
        out.append(f)
    return out


def rusanov(L, R, gamma):
    """Local Lax-Friedrichs flux for ideal-gas states (rho, u_n, u_t, p); see :func:`rusanov_states`."""
    return rusanov_states(*_ideal(L, R, gamma))


def rusanov_states(L, R):
    """Local Lax-Friedrichs flux with the largest |u_n| + c of two full states (rho, u_n, u_t, p, E, c)."""
    rl, ul, vl, pl, el, cl = L
    rr, ur, vr, pr, er, cr = R
    a = np.maximum(np.abs(ul) + cl, np.abs(ur) + cr)
    fl = _euler_flux(rl, ul, vl, pl, el)
    fr = _euler_flux(rr, ur, vr, pr, er)
    ul_c = (rl, rl * ul, rl * vl, el)
    ur_c = (rr, rr * ur, rr * vr, er)
    return [0.5 * (fl[k] + fr[k]) - 0.5 * a * (ur_c[k] - ul_c[k]) for k in range(4)]


def inviscid_divergence(rho, ux, uy, p, h, dim, limiter, riemann, eos=None, theta=None):
    """-div F_inviscid (shape (4, *grid)) by MUSCL + HLLC/Rusanov along every axis of the grid.

    ``eos`` (a dense gas): an object whose ``state(rho, theta)`` gives (p, c); then
    (rho, u_n, u_t, theta) are reconstructed (``theta`` the cell temperatures) and p, E, c follow at the faces.
    Without it the gas is ideal with gamma = (d+2)/d and (rho, u_n, u_t, p) are reconstructed."""
    gamma = (dim + 2.0) / dim
    solver = hllc if riemann == "hllc" else rusanov
    solver_states = hllc_states if riemann == "hllc" else rusanov_states
    out = np.zeros((4,) + rho.shape)
    for axis, hx in enumerate(h):
        un, ut = (ux, uy) if axis == 0 else (uy, ux)
        if eos is None:
            L, R = reconstruct((rho, un, ut, p), axis, limiter)
            fm, fn, ft, fe = solver(L, R, gamma)
        else:
            L, R = reconstruct((rho, un, ut, theta), axis, limiter)
            full = []
            for r, u, v, th in (L, R):
                e = 0.5 * dim * r * th + 0.5 * r * (u * u + v * v)
                pr, c = eos.state(r, th)
                full.append((r, u, v, pr, e, c))
            fm, fn, ft, fe = solver_states(*full)
        fx, fy = (fn, ft) if axis == 0 else (ft, fn)
        for k, f in enumerate((fm, fx, fy, fe)):
            out[k] -= (f - np.roll(f, 1, axis)) / hx
    return out


# ------------------------------------------------------------------------- viscous / heat fluxes
def _central(q, axis, hx):
    return (np.roll(q, -1, axis) - np.roll(q, 1, axis)) / (2.0 * hx)


def _face(q, axis):
    return 0.5 * (q + np.roll(q, -1, axis))


def dissipative_divergence(rho, ux, uy, theta, eta, kappa, mu, h, dim, eta_bulk=None):
    """-div of the Navier-Stokes fluxes (2.26), (2.27): viscous stress and heat flux, second order;
    ``eta_bulk`` adds the bulk-viscous stress eta_b div u I of a dense gas."""
    out = np.zeros((4,) + rho.shape)
    ndim = len(h)
    # cell-centred transverse derivatives (needed only in 2-D)
    if ndim == 2:
        dux_dy, duy_dy = _central(ux, 1, h[1]), _central(uy, 1, h[1])
        dux_dx, duy_dx = _central(ux, 0, h[0]), _central(uy, 0, h[0])
    for axis, hx in enumerate(h):
        def grad(q):
            return (np.roll(q, -1, axis) - q) / hx

        ef, kf, mf = _face(eta, axis), _face(kappa, axis), _face(mu, axis)
        bf = None if eta_bulk is None else _face(eta_bulk, axis)
        uxf, uyf = _face(ux, axis), _face(uy, axis)
        if axis == 0:
            d_ux_x, d_uy_x = grad(ux), grad(uy)
            if ndim == 2:
                d_ux_y, d_uy_y = _face(dux_dy, 0), _face(duy_dy, 0)
            else:
                d_ux_y = d_uy_y = 0.0
            div = d_ux_x + d_uy_y
            t_nn = ef * (2.0 * d_ux_x - (2.0 / dim) * div)  # tau_xx
            if bf is not None:
                t_nn = t_nn + bf * div
            t_tn = ef * (d_uy_x + d_ux_y)  # tau_xy
            fx, fy = -t_nn, -t_tn
            work = t_nn * uxf + t_tn * uyf
        else:
            d_ux_y, d_uy_y = grad(ux), grad(uy)
            d_ux_x, d_uy_x = _face(dux_dx, 1), _face(duy_dx, 1)
            div = d_ux_x + d_uy_y
            t_nn = ef * (2.0 * d_uy_y - (2.0 / dim) * div)  # tau_yy
            if bf is not None:
                t_nn = t_nn + bf * div
            t_tn = ef * (d_ux_y + d_uy_x)  # tau_yx
            fx, fy = -t_tn, -t_nn
            work = t_tn * uxf + t_nn * uyf
        q = -kf * grad(theta) - mf * grad(rho)  # (2.27)
        fe = -work + q
        for k, f in ((1, fx), (2, fy), (3, fe)):
            out[k] -= (f - np.roll(f, 1, axis)) / hx
    return out


def divergence(ux, uy, h):
    """Cell-centred central div u."""
    d = _central(ux, 0, h[0])
    if len(h) == 2:
        d = d + _central(uy, 1, h[1])
    return d
