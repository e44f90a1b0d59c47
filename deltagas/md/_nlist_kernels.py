"""Numba kernels of the neighbour-list event-driven MD engine (the default, ``engine="lists"``).

The physics (collision rule, observables, collapse guard, pair arithmetic, clock) is shared with the cell
engine and lives in :mod:`deltagas.md._kernels`; this module holds what differs: neighbour lists with a
shell, the bucketed calendar, the event loop and the spatial re-sorting.

Neighbour lists with a shell
----------------------------
Every particle i has a shell centre c_i (its position when its list was last built) and stays within
``delta`` of it: leaving the shell is an event, at which its list is rebuilt around its new position.  The
list holds every particle k whose centre is closer than r_list = sigma + 2 delta (times 1 + 1e-9, for
round-off) to c_i, so no pair outside the lists can touch while both particles are inside their shells;
lists are symmetric (a rebuild removes i from its old neighbours' lists and adds it to the new ones).
Centres are binned into cells of side >= r_list (doubly linked lists, the cell engine's layout), scanned
only at rebuilds.  A list entry packs the partner's slot and its periodic image: ``(k << 5) | code`` with
code = (o_x + 1) + 3 (o_y + 1) + 9 (o_z + 1), the pair vector being r_i - (r_k + o L); seen from k the code
is 26 - code.  A particle's stored position is wrapped into the box only at its own rebuild, when every
entry involving it is rewritten, so stored images are always consistent (between rebuilds a position may
lie up to delta outside the box).  A particle's events are its collisions with its listed neighbours and
its shell exit; one event per particle (the earliest), invalidated lazily by collision counters as in the
cell engine.  There are no cell crossings.

Calendar (Paul, J. Comput. Phys. 221, 615 (2007))
-------------------------------------------------
Time is cut into buckets of width w (``F[F_BW]``); the events of the current bucket sit in a binary
min-heap ``HK/HI`` (key, particle; ``CQ[:, Q_HPOS]`` its position), those of the next nb - 1 buckets in
unsorted doubly linked lists (``BH`` heads, ``CQ[:, Q_PREV/Q_NEXT]``), later ones in an overflow list that
is redistributed each time the bucket index wraps.  Insertion and removal are O(1) outside the heap and
O(log m) inside it (m events per bucket); when the heap empties the next bucket's list is moved into it.
That move is a chain of dependent loads (each node's links give the next node), one memory latency a node
when the lists are not cached (large N); with prefetching on, a hint walker (:func:`cal_walk`) runs along
the next buckets' lists one node an event ahead of the move, so that the move finds its nodes cached.
w is set at every rebuild of the calendar (every renormalisation) from the mean time to the scheduled
events, so that a bucket holds about ``par[P_BUCKET_EVENTS]`` events; nb (a power of two) covers about
``MD_CALENDAR_HORIZON`` mean event times.  The cell engine's tournament tree can be used instead
(``ipar[I_TREE]``), for comparison.

Memory layout (N particles)
---------------------------
``R[N, 8]`` float64, one cache line: ``x y z vx vy vz t_loc count`` (position at the particle's own time
t_loc; collision counter as a float, exact to 2^53).  ``E[N, 8]`` float64: event time, shell centre
(3), the best partner's counter at prediction, time of the last collision (collapse guard), time of the
best predicted collision (kept when the shell exit comes first: after the exit only new partners need
looking at), 1 spare.
``I[N, 16]`` int32: partner entry, list length, event type, -, -, -, cell of the centre, collapse counter,
cell coordinates, previous in cell, periodic images, original number (columns shared with the cell
engine where they mean the same).  ``NB[N, 1 + cap]`` int32: list length, then the entries; ``CQ[N, 4]`` int32 calendar
links.  Every ``MD_RENORM_EVENTS_PER_PARTICLE`` events per particle the particles are renumbered in the
Morton (Z-curve) order of their centre cells, so that particles close in space are close in memory.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._prefetch import prefetch, prefetch_at
from ._kernels import (  # noqa: F401  (shared layout and physics)
    F_MINC, F_T, I_CHECK, I_COLLAPSE_COUNT, I_CX, I_CY, I_CZ, I_CID, I_FAST, I_ID, I_IX, I_PRV, I_RENORM_EVERY,
    I_SORT_EVERY, INF, NF, NIPAR, NPAR, NS, NW, P_ALPHA, P_COLLAPSE_TAU, P_DELTA, P_MASS, P_OVERLAP_TOL,
    P_SIGMA, S_COLL, S_EVENTS, S_RENORM, S_PROMOTE, S_SINCE, S_SINCE_SORT, S_SORTS, S_STALE, S_STATUS, ST_COLLAPSE,
    ST_EVENTS, ST_OVERLAP, ST_TIME, TL, VX, VY, VZ, W_SX, W_SY, W_SZ, W_TC, W_TL, W_C, W_VX, W_VY, W_VZ, W_X,
    W_Y, W_Z, X, Y, Z, _JIT, _sync, collide_pair, collision_guards, contact_times, gather_into, permute_records,
    stencil_cell, wrap_and_bin, wrap_cell,
    record_pair, shift_origin, stream_all, tree_fill, tree_update,
)

# R column 7: the collision counter (a float)
CNT = 7
# columns of E
EV_T, CX, CY, CZ, T2, TLAST, TCOL = 0, 1, 2, 3, 4, 5, 6
NEV = 8
# columns of I (I_CID, I_FAST, I_CX.., I_PRV, I_IX.., I_ID as in the cell engine)
I_PART, I_PART2, I_TYPE, I_CNT1, I_CNT2 = 0, 1, 2, 3, 4
NI = 16
# event types
EV_NONE, EV_COLL, EV_EXIT = 0, 1, 2
# columns of CQ; Q_WHERE: -1 unscheduled, 0 .. nb-1 a bucket list, nb the overflow list, -2 the heap
Q_PREV, Q_NEXT, Q_WHERE, Q_HPOS = 0, 1, 2, 3
NQ = 4
Q_NONE, Q_HEAP = -1, -2

# float state: the cell engine's, then the bucket width and its inverse
F_BW, F_IBW = NF, NF + 1
NF_L = NF + 2
# int state: the cell engine's, then shell exits, the calendar and its statistics
(S_EXIT, S_CB, S_HSIZE, S_NCAL, S_NB, S_MOVED, S_ADVANCE, S_OVERFLOW, S_BUILDS, S_GROW, S_NOVER,
 S_JUMPS) = range(NS, NS + 12)
NS_L = NS + 12
# parameters
P_SHELL, P_RLIST2, P_BUCKET_EVENTS, P_AHEAD = NPAR, NPAR + 1, NPAR + 2, NPAR + 3
NPAR_L = NPAR + 4
I_TREE, I_PREFETCH = NIPAR, NIPAR + 1
NIPAR_L = NIPAR + 2
# status: a neighbour list is full (the engine widens NB and continues)
ST_GROW = 4

CODE_SHIFT = 5
CODE_MASK = 31


# ----------------------------------------------------------------------------------------- calendar
@njit(inline="always")
def _heap_up(HK, HI, CQ, k, key, p):
    while k > 1:
        q = k >> 1
        if HK[q] <= key:
            break
        HK[k] = HK[q]
        HI[k] = HI[q]
        CQ[HI[k], Q_HPOS] = k
        k = q
    HK[k] = key
    HI[k] = p
    CQ[p, Q_HPOS] = k


@njit(inline="always")
def _heap_down(HK, HI, CQ, k, size, key, p):
    while True:
        c = 2 * k
        if c > size:
            break
        if c < size and HK[c + 1] < HK[c]:
            c += 1
        if HK[c] >= key:
            break
        HK[k] = HK[c]
        HI[k] = HI[c]
        CQ[HI[k], Q_HPOS] = k
        k = c
    HK[k] = key
    HI[k] = p
    CQ[p, Q_HPOS] = k


@njit(inline="always")
def _heap_push(i, key, HK, HI, CQ, S):
    size = S[S_HSIZE] + 1
    S[S_HSIZE] = size
    CQ[i, Q_WHERE] = Q_HEAP
    _heap_up(HK, HI, CQ, size, key, i)


@njit(inline="always")
def _heap_delete(k, HK, HI, CQ, S):
    size = S[S_HSIZE]
    key = HK[size]
    p = HI[size]
    size -= 1
    S[S_HSIZE] = size
    if k <= size:
        if k > 1 and key < HK[k >> 1]:
            _heap_up(HK, HI, CQ, k, key, p)
        else:
            _heap_down(HK, HI, CQ, k, size, key, p)


@njit(inline="always")
def _list_push(i, b, BH, CQ):
    h = BH[b]
    CQ[i, Q_NEXT] = h
    CQ[i, Q_PREV] = -1
    if h >= 0:
        CQ[h, Q_PREV] = i
    BH[b] = i
    CQ[i, Q_WHERE] = b


@njit(inline="always")
def cal_insert(i, key, HK, HI, CQ, BH, F, S):
    """Schedule particle i (unscheduled) at time ``key`` (never earlier than the current bucket)."""
    if not key < INF:
        CQ[i, Q_WHERE] = Q_NONE
        return
    S[S_NCAL] += 1
    x = key * F[F_IBW]
    cb = S[S_CB]
    nb = S[S_NB]
    if x < cb + 1.0:
        _heap_push(i, key, HK, HI, CQ, S)
    elif x < cb + nb:
        _list_push(i, np.int64(x) & (nb - 1), BH, CQ)
    else:
        S[S_OVERFLOW] += 1
        S[S_NOVER] += 1
        _list_push(i, nb, BH, CQ)


@njit(inline="always")
def cal_remove(i, HK, HI, CQ, BH, S):
    """Unschedule particle i (a no-op if it is not scheduled)."""
    w = CQ[i, Q_WHERE]
    if w == Q_NONE:
        return
    S[S_NCAL] -= 1
    if w == Q_HEAP:
        _heap_delete(CQ[i, Q_HPOS], HK, HI, CQ, S)
    else:
        if w == S[S_NB]:
            S[S_NOVER] -= 1
        p = CQ[i, Q_PREV]
        q = CQ[i, Q_NEXT]
        if p >= 0:
            CQ[p, Q_NEXT] = q
        else:
            BH[w] = q
        if q >= 0:
            CQ[q, Q_PREV] = p
    CQ[i, Q_WHERE] = Q_NONE


@njit(inline="always")
def cal_top(E, HK, HI, CQ, BH, F, S):
    """The particle with the earliest scheduled event (-1 if none): advances through empty buckets,
    moving the next bucket's list into the heap (and, when the bucket index wraps, redistributing the
    overflow list)."""
    nb = S[S_NB]
    while S[S_HSIZE] == 0:
        if S[S_NCAL] == 0:
            return -1
        jump = S[S_NCAL] == S[S_NOVER]  # only far events: go straight to the earliest one's bucket
        if jump:
            tmin = INF
            p = BH[nb]
            while p >= 0:
                tmin = min(tmin, E[p, EV_T])
                p = CQ[p, Q_NEXT]
            S[S_CB] = np.int64(tmin * F[F_IBW])
            S[S_JUMPS] += 1
        else:
            S[S_CB] += 1
            S[S_ADVANCE] += 1
        cb = S[S_CB]
        slot = cb & (nb - 1)
        if slot == 0 or jump:
            p = BH[nb]
            BH[nb] = -1
            S[S_NOVER] = 0
            while p >= 0:
                q = CQ[p, Q_NEXT]
                S[S_NCAL] -= 1
                cal_insert(p, E[p, EV_T], HK, HI, CQ, BH, F, S)
                p = q
        p = BH[slot]
        BH[slot] = -1
        while p >= 0:
            q = CQ[p, Q_NEXT]
            _heap_push(p, E[p, EV_T], HK, HI, CQ, S)
            S[S_MOVED] += 1
            p = q
    return HI[1]


@njit(inline="always")
def cal_walk(w, E, CQ, BH, S):
    """One step of the calendar's hint walker, w its node (-1 at the start): the walker runs along the
    lists of the next two buckets, one node a step, hinting each node's links (``CQ``) and key
    (``E[:, EV_T]``), so that the move of the next bucket into the heap, a chain of dependent loads,
    finds its nodes cached.  Returns the new node (-1: none).  It only reads and hints: a node that has
    left those two buckets (or the bucket it walked has been moved) restarts it at the next bucket's
    head; at the end of the bucket after next it waits."""
    mask = S[S_NB] - 1
    s1 = (S[S_CB] + 1) & mask
    s2 = (S[S_CB] + 2) & mask
    q = -1
    if w >= 0:
        where = CQ[w, Q_WHERE]
        if where == s1 or where == s2:
            q = CQ[w, Q_NEXT]
            if q < 0:
                if where == s2:
                    return w
                q = BH[s2]
                if q < 0:
                    return w
        else:
            w = -1
    if w < 0:
        q = BH[s1]
        if q < 0:
            q = BH[s2]
    if q >= 0:
        prefetch(CQ, q)
        prefetch(E, q)
    return q


@njit(**_JIT)
def cal_build(t, E, HK, HI, CQ, BH, F, S, par):
    """Empty the calendar, choose the bucket width from the mean time to the scheduled events (about
    ``par[P_BUCKET_EVENTS]`` events per bucket) and schedule every particle at ``E[:, EV_T]``; t is the
    current clock."""
    n = E.shape[0]
    tot = 0.0
    m = 0
    for i in range(n):
        if E[i, EV_T] < INF:
            tot += E[i, EV_T] - t
            m += 1
    if m > 0 and tot > 0.0:
        F[F_BW] = par[P_BUCKET_EVENTS] * tot / (m * float(m))
        F[F_IBW] = 1.0 / F[F_BW]
    elif not F[F_BW] > 0.0:
        F[F_BW] = 1.0
        F[F_IBW] = 1.0
    BH[:] = -1
    S[S_HSIZE] = 0
    S[S_NCAL] = 0
    S[S_NOVER] = 0
    S[S_CB] = np.int64(math.floor(t * F[F_IBW])) if t > 0.0 else 0
    S[S_BUILDS] += 1
    for i in range(n):
        cal_insert(i, E[i, EV_T], HK, HI, CQ, BH, F, S)


# --------------------------------------------------------------------------- one calendar interface
# The event loop talks to the calendar only through these: Paul's buckets, or (for comparison) the
# cell engine's tournament tree T, whose leaf update overwrites (no removal needed).
@njit(inline="always")
def _next(tree, T, E, HK, HI, CQ, BH, F, S):
    """(particle, time) of the earliest event; particle -1 if none."""
    if tree:
        if T[1, 0] < INF:
            return np.int64(T[1, 1]), T[1, 0]
        return -1, INF
    i = cal_top(E, HK, HI, CQ, BH, F, S)
    if i < 0:
        return -1, INF
    return np.int64(i), HK[1]


@njit(inline="always")
def _pop(tree, HK, HI, CQ, S):
    """Take the earliest event out (it is rescheduled after it has been handled)."""
    if not tree:
        S[S_NCAL] -= 1
        CQ[HI[1], Q_WHERE] = Q_NONE
        _heap_delete(1, HK, HI, CQ, S)


@njit(inline="always")
def _peek(tree, T, HI, S):
    """The particle of the earliest event if it is at hand without advancing buckets, else -1."""
    if tree:
        return np.int64(T[1, 1]) if T[1, 0] < INF else -1
    return np.int64(HI[1]) if S[S_HSIZE] > 0 else -1


@njit(inline="always")
def _peek2(tree, HK, HI, S):
    """The particle of the event after the earliest, if the heap shows it (a root child), else -1."""
    if tree:
        return -1
    size = S[S_HSIZE]
    if size >= 3:
        return np.int64(HI[2]) if HK[2] <= HK[3] else np.int64(HI[3])
    if size == 2:
        return np.int64(HI[2])
    return -1


@njit(inline="always")
def _walk(tree, w, E, CQ, BH, S):
    """A step of the calendar's hint walker (:func:`cal_walk`); the tree has none."""
    if tree:
        return w
    return cal_walk(w, E, CQ, BH, S)


