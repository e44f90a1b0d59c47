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
