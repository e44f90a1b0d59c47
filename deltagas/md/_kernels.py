"""Numba kernels of the event-driven MD engine.

Everything here works on preallocated arrays owned by :class:`deltagas.md.engine.EventDrivenMD`; nothing
allocates inside the event loop.  Positions and velocities always have three components: in d = 2 the z
components are zero, the box has one cell along z and the neighbour stencil has no z offsets, so one
compiled code path serves disks and spheres (the kick of a collision lies along sigma_hat, whose z
component is exactly 0 in d = 2).

Data layout (N particles; each particle's data are three cache lines)
----------------------------------------------------------------------
``R[N, 8]`` float64, 64 bytes per particle: ``x y z vx vy vz t_loc t_last``.  The position is the one at
the particle's own time ``t_loc`` (lazy streaming: a particle is moved only when it takes part in an
event); ``t_last`` is the time of its last collision (inelastic-collapse guard).

``E[N, 4]`` float64: the best and second-best predicted collision times ``t1 <= t2`` and the next cell
crossing time.

``I[N, 16]`` int32, 64 bytes per particle: partners and their collision counters at prediction time
(``p1 c1 p2 c2``), the crossing code (2 axis + up), the particle's collision counter, its linear cell,
the collapse-guard counter, its cell coordinates, the previous particle in its cell list, its periodic
image counters (unwrapped position = ``x + img L``) and its original number (particles are renumbered in
cell order from time to time, :func:`sort_particles`, so that neighbours are close in memory).

Cell lists: ``head[ncells]``, ``nxt[N]`` (int32; doubly linked through ``I[:, I_PRV]``, O(1) removal).
Cells have sides >= sigma (times 1 + 1e-8), so every possible partner of a particle is in its 3^d
neighbouring cells; with fewer than three cells along an axis the stencil visits the same cell with
different image shifts, which is exactly right.

Event calendar: one event per particle (Marin, Risso & Cordero, J. Comput. Phys. 109, 306 (1993)): the
earlier of its best predicted collision and its next cell crossing.  The keys sit in a complete binary
tournament tree ``T[2P, 2]`` (key, particle) with P = next power of two >= N; node 1 holds the earliest
event, updating a leaf is O(log N).  Lazy invalidation: a collision whose partner has collided since the
prediction (counter changed) is stale.  Every particle keeps its two best predictions from its last
scan, and everything it did not keep is no earlier than the second: a stale best is replaced by the
second (a pair whose partner has changed since is covered by the partner's own, newer, prediction) and
only when nothing is left the particle is predicted from scratch.

Round-off strategy
------------------
* Times are relative to ``F[F_ORIGIN]``; every ``renorm_every`` events and at the end of every
  :func:`run_events` call all particles are streamed to the current time and the clock is reset to 0
  (:func:`renormalise`), so that neither the clock nor ``t - t_loc`` grows without bound.
* Pair geometry is computed in one form wherever it is evaluated (:func:`_flush`, the collision): seen from
  either particle, b = r . g and r . r come out bit-identical (IEEE rounding is symmetric), so a prediction
  and the collision it triggers agree on whether the pair approaches.
* A pair that is (by round-off) overlapping and approaching is given collision time 0: it collides at
  once, so overlaps can never grow.  A pair that reaches its predicted contact not approaching (a grazing
  contact, b >= 0 by round-off) does not collide; it is re-predicted and, evaluated in the same
  arithmetic, is then receding.
* Crossing times are clamped at 0 (a particle that round-off left just outside its cell moves on at once).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# columns of R
X, Y, Z, VX, VY, VZ, TL, TC = 0, 1, 2, 3, 4, 5, 6, 7
NREC = 8
# columns of E
E_T1, E_T2, E_TX = 0, 1, 2
NE = 4
# columns of I
(I_P1, I_C1, I_P2, I_C2, I_CODE, I_COUNT, I_CID, I_FAST, I_CX, I_CY, I_CZ, I_PRV, I_IX, I_IY, I_IZ,
 I_ID) = range(16)
NI = 16

# float state F
F_T = 0  # clock (relative to F_ORIGIN)
F_ORIGIN = 1  # absolute time of clock 0
F_W = 2  # 9 entries: collision virial sum_coll m dv_1,a r_12,b (a, b = x, y, z)
F_DE = 11  # sum of collisional kinetic-energy changes
F_MINR = 12  # smallest |r_12| / sigma at a collision
F_MINC = 13  # smallest (r_12^2 - sigma^2) / sigma^2 of scanned pairs (only with the overlap check on)
F_GN = 14  # sum of |g . sigma_hat| over collisions
F_ORIGIN_C = 15  # Kahan compensation of F_ORIGIN
# transfer sums for the Einstein-Helfand transport coefficients (closed free-flight segments only: a
# particle's flight since its last collision t_last is added at its next collision; the engine adds the
# open ones when the sums are read)
F_KS = 16  # 9 entries: sum over closed flights of m v_a v_b dt (kinetic momentum flux, time-integrated)
F_KQ = 25  # 3 entries: sum over closed flights of (m v^2/2) v_a dt (kinetic energy flux, time-integrated)
F_CQ = 28  # 3 entries: collisional energy transfer sum_coll (de_1 - de_2)/2 r_12,a
NF = 31

# int state S
(S_EVENTS, S_COLL, S_CROSS, S_STALE, S_GRAZE, S_RENORM, S_SINCE, S_STATUS, S_BAD_I, S_BAD_J, S_NLOG, S_PROMOTE,
 S_SINCE_SORT, S_SORTS) = range(14)
NS = 14

# float parameters par / int parameters ipar
P_ALPHA, P_DELTA, P_SIGMA, P_MASS, P_OVERLAP_TOL, P_COLLAPSE_TAU = range(6)
NPAR = 6
I_CHECK, I_COLLAPSE_COUNT, I_RENORM_EVERY, I_SORT_EVERY = range(4)
NIPAR = 4

# status codes
ST_TIME, ST_EVENTS, ST_COLLAPSE, ST_OVERLAP = 0, 1, 2, 3

# log columns: t, v1(3), v2(3), sigma_hat(3), v1'(3), v2'(3), dE, |r_12|, particle 1, particle 2
LOG_T, LOG_V1, LOG_V2, LOG_S, LOG_V1P, LOG_V2P, LOG_DE, LOG_R, LOG_I, LOG_J = 0, 1, 4, 7, 10, 13, 16, 17, 18, 19
NLOG = 20

INF = np.inf

_JIT = dict(cache=True, error_model="numpy", nogil=True)


# ----------------------------------------------------------------------------------------- utilities
@njit(**_JIT)
def neighbour_offsets(dim):
    """The 3^d stencil offsets (rows of (ex, ey, ez)) and, for each crossing code 2 a + up, the rows of
    the layer of 3^(d-1) cells that a crossing along axis a brings into the neighbourhood."""
    n = 3**dim
    offs = np.zeros((n, 3), dtype=np.int64)
    k = 0
    zlo = -1 if dim == 3 else 0
    zhi = 2 if dim == 3 else 1
    for ez in range(zlo, zhi):
        for ey in range(-1, 2):
            for ex in range(-1, 2):
                offs[k, 0] = ex
                offs[k, 1] = ey
                offs[k, 2] = ez
                k += 1
    m = 3 ** (dim - 1)
    layers = np.zeros((6, m), dtype=np.int64)
    for a in range(dim):
        for up in range(2):
            s = 1 if up == 1 else -1
            q = 0
            for r in range(n):
                if offs[r, a] == s:
                    layers[2 * a + up, q] = r
                    q += 1
    return offs, layers


@njit(**_JIT)
def tree_update(T, i, key):
    """Set particle i's key and restore the tournament tree on its path to the root (O(log N))."""
    P = T.shape[0] // 2
    k = P + i
    T[k, 0] = key
    k >>= 1
    while k >= 1:
        lft = 2 * k
        if T[lft, 0] <= T[lft + 1, 0]:
            wt = T[lft, 0]
            w = T[lft, 1]
        else:
            wt = T[lft + 1, 0]
            w = T[lft + 1, 1]
        if T[k, 1] == w and T[k, 0] == wt:
            return  # this node (hence every ancestor) is unchanged
        T[k, 0] = wt
        T[k, 1] = w
        k >>= 1