@njit(inline="always")
def _prefetch_next(p, R, E, I, NB, CQ):
    """Hint the records of the particle whose event comes next into the caches."""
    prefetch(R, p)
    prefetch(E, p)
    prefetch(I, p)
    prefetch(NB, p)
    prefetch(CQ, p)


@njit(inline="always")
def _prefetch_neighbours(p, R, NB):
    """Hint the positions of p's listed neighbours (its list row should have arrived)."""
    for q in range(1, NB[p, 0] + 1):
        prefetch(R, NB[p, q] >> CODE_SHIFT)


@njit(inline="always")
def _prefetch_partners(p, R, E, I, NB, CQ, CP, CN, box, clen, nc, offs, ahead):
    """Hint the records that the next event (of particle p) will read: for a collision its neighbours'
    positions and its partner's records, for a shell exit its neighbours' lists (those no longer listed
    drop p) and the cells around the new centre its exit point will give (the stencil the rebuild scans)."""
    if I[p, I_TYPE] == EV_COLL:
        _prefetch_neighbours(p, R, NB)
        j = I[p, I_PART] >> CODE_SHIFT
        prefetch(E, j)
        prefetch(I, j)  # the collapse guard and the partner's prediction read it
        prefetch(NB, j)
        prefetch(CQ, j)
    else:
        for q in range(1, NB[p, 0] + 1):
            prefetch(NB, NB[p, q] >> CODE_SHIFT)
        dt = E[p, EV_T] - R[p, TL]  # the exit point, and the centre the rebuild will make of it
        vx, vy, vz = R[p, VX], R[p, VY], R[p, VZ]
        x, y, z = new_centre(R[p, X] + vx * dt, R[p, Y] + vy * dt, R[p, Z] + vz * dt, vx, vy, vz, ahead, box)[:3]
        c0 = _cell_of(x, 0, clen, nc)
        c1 = _cell_of(y, 1, clen, nc)
        c2 = _cell_of(z, 2, clen, nc)
        for r in range(offs.shape[0]):
            c = stencil_cell(c0, c1, c2, offs[r, 0], offs[r, 1], offs[r, 2], nc)[0]
            prefetch(CP, c)
            prefetch_at(CP, c, 2)  # the entries past the first two (32 bytes each) are on the next line
            prefetch(CN, c)


