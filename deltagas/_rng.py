"""Counter-based random numbers for compiled kernels.

A random number is a pure function of a key (seed, a, b, c) -- for example (seed, step, particle, k) --
so that simulations do not depend on thread count, on the order in which particles or cells are
processed, or on how a run is chunked or resumed (the HOOMD convention).  The mixing function is the
SplitMix64 finaliser applied to the key words in turn; its output passes the usual statistical batteries
for such hashed counters and is more than adequate for Monte Carlo collision sampling.

All functions are numba-compiled and callable from other kernels; they also run as plain Python (with
``NUMBA_DISABLE_JIT=1``), where NumPy may warn about the intended uint64 wrap-around.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0  # 2**-53


@njit(cache=True, inline="always")
def mix64(z):
    """SplitMix64 finaliser of a uint64."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True, inline="always")
def hash3_prefix(seed, a, b):
    """The state of :func:`hash4` after its first three key words (hoisted out of loops over the fourth)."""
    h = mix64(np.uint64(seed) + _GOLDEN)
    h = mix64(h ^ (np.uint64(a) + _GOLDEN))
    return mix64(h ^ (np.uint64(b) + _GOLDEN))


@njit(cache=True, inline="always")
def hash4_tail(h, c):
    """hash4(seed, a, b, c) from h = hash3_prefix(seed, a, b)."""
    return mix64(h ^ (np.uint64(c) + _GOLDEN))


@njit(cache=True, inline="always")
def hash4(seed, a, b, c):
    """uint64 hash of four non-negative integer key words."""
    return hash4_tail(hash3_prefix(seed, a, b), c)


@njit(cache=True, inline="always")
def uniform(seed, a, b, c):
    """Uniform float in [0, 1) keyed by (seed, a, b, c); 53 random bits."""
    return float(hash4(seed, a, b, c) >> _S11) * _INV53


@njit(cache=True, inline="always")
def normal_pair(seed, a, b, c):
    """Two independent standard normal numbers keyed by (seed, a, b, c) (Box-Muller on the keys
    (seed, a, b, 2c) and (seed, a, b, 2c + 1))."""
    u1 = 1.0 - uniform(seed, a, b, 2 * c)  # (0, 1]
    u2 = uniform(seed, a, b, 2 * c + 1)
    r = math.sqrt(-2.0 * math.log(u1))
    return r * math.cos(2.0 * math.pi * u2), r * math.sin(2.0 * math.pi * u2)


@njit(cache=True)
def uniform_array(seed, a, b, n):
    """n uniforms keyed (seed, a, b, 0..n-1): the vectorised form of :func:`uniform`, for tests."""
    out = np.empty(n)
    for i in range(n):
        out[i] = uniform(seed, a, b, i)
    return out