@njit(**_JIT)
def tree_build(T, E, n):
    P = T.shape[0] // 2
    for i in range(P):
        T[P + i, 1] = i
        T[P + i, 0] = min(E[i, E_T1], E[i, E_TX]) if i < n else INF
    tree_fill(T)


@njit(inline="always")
def tree_fill(T):
    """The internal nodes of the tournament tree from its leaves ``T[P:]``."""
    P = T.shape[0] // 2
    for k in range(P - 1, 0, -1):
        lft = 2 * k
        if T[lft, 0] <= T[lft + 1, 0]:
            T[k, 0] = T[lft, 0]
            T[k, 1] = T[lft, 1]
        else:
            T[k, 0] = T[lft + 1, 0]
            T[k, 1] = T[lft + 1, 1]


@njit(inline="always")
def cell_insert(i, c, head, nxt, I):
    h = head[c]
    nxt[i] = h
    I[i, I_PRV] = -1
    if h >= 0:
        I[h, I_PRV] = i
    head[c] = i
    I[i, I_CID] = c


@njit(inline="always")
def cell_remove(i, head, nxt, I):
    p = I[i, I_PRV]
    q = nxt[i]
    if p >= 0:
        nxt[p] = q
    else:
        head[I[i, I_CID]] = q
    if q >= 0:
        I[q, I_PRV] = p


@njit(inline="always")
def wrap_cell(c, n):
    """(c wrapped into 0 .. n-1, the image offset -1, 0 or 1) for a cell index at most one box away."""
    if c < 0:
        return c + n, -1
    if c >= n:
        return c - n, 1
    return c, 0


@njit(inline="always")
def stencil_cell(cx, cy, cz, ox, oy, oz, nc):
    """Linear index of cell (cx + ox, cy + oy, cz + oz) of the periodic grid of nc cells per axis, and the
    image offsets (-1, 0, 1 per axis) of the wrap: partners there are seen at r + offset * L."""
    nx, ix = wrap_cell(cx + ox, nc[0])
    ny, iy = wrap_cell(cy + oy, nc[1])
    nz, iz = wrap_cell(cz + oz, nc[2])
    return nx + nc[0] * (ny + nc[1] * nz), ix, iy, iz


@njit(inline="always")
def gather_into(W, q, R, j, sx, sy, sz):
    """Column q of a prediction workspace: particle j's record and the image shift S it is seen with."""
    W[W_X, q] = R[j, X]
    W[W_Y, q] = R[j, Y]
    W[W_Z, q] = R[j, Z]
    W[W_VX, q] = R[j, VX]
    W[W_VY, q] = R[j, VY]
    W[W_VZ, q] = R[j, VZ]
    W[W_TL, q] = R[j, TL]
    W[W_SX, q] = sx
    W[W_SY, q] = sy
    W[W_SZ, q] = sz