@njit(inline="always")
def _prefetch_partner_lists(p, R, I, NB):
    """Hint the positions of the neighbours of the partner of p's next event, if a collision (the partner's
    list row was hinted one event before)."""
    if I[p, I_TYPE] == EV_COLL:
        j = I[p, I_PART] >> CODE_SHIFT
        _prefetch_neighbours(j, R, NB)
        return j
    return -1


@njit(inline="always")
def _reschedule(i, tree, T, E, HK, HI, CQ, BH, F, S):
    """(Re)schedule particle i at ``E[i, EV_T]``."""
    if tree:
        tree_update(T, i, E[i, EV_T])
    else:
        cal_remove(i, HK, HI, CQ, BH, S)
        cal_insert(i, E[i, EV_T], HK, HI, CQ, BH, F, S)


@njit(**_JIT)
def calendar_build(tree, t, T, E, HK, HI, CQ, BH, F, S, par):
    """Rebuild the calendar in use from ``E[:, EV_T]``."""
    if tree:
        P = T.shape[0] // 2
        n = E.shape[0]
        for i in range(P):
            T[P + i, 1] = i
            T[P + i, 0] = E[i, EV_T] if i < n else INF
        tree_fill(T)
    else:
        cal_build(t, E, HK, HI, CQ, BH, F, S, par)


