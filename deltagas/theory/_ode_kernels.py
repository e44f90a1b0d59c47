"""Compiled kernel of the linear singular-ODE integrator (see :mod:`deltagas.theory.normal`)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def exp_linear_march(h, eps_m, p_m, q_m, ysm, stiff, y0):
    """March eps y' = p + q y over cells of signed widths ``h`` (in s = ln Delta*).

    Coefficients are frozen at cell midpoints (``eps_m``, ``p_m``, ``q_m``); ``ysm`` is the slow manifold
    -p/q at the cell ends.  Each step is exact for constant lambda = q/eps and constant r = p/eps (standard
    form), or, where ``stiff[k]`` is set, for constant lambda and a slow manifold linear across the cell
    (stiff form: L-stable and free of the O(h) lag of the standard form when |lambda h| >> 1).  Both are
    second order.  Returns y at the ``h.size + 1`` cell ends.
    """
    n = h.size
    y = np.empty(n + 1)
    y[0] = y0
    for k in range(n):
        z = q_m[k] * h[k] / eps_m[k]
        if abs(z) < 1e-10:
            phi = 1.0 + 0.5 * z
        else:
            phi = math.expm1(z) / z
        if stiff[k]:
            y[k + 1] = ysm[k + 1] + math.exp(z) * (y[k] - ysm[k]) - (ysm[k + 1] - ysm[k]) * phi
        else:
            y[k + 1] = math.exp(z) * y[k] + h[k] * p_m[k] / eps_m[k] * phi
    return y


@njit(cache=True)
def _expm_augmented(A, b):
    """exp([[A, b], [0, 0]]) for a small square A: returns (e^A, phi1(A) b), phi1(z) = (e^z - 1)/z
    (scaling and squaring of a degree-14 Taylor polynomial)."""
    n = A.shape[0]
    m = n + 1
    M = np.zeros((m, m))
    for i in range(n):
        for j in range(n):
            M[i, j] = A[i, j]
        M[i, n] = b[i]
    norm = 0.0
    for i in range(m):
        row = 0.0
        for j in range(m):
            row += abs(M[i, j])
        norm = max(norm, row)
    s = 0
    while norm > 0.25:
        norm *= 0.5
        s += 1
    scale = 0.5**s
    for i in range(m):
        for j in range(m):
            M[i, j] *= scale
    E = np.eye(m)
    T = np.eye(m)
    for k in range(1, 15):
        T = (T @ M) / k
        E = E + T
    for _ in range(s):
        E = E @ E
    return E[:n, :n].copy(), E[:n, n].copy()


@njit(cache=True)
def exp_linear_march_system(h, eps_m, p_m, q_m, ysm, stiff, y0):
    """The vector form of :func:`exp_linear_march`: eps y' = p + Q y, y in R^n, over cells of signed
    widths ``h`` in s, coefficients frozen at cell midpoints (``p_m`` (cells, n), ``q_m`` (cells, n, n)),
    ``ysm`` = -Q^(-1) p at the cell ends.  Each step is exact for frozen Lambda = Q/eps and r = p/eps
    (standard form) or, where ``stiff``, for frozen Lambda and a slow manifold linear across the cell;
    the matrix functions come from one augmented exponential per cell.  Returns y (cells + 1, n)."""
    ncell = h.size
    n = y0.size
    y = np.empty((ncell + 1, n))
    y[0] = y0
    for k in range(ncell):
        A = q_m[k] * (h[k] / eps_m[k])
        if stiff[k]:
            dys = ysm[k + 1] - ysm[k]
            E, P = _expm_augmented(A, dys)
            y[k + 1] = ysm[k + 1] + E @ (y[k] - ysm[k]) - P
        else:
            E, P = _expm_augmented(A, p_m[k] * (h[k] / eps_m[k]))
            y[k + 1] = E @ y[k] + P
    return y