@njit(inline="always")
def permute_records(perm, R, E, I, c1, c2, shift):
    """Apply the renumbering perm (perm[new] = old slot) to the records R, E, I and to the partner columns
    c1, c2 of I (values slot << shift | low bits, negative = none).  Returns the inverse permutation."""
    n = R.shape[0]
    inv = np.empty(n, dtype=np.int64)
    for q in range(n):
        inv[perm[q]] = q
    tmp = R[perm]
    R[:, :] = tmp
    tmpe = E[perm]
    E[:, :] = tmpe
    tmpi = I[perm]
    low = (np.int32(1) << shift) - 1
    for q in range(n):
        for col in (c1, c2):
            p = tmpi[q, col]
            if p >= 0:
                tmpi[q, col] = (np.int32(inv[p >> shift]) << shift) | (p & low)
    I[:, :] = tmpi
    return inv


@njit(inline="always")
def wrap_and_bin(i, R, I, box, clen, nc):
    """Wrap particle i's position into the box (counting images), store its cell coordinates and return
    its linear cell index (cells of side ``clen``)."""
    for a in range(3):
        L = box[a]
        x = R[i, a]
        s = math.floor(x / L)
        if s != 0.0:
            R[i, a] = x - s * L
            I[i, I_IX + a] += np.int32(s)
        if R[i, a] >= L:  # x - floor(x/L) L can round up to L
            R[i, a] -= L
            I[i, I_IX + a] += 1
        c = np.int64(math.floor(R[i, a] / clen[a]))
        if c >= nc[a]:
            c = nc[a] - 1
        if c < 0:
            c = 0
        I[i, I_CX + a] = c
    return I[i, I_CX] + nc[0] * (I[i, I_CY] + nc[1] * I[i, I_CZ])


@njit(**_JIT)
def build_cells(R, I, head, nxt, box, clen, nc):
    """Wrap positions into the box (counting images) and fill the cell lists."""
    head[:] = -1
    for i in range(R.shape[0]):
        cell_insert(i, wrap_and_bin(i, R, I, box, clen, nc), head, nxt, I)


# ----------------------------------------------------------------------------------- collision rule
@njit(inline="always")
def kick(gn, alpha, delta):
    """Velocity change of particle 1 along sigma_hat, (2.7): -(1 + alpha)/2 (g . sigma_hat) + Delta;
    particle 2 gets minus that (2.8)."""
    return -0.5 * (1.0 + alpha) * gn + delta


@njit(**_JIT)
def collide_scalar(v1, v2, s, alpha, delta, mass):
    """The engine's collision rule on one pair (2- or 3-vectors; s the unit vector from particle 2 to
    particle 1): returns (v1', v2', energy change).  Used by the tests against deltagas.model.collide."""
    d = v1.shape[0]
    gn = 0.0
    for a in range(d):
        gn += (v1[a] - v2[a]) * s[a]
    k = kick(gn, alpha, delta)
    v1p = np.empty(d)
    v2p = np.empty(d)
    e0 = 0.0
    e1 = 0.0
    for a in range(d):
        v1p[a] = v1[a] + k * s[a]
        v2p[a] = v2[a] - k * s[a]
        e0 += v1[a] * v1[a] + v2[a] * v2[a]
        e1 += v1p[a] * v1p[a] + v2p[a] * v2p[a]
    return v1p, v2p, 0.5 * mass * (e1 - e0)


@njit(inline="always")
def record_pair(S, I, i, j):
    """Remember the pair (original numbers, lower storage slot first) behind a stop (collapse, overlap)."""
    lo = i if i < j else j
    hi = j if i < j else i
    S[S_BAD_I] = I[lo, I_ID]
    S[S_BAD_J] = I[hi, I_ID]


@njit(inline="always")
def collapse_guard(p, t, A, tcol, I, tau, ncollapse):
    """Inelastic-collapse guard at a collision of particle p at time t: ``A[p, tcol]`` holds the time of
    its previous collision, ``I[p, I_FAST]`` the collisions in a row each within ``tau`` of the previous
    one.  True when that count reaches ``ncollapse``."""
    fast = False
    if t - A[p, tcol] < tau:
        I[p, I_FAST] += 1
        fast = I[p, I_FAST] >= ncollapse
    else:
        I[p, I_FAST] = 0
    A[p, tcol] = t
    return fast


@njit(inline="always")
def collision_guards(i, j, t, r, A, tcol, I, tau, ncollapse, check, sig2, tol, S):
    """The checks after a collision of i and j at time t, distance r: the inelastic-collapse guard of both
    (:func:`collapse_guard`) and, with the overlap check on, the contact distance.  Returns ST_COLLAPSE,
    ST_OVERLAP or ST_TIME (carry on), the pair recorded in S for the first two."""
    ci = collapse_guard(i, t, A, tcol, I, tau, ncollapse)
    cj = collapse_guard(j, t, A, tcol, I, tau, ncollapse)
    if ci or cj or check and r * r - sig2 < -tol * sig2:
        record_pair(S, I, i, j)
        return ST_COLLAPSE if ci or cj else ST_OVERLAP
    return ST_TIME