# ------------------------------------------------------------------------------------ predictions
@njit(inline="always")
def exit_time(i, R, E, dsh2):
    """Time until particle i (synced) is ``delta`` (dsh2 = delta^2) from its shell centre: the positive root
    of |d + v tau|^2 = delta^2, d = r - c, in the cancellation-free form; 0 if it is (by round-off) out."""
    dx = R[i, X] - E[i, CX]
    dy = R[i, Y] - E[i, CY]
    dz = R[i, Z] - E[i, CZ]
    vx = R[i, VX]
    vy = R[i, VY]
    vz = R[i, VZ]
    v2 = vx * vx + vy * vy + vz * vz
    if not v2 > 0.0:
        return INF
    b = dx * vx + dy * vy + dz * vz
    a = max(dsh2 - (dx * dx + dy * dy + dz * dz), 0.0)
    sq = math.sqrt(b * b + v2 * a)
    return a / (b + sq) if b > 0.0 else (sq - b) / v2


@njit(inline="always")
def _merge(i, t, A, lo, m, R, SH, sig2, W, F, check, t1, e1, t2, e2):
    """Merge the collisions of particle i (synced to t) with the partners ``A[lo:lo + m]`` (list entries)
    into the two slots (t1, e1) <= (t2, e2) (time, partner entry; t2 bounds every pair not kept).

    The partners' records are gathered into the columns of W (one row per quantity), their contact times
    computed by the shared :func:`~deltagas.md._kernels.contact_times`, which has no branches and compiles
    to a loop over four partners at a time (AVX2), then merged into the slots."""
    for q in range(m):
        e = A[lo + q]
        code = e & CODE_MASK
        # entries are >= 0: an unsigned partner number spares the negative-index wraparound
        gather_into(W, q, R, np.uint32(e) >> np.uint32(CODE_SHIFT), SH[code, 0], SH[code, 1], SH[code, 2])
    contact_times(m, t, R[i, X], R[i, Y], R[i, Z], R[i, VX], R[i, VY], R[i, VZ], W, sig2)
    for q in range(m):
        tt = t + W[W_TC, q]
        if tt < t2:  # sorted insertion into the two slots
            if tt < t1:
                t2 = t1
                e2 = e1
                t1 = tt
                e1 = A[lo + q]
            else:
                t2 = tt
                e2 = A[lo + q]
    if check:
        minc = INF
        for q in range(m):
            minc = min(minc, W[W_C, q])
        if minc / sig2 < F[F_MINC]:
            F[F_MINC] = minc / sig2
    return t1, e1, t2, e2


@njit(inline="always")
def _counter(t, e, o1t, o1e, o1c, o2t, o2e, o2c, R):
    """Counter to store with slot (t, e): the one it had if it is a slot kept from before (it may be
    stale), else the partner's counter now."""
    if e == o1e and t == o1t:
        return o1c
    if e == o2e and t == o2t:
        return o2c
    return np.int32(R[e >> CODE_SHIFT, CNT]) if e >= 0 else np.int32(-1)


@njit(inline="always")
def _set_event(i, t, R, E, I, dsh2, t1, e1, t2, e2):
    """Store i's two collision slots (with the partners' counters) and its event: the earlier of the
    first and its shell exit.  The caller reschedules."""
    o1t = E[i, TCOL]
    o1e = I[i, I_PART]
    o1c = I[i, I_CNT1]
    o2t = E[i, T2]
    o2e = I[i, I_PART2]
    o2c = I[i, I_CNT2]
    I[i, I_CNT1] = _counter(t1, e1, o1t, o1e, o1c, o2t, o2e, o2c, R)
    I[i, I_CNT2] = _counter(t2, e2, o1t, o1e, o1c, o2t, o2e, o2c, R)
    E[i, TCOL] = t1
    I[i, I_PART] = e1
    E[i, T2] = t2
    I[i, I_PART2] = e2
    tx = t + exit_time(i, R, E, dsh2)
    if t1 < tx:
        E[i, EV_T] = t1
        I[i, I_TYPE] = EV_COLL
    else:
        E[i, EV_T] = tx
        I[i, I_TYPE] = EV_EXIT


