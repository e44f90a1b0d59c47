"""Compiled loops of :mod:`deltagas.particles` (numba).  Each has a plain NumPy reference in the tests."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def velocity_records(v, ns, dc, out):
    """Records of the reduced velocities of replicas ``v`` (R, N, d) into ``out`` (R, 3 ns + 3):
    [speed counts on [0, ns dc) | component counts on [-ns dc, ns dc) | N | sum c^4 | sum c^6], with
    c = (v - mean v) / v0, v0^2 = 2 <V^2> / d (ap1.6), (2.16).  One replica per thread."""
    R, N, d = v.shape
    for r in prange(R):
        mean = np.zeros(d)
        for i in range(N):
            for k in range(d):
                mean[k] += v[r, i, k]
        for k in range(d):
            mean[k] /= N
        s2 = 0.0
        for i in range(N):
            for k in range(d):
                x = v[r, i, k] - mean[k]
                s2 += x * x
        inv = 1.0 / math.sqrt(2.0 * s2 / (d * N))
        for j in range(3 * ns + 3):
            out[r, j] = 0.0
        s4 = 0.0
        s6 = 0.0
        for i in range(N):
            c2 = 0.0
            for k in range(d):
                c = (v[r, i, k] - mean[k]) * inv
                c2 += c * c
                b = int(math.floor(c / dc)) + ns
                if 0 <= b < 2 * ns:
                    out[r, ns + b] += 1.0
            b = int(math.floor(math.sqrt(c2) / dc))
            if b < ns:
                out[r, b] += 1.0
            s4 += c2 * c2
            s6 += c2 * c2 * c2
        out[r, 3 * ns] = N
        out[r, 3 * ns + 1] = s4
        out[r, 3 * ns + 2] = s6