@njit(inline="always")
def collide_pair(i, j, t, R, I, A, tcol, Lx, Ly, Lz, alpha, delta, sigma, mass, F, S, log):
    """The collision (2.7)-(2.8) of particles i and j, both synced to t, with every collisional observable
    (virial tensor, energy change (2.9), sum of |g_n|, smallest contact distance, the kinetic transfer sums
    of the two free flights it ends and the collisional energy transfer, the log).  Shared by both
    engines.

    The geometry is evaluated in the canonical form of :func:`_pair_geometry` (lower storage slot first)
    with the nearest periodic image (the colliding one: boxes are longer than 2 sigma).  Returns |r_12|, or
    -1 if the pair is found receding (a grazing contact reached by round-off: no collision, counted in
    ``S[S_GRAZE]``); the caller re-predicts both particles either way.  Collision counters are the caller's."""
    lo = i if i < j else j
    hi = j if i < j else i
    ex = R[lo, X] - R[hi, X]
    ey = R[lo, Y] - R[hi, Y]
    ez = R[lo, Z] - R[hi, Z]
    sx = Lx * math.floor(ex / Lx + 0.5)
    sy = Ly * math.floor(ey / Ly + 0.5)
    sz = Lz * math.floor(ez / Lz + 0.5)
    dx, dy, dz, gx, gy, gz = _pair_geometry(R, lo, hi, t, sx, sy, sz)
    b = dx * gx + dy * gy + dz * gz
    if b >= 0.0:
        S[S_GRAZE] += 1
        return -1.0
    S[S_COLL] += 1
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    if r < F[F_MINR] * sigma:
        F[F_MINR] = r / sigma
    nxh = dx / r  # sigma_hat: from hi's centre to lo's centre
    nyh = dy / r
    nzh = dz / r
    gn = b / r  # g . sigma_hat < 0
    kk = kick(gn, alpha, delta)  # (2.7): v_lo' = v_lo + kk sigma_hat
    v1x = R[lo, VX]
    v1y = R[lo, VY]
    v1z = R[lo, VZ]
    v2x = R[hi, VX]
    v2y = R[hi, VY]
    v2z = R[hi, VZ]
    e0 = v1x * v1x + v1y * v1y + v1z * v1z + v2x * v2x + v2y * v2y + v2z * v2z
    _close_flight(F, mass, t - A[lo, tcol], v1x, v1y, v1z)  # the free flights ending here (A[:, tcol]:
    _close_flight(F, mass, t - A[hi, tcol], v2x, v2y, v2z)  # the engine's last-collision times)
    R[lo, VX] = v1x + kk * nxh
    R[lo, VY] = v1y + kk * nyh
    R[lo, VZ] = v1z + kk * nzh
    R[hi, VX] = v2x - kk * nxh  # (2.8)
    R[hi, VY] = v2y - kk * nyh
    R[hi, VZ] = v2z - kk * nzh
    e1 = (R[lo, VX] ** 2 + R[lo, VY] ** 2 + R[lo, VZ] ** 2
          + R[hi, VX] ** 2 + R[hi, VY] ** 2 + R[hi, VZ] ** 2)
    de = 0.5 * mass * (e1 - e0)  # (2.9), as it happened in floating point
    F[F_DE] += de
    F[F_GN] -= gn
    # collision virial sum m dv_lo,a r_b (the momentum carried across contact)
    mk = mass * kk
    F[F_W + 0] += mk * nxh * dx
    F[F_W + 1] += mk * nxh * dy
    F[F_W + 2] += mk * nxh * dz
    F[F_W + 3] += mk * nyh * dx
    F[F_W + 4] += mk * nyh * dy
    F[F_W + 5] += mk * nyh * dz
    F[F_W + 6] += mk * nzh * dx
    F[F_W + 7] += mk * nzh * dy
    F[F_W + 8] += mk * nzh * dz
    # energy carried across contact, (de_lo - de_hi)/2 r_12: symmetric in the labels (the collision's loss
    # de_lo + de_hi is booked at the midpoint; elastic: de_lo r_12)
    de1 = 0.25 * mass * (R[lo, VX] ** 2 + R[lo, VY] ** 2 + R[lo, VZ] ** 2
                         - (v1x * v1x + v1y * v1y + v1z * v1z)
                         - R[hi, VX] ** 2 - R[hi, VY] ** 2 - R[hi, VZ] ** 2
                         + (v2x * v2x + v2y * v2y + v2z * v2z))
    F[F_CQ + 0] += de1 * dx
    F[F_CQ + 1] += de1 * dy
    F[F_CQ + 2] += de1 * dz
    nl = S[S_NLOG]
    if nl < log.shape[0]:  # described with particle 1 the lower original number
        sw = I[lo, I_ID] > I[hi, I_ID]
        sg = -1.0 if sw else 1.0
        log[nl, LOG_T] = F[F_ORIGIN] + t
        log[nl, LOG_V1 + 0] = v2x if sw else v1x
        log[nl, LOG_V1 + 1] = v2y if sw else v1y
        log[nl, LOG_V1 + 2] = v2z if sw else v1z
        log[nl, LOG_V2 + 0] = v1x if sw else v2x
        log[nl, LOG_V2 + 1] = v1y if sw else v2y
        log[nl, LOG_V2 + 2] = v1z if sw else v2z
        log[nl, LOG_S + 0] = sg * nxh
        log[nl, LOG_S + 1] = sg * nyh
        log[nl, LOG_S + 2] = sg * nzh
        p1 = hi if sw else lo
        p2 = lo if sw else hi
        for a in range(3):
            log[nl, LOG_V1P + a] = R[p1, VX + a]
            log[nl, LOG_V2P + a] = R[p2, VX + a]
        log[nl, LOG_DE] = de
        log[nl, LOG_R] = r
        log[nl, LOG_I] = I[p1, I_ID]
        log[nl, LOG_J] = I[p2, I_ID]
        S[S_NLOG] = nl + 1
    return r


# ----------------------------------------------------------------------------------- predictions
@njit(inline="always")
def _pair_geometry(R, lo, hi, t, sx, sy, sz):
    """Canonical relative position r_lo - (r_hi + S) and velocity v_lo - v_hi at time t (hi's image shifted
    by S); the same operations in the same order wherever the pair is evaluated."""
    tlo = t - R[lo, TL]
    thi = t - R[hi, TL]
    dx = (R[lo, X] + R[lo, VX] * tlo) - (R[hi, X] + R[hi, VX] * thi) - sx
    dy = (R[lo, Y] + R[lo, VY] * tlo) - (R[hi, Y] + R[hi, VY] * thi) - sy
    dz = (R[lo, Z] + R[lo, VZ] * tlo) - (R[hi, Z] + R[hi, VZ] * thi) - sz
    gx = R[lo, VX] - R[hi, VX]
    gy = R[lo, VY] - R[hi, VY]
    gz = R[lo, VZ] - R[hi, VZ]
    return dx, dy, dz, gx, gy, gz