@njit(inline="always")
def predict(i, t, R, E, I, NB, SH, sig2, dsh2, W, F, check):
    """Particle i's next event from scratch (i synced to t): its two first collisions with listed
    neighbours and its shell exit."""
    t1, e1, t2, e2 = _merge(i, t, NB[i], 1, NB[i, 0], R, SH, sig2, W, F, check, INF, -1, INF, -1)
    I[i, I_PART] = -2  # a new prediction: every counter is read again
    I[i, I_PART2] = -2
    _set_event(i, t, R, E, I, dsh2, t1, e1, t2, e2)


@njit(inline="always")
def predict_after_exit(i, t, R, E, I, ADD, m, SH, sig2, dsh2, W, F, check):
    """Particle i's next event after a shell exit (i synced to t, velocity unchanged): its kept slots
    (valid, or stale: lower bounds that lead to a fresh prediction when they come; a pair whose partner
    has changed since is covered by the partner's own, newer, prediction), merged with the collisions of
    the m partners ``ADD`` newly listed, and the new shell exit."""
    t1, e1, t2, e2 = _merge(i, t, ADD, 0, m, R, SH, sig2, W, F, check, E[i, TCOL], np.int64(I[i, I_PART]),
                            E[i, T2], np.int64(I[i, I_PART2]))
    _set_event(i, t, R, E, I, dsh2, t1, e1, t2, e2)


@njit(inline="always")
def promote(i, t, R, E, I, dsh2):
    """A stale first slot: the second takes its place (every pair not kept is no earlier than it, and a
    pair whose partner has changed since is covered by that partner's prediction); the bound ``E[i, T2]``
    stays, for the pairs not kept.  False (nothing done) if there is no second."""
    if I[i, I_PART2] < 0:
        return False
    E[i, TCOL] = E[i, T2]
    I[i, I_PART] = I[i, I_PART2]
    I[i, I_CNT1] = I[i, I_CNT2]
    I[i, I_PART2] = -1
    I[i, I_CNT2] = -1
    tx = t + exit_time(i, R, E, dsh2)
    if E[i, TCOL] < tx:
        E[i, EV_T] = E[i, TCOL]
        I[i, I_TYPE] = EV_COLL
    else:
        E[i, EV_T] = tx
        I[i, I_TYPE] = EV_EXIT
    return True


# --------------------------------------------------------------------------------- neighbour lists
@njit(**_JIT)
def shift_table(box):
    """SH[code] = (o_x L_x, o_y L_y, o_z L_z) for the 27 image codes."""
    SH = np.zeros((32, 3))
    for oz in range(-1, 2):
        for oy in range(-1, 2):
            for ox in range(-1, 2):
                c = (ox + 1) + 3 * (oy + 1) + 9 * (oz + 1)
                SH[c, 0] = ox * box[0]
                SH[c, 1] = oy * box[1]
                SH[c, 2] = oz * box[2]
    return SH


@njit(inline="always")
def collect(i, px, py, pz, cx, cy, cz, CP, CN, box, nc, offs, rl2, TMP):
    """Entries (k << 5 | image code) of every particle k != i whose shell centre is closer than r_list
    (rl2 = r_list^2) to the point p (i's new centre, in cell (cx, cy, cz)), from the 3^d cells around it
    (in the order of ``offs``: z slowest, x fastest).  Returns their number; the first
    ``TMP.shape[0] - 1`` are stored (the last slot is scratch; the caller widens the lists if more are
    found).  Each axis is wrapped once, and the candidates are tested without a branch: every one is
    written to the next free slot, which advances only if it is kept."""
    m = 0
    last = TMP.shape[0] - 1
    nz = 3 if offs.shape[0] == 27 else 1
    for rz in range(nz):
        wz, iz = wrap_cell(cz + offs[9 * rz, 2], nc[2])
        qz = pz - iz * box[2]
        for ry in range(3):
            wy, iy = wrap_cell(cy + ry - 1, nc[1])
            qy = py - iy * box[1]
            row = nc[0] * (wy + nc[1] * wz)
            for rx in range(3):
                wx, ix = wrap_cell(cx + rx - 1, nc[0])
                c = wx + row
                code = (ix + 1) + 3 * (iy + 1) + 9 * (iz + 1)
                qx = px - ix * box[0]
                for s in range(CN[c]):
                    dx = qx - CP[c, s, 0]
                    dy = qy - CP[c, s, 1]
                    dz = qz - CP[c, s, 2]
                    k = np.int64(CP[c, s, 3])
                    TMP[min(m, last)] = (np.int32(k) << CODE_SHIFT) | code
                    m += (dx * dx + dy * dy + dz * dz < rl2) & (k != i)
    return m


@njit(inline="always")
def cell_add(i, c, CP, CN, E):
    """Put particle i's shell centre into cell c (the caller made sure there is room)."""
    s = CN[c]
    CP[c, s, 0] = E[i, CX]
    CP[c, s, 1] = E[i, CY]
    CP[c, s, 2] = E[i, CZ]
    CP[c, s, 3] = i
    CN[c] = s + 1


@njit(inline="always")
def cell_del(i, c, CP, CN):
    """Take particle i out of cell c (the last entry fills the gap)."""
    m = CN[c] - 1
    for s in range(m + 1):
        if CP[c, s, 3] == i:
            for a in range(4):
                CP[c, s, a] = CP[c, m, a]
            break
    CN[c] = m


