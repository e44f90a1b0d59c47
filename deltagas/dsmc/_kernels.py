"""Compiled kernels of the DSMC solver (numba, ``cache=True``; no allocation inside the hot loops).

The collision process
---------------------
The Boltzmann equation (2.1)-(2.2) is solved by its N-particle Kac process: every pair (i, j) of a group
of ``n`` particles (the whole system, or one spatial cell) collides at rate

    lambda * Theta(-g . s) |g . s| ds ,   g = v_i - v_j ,                        (loss term of (2.2), (2.6))

i.e. at total rate ``lambda * beta_d * sigma^(d-1) |g|`` with ``beta_d`` the hemisphere integral, and the
collision unit vector ``s`` has density proportional to ``Theta(-g . s) |g . s|`` ("uniform impact
parameter").  A collision changes the velocities by the Delta-rule (2.7)-(2.8).  ``lambda`` is the pair
rate per unit cross section and relative speed: ``n_density / (N - 1)`` for the homogeneous system (so
that each particle collides at the Boltzmann rate ``n sigma_T <g>``) and Bird's ``n_density / <N_cell>``
in a spatial cell.

The pair process is simulated exactly by thinning a majorant ("no time counter" with an exact bound):
candidates are proposed at rate ``n (n - 1)/2 * lambda sigma_T g_max`` with ``g_max = 2 s_max``,
``s_max = max_i |v_i - w|`` (``w`` the group's mean velocity, conserved by the collisions), a candidate
pair is drawn uniformly and accepted with probability ``|g| / g_max`` (never larger than 1, since
``|g| <= |v_i - w| + |v_j - w|``).  When a collision produces a particle faster than ``s_max`` the bound is
raised at once and the number of candidates for the rest of the step recomputed, so the majorant is never
violated.  Candidate counts are rounded stochastically (unbiased), so a step carries no state.

Random numbers are keyed, never sequential: candidate ``c`` of group ``group`` in step ``step`` uses
``mix64(hash4(seed, tag, step, group) + k * golden)`` with a counter ``k`` fixed by ``c`` (a SplitMix64
stream per (seed, tag, step, group); :mod:`deltagas._rng` supplies the key hash).  A run therefore
depends neither on the thread count, nor on how it is chunked or resumed, nor on the prefetch batch length.

Throughput
----------
Each candidate touches two random particles; for N >~ 1e6 that is a cache miss each.  Candidates are
proposed in batches: the indices of a batch are drawn and the two velocity cache lines prefetched first
(``llvm.prefetch``), then the candidates are processed strictly in order with the current velocities
(the batching changes nothing but the memory traffic).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .. import config
from .._borrow import borrow
from .._prefetch import prefetch as _prefetch
from .._rng import hash3_prefix, hash4, hash4_tail, mix64, normal_pair

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_S11 = np.uint64(11)
_INV53 = 1.0 / 9007199254740992.0  # 2**-53
#: Each candidate owns this many counters of the sigma_hat stream (d = 3 uses rejection in the unit disk:
#: 2 counters per try; more than 32 tries has probability (1 - pi/4)^32 ~ 1e-21).
SIGMA_COUNTERS = 64

# stream tags (the second key word of hash4; the replica number is added in units of TAG_STRIDE)
TAG_INIT = 1
TAG_PAIRS = 2
TAG_SIGMA = 3
TAG_ROUND = 4
TAG_STRIDE = 16

# columns of the per-step record of the homogeneous kernel
REC_DT, REC_SUM_V2, REC_SUM_V4, REC_SUM_V6, REC_UX, REC_UY, REC_UZ = 0, 1, 2, 3, 4, 5, 6
REC_NCAND, REC_NCOLL, REC_SUM_GN, REC_SUM_GN2, REC_NRAISE, REC_SMAX = 7, 8, 9, 10, 11, 12
N_REC = 13
# accumulator slots of collide_group
ACC_NCAND, ACC_NCOLL, ACC_SUM_GN, ACC_SUM_GN2, ACC_NRAISE = 0, 1, 2, 3, 4
N_ACC = 5


# ------------------------------------------------------------------------------------ primitives
@njit(cache=True, inline="always")
def stream_uniform(base, k):
    """Uniform in [0, 1): output ``k`` of the SplitMix64 stream started at ``base`` (53 bits)."""
    return float(mix64(base + np.uint64(k) * _GOLDEN) >> _S11) * _INV53


@njit(cache=True, inline="always")
def stochastic_round(x, u):
    """floor(x) or floor(x) + 1 with the probability that makes the mean exactly x (u uniform)."""
    m = math.floor(x)
    if u < x - m:
        m += 1.0
    return int(m)


@njit(cache=True, inline="always")
def collide_pair(v, i, j, dim, sx, sy, sz, alpha, delta):
    """Apply the Delta-rule (2.7)-(2.8) to particles i, j of ``v`` (shape (N, dim)) with unit vector s.

    v_i' = v_i - (1 + alpha)/2 (g . s) s + Delta s,  v_j' = v_j + (1 + alpha)/2 (g . s) s - Delta s,
    g = v_i - v_j.  Returns g . s (pre-collisional; negative for an approaching pair).
    """
    gn = (v[i, 0] - v[j, 0]) * sx + (v[i, 1] - v[j, 1]) * sy
    if dim == 3:
        gn += (v[i, 2] - v[j, 2]) * sz
    kick = -0.5 * (1.0 + alpha) * gn + delta  # (2.7)
    v[i, 0] += kick * sx
    v[i, 1] += kick * sy
    v[j, 0] -= kick * sx  # (2.8)
    v[j, 1] -= kick * sy
    if dim == 3:
        v[i, 2] += kick * sz
        v[j, 2] -= kick * sz
    return gn


@njit(cache=True, inline="always")
def sample_sigma_hat(gx, gy, gz, g, dim, base, k0):
    """Unit vector s with density proportional to Theta(-g . s) |g . s| on the sphere (2.2).

    Uniform impact parameter: d = 2, b uniform in (-1, 1), s = -sqrt(1 - b^2) g_hat + b g_perp;
    d = 3, (b1, b2) uniform in the unit disk (rejection), s = -sqrt(1 - b^2) g_hat + b1 e1 + b2 e2 with
    (e1, e2) an orthonormal basis of the plane normal to g_hat (Duff et al. 2017).  Uses the counters
    k0, k0 + 1, ... of the stream ``base``.
    """
    ex = gx / g
    ey = gy / g
    if dim == 2:
        b = 2.0 * stream_uniform(base, k0) - 1.0
        c = math.sqrt(1.0 - b * b)
        return -c * ex - b * ey, -c * ey + b * ex, 0.0
    ez = gz / g
    k = k0
    b1 = 0.0
    b2 = 0.0
    while True:
        b1 = 2.0 * stream_uniform(base, k) - 1.0
        b2 = 2.0 * stream_uniform(base, k + 1) - 1.0
        k += 2
        if b1 * b1 + b2 * b2 < 1.0:
            break
    c = math.sqrt(1.0 - b1 * b1 - b2 * b2)
    sign = 1.0 if ez >= 0.0 else -1.0
    a = -1.0 / (sign + ez)
    bb = ex * ey * a
    e1x = 1.0 + sign * ex * ex * a
    e1y = sign * bb
    e1z = -sign * ex
    e2x = bb
    e2y = sign + ey * ey * a
    e2z = -ey
    return (-c * ex + b1 * e1x + b2 * e2x, -c * ey + b1 * e1y + b2 * e2y, -c * ez + b1 * e1z + b2 * e2z)


@njit(cache=True, inline="always")
def _speed2(v, i, dim, wx, wy, wz):
    dx = v[i, 0] - wx
    dy = v[i, 1] - wy
    q = dx * dx + dy * dy
    if dim == 3:
        dz = v[i, 2] - wz
        q += dz * dz
    return q


@njit(cache=True, inline="always")
def small_phase(t):
    """(cos t, sin t) by their Taylor series through t^15, exact to round-off for |t| <= 0.4 (the largest
    offset of a particle from its cell centre, in radians of the base mode, is pi / n_cells <= 0.4)."""
    t2 = t * t
    c = 1.0 + t2 * (-1.0 / 2 + t2 * (1.0 / 24 + t2 * (-1.0 / 720 + t2 * (1.0 / 40320 + t2 * (
        -1.0 / 3628800 + t2 * (1.0 / 479001600 + t2 * (-1.0 / 87178291200)))))))
    sn = t * (1.0 + t2 * (-1.0 / 6 + t2 * (1.0 / 120 + t2 * (-1.0 / 5040 + t2 * (1.0 / 362880 + t2 * (
        -1.0 / 39916800 + t2 * (1.0 / 6227020800 + t2 * (-1.0 / 1307674368000))))))))
    return c, sn


@njit(cache=True, inline="always")
def transfer(v, i, j, dim, kick, sx, sy, sz, ci, si, cj, sj, cph, tacc):
    """Fourier book-keeping of one collision (after :func:`collide_pair` with its ``kick``); (ci, si) and
    (cj, sj) are the (cos, sin) of kwave (x - xc) of the partners (:func:`small_phase`, xc the cell centre).

    With phi(x) = exp(-i m kwave x) for the modes m = 0 .. M, the collision changes the Fourier sums of the
    momentum by dv_i (phi_i - phi_j) (dv_j = -dv_i) and of the kinetic energy (per unit mass) by
    dE_i phi_i + dE_j phi_j = (dE_i + dE_j)/2 (phi_i + phi_j) + (dE_i - dE_j)/2 (phi_i - phi_j).  The
    terms with phi_i - phi_j are the *collisional transfer* of momentum and energy between the positions of
    the partners (a flux: -i k J_col); the first energy term is the *source* (the energy (2.9) the
    collision creates, at the pair's mean phase).  tacc[m] accumulates (re, im) of: the d momentum transfers,
    the energy transfer, the source.  Mode 0 receives the source only (its transfers vanish).
    """
    k2 = 0.5 * kick * kick
    vis = v[i, 0] * sx + v[i, 1] * sy
    vjs = v[j, 0] * sx + v[j, 1] * sy
    if dim == 3:
        vis += v[i, 2] * sz
        vjs += v[j, 2] * sz
    de_i = kick * vis - k2  # (|v_i'|^2 - |v_i|^2) / 2 from the post-collision velocity
    de_j = -kick * vjs - k2
    half_d = 0.5 * (de_i - de_j)
    half_s = 0.5 * (de_i + de_j)
    tacc[0, dim + 1, 0] += de_i + de_j
    pir, pii, pjr, pji = 1.0, 0.0, 1.0, 0.0
    for m in range(1, tacc.shape[0]):
        # (p)(c - i s): the m-th power of exp(-i kwave (x - xc))
        pir, pii = pir * ci + pii * si, pii * ci - pir * si
        pjr, pji = pjr * cj + pji * sj, pji * cj - pjr * sj
        ar = cph[m - 1, 0]
        ai = cph[m - 1, 1]
        fir = ar * pir - ai * pii
        fii = ar * pii + ai * pir
        fjr = ar * pjr - ai * pji
        fji = ar * pji + ai * pjr
        dr = fir - fjr
        di = fii - fji
        tacc[m, 0, 0] += kick * sx * dr
        tacc[m, 0, 1] += kick * sx * di
        tacc[m, 1, 0] += kick * sy * dr
        tacc[m, 1, 1] += kick * sy * di
        if dim == 3:
            tacc[m, 2, 0] += kick * sz * dr
            tacc[m, 2, 1] += kick * sz * di
        tacc[m, dim, 0] += half_d * dr
        tacc[m, dim, 1] += half_d * di
        tacc[m, dim + 1, 0] += half_s * (fir + fjr)
        tacc[m, dim + 1, 1] += half_s * (fii + fji)


# ------------------------------------------------------------------------- collisions in a group
@njit(cache=True)
def collide_group(v, vflat, start, count, dim, wx, wy, wz, smax, pair_rate, dt, alpha, delta,
                  seed, tag_a, step, group, bi, bj, bu, acc, xr, kwave, xc, cph, tacc, cache_bytes):
    """Collisions of the particles ``v[start:start + count]`` during a time ``dt`` (majorant thinning).

    Parameters
    ----------
    v : float64 array (N, dim), C-contiguous; ``vflat`` is the same memory, flat (for the prefetch).
    wx, wy, wz : the group's mean velocity (conserved by the collisions).
    smax : float
        An upper bound of |v_i - w| over the group.
    pair_rate : float
        lambda * sigma_T: candidates are proposed at rate count (count - 1)/2 * pair_rate * 2 smax.
    tag_a : int
        Second key word (stream tag base incl. the replica); tags TAG_PAIRS, TAG_SIGMA, TAG_ROUND are added.
    bi, bj : int64 work arrays of the batch length; bu : float64 work array of 3 x the batch length.
    acc : float64 array (N_ACC,), accumulated: candidates, collisions, sum |g.s|, sum (g.s)^2, bound raises.
    xr, kwave, xc, cph, tacc
        Fourier book-keeping of the collisions (only if ``kwave`` != 0): positions ``xr``, the base wave
        number, the centre ``xc`` of the group's cell and ``cph[m - 1]`` = exp(-i m kwave xc) (re, im) for
        the modes m = 1 .. M; :func:`transfer` adds every accepted collision to ``tacc`` (M + 1, dim + 2, 2).
    cache_bytes : int
        Groups whose velocities take at most this many bytes are treated as cache-resident: the random numbers
        of a batch are drawn in flat loops the compiler vectorises, without prefetch (+10-20 % at N = 1e4 and
        1e5 in d = 2); larger groups prefetch each pair as it is drawn, the hashing of the next candidates
        hiding the memory latency.  The numbers drawn, hence the results, are the same either way.

    Returns the final bound s_max.
    """
    return collide_keyed(v, vflat, start, count, dim, wx, wy, wz, smax, pair_rate, dt, alpha, delta,
                         hash4(seed, tag_a + TAG_PAIRS, step, group), hash4(seed, tag_a + TAG_SIGMA, step, group),
                         hash4(seed, tag_a + TAG_ROUND, step, group), bi, bj, bu, acc, xr, kwave, xc, cph, tacc,
                         cache_bytes)


@njit(cache=True)
def collide_keyed(v, vflat, start, count, dim, wx, wy, wz, smax, pair_rate, dt, alpha, delta, base_p, base_s, base_r,
                  bi, bj, bu, acc, xr, kwave, xc, cph, tacc, cache_bytes):
    """:func:`collide_group` with the keys of its three random streams (pairs, collision vectors, rounding)
    given: hash4(seed, tag_a + TAG_PAIRS / TAG_SIGMA / TAG_ROUND, step, group)."""
    if count < 2 or dt <= 0.0 or smax <= 0.0:
        return smax
    batch = bi.shape[0]
    npair_rate = 0.5 * count * (count - 1) * pair_rate
    gmax = 2.0 * smax
    rate = npair_rate * gmax  # candidates per unit time
    smax2 = smax * smax
    t_rem = dt
    c0 = 0
    nround = 0
    m_end = c0 + stochastic_round(rate * t_rem, stream_uniform(base_r, nround))
    nround += 1
    cm1 = count - 1
    in_cache = count * dim * 8 <= cache_bytes
    c = 0
    while c < m_end:
        nb = min(batch, m_end - c)
        # phase A: draw the batch (3 uniforms per candidate at counters 3c, 3c + 1, ...).  Groups that fit
        # in cache: flat loops the compiler vectorises.  Larger groups: one loop that prefetches each pair
        # as it is drawn (the hashing of the next candidates hides the memory latency).  Same numbers.
        if in_cache:
            k3 = 3 * c
            for t in range(3 * nb):
                bu[t] = stream_uniform(base_p, k3 + t)
            for q in range(nb):
                ii = min(int(bu[3 * q] * count), count - 1)
                jj = min(int(bu[3 * q + 1] * cm1), cm1 - 1)
                bi[q] = start + ii
                bj[q] = start + jj + (1 if jj >= ii else 0)
        else:
            for q in range(nb):
                kk = 3 * (c + q)
                ii = int(stream_uniform(base_p, kk) * count)
                if ii >= count:
                    ii = count - 1
                jj = int(stream_uniform(base_p, kk + 1) * cm1)
                if jj >= cm1:
                    jj = cm1 - 1
                if jj >= ii:
                    jj += 1
                bi[q] = start + ii
                bj[q] = start + jj
                bu[3 * q + 2] = stream_uniform(base_p, kk + 2)
                _prefetch(vflat, (start + ii) * dim)
                _prefetch(vflat, (start + jj) * dim)
        # phase B: the candidates in order, with the current velocities
        restarted = False
        for q in range(nb):
            i = bi[q]
            j = bj[q]
            gx = v[i, 0] - v[j, 0]
            gy = v[i, 1] - v[j, 1]
            gz = 0.0
            g2 = gx * gx + gy * gy
            if dim == 3:
                gz = v[i, 2] - v[j, 2]
                g2 += gz * gz
            u = bu[3 * q + 2] * gmax
            if u * u >= g2:  # reject with probability 1 - |g| / g_max
                continue
            ci, si, cj, sj = 1.0, 0.0, 1.0, 0.0
            if kwave != 0.0:  # the phases first: their latency hides behind the collision
                ci, si = small_phase(kwave * (xr[i] - xc))
                cj, sj = small_phase(kwave * (xr[j] - xc))
            g = math.sqrt(g2)
            sx, sy, sz = sample_sigma_hat(gx, gy, gz, g, dim, base_s, SIGMA_COUNTERS * (c + q))
            gn = collide_pair(v, i, j, dim, sx, sy, sz, alpha, delta)
            if kwave != 0.0:
                transfer(v, i, j, dim, -0.5 * (1.0 + alpha) * gn + delta, sx, sy, sz, ci, si, cj, sj, cph, tacc)
            acc[ACC_NCOLL] += 1.0
            acc[ACC_SUM_GN] -= gn
            acc[ACC_SUM_GN2] += gn * gn
            q1 = _speed2(v, i, dim, wx, wy, wz)
            q2 = _speed2(v, j, dim, wx, wy, wz)
            if q1 > smax2 or q2 > smax2:
                # a new fastest particle: raise the bound, recount the candidates of the remaining time
                smax2 = max(q1, q2)
                smax = math.sqrt(smax2) * (1.0 + 1e-12)
                smax2 = smax * smax
                done = c + q + 1
                t_rem -= (done - c0) / rate
                if t_rem < 0.0:
                    t_rem = 0.0
                gmax = 2.0 * smax
                rate = npair_rate * gmax
                c0 = done
                m_end = c0 + stochastic_round(rate * t_rem, stream_uniform(base_r, nround))
                nround += 1
                acc[ACC_NRAISE] += 1.0
                c = done
                restarted = True
                break
        if not restarted:
            c += nb
    acc[ACC_NCAND] += m_end
    return smax


# ------------------------------------------------------------------------------ initial states
@njit(cache=True, parallel=True)
def init_velocities(v, seed, kind, replica0):
    """Fill v (R, N, d) with zero-mean velocities of unit temperature (m = 1), keyed by
    (seed, TAG_INIT + replica, particle, k).  kind 0: Maxwellian; kind 1: shell (all |v| equal:
    isotropic directions from normalised Gaussians).  Exact zero mean and T = 1 are imposed afterwards."""
    R, N, d = v.shape
    for r in prange(R):
        tag = TAG_INIT + TAG_STRIDE * (replica0 + r)
        for i in range(N):
            z0, z1 = normal_pair(seed, tag, i, 0)
            v[r, i, 0] = z0
            v[r, i, 1] = z1
            if d == 3:
                z2, _ = normal_pair(seed, tag, i, 1)
                v[r, i, 2] = z2
            if kind == 1:
                q = 0.0
                for a in range(d):
                    q += v[r, i, a] * v[r, i, a]
                q = math.sqrt(q)
                for a in range(d):
                    v[r, i, a] /= q
        # zero mean, unit temperature: (1/(N d)) sum |v|^2 = 1
        for a in range(d):
            s = 0.0
            for i in range(N):
                s += v[r, i, a]
            s /= N
            for i in range(N):
                v[r, i, a] -= s
        q = 0.0
        for i in range(N):
            for a in range(d):
                q += v[r, i, a] * v[r, i, a]
        f = math.sqrt(N * d / q)
        for i in range(N):
            for a in range(d):
                v[r, i, a] *= f


# --------------------------------------------------------------------------- homogeneous kernel
@njit(cache=True, inline="always")
def _moments(vr, rec):
    """Raw moments of one replica's velocities into rec: sums of v^2, v^4, v^6, mean velocity, max |v|."""
    N, d = vr.shape
    s2 = 0.0
    s4 = 0.0
    s6 = 0.0
    ux = 0.0
    uy = 0.0
    uz = 0.0
    q_max = 0.0
    for i in range(N):
        x = vr[i, 0]
        y = vr[i, 1]
        q = x * x + y * y
        ux += x
        uy += y
        if d == 3:
            z = vr[i, 2]
            q += z * z
            uz += z
        s2 += q
        s4 += q * q
        s6 += q * q * q
        if q > q_max:
            q_max = q
    rec[REC_SUM_V2] = s2
    rec[REC_SUM_V4] = s4
    rec[REC_SUM_V6] = s6
    rec[REC_UX] = ux / N
    rec[REC_UY] = uy / N
    rec[REC_UZ] = uz / N
    rec[REC_SMAX] = math.sqrt(q_max)


@njit(cache=True, parallel=True)
def measure(v, out):
    """Moments of every replica of v (R, N, d) into out (R, N_REC) (time-step columns left 0)."""
    for r in prange(v.shape[0]):
        out[r, :] = 0.0
        _moments(v[r], out[r])


@njit(cache=True, parallel=True)
def homogeneous_chunk(v, seed, step0, n_steps, replica0, alpha, delta, mass, pair_rate, nu_unit, dtau,
                      dt_fixed, batch, rec, cache_bytes=config.DSMC_IN_CACHE_BYTES):
    """Advance every replica of v (R, N, d) by ``n_steps`` steps; record each step into rec (R, n_steps, N_REC).

    Step ``s`` lasts dt = dtau / nu_E(T_s) (dtau mean free times at the temperature T_s at its start,
    nu_E(T) = nu_unit sqrt(T)), or ``dt_fixed`` if that is > 0; rec[r, s] holds the moments at the start of the step, dt, and the
    collision sums of the step (for the energy balance (2.9)).  Replicas run in parallel (one per thread);
    each is independent of the others and of the thread count.
    """
    R, N, d = v.shape
    for r in prange(R):
        vr = v[r]
        vflat = vr.reshape(N * d)
        bi = np.empty(batch, np.int64)
        bj = np.empty(batch, np.int64)
        bu = np.empty(3 * batch)
        acc = np.zeros(N_ACC)
        no_x = np.zeros(1)
        no_ph = np.zeros((0, 2))
        no_t = np.zeros((0, d + 2, 2))
        tag_a = TAG_STRIDE * (replica0 + r)
        for s in range(n_steps):
            out = rec[r, s]
            _moments(vr, out)
            ux = out[REC_UX]
            uy = out[REC_UY]
            uz = out[REC_UZ]
            t_kin = mass * (out[REC_SUM_V2] / N - (ux * ux + uy * uy + uz * uz)) / d
            if dt_fixed > 0.0:
                dt = dt_fixed
            else:
                dt = dtau / (nu_unit * math.sqrt(t_kin)) if t_kin > 0.0 else 0.0
            # bound of |v_i - w| with w = 0: |v_i| <= max |v| (exact, w need not be the mean)
            smax = out[REC_SMAX] * (1.0 + 1e-12)
            for a in range(N_ACC):
                acc[a] = 0.0
            collide_group(vr, vflat, 0, N, d, 0.0, 0.0, 0.0, smax, pair_rate, dt, alpha, delta,
                          seed, tag_a, step0 + s, 0, bi, bj, bu, acc, no_x, 0.0, 0.0, no_ph, no_t, cache_bytes)
            out[REC_DT] = dt
            out[REC_NCAND] = acc[ACC_NCAND]
            out[REC_NCOLL] = acc[ACC_NCOLL]
            out[REC_SUM_GN] = acc[ACC_SUM_GN]
            out[REC_SUM_GN2] = acc[ACC_SUM_GN2]
            out[REC_NRAISE] = acc[ACC_NRAISE]


# ------------------------------------------------------------------------- inhomogeneous kernel
# The slab kernel: positions resolved along x (periodic, n_cells slabs), d = 2 or 3 velocities.  Per sample
# it records the scalars below and, for every mode m = 0 .. M (m = 0: box totals), the complex Fourier sums
# sum_i psi_i exp(-i m k x_i) (re, im) of the quantities (per unit mass):
#   post-collision:  1, v_a (a < d), e = |v|^2/2, v_x v_a (a < d), e v_x        (2d + 3)
#   pre-collision (at the same positions, velocities before the step's collisions):  v_x v_a, e v_x  (d + 1)
#   collisions of the sample period: momentum transfer (d), energy transfer, energy source  (d + 2)
#   post-collision: e^2 (the fourth moment: the local a2)  (1)
# (see :func:`transfer`; the time integrals over the period, not rates).
SLAB_TIME, SLAB_NCOLL, SLAB_NCAND, SLAB_SUM_GN, SLAB_SUM_GN2, SLAB_NRAISE, SLAB_SUM_V4 = 0, 1, 2, 3, 4, 5, 6
SLAB_NSCALAR = 7


def slab_layout(dim: int) -> dict:
    """Offsets (in complex quantities) of the per-mode block of a slab record, and its length."""
    d = dim
    lay = {"n": 0, "p": 1, "e": d + 1, "fp": d + 2, "fe": 2 * d + 2, "pre_fp": 2 * d + 3, "pre_fe": 3 * d + 3,
           "tp": 3 * d + 4, "te": 4 * d + 4, "src": 4 * d + 5, "e2": 4 * d + 6, "per_mode": 4 * d + 7}
    return lay


def slab_record_width(dim: int, n_modes: int) -> int:
    """Floats per sample of the slab record with modes 0 .. n_modes."""
    return SLAB_NSCALAR + 2 * (n_modes + 1) * slab_layout(dim)["per_mode"]


@njit(cache=True, inline="always")
def _cell_of(x, inv_dx, n_cells):
    c = int(x * inv_dx)
    if c >= n_cells:
        c = n_cells - 1
    if c < 0:
        c = 0
    return c


@njit(cache=True)
def _stream_sort_periodic(xr, vr, xo, vo, cell_of, cnt, off, wsum, dt, length, inv_dx, n_cells):
    """:func:`_stream_sort_d` for d = vr.shape[1]."""
    if vr.shape[1] == 2:
        _stream_sort_d(xr, vr, xo, vo, cell_of, cnt, off, wsum, dt, length, inv_dx, n_cells, 2)
    else:
        _stream_sort_d(xr, vr, xo, vo, cell_of, cnt, off, wsum, dt, length, inv_dx, n_cells, 3)


@njit(cache=True)
def _stream_sort_d(xr, vr, xo, vo, cell_of, cnt, off, wsum, dt, length, inv_dx, n_cells, d):
    """Free streaming x += v_x dt in the periodic box [0, length) and a stable counting sort of the particles
    by slab into (xo, vo); off[c] is then the first particle of cell c and wsum[c] the sum of its velocities
    (added in the cell's order, as a loop over the sorted cell would add them).  (The geometry of the box
    lives here: walls or a second resolved direction change this function and the cell index.)

    ``cell_of`` (int32, N) is work space.  The position is wrapped by x - length floor(x / length) (then x >=
    length is folded back); inside (0, length (1 - 2^-50)) that is x itself, taken without the division.
    ``d`` = vr.shape[1], a literal (2 or 3; see :func:`slab_chunk`)."""
    N = vr.shape[0]
    inside = length * (1.0 - 2.0 ** -50)  # 0 < x < inside: x / length rounds below 1, floor 0, x unchanged
    for c in range(n_cells + 1):
        cnt[c] = 0
    for i in range(N):
        xi = xr[i] + vr[i, 0] * dt
        if not (0.0 < xi < inside):
            xi -= length * math.floor(xi / length)
            if xi >= length:
                xi -= length
        xr[i] = xi
        c = _cell_of(xi, inv_dx, n_cells)
        cell_of[i] = c
        cnt[c] += 1
    off[0] = 0
    for c in range(n_cells):
        off[c + 1] = off[c] + cnt[c]
    for c in range(n_cells):
        cnt[c] = off[c]
        for a in range(d):
            wsum[c, a] = 0.0
    for i in range(N):
        c = cell_of[i]
        p = cnt[c]
        cnt[c] = p + 1
        xo[p] = xr[i]
        for a in range(d):
            w = vr[i, a]
            vo[p, a] = w
            wsum[c, a] += w


@njit(cache=True)
def _phases(xr, k, cs, sn, i0, i1):
    """(cos, sin) of k x of the particles i0 .. i1 - 1 into cs, sn."""
    for i in range(i0, i1):
        t = k * xr[i]
        c = math.cos(t)  # both of one argument before the stores (which might alias xr): one sincos call
        s = math.sin(t)
        cs[i] = c
        sn[i] = s


#: Particles per block of :func:`_probe` (their velocities and phase powers stay in L1 over the modes); the
#: sampled steps of :func:`slab_chunk` probe and collide groups of whole cells of at least this many particles.
PROBE_BLOCK = 256
#: Rows of the work space of :func:`_probe` (PROBE_ROWS, 2 PROBE_BLOCK): the phase powers and the weights.
PROBE_ROWS = 8


@njit(cache=True, inline="always")
def _probe_terms(vr, i, d):
    """v_x, v_y, v_z (0 in d = 2), |v|^2 and e = |v|^2 / 2 of particle i."""
    vx = vr[i, 0]
    vy = vr[i, 1]
    vz = vr[i, 2] if d == 3 else 0.0
    q = vx * vx
    q += vy * vy
    if d == 3:
        q += vz * vz
    return vx, vy, vz, q, q * 0.5


@njit(cache=True, inline="always")
def _add_phased(sr, si, w, pr, pim):
    """(sr, si) + w (pr, pim): a weight added to a complex Fourier sum."""
    return sr + w * pr, si + w * pim


@njit(cache=True, inline="always")
def _stored_add(s, buf, q, w):
    """s + w, with the weight w kept in buf[q] for the later modes."""
    buf[q] = w
    return s + w


@njit(cache=True)
def _probe(vr, cs, sn, out, n_modes, pre, i_begin, i_end, pp):
    """:func:`_probe_d` for d = vr.shape[1]."""
    if vr.shape[1] == 2:
        _probe_d(vr, cs, sn, out, n_modes, pre, i_begin, i_end, pp, 2)
    else:
        _probe_d(vr, cs, sn, out, n_modes, pre, i_begin, i_end, pp, 3)


@njit(cache=True)
def _probe_d(vr, cs, sn, out, n_modes, pre, i_begin, i_end, pp, d):
    """Fourier sums of the slab record (see the layout above) over the particles i_begin .. i_end - 1 added
    into ``out`` (the record of one sample, zeroed by the caller; the particles of a sample are added in
    order, in one call or in consecutive ranges): post-collision quantities and the sum of |v|^4, or
    (``pre``) the fluxes before the collisions.  Modes m >= 1 by powers of the mode-1 phase (cs - i sn).
    ``pp`` (PROBE_ROWS, 2 PROBE_BLOCK) is work space; ``d`` = vr.shape[1], a literal (see :func:`slab_chunk`).

    The particles are taken in blocks of PROBE_BLOCK (the last block of the range up to twice that).  A first
    pass over a block adds mode 0 (phase 1: the weights themselves, w * 1 = w; its imaginary parts, sums of
    w * 0 = +-0 from +0, stay +0 untouched) and stores the weights (v_x v_a, e v_x, e, e^2) in ``pp``; then
    mode after mode, the phase powers and the flux sums in one pass and (not ``pre``) the other sums in a
    second, with the sums of a pass held in scalars (registers) over the block.  Every sum still adds its
    terms in particle order, the same terms (the same products, rounded once) as a plain double loop
    (particles, then modes) adding into ``out``."""
    per = 4 * d + 7
    ppr = pp[0]  # the phase power of the current mode, per particle of the block
    ppi = pp[1]
    wxx = pp[2]  # the weights v_x v_x, v_x v_y, v_x v_z, e v_x, e, e^2 of the block's particles
    wxy = pp[3]
    wxz = pp[4]
    wex = pp[5]
    we = pp[6]
    wee = pp[7]
    v4 = out[SLAB_SUM_V4]
    i0 = i_begin
    while i0 < i_end:
        nb = i_end - i0 if i_end - i0 < 2 * PROBE_BLOCK else PROBE_BLOCK
        for m in range(n_modes + 1):
            b = SLAB_NSCALAR + 2 * per * m
            o = b + 2 * (2 * d + 3) if pre else b + 2 * (d + 2)  # the flux sums v_x v_a, e v_x
            fxr, fxi, fyr, fyi = out[o], out[o + 1], out[o + 2], out[o + 3]
            fzr = out[o + 4] if d == 3 else 0.0
            fzi = out[o + 5] if d == 3 else 0.0
            fer, fei = out[o + 2 * d], out[o + 2 * d + 1]
            nr, ni, vxr, vxi, vyr, vyi, vzr, vzi, er, ei, e2r, e2i = (0.0,) * 12
            if not pre:
                nr, ni, vxr, vxi, vyr, vyi = out[b], out[b + 1], out[b + 2], out[b + 3], out[b + 4], out[b + 5]
                vzr = out[b + 6] if d == 3 else 0.0
                vzi = out[b + 7] if d == 3 else 0.0
                er, ei = out[b + 2 * (d + 1)], out[b + 2 * (d + 1) + 1]
                e2r, e2i = out[b + 2 * (4 * d + 6)], out[b + 2 * (4 * d + 6) + 1]
            if m == 0:
                for q in range(nb):
                    vx, vy, vz, v2, e = _probe_terms(vr, i0 + q, d)
                    ppr[q] = 1.0
                    ppi[q] = 0.0
                    fxr = _stored_add(fxr, wxx, q, vx * vx)
                    fyr = _stored_add(fyr, wxy, q, vx * vy)
                    if d == 3:
                        fzr = _stored_add(fzr, wxz, q, vx * vz)
                    fer = _stored_add(fer, wex, q, e * vx)
                    if not pre:
                        v4 += v2 * v2
                        nr += 1.0
                        vxr += vx
                        vyr += vy
                        if d == 3:
                            vzr += vz
                        er = _stored_add(er, we, q, e)
                        e2r = _stored_add(e2r, wee, q, e * e)
            else:
                for q in range(nb):
                    i = i0 + q
                    # (p)(cs - i sn)
                    pr, pim = ppr[q] * cs[i] + ppi[q] * sn[i], ppi[q] * cs[i] - ppr[q] * sn[i]
                    ppr[q] = pr
                    ppi[q] = pim
                    fxr, fxi = _add_phased(fxr, fxi, wxx[q], pr, pim)
                    fyr, fyi = _add_phased(fyr, fyi, wxy[q], pr, pim)
                    if d == 3:
                        fzr, fzi = _add_phased(fzr, fzi, wxz[q], pr, pim)
                    fer, fei = _add_phased(fer, fei, wex[q], pr, pim)
                if not pre:  # a second pass with the powers just stored: fewer live sums (no spills)
                    for q in range(nb):
                        i = i0 + q
                        pr = ppr[q]
                        pim = ppi[q]
                        nr += pr
                        ni += pim
                        vxr, vxi = _add_phased(vxr, vxi, vr[i, 0], pr, pim)
                        vyr, vyi = _add_phased(vyr, vyi, vr[i, 1], pr, pim)
                        if d == 3:
                            vzr, vzi = _add_phased(vzr, vzi, vr[i, 2], pr, pim)
                        er, ei = _add_phased(er, ei, we[q], pr, pim)
                        e2r, e2i = _add_phased(e2r, e2i, wee[q], pr, pim)
            out[o], out[o + 1], out[o + 2], out[o + 3] = fxr, fxi, fyr, fyi
            if d == 3:
                out[o + 4], out[o + 5] = fzr, fzi
            out[o + 2 * d], out[o + 2 * d + 1] = fer, fei
            if not pre:
                out[b], out[b + 1], out[b + 2], out[b + 3], out[b + 4], out[b + 5] = nr, ni, vxr, vxi, vyr, vyi
                if d == 3:
                    out[b + 6], out[b + 7] = vzr, vzi
                out[b + 2 * (d + 1)], out[b + 2 * (d + 1) + 1] = er, ei
                out[b + 2 * (4 * d + 6)], out[b + 2 * (4 * d + 6) + 1] = e2r, e2i
        i0 += nb
    if not pre:
        out[SLAB_SUM_V4] = v4


@njit(cache=True, inline="always")
def _cell_bound(vr, start, n_c, wsum, c, d):
    """Mean velocity (wx, wy, wz) of the particles vr[start:start + n_c] of cell c (wsum[c]: the sum of their
    velocities) and the exact bound of their speeds about it, max |v_i - w| (1 + 1e-12).  (Inlined, and no
    view of wsum: a call per cell costs a third of the collision stage at 40 particles per cell.)  d =
    vr.shape[1]."""
    wx = wsum[c, 0] / n_c
    wy = wsum[c, 1] / n_c
    wz = wsum[c, 2] / n_c if d == 3 else 0.0
    q_max = 0.0
    for i in range(start, start + n_c):
        q = _speed2(vr, i, d, wx, wy, wz)
        if q > q_max:
            q_max = q
    return wx, wy, wz, math.sqrt(q_max) * (1.0 + 1e-12)


@njit(cache=True)
def _collide_cells(vr, vflat, xr, off, wsum, c_begin, c_end, pair_rate, dt, alpha, delta, seed, tag_a, step, bi,
                   bj, bu, acc, k, dx, cph, tacc, cache_bytes):
    """:func:`_collide_cells_d` for d = vr.shape[1]."""
    if vr.shape[1] == 2:
        _collide_cells_d(vr, vflat, xr, off, wsum, c_begin, c_end, pair_rate, dt, alpha, delta, seed, tag_a, step, bi,
                         bj, bu, acc, k, dx, cph, tacc, cache_bytes, 2)
    else:
        _collide_cells_d(vr, vflat, xr, off, wsum, c_begin, c_end, pair_rate, dt, alpha, delta, seed, tag_a, step, bi,
                         bj, bu, acc, k, dx, cph, tacc, cache_bytes, 3)


@njit(cache=True)
def _collide_cells_d(vr, vflat, xr, off, wsum, c_begin, c_end, pair_rate, dt, alpha, delta, seed, tag_a, step, bi,
                     bj, bu, acc, k, dx, cph, tacc, cache_bytes, d):
    """The collisions of one step in the cells c_begin .. c_end - 1, cell after cell (cell c holds
    vr[off[c]:off[c + 1]], the sum of its velocities is wsum[c]): :func:`collide_group` with the cell's mean velocity and exact speed bound, Bird's pair rate, the group key = cell, and the
    Fourier book-keeping (``k`` != 0) about the cell centre (c + 1/2) dx with the phases cph[c].  ``d`` =
    vr.shape[1], a literal (see :func:`slab_chunk`)."""
    n_cells = off.shape[0] - 1
    pre_p = hash3_prefix(seed, tag_a + TAG_PAIRS, step)  # the keys of cell c: hash4(seed, tag, step, c)
    pre_s = hash3_prefix(seed, tag_a + TAG_SIGMA, step)
    pre_r = hash3_prefix(seed, tag_a + TAG_ROUND, step)
    # borrowed views for the call per cell: no reference counting of 9 arrays (18 atomic updates) per cell
    bv, bvflat, bxr, bbi, bbj, bbu, bacc, bcph, btacc = (borrow(vr), borrow(vflat), borrow(xr), borrow(bi),
                                                         borrow(bj), borrow(bu), borrow(acc), borrow(cph),
                                                         borrow(tacc))
    for c in range(c_begin, c_end):
        start = off[c]
        n_c = off[c + 1] - start
        if k != 0.0 and c + 1 < n_cells:  # the positions of the next cell (read by the book-keeping only)
            for i in range(off[c + 1], off[c + 2], 8):
                _prefetch(xr, i)
        if n_c < 2:
            continue
        wx, wy, wz, smax = _cell_bound(vr, start, n_c, wsum, c, d)
        collide_keyed(bv, bvflat, start, n_c, d, wx, wy, wz, smax, pair_rate, dt, alpha, delta, hash4_tail(pre_p, c),
                      hash4_tail(pre_s, c), hash4_tail(pre_r, c), bbi, bbj, bbu, bacc, bxr, k, (c + 0.5) * dx, bcph[c],
                      btacc, cache_bytes)


@njit(cache=True, parallel=True)
def slab_chunk(x, v, xb, vb, seed, step0, n_steps, sample_every, replica0, alpha, delta, length, n_cells,
               pair_rate, dt, k, n_modes, batch, rec, cache_bytes=config.DSMC_IN_CACHE_BYTES):
    """Advance every replica of the slab DSMC by ``n_steps`` steps of dt.

    x (R, N) positions in [0, length), v (R, N, d) velocities; xb, vb same-shape work buffers.  A step is
    Bird's splitting: free streaming along x (periodic), a stable counting sort into ``n_cells`` slabs (a
    cell is then contiguous), and the collisions of every cell during dt (:func:`collide_group` with the
    cell's mean velocity, the exact bound of its speeds, Bird's pair rate and the group key = cell; the
    Fourier book-keeping of :func:`transfer` for the modes 0 .. n_modes of k).  Every ``sample_every``
    steps (step0 and n_steps are multiples of it) the slab record of the sample (layout above) is written
    to rec[r, (s + 1) // sample_every - 1].  Replicas run in parallel, one per thread (:func:`_slab_replica`).
    """
    R, N = x.shape
    d = v.shape[2]
    dx = length / n_cells
    cph = np.empty((n_cells, max(n_modes, 1), 2))
    for c in range(n_cells):
        xc = (c + 0.5) * dx
        for m in range(n_modes):
            cph[c, m, 0] = math.cos((m + 1) * k * xc)
            cph[c, m, 1] = -math.sin((m + 1) * k * xc)
    for r in prange(R):
        cnt = np.zeros(n_cells + 1, np.int64)
        off = np.zeros(n_cells + 1, np.int64)
        cell_of = np.empty(N, np.int32)
        wsum = np.empty((n_cells, d))
        cs = np.empty(N)
        sn = np.empty(N)
        pp = np.empty((PROBE_ROWS, 2 * PROBE_BLOCK))
        bi = np.empty(batch, np.int64)
        bj = np.empty(batch, np.int64)
        bu = np.empty(3 * batch)
        acc = np.zeros(N_ACC)
        acc_sample = np.zeros(N_ACC)
        tacc = np.zeros((n_modes + 1, d + 2, 2))
        # d as a literal: the stages are compiled for d = 2 and d = 3, with no test of d left in their loops
        if d == 2:
            _slab_replica(x[r], v[r], xb[r], vb[r], rec[r], cph, cnt, off, cell_of, wsum, cs, sn, pp, bi, bj, bu, acc,
                          acc_sample, tacc, seed, step0, n_steps, sample_every, replica0 + r, alpha, delta, length,
                          n_cells, pair_rate, dt, k, n_modes, cache_bytes, 2)
        else:
            _slab_replica(x[r], v[r], xb[r], vb[r], rec[r], cph, cnt, off, cell_of, wsum, cs, sn, pp, bi, bj, bu, acc,
                          acc_sample, tacc, seed, step0, n_steps, sample_every, replica0 + r, alpha, delta, length,
                          n_cells, pair_rate, dt, k, n_modes, cache_bytes, 3)


@njit(cache=True)
def _slab_replica(x, v, xb, vb, rec, cph, cnt, off, cell_of, wsum, cs, sn, pp, bi, bj, bu, acc, acc_sample, tacc, seed,
                  step0, n_steps, sample_every, replica, alpha, delta, length, n_cells, pair_rate, dt, k, n_modes,
                  cache_bytes, d):
    """The steps of :func:`slab_chunk` for one replica: x (N,), v (N, d), work buffers xb, vb, its records rec
    (samples, width), cph[c, m - 1] = exp(-i m k xc) of the cell centres xc, and the work arrays of the stages
    (allocated by the caller; ``acc``, ``acc_sample`` and ``tacc`` zero).  ``d`` = v.shape[1] is a literal.

    Every array is used through a borrowed view (:func:`deltagas._borrow.borrow`; the arguments stay alive in
    the caller): the stage calls, per step and, on sampled steps, per group of cells, count no references."""
    N = x.shape[0]
    inv_dx = n_cells / length
    dx = length / n_cells
    nt = d + 2
    xr, vr, xo, vo, brec, cph = borrow(x), borrow(v), borrow(xb), borrow(vb), borrow(rec), borrow(cph)
    cnt, off, cell_of, wsum, cs, sn, pp = (borrow(cnt), borrow(off), borrow(cell_of), borrow(wsum), borrow(cs),
                                           borrow(sn), borrow(pp))
    bi, bj, bu, acc, acc_sample, tacc = borrow(bi), borrow(bj), borrow(bu), borrow(acc), borrow(acc_sample), borrow(tacc)
    swapped = False
    tag_a = TAG_STRIDE * replica
    for s in range(n_steps):
        step = step0 + s
        _stream_sort_d(xr, vr, xo, vo, cell_of, cnt, off, wsum, dt, length, inv_dx, n_cells, d)
        xr, xo = xo, xr
        vr, vo = vo, vr
        swapped = not swapped
        vflat = vr.reshape(N * d)
        sampling = (step + 1) % sample_every == 0
        for a in range(N_ACC):
            acc[a] = 0.0
        if sampling:
            out = brec[(s + 1) // sample_every - 1]
            out[:] = 0.0
        # sampled steps: groups of whole cells, in order: probe (before), collide, probe (after) while the
        # group is in cache (the collisions of a cell touch no other cell; every sum still runs in particle
        # order); other steps: one group of all cells
        c0 = 0
        while c0 < n_cells:
            c1 = n_cells
            if sampling:
                c1 = c0 + 1
                while c1 < n_cells and off[c1] - off[c0] < PROBE_BLOCK:
                    c1 += 1
                _phases(xr, k, cs, sn, off[c0], off[c1])  # collisions do not move particles: reused after them
                _probe_d(vr, cs, sn, out, n_modes, True, off[c0], off[c1], pp, d)
            _collide_cells_d(vr, vflat, xr, off, wsum, c0, c1, pair_rate, dt, alpha, delta, seed, tag_a, step, bi,
                             bj, bu, acc, k, dx, cph, tacc, cache_bytes, d)
            if sampling:
                _probe_d(vr, cs, sn, out, n_modes, False, off[c0], off[c1], pp, d)
            c0 = c1
        for a in range(N_ACC):
            acc_sample[a] += acc[a]
        if sampling:
            per = 4 * d + 7
            for m in range(n_modes + 1):
                o = SLAB_NSCALAR + 2 * (per * m + 3 * d + 4)
                for q in range(nt):
                    out[o + 2 * q] = tacc[m, q, 0]
                    out[o + 2 * q + 1] = tacc[m, q, 1]
            tacc[:] = 0.0
            out[SLAB_TIME] = (step + 1) * dt
            out[SLAB_NCOLL] = acc_sample[ACC_NCOLL]
            out[SLAB_NCAND] = acc_sample[ACC_NCAND]
            out[SLAB_SUM_GN] = acc_sample[ACC_SUM_GN]
            out[SLAB_SUM_GN2] = acc_sample[ACC_SUM_GN2]
            out[SLAB_NRAISE] = acc_sample[ACC_NRAISE]
            for a in range(N_ACC):
                acc_sample[a] = 0.0
    if swapped:
        x[:] = xr
        v[:, :] = vr


@njit(cache=True)
def row_mean(v):
    """The mean of the rows of v (N, d): the sums taken row after row, then divided by N, which is bit for bit
    numpy's ``v.mean(axis=0)`` of a C-contiguous array (its reduction over the outer axis adds row by row), at
    a fraction of its cost for small d (the perturbations of the slab DSMC)."""
    n, d = v.shape
    out = np.zeros(d)
    for i in range(n):
        for a in range(d):
            out[a] += v[i, a]
    for a in range(d):
        out[a] /= n
    return out


# ------------------------------------------------------------------------------- test wrappers
@njit(cache=True)
def collide_pairs_array(v1, v2, s_hat, alpha, delta):
    """Vectorised wrapper of :func:`collide_pair` (for tests against :func:`deltagas.model.collide`).
    Returns (v1', v2', g.s)."""
    n, d = v1.shape
    out1 = np.empty_like(v1)
    out2 = np.empty_like(v2)
    gn = np.empty(n)
    w = np.empty((2, d))
    for m in range(n):
        for a in range(d):
            w[0, a] = v1[m, a]
            w[1, a] = v2[m, a]
        sz = s_hat[m, 2] if d == 3 else 0.0
        gn[m] = collide_pair(w, 0, 1, d, s_hat[m, 0], s_hat[m, 1], sz, alpha, delta)
        for a in range(d):
            out1[m, a] = w[0, a]
            out2[m, a] = w[1, a]
    return out1, out2, gn


@njit(cache=True)
def sample_sigma_array(g, seed, n):
    """n samples of :func:`sample_sigma_hat` for one relative velocity g (d = len(g)), for tests."""
    d = g.shape[0]
    gg = 0.0
    for a in range(d):
        gg += g[a] * g[a]
    gg = math.sqrt(gg)
    gz = g[2] if d == 3 else 0.0
    out = np.empty((n, d))
    for m in range(n):
        base = hash4(seed, TAG_SIGMA, m, 0)
        sx, sy, sz = sample_sigma_hat(g[0], g[1], gz, gg, d, base, 0)
        out[m, 0] = sx
        out[m, 1] = sy
        if d == 3:
            out[m, 2] = sz
    return out


@njit(cache=True, inline="always")
def _uniform_key(seed, a, b, c):
    return float(hash4(seed, a, b, c) >> _S11) * _INV53


@njit(cache=True, parallel=True)
def init_positions(x, seed, length, replica0):
    """Uniform random positions in [0, length) keyed by (seed, TAG_INIT + replica, particle, 7)."""
    R, N = x.shape
    for r in prange(R):
        tag = TAG_INIT + TAG_STRIDE * (replica0 + r)
        for i in range(N):
            x[r, i] = length * _uniform_key(seed, tag, i, 7)