# workspace rows of a scan: the gathered partner data, then the results
W_X, W_Y, W_Z, W_VX, W_VY, W_VZ, W_TL, W_SX, W_SY, W_SZ, W_TC, W_C = range(12)
NW = 12
WCAP = 64  # partners gathered before they are evaluated (any value >= 1 works: a full buffer is flushed)


@njit(inline="always")
def contact_time(t, px, py, pz, ux, uy, uz, qx, qy, qz, vx, vy, vz, tl, sx, sy, sz, sig2):
    """Contact time (relative to t) of particle i, synced to t (position p, velocity u), with a partner
    whose record holds position q at its own time tl and velocity v, seen with the image shift S; and
    c = r^2 - sigma^2 at t.

    The geometry is that of :func:`_pair_geometry` from i's side: r = (p - q(t)) - S, g = u - v.  Seen from
    the partner's side the same numbers come out negated bit for bit (IEEE rounding is symmetric:
    a - b == -(b - a)), so b = r . g, c and g . g are identical whichever particle scans (and, for a synced
    particle, x + v * 0 == x, so its stored position can be used as is).  The time is inf unless the pair
    approaches (b < 0) with real roots (disc > 0); then 0 if it overlaps (c <= 0), else the smaller root
    in the cancellation-free form c / (-b + sqrt(disc)).

    Written without branches, as selects: the root is computed for every pair and clipped at 0.  Where
    b < 0 its denominator is positive, so it is <= 0 exactly when c <= 0, and ``max(root, 0.0)`` is the
    root for c > 0 and a zero for c <= 0 (+0, or -0 where c / (-b + sqrt(disc)) underflows; t + tau is
    the same for both, and only t + tau is used).  A branch per pair on data this random would be
    mispredicted for a good share of the pairs; without branches the loop over partners vectorises."""
    thj = t - tl
    dx = (px - (qx + vx * thj)) - sx
    dy = (py - (qy + vy * thj)) - sy
    dz = (pz - (qz + vz * thj)) - sz
    gx = ux - vx
    gy = uy - vy
    gz = uz - vz
    b = dx * gx + dy * gy + dz * gz
    c = dx * dx + dy * dy + dz * dz - sig2
    g2 = gx * gx + gy * gy + gz * gz
    disc = b * b - g2 * c
    root = max(c / (-b + math.sqrt(max(disc, 0.0))), 0.0)
    return (INF if (b >= 0.0) | (disc <= 0.0) else root), c


@njit(inline="always")
def contact_times(m, t, px, py, pz, ux, uy, uz, W, sig2):
    """Contact times of particle i (synced to t: position p, velocity u) with the m partners gathered in
    ``W`` (rows W_X ... W_SZ), into ``W[W_TC]`` (relative to t), and r^2 - sigma^2 into ``W[W_C]``: the
    arithmetic of :func:`contact_time` for each.  W's rows are contiguous and the body has no branches,
    so the compiler vectorises the loop (four partners at a time with AVX2).  Shared by both engines."""
    for q in range(m):
        W[W_TC, q], W[W_C, q] = contact_time(t, px, py, pz, ux, uy, uz, W[W_X, q], W[W_Y, q], W[W_Z, q],
                                             W[W_VX, q], W[W_VY, q], W[W_VZ, q], W[W_TL, q], W[W_SX, q],
                                             W[W_SY, q], W[W_SZ, q], sig2)


@njit(inline="always")
def _flush(m, t, px, py, pz, ux, uy, uz, W, J, sig2, b1t, b1j, b2t, b2j, minc):
    """Contact times of particle i (synced to t) with the m gathered partners (:func:`contact_times`), merged
    into the two slots (the two earliest are kept)."""
    contact_times(m, t, px, py, pz, ux, uy, uz, W, sig2)
    for q in range(m):
        tt = t + W[W_TC, q]
        if tt < b2t:  # sorted insertion into the two slots (slot 2 bounds everything not kept)
            if tt < b1t:
                b2t = b1t
                b2j = b1j
                b1t = tt
                b1j = J[q]
            else:
                b2t = tt
                b2j = J[q]
        if W[W_C, q] < minc:
            minc = W[W_C, q]
    return b1t, b1j, b2t, b2j, minc


@njit(inline="always")
def _gather(i, j, sx, sy, sz, R, nxt, W, J, m, t, px, py, pz, ux, uy, uz, sig2, b1t, b1j, b2t, b2j, minc):
    """Append the particles of the list starting at j (images shifted by S) to the workspace, evaluating
    it whenever it is full."""
    cap = W.shape[1]
    while j >= 0:
        if j != i:
            if m == cap:
                b1t, b1j, b2t, b2j, minc = _flush(m, t, px, py, pz, ux, uy, uz, W, J, sig2, b1t, b1j, b2t, b2j,
                                                  minc)
                m = 0
            gather_into(W, m, R, j, sx, sy, sz)
            J[m] = j
            m += 1
        j = nxt[j]
    return m, b1t, b1j, b2t, b2j, minc