@njit(**_JIT)
def fill_cells(R, E, I, CP, CN, box, clen, nc):
    """Wrap every position into the box (counting images), make it the particle's shell centre and bin
    the centres into the cells.  Returns the fullest cell's count; if it exceeds ``CP.shape[1]`` the
    cells are unusable (widen, call again)."""
    CN[:] = 0
    cap = CP.shape[1]
    most = 0
    for i in range(R.shape[0]):
        c = wrap_and_bin(i, R, I, box, clen, nc)
        I[i, I_CID] = c
        E[i, CX] = R[i, X]
        E[i, CY] = R[i, Y]
        E[i, CZ] = R[i, Z]
        if CN[c] < cap:
            cell_add(i, c, CP, CN, E)
        else:
            CN[c] += 1
        most = max(most, CN[c])
    return most


@njit(**_JIT)
def build_lists(R, E, I, NB, CP, CN, box, nc, offs, rl2, TMP):
    """Every particle's neighbour list from scratch (shell centres in place, :func:`fill_cells`).  Returns
    the longest list; if it exceeds ``NB.shape[1]`` nothing usable was written (widen, call again)."""
    n = R.shape[0]
    cap = NB.shape[1] - 1
    longest = 0
    for i in range(n):
        m = collect(i, E[i, CX], E[i, CY], E[i, CZ], I[i, I_CX], I[i, I_CY], I[i, I_CZ], CP, CN, box, nc, offs,
                    rl2, TMP)
        longest = max(longest, m)
        if m <= cap:
            for q in range(m):
                NB[i, q + 1] = TMP[q]
            NB[i, 0] = m
    return longest


@njit(inline="always")
def _drop(k, e, NB):
    """Remove entry e from k's list (the last entry fills the gap)."""
    nn = NB[k, 0]
    for q in range(1, nn + 1):
        if NB[k, q] == e:
            NB[k, q] = NB[k, nn]
            NB[k, 0] = nn - 1
            return


@njit(inline="always")
def _has(a, lo, hi, e):
    for q in range(lo, hi):
        if a[q] == e:
            return True
    return False


@njit(inline="always")
def _wrapped(x, L):
    """(x wrapped into [0, L], image change) for a coordinate at most L outside."""
    if x >= L:
        return x - L, 1
    if x < 0.0:
        return x + L, -1
    return x, 0


@njit(inline="always")
def _cell_of(x, a, clen, nc):
    c = np.int64(x / clen[a])
    return min(max(c, np.int64(0)), nc[a] - 1)


@njit(inline="always")
def new_centre(px, py, pz, vx, vy, vz, ahead, box):
    """The shell centre of a list rebuilt at the point p by a particle moving with velocity v: p moved
    ``ahead`` (a distance below the shell's half-width delta) along v, wrapped into the box, and its image
    change (the particle is shifted with it: a position and its centre always share a frame).  A particle
    starts its shell a distance ``ahead`` behind the centre, so it crosses up to delta + ahead before
    leaving instead of delta (docs/md.md, "The shell centre ahead").  ``ahead`` = 0: the centre is p."""
    v2 = vx * vx + vy * vy + vz * vz
    s = ahead / math.sqrt(v2) if v2 > 0.0 else 0.0
    cx, jx = _wrapped(px + s * vx, box[0])
    cy, jy = _wrapped(py + s * vy, box[1])
    cz, jz = _wrapped(pz + s * vz, box[2])
    return cx, cy, cz, jx, jy, jz


REBUILT, GROW_LISTS, GROW_CELLS = 0, 1, 2


@njit(inline="always")
def rebuild(i, R, E, I, NB, CP, CN, box, clen, nc, offs, rl2, TMP, ADD, ahead, hint=False):
    """Shell exit of particle i (synced): its new shell centre (:func:`new_centre`: ``ahead`` along its
    velocity, wrapped into the box, the position shifted by the same image) and its list rebuilt around
    it, keeping the lists symmetric: only the partners whose entry changed are touched (dropped from or
    added to).  Returns REBUILT, or GROW_CELLS / GROW_LISTS, with nothing changed, if its
    new cell or a list (``NB[k, 0]`` the length of k's list, ``NB[k, 1:]`` its entries) would overflow;
    calling again after widening does the job.  The new partners' entries go to ``ADD[:n]``, n to
    ``ADD[cap]``.  With ``hint``, the new partners' list rows and positions are hinted as soon as they are
    known (the lists are edited next, the positions gathered after the commit)."""
    cap = NB.shape[1] - 1
    x, y, z, jx, jy, jz = new_centre(R[i, X], R[i, Y], R[i, Z], R[i, VX], R[i, VY], R[i, VZ], ahead, box)
    c0 = _cell_of(x, 0, clen, nc)
    c1 = _cell_of(y, 1, clen, nc)
    c2 = _cell_of(z, 2, clen, nc)
    cid = c0 + nc[0] * (c1 + nc[1] * c2)
    old = I[i, I_CID]
    if cid != old and CN[cid] >= CP.shape[1]:
        return GROW_CELLS
    m = collect(i, x, y, z, c0, c1, c2, CP, CN, box, nc, offs, rl2, TMP)
    if m > cap:
        return GROW_LISTS
    # the new partners (entries not in the old list, in list order) into ADD
    n_old = NB[i, 0]
    n_add = 0
    for q in range(m):
        e = TMP[q]
        known = False
        for p in range(1, n_old + 1):
            known |= NB[i, p] == e
        ADD[n_add] = e
        if hint and not known:
            prefetch(NB, e >> CODE_SHIFT)
            prefetch(R, e >> CODE_SHIFT)
        n_add += not known
    # room for them in every new partner's list?  (count them in its length, undo)
    ok = True
    for q in range(n_add):
        k = ADD[q] >> CODE_SHIFT
        NB[k, 0] += 1
        ok &= NB[k, 0] <= cap
    for q in range(n_add):
        NB[ADD[q] >> CODE_SHIFT, 0] -= 1
    if not ok:
        return GROW_LISTS
    # commit: partners gone, partners new, i's list, the position shifted with the centre, the centre, its cell
    for q in range(1, n_old + 1):
        e = NB[i, q]
        if not _has(TMP, 0, m, e):
            _drop(e >> CODE_SHIFT, (np.int32(i) << CODE_SHIFT) | (26 - (e & CODE_MASK)), NB)
    for q in range(n_add):
        e = ADD[q]
        k = e >> CODE_SHIFT
        nk = NB[k, 0] + 1
        NB[k, nk] = (np.int32(i) << CODE_SHIFT) | (26 - (e & CODE_MASK))
        NB[k, 0] = nk
    for q in range(m):
        NB[i, q + 1] = TMP[q]
    NB[i, 0] = m
    R[i, X] -= jx * box[0]
    R[i, Y] -= jy * box[1]
    R[i, Z] -= jz * box[2]
    I[i, I_IX] += jx
    I[i, I_IX + 1] += jy
    I[i, I_IX + 2] += jz
    cell_del(i, old, CP, CN)
    E[i, CX] = x
    E[i, CY] = y
    E[i, CZ] = z
    cell_add(i, cid, CP, CN, E)
    I[i, I_CID] = cid
    I[i, I_CX] = c0
    I[i, I_CY] = c1
    I[i, I_CZ] = c2
    ADD[cap] = n_add
    return REBUILT