@njit(**_JIT)
def scan(i, t, rows, nrows, R, I, head, nxt, box, nc, offs, sig2, b1t, b1j, b2t, b2j, F, check, W, J):
    """The two earliest collisions of particle i (synced to t) with the particles of the stencil rows
    ``rows[:nrows]`` of ``offs``, merged into the slots (b1t, b1j) <= (b2t, b2j) given (INF, -1 for empty);
    every pair not kept has a time >= the returned b2t.  ``W[NW, cap]``, ``J[cap]``: workspace."""
    cx = np.int64(I[i, I_CX])
    cy = np.int64(I[i, I_CY])
    cz = np.int64(I[i, I_CZ])
    ncx = nc[0]
    ncy = nc[1]
    ncz = nc[2]
    px = R[i, X]
    py = R[i, Y]
    pz = R[i, Z]
    ux = R[i, VX]
    uy = R[i, VY]
    uz = R[i, VZ]
    minc = INF
    m = 0
    twod = offs.shape[0] == 9
    interior = (0 < cx < ncx - 1) and (0 < cy < ncy - 1) and (twod or 0 < cz < ncz - 1)
    if interior:  # no wrap-around: the neighbour cells are at fixed linear offsets, no image shifts
        base = cx + ncx * (cy + ncy * cz)
        for r in range(nrows):
            o = rows[r]
            j = head[base + offs[o, 0] + ncx * (offs[o, 1] + ncy * offs[o, 2])]
            m, b1t, b1j, b2t, b2j, minc = _gather(i, j, 0.0, 0.0, 0.0, R, nxt, W, J, m, t, px, py, pz, ux, uy, uz,
                                                  sig2, b1t, b1j, b2t, b2j, minc)
    else:
        for r in range(nrows):
            o = rows[r]
            c, ix, iy, iz = stencil_cell(cx, cy, cz, offs[o, 0], offs[o, 1], offs[o, 2], nc)
            sx = -box[0] if ix < 0 else (box[0] if ix > 0 else 0.0)
            sy = -box[1] if iy < 0 else (box[1] if iy > 0 else 0.0)
            sz = -box[2] if iz < 0 else (box[2] if iz > 0 else 0.0)
            m, b1t, b1j, b2t, b2j, minc = _gather(i, head[c], sx, sy, sz, R, nxt, W, J, m, t, px, py, pz, ux, uy, uz,
                                                  sig2, b1t, b1j, b2t, b2j, minc)
    b1t, b1j, b2t, b2j, minc = _flush(m, t, px, py, pz, ux, uy, uz, W, J, sig2, b1t, b1j, b2t, b2j, minc)
    if check and minc / sig2 < F[F_MINC]:
        F[F_MINC] = minc / sig2
    return b1t, b1j, b2t, b2j


@njit(inline="always")
def cross_time(i, t, R, I, clen):
    """Next cell crossing of particle i (synced to t): (time, 2 axis + up)."""
    best = INF
    code = -1
    for a in range(3):
        v = R[i, VX + a]
        if v > 0.0:
            dt = ((I[i, I_CX + a] + 1) * clen[a] - R[i, a]) / v
            if dt < best:
                best = dt
                code = 2 * a + 1
        elif v < 0.0:
            dt = (I[i, I_CX + a] * clen[a] - R[i, a]) / v
            if dt < best:
                best = dt
                code = 2 * a
    if best < 0.0:
        best = 0.0
    return t + best, code


@njit(inline="always")
def _close_flight(F, mass, dt, vx, vy, vz):
    """Add a free flight of duration dt at velocity v to the kinetic transfer sums (no-op before the first
    collision, where t_last = -inf)."""
    if dt < INF:
        w = mass * dt
        F[F_KS + 0] += w * vx * vx
        F[F_KS + 1] += w * vx * vy
        F[F_KS + 2] += w * vx * vz
        F[F_KS + 3] += w * vy * vx
        F[F_KS + 4] += w * vy * vy
        F[F_KS + 5] += w * vy * vz
        F[F_KS + 6] += w * vz * vx
        F[F_KS + 7] += w * vz * vy
        F[F_KS + 8] += w * vz * vz
        e = 0.5 * w * (vx * vx + vy * vy + vz * vz)
        F[F_KQ + 0] += e * vx
        F[F_KQ + 1] += e * vy
        F[F_KQ + 2] += e * vz


@njit(inline="always")
def _sync(R, i, t):
    dt = t - R[i, TL]
    R[i, X] += R[i, VX] * dt
    R[i, Y] += R[i, VY] * dt
    R[i, Z] += R[i, VZ] * dt
    R[i, TL] = t


@njit(inline="always")
def _store(i, I, E, b1t, b1j, b2t, b2j):
    E[i, E_T1] = b1t
    I[i, I_P1] = b1j
    I[i, I_C1] = I[b1j, I_COUNT] if b1j >= 0 else -1
    E[i, E_T2] = b2t
    I[i, I_P2] = b2j
    I[i, I_C2] = I[b2j, I_COUNT] if b2j >= 0 else -1


@njit(**_JIT)
def predict_full(i, t, R, E, I, head, nxt, box, clen, nc, offs, rows, T, sig2, F, check, W, J):
    """Predict particle i's next event from scratch (i synced to t) and update the calendar."""
    b1t, b1j, b2t, b2j = scan(i, t, rows, rows.shape[0], R, I, head, nxt, box, nc, offs, sig2, INF, -1, INF, -1, F,
                              check, W, J)
    _store(i, I, E, b1t, b1j, b2t, b2j)
    ct, code = cross_time(i, t, R, I, clen)
    E[i, E_TX] = ct
    I[i, I_CODE] = code
    tree_update(T, i, b1t if b1t <= ct else ct)


@njit(**_JIT)
def init_events(R, E, I, head, nxt, box, clen, nc, offs, T, par, ipar, F):
    """Predict every particle's next event at the current clock and build the tree."""
    n = R.shape[0]
    t = F[F_T]
    sig2 = par[P_SIGMA] ** 2
    rows = np.arange(offs.shape[0])
    check = ipar[I_CHECK] != 0
    W = np.empty((NW, WCAP))
    J = np.empty(WCAP, dtype=np.int64)
    for i in range(n):
        _sync(R, i, t)
    for i in range(n):
        b1t, b1j, b2t, b2j = scan(i, t, rows, rows.shape[0], R, I, head, nxt, box, nc, offs, sig2, INF, -1, INF,
                                  -1, F, check, W, J)
        _store(i, I, E, b1t, b1j, b2t, b2j)
        ct, code = cross_time(i, t, R, I, clen)
        E[i, E_TX] = ct
        I[i, I_CODE] = code
    tree_build(T, E, n)


@njit(inline="always")
def stream_all(R, t):
    """Stream every particle to time t and make t the new clock origin of its record (t_loc = 0)."""
    for i in range(R.shape[0]):
        dt = t - R[i, TL]
        R[i, X] += R[i, VX] * dt
        R[i, Y] += R[i, VY] * dt
        R[i, Z] += R[i, VZ] * dt
        R[i, TL] = 0.0


@njit(inline="always")
def shift_origin(t, F, S):
    """Move the clock origin to clock time t (Kahan-summed absolute origin) and reset the clock to 0."""
    y = t - F[F_ORIGIN_C]
    s = F[F_ORIGIN] + y
    F[F_ORIGIN_C] = (s - F[F_ORIGIN]) - y
    F[F_ORIGIN] = s
    F[F_T] = 0.0
    S[S_RENORM] += 1
    S[S_SINCE] = 0


@njit(**_JIT)
def renormalise(t, R, E, T, F, S):
    """Stream every particle to time t, then shift the clock so that t becomes 0 (Kahan-summed origin)."""
    n = R.shape[0]
    stream_all(R, t)
    for i in range(n):
        R[i, TC] -= t
        E[i, E_T1] -= t
        E[i, E_T2] -= t
        E[i, E_TX] -= t
    tree_build(T, E, n)
    shift_origin(t, F, S)


@njit(**_JIT)
def sort_particles(R, E, I, head, nxt):
    """Renumber the particles in cell order (cell by cell, along each cell list), so that particles close
    in space are close in memory; ``I[:, I_ID]`` keeps each particle's original number.  Stored partners
    are renumbered; the tree must be rebuilt afterwards (:func:`renormalise` does)."""
    n = R.shape[0]
    perm = np.empty(n, dtype=np.int64)  # perm[new] = old
    k = 0
    for c in range(head.shape[0]):
        j = head[c]
        while j >= 0:
            perm[k] = j
            k += 1
            j = nxt[j]
    permute_records(perm, R, E, I, I_P1, I_P2, 0)
    head[:] = -1
    for q in range(n - 1, -1, -1):  # rebuild the lists, each in increasing slot order
        cell_insert(q, I[q, I_CID], head, nxt, I)