# ------------------------------------------------------------------------------------ set-up, order
@njit(**_JIT)
def init_events(R, E, I, NB, SH, T, HK, HI, CQ, BH, par, ipar, F, S):
    """Predict every particle's next event at the current clock and build the calendar."""
    n = R.shape[0]
    t = F[F_T]
    sig2 = par[P_SIGMA] ** 2
    dsh2 = par[P_SHELL] ** 2
    W = np.empty((NW, max(1, NB.shape[1])))
    check = ipar[I_CHECK] != 0
    for i in range(n):
        _sync(R, i, t)
    for i in range(n):
        predict(i, t, R, E, I, NB, SH, sig2, dsh2, W, F, check)
    for i in range(n):
        CQ[i, Q_WHERE] = Q_NONE
    calendar_build(ipar[I_TREE] != 0, t, T, E, HK, HI, CQ, BH, F, S, par)


@njit(**_JIT)
def renormalise(t, R, E, T, HK, HI, CQ, BH, par, ipar, F, S):
    """Stream every particle to time t, shift the clock so that t becomes 0, rebuild the calendar."""
    stream_all(R, t)
    for i in range(R.shape[0]):
        E[i, EV_T] -= t
        E[i, TCOL] -= t
        E[i, T2] -= t
        E[i, TLAST] -= t
    shift_origin(t, F, S)
    calendar_build(ipar[I_TREE] != 0, 0.0, T, E, HK, HI, CQ, BH, F, S, par)


@njit(inline="always")
def _spread(x, dim):
    """The bits of x spread out with dim - 1 zeros between them (Morton interleaving)."""
    r = np.int64(0)
    for b in range(21 if dim == 3 else 31):
        r |= ((x >> b) & 1) << (dim * b)
    return r


@njit(**_JIT)
def morton_keys(I, dim):
    """Z-curve index of every particle's centre cell."""
    n = I.shape[0]
    key = np.empty(n, dtype=np.int64)
    for i in range(n):
        k = _spread(np.int64(I[i, I_CX]), dim) | (_spread(np.int64(I[i, I_CY]), dim) << 1)
        if dim == 3:
            k |= _spread(np.int64(I[i, I_CZ]), dim) << 2
        key[i] = k
    return key


@njit(**_JIT)
def sort_particles(R, E, I, NB, CP, CN, dim):
    """Renumber the particles in the Morton order of their centre cells (stable), so that neighbours are
    close in memory; ``I[:, I_ID]`` keeps each particle's original number, list entries and partners are
    renumbered, the cell lists rebuilt.  The calendar must be rebuilt afterwards (renormalise does)."""
    n = R.shape[0]
    perm = np.argsort(morton_keys(I, dim), kind="mergesort")  # perm[new] = old
    inv = permute_records(perm, R, E, I, I_PART, I_PART2, CODE_SHIFT)
    tmpn = NB[perm]
    for q in range(n):
        for r in range(1, tmpn[q, 0] + 1):
            e = tmpn[q, r]
            tmpn[q, r] = (np.int32(inv[e >> CODE_SHIFT]) << CODE_SHIFT) | (e & CODE_MASK)
    NB[:, :] = tmpn
    CN[:] = 0
    for q in range(n):  # refill the cells, each in increasing slot order
        cell_add(q, I[q, I_CID], CP, CN, E)


# ------------------------------------------------------------------------------------ event loop
ST_RENORM = 5  # internal: the chunk stops for a renormalisation (and perhaps a re-sort)