# ------------------------------------------------------------------------------------ event loop
@njit(**_JIT)
def run_events(R, E, I, head, nxt, T, box, clen, nc, offs, layers, par, ipar, F, S, log, t_stop, max_events):
    """Process events in time order until the next one is at or after ``t_stop`` (clock units) or
    ``max_events`` have been processed, or a guard trips (status in S[S_STATUS]).  On return every
    particle has been streamed to the stop time (``t_stop``, or the last event time) and the clock reset
    to 0 there.  Returns the status."""
    alpha = par[P_ALPHA]
    delta = par[P_DELTA]
    sigma = par[P_SIGMA]
    mass = par[P_MASS]
    sig2 = sigma * sigma
    tol = par[P_OVERLAP_TOL]
    tau = par[P_COLLAPSE_TAU]
    check = ipar[I_CHECK] != 0
    ncollapse = ipar[I_COLLAPSE_COUNT]
    renorm_every = ipar[I_RENORM_EVERY]
    sort_every = ipar[I_SORT_EVERY]
    all_rows = np.arange(offs.shape[0])
    nlayer = layers.shape[1]
    W = np.empty((NW, WCAP))  # scan workspace (allocated once per call)
    J = np.empty(WCAP, dtype=np.int64)
    Lx = box[0]
    Ly = box[1]
    Lz = box[2]

    t = F[F_T]
    nev = 0
    status = ST_TIME
    while True:
        te = T[1, 0]
        if not te < t_stop:  # also stops on an empty calendar (te = inf)
            break
        if nev >= max_events:
            status = ST_EVENTS
            break
        i = np.int64(T[1, 1])
        t = te
        nev += 1
        S[S_EVENTS] += 1
        if E[i, E_T1] <= E[i, E_TX]:
            j = np.int64(I[i, I_P1])
            if I[j, I_COUNT] != I[i, I_C1]:
                # ---------------------------------------------------------------- stale
                S[S_STALE] += 1
                if I[i, I_P2] >= 0:
                    # promote the second-best prediction: every pair not kept is no earlier than it, and a
                    # pair whose partner has changed since is covered by that partner's own prediction
                    S[S_PROMOTE] += 1
                    E[i, E_T1] = E[i, E_T2]  # E_T2 stays: the bound of the pairs not kept
                    I[i, I_P1] = I[i, I_P2]
                    I[i, I_C1] = I[i, I_C2]
                    I[i, I_P2] = -1
                    I[i, I_C2] = -1
                    c0 = E[i, E_T1]
                    c1 = E[i, E_TX]
                    tree_update(T, i, c0 if c0 <= c1 else c1)
                else:  # nothing known is left: predict from scratch
                    _sync(R, i, t)
                    predict_full(i, t, R, E, I, head, nxt, box, clen, nc, offs, all_rows, T, sig2, F, check, W, J)
            else:
                # ---------------------------------------------------------------- collision (2.7)-(2.8)
                _sync(R, i, t)
                _sync(R, j, t)
                r = collide_pair(i, j, t, R, I, R, TC, Lx, Ly, Lz, alpha, delta, sigma, mass, F, S, log)
                if r < 0.0:
                    # grazing contact reached receding (round-off): no collision, re-predict both
                    predict_full(i, t, R, E, I, head, nxt, box, clen, nc, offs, all_rows, T, sig2, F, check, W, J)
                    predict_full(j, t, R, E, I, head, nxt, box, clen, nc, offs, all_rows, T, sig2, F, check, W, J)
                else:
                    I[i, I_COUNT] += 1
                    I[j, I_COUNT] += 1
                    status = collision_guards(i, j, t, r, R, TC, I, tau, ncollapse, check, sig2, tol, S)
                    predict_full(i, t, R, E, I, head, nxt, box, clen, nc, offs, all_rows, T, sig2, F, check, W, J)
                    predict_full(j, t, R, E, I, head, nxt, box, clen, nc, offs, all_rows, T, sig2, F, check, W, J)
                    if status != ST_TIME:
                        break
        else:
            # -------------------------------------------------------------------- cell crossing
            S[S_CROSS] += 1
            _sync(R, i, t)
            code = np.int64(I[i, I_CODE])
            a = code >> 1
            up = code & 1
            cell_remove(i, head, nxt, I)
            if up == 1:
                c = I[i, I_CX + a] + 1
                if c == nc[a]:
                    c = 0
                    R[i, a] -= box[a]
                    I[i, I_IX + a] += 1
            else:
                c = I[i, I_CX + a] - 1
                if c < 0:
                    c = nc[a] - 1
                    R[i, a] += box[a]
                    I[i, I_IX + a] -= 1
            I[i, I_CX + a] = c
            cell_insert(i, I[i, I_CX] + nc[0] * (I[i, I_CY] + nc[1] * I[i, I_CZ]), head, nxt, I)
            # keep the stored predictions (valid, or stale = lower bounds) and merge in the new layer of cells
            o1t = E[i, E_T1]
            o1j = np.int64(I[i, I_P1])
            o2t = E[i, E_T2]
            o2j = np.int64(I[i, I_P2])
            o1c = I[i, I_C1]
            o2c = I[i, I_C2]
            b1t, b1j, b2t, b2j = scan(i, t, layers[code], nlayer, R, I, head, nxt, box, nc, offs, sig2, o1t, o1j,
                                      o2t, o2j, F, check, W, J)
            _store(i, I, E, b1t, b1j, b2t, b2j)
            if b1t == o1t and b1j == o1j:  # a kept old prediction keeps its counter (it may be stale)
                I[i, I_C1] = o1c
            elif b1t == o2t and b1j == o2j:
                I[i, I_C1] = o2c
            if b2t == o1t and b2j == o1j:
                I[i, I_C2] = o1c
            elif b2t == o2t and b2j == o2j:
                I[i, I_C2] = o2c
            ct, ncode = cross_time(i, t, R, I, clen)
            E[i, E_TX] = ct
            I[i, I_CODE] = ncode
            tree_update(T, i, b1t if b1t <= ct else ct)
        if check and F[F_MINC] < -tol:
            status = ST_OVERLAP
            break
        S[S_SINCE] += 1
        S[S_SINCE_SORT] += 1
        if S[S_SINCE] >= renorm_every:
            if sort_every > 0 and S[S_SINCE_SORT] >= sort_every:
                sort_particles(R, E, I, head, nxt)
                S[S_SINCE_SORT] = 0
                S[S_SORTS] += 1
            renormalise(t, R, E, T, F, S)
            t_stop -= t
            t = 0.0
    if status == ST_TIME:
        t = t_stop if t_stop < INF else t
    renormalise(t, R, E, T, F, S)
    S[S_STATUS] = status
    return status


# --------------------------------------------------------------------------------- diagnostics
@njit(**_JIT)
def closest_pair(R, box, nc, sigma, dim):
    """Smallest centre distance over all pairs and periodic images, exact, for either engine: positions
    (synced; any image) are wrapped into the box and binned into a temporary grid of ``nc`` cells per
    axis (sides >= sigma, so every pair closer than sigma is in neighbouring cells; the caller may use
    larger cells).  Returns (r_min / sigma, slot i, slot j); (inf, -1, -1) if no pair is within one cell.
    With fewer than three cells along an axis a cell is visited once per image shift, which is right."""
    n = R.shape[0]
    P = np.empty((n, 3))
    cell = np.empty(n, dtype=np.int64)
    head = np.full(nc[0] * nc[1] * nc[2], -1, dtype=np.int64)
    nxt = np.empty(n, dtype=np.int64)
    cc = np.empty((n, 3), dtype=np.int64)
    for i in range(n):
        for a in range(3):
            L = box[a]
            x = R[i, a] - L * math.floor(R[i, a] / L)
            if x >= L:
                x -= L
            P[i, a] = x
            c = np.int64(x / L * nc[a])
            cc[i, a] = min(max(c, 0), nc[a] - 1)
        cell[i] = cc[i, 0] + nc[0] * (cc[i, 1] + nc[1] * cc[i, 2])
        nxt[i] = head[cell[i]]
        head[cell[i]] = i
    zr = 1 if dim == 3 else 0
    best = INF
    bi = -1
    bj = -1
    for i in range(n):
        for ez in range(-zr, zr + 1):
            for ey in range(-1, 2):
                for ex in range(-1, 2):
                    c, ix, iy, iz = stencil_cell(cc[i, 0], cc[i, 1], cc[i, 2], ex, ey, ez, nc)
                    s0 = ix * box[0]
                    s1 = iy * box[1]
                    s2 = iz * box[2]
                    j = head[c]
                    while j >= 0:
                        if j > i:
                            dx = P[i, 0] - P[j, 0] - s0
                            dy = P[i, 1] - P[j, 1] - s1
                            dz = P[i, 2] - P[j, 2] - s2
                            d2 = dx * dx + dy * dy + dz * dz
                            if d2 < best:
                                best = d2
                                bi = i
                                bj = j
                        j = nxt[j]
    return math.sqrt(best) / sigma, bi, bj