@njit(_nrt=False, cache=True, error_model="numpy", nogil=True)
def _events(R, E, I, NB, CP, CN, SH, T, HK, HI, CQ, BH, box, clen, nc, offs, par, ipar, F, S, log, W, TMP, ADD,
            t_stop, max_events):
    """The event loop proper, compiled without reference counting (no allocation here: the workspaces W,
    TMP, ADD come from :func:`run_events`).  Processes events until the next one is at or after ``t_stop``,
    ``max_events`` have been processed, a guard trips, a list needs widening, or a renormalisation is
    due (ST_RENORM).  Returns (status, clock time reached, events processed)."""
    alpha = par[P_ALPHA]
    delta = par[P_DELTA]
    sigma = par[P_SIGMA]
    mass = par[P_MASS]
    sig2 = sigma * sigma
    dsh2 = par[P_SHELL] ** 2
    rl2 = par[P_RLIST2]
    ahead = par[P_AHEAD]
    tol = par[P_OVERLAP_TOL]
    tau = par[P_COLLAPSE_TAU]
    check = ipar[I_CHECK] != 0
    ncollapse = ipar[I_COLLAPSE_COUNT]
    renorm_every = ipar[I_RENORM_EVERY]
    tree = ipar[I_TREE] != 0
    prefetching = ipar[I_PREFETCH] != 0
    Lx = box[0]
    Ly = box[1]
    Lz = box[2]

    t = F[F_T]
    nev = 0
    status = ST_TIME
    hinted = -1  # the partner whose neighbours' positions the last event hinted
    walker = -1  # the calendar's hint walker: its node in the next buckets' lists
    while True:
        i, te = _next(tree, T, E, HK, HI, CQ, BH, F, S)
        if not te < t_stop:  # also stops on an empty calendar
            break
        if nev >= max_events:
            status = ST_EVENTS
            break
        _pop(tree, HK, HI, CQ, S)
        if prefetching:  # a two-event pipeline of hints: own records two events ahead, the rest one ahead
            nx = _peek2(tree, HK, HI, S)
            if nx >= 0:
                _prefetch_next(nx, R, E, I, NB, CQ)
            nx = _peek(tree, T, HI, S)
            if nx >= 0:
                _prefetch_partners(nx, R, E, I, NB, CQ, CP, CN, box, clen, nc, offs, ahead)
            walker = _walk(tree, walker, E, CQ, BH, S)  # the next bucket's list, a node an event
        t = te
        nev += 1
        S[S_EVENTS] += 1
        if I[i, I_TYPE] == EV_COLL:
            j = np.int64(I[i, I_PART] >> CODE_SHIFT)
            _sync(R, i, t)
            if np.int32(R[j, CNT]) != I[i, I_CNT1]:
                # ---------------------------------------------------------------- stale: the second, or anew
                S[S_STALE] += 1
                if promote(i, t, R, E, I, dsh2):
                    S[S_PROMOTE] += 1
                else:
                    predict(i, t, R, E, I, NB, SH, sig2, dsh2, W, F, check)
                _reschedule(i, tree, T, E, HK, HI, CQ, BH, F, S)
            else:
                # ---------------------------------------------------------------- collision (2.7)-(2.8)
                if prefetching and j != hinted:  # j's list row was hinted: now its neighbours' records
                    _prefetch_neighbours(j, R, NB)
                _sync(R, j, t)
                r = collide_pair(i, j, t, R, I, E, TLAST, Lx, Ly, Lz, alpha, delta, sigma, mass, F, S, log)
                if r >= 0.0:
                    R[i, CNT] += 1.0
                    R[j, CNT] += 1.0
                    status = collision_guards(i, j, t, r, E, TLAST, I, tau, ncollapse, check, sig2, tol, S)
                # (a grazing contact, r < 0, reached receding by round-off: no collision, both re-predicted)
                predict(i, t, R, E, I, NB, SH, sig2, dsh2, W, F, check)
                predict(j, t, R, E, I, NB, SH, sig2, dsh2, W, F, check)
                _reschedule(i, tree, T, E, HK, HI, CQ, BH, F, S)
                _reschedule(j, tree, T, E, HK, HI, CQ, BH, F, S)
                if status != ST_TIME:
                    break
        else:
            # -------------------------------------------------------------------- shell exit: new list
            S[S_EXIT] += 1
            _sync(R, i, t)
            res = rebuild(i, R, E, I, NB, CP, CN, box, clen, nc, offs, rl2, TMP, ADD, ahead, prefetching)
            if res != REBUILT:
                S[S_GROW] = res
                S[S_EXIT] -= 1
                S[S_EVENTS] -= 1
                nev -= 1
                E[i, EV_T] = t  # the exit is handled again once the lists are wider
                I[i, I_TYPE] = EV_EXIT
                _reschedule(i, tree, T, E, HK, HI, CQ, BH, F, S)
                status = ST_GROW
                break
            predict_after_exit(i, t, R, E, I, ADD, ADD[NB.shape[1] - 1], SH, sig2, dsh2, W, F, check)
            _reschedule(i, tree, T, E, HK, HI, CQ, BH, F, S)
        hinted = -1
        if prefetching:
            nx = _peek(tree, T, HI, S)
            if nx >= 0:
                _prefetch_next(nx, R, E, I, NB, CQ)
                # the next event's partner's list row was hinted at the start of this one: its
                # neighbours' positions now, an event earlier than at the collision itself
                hinted = _prefetch_partner_lists(nx, R, I, NB)
        if check and F[F_MINC] < -tol:
            status = ST_OVERLAP
            break
        S[S_SINCE] += 1
        S[S_SINCE_SORT] += 1
        if S[S_SINCE] >= renorm_every:
            status = ST_RENORM
            break
    return status, t, nev


@njit(**_JIT)
def run_events(R, E, I, NB, CP, CN, SH, T, HK, HI, CQ, BH, box, clen, nc, offs, par, ipar, F, S, log, t_stop,
               max_events, dim):
    """Process events in time order until the next one is at or after ``t_stop`` (clock units) or
    ``max_events`` have been processed, or a guard trips, or a list needs widening (status ST_GROW).  On
    return every particle has been streamed to the stop time and the clock reset to 0 there.  Returns
    the status."""
    cap = max(1, NB.shape[1])
    W = np.empty((NW, cap))  # prediction workspace (allocated once per call)
    TMP = np.empty(cap + 1, dtype=np.int32)
    ADD = np.empty(cap + 1, dtype=np.int32)
    sort_every = ipar[I_SORT_EVERY]
    while True:
        status, t, nev = _events(R, E, I, NB, CP, CN, SH, T, HK, HI, CQ, BH, box, clen, nc, offs, par, ipar, F,
                                 S, log, W, TMP, ADD, t_stop, max_events)
        max_events -= nev
        if status == ST_TIME:
            t = t_stop if t_stop < INF else t
        # re-sort when due, at any renormalisation (also the one that ends the call: runs made of many
        # short calls are re-sorted as often as one long call)
        if sort_every > 0 and S[S_SINCE_SORT] >= sort_every:
            sort_particles(R, E, I, NB, CP, CN, dim)
            S[S_SINCE_SORT] = 0
            S[S_SORTS] += 1
        renormalise(t, R, E, T, HK, HI, CQ, BH, par, ipar, F, S)
        if status != ST_RENORM:
            break
        t_stop -= t
    S[S_STATUS] = status
    return status
