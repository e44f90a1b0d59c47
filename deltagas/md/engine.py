"""Event-driven molecular dynamics of Delta-model disks (d = 2) and spheres (d = 3) in a periodic box.

:class:`EventDrivenMD` is a thin, validated layer over the numba kernels of :mod:`deltagas.md._kernels`
(cell lists, one-event-per-particle tournament-tree calendar with lazy invalidation, lazy streaming,
periodic renumbering of the particles in cell order; arrays handed out are always in the original
particle order).  The
dynamics is exact: particles fly freely between binary collisions, which follow (2.7)-(2.8) with
sigma_hat the unit vector from the centre of the second particle to the centre of the first at contact,
g = v1 - v2, g . sigma_hat < 0, and the outgoing normal relative speed alpha |g . sigma_hat| + 2 Delta.
alpha = 1, Delta = 0 is the elastic hard-sphere fluid.

Units are those of the inputs (sigma, mass, velocities); all times are in the unit length / velocity.
"""

from __future__ import annotations

import math

import numpy as np

from .. import config
from .._validation import check_alpha, check_delta, check_positive
from . import _kernels as K


class InelasticCollapseError(RuntimeError):
    """Inelastic collapse: a particle suffered many collisions in a vanishing time (alpha < 1, Delta = 0)."""


class OverlapError(RuntimeError):
    """Two particles overlap by more than the round-off tolerance (a broken invariant; report it)."""


def _as_box(box, dim, sigma):
    b = np.asarray(box, dtype=float)
    if b.ndim == 0:
        b = np.full(dim, float(b))
    if b.shape != (dim,):
        raise ValueError(f"box must be a number or {dim} side lengths, got shape {b.shape}")
    if not np.all(np.isfinite(b)):
        raise ValueError("box side lengths must be finite")
    if np.any(b <= 2.0 * sigma):
        raise ValueError(f"box side lengths must exceed 2 sigma = {2 * sigma:g} (the nearest image must be "
                         f"unique at contact), got {b.min():g}; use more particles or a lower packing fraction")
    return b


def _aligned_empty(shape, align=64, dtype=np.float64):
    """A C-contiguous array starting on an ``align``-byte boundary (particle records on cache lines)."""
    dtype = np.dtype(dtype)
    n = int(np.prod(shape))
    buf = np.empty(n + align // dtype.itemsize, dtype=dtype)
    off = (-buf.ctypes.data % align) // dtype.itemsize
    return buf[off:off + n].reshape(shape)


def cell_grid(box, n, sigma, cell_min=None, occupancy=None):
    """Cells per axis for a box: sides >= cell_min * sigma (times 1 + 1e-8) and, in dilute systems, large
    enough to hold about ``occupancy`` particles on average (defaults ``config.MD_CELL_MIN`` and
    ``config.MD_CELL_OCCUPANCY[d]``)."""
    box = np.asarray(box, dtype=float)
    dim = box.size
    cell_min = config.MD_CELL_MIN if cell_min is None else float(cell_min)
    if occupancy is None:
        occupancy = config.MD_CELL_OCCUPANCY
        occupancy = occupancy.get(dim, 0.0) if isinstance(occupancy, dict) else occupancy
    occupancy = float(occupancy)
    if not cell_min >= 1.0:
        raise ValueError(f"cell_min must be >= 1 (cells narrower than sigma miss partners), got {cell_min:g}")
    if not occupancy >= 0.0:
        raise ValueError(f"occupancy must be >= 0, got {occupancy:g}")
    vol = float(np.prod(box))
    side = max(cell_min * sigma, (occupancy * vol / n) ** (1.0 / dim) if occupancy > 0 else 0.0)
    side *= 1.0 + 1e-8
    return np.maximum(1, np.floor(box / side)).astype(np.int64)


class EventDrivenMD:
    """Exact event-driven dynamics of N Delta-model hard disks/spheres in a periodic box.

    Parameters
    ----------
    positions : array_like, shape (N, d)
        Centres (any position; wrapped into the box).  Pairs may not overlap.
    velocities : array_like, shape (N, d)
    box : float or array_like of d floats
        Side lengths of the periodic box; each must exceed 2 sigma.
    alpha : float, default 1
        Coefficient of normal restitution, 0 < alpha <= 1.
    delta : float, default 0
        The speed Delta >= 0 of the model (velocity units).
    sigma, mass : float, default 1
        Diameter and mass.
    check_overlaps : bool, default False
        Check every scanned pair and every collision for overlaps beyond ``config.MD_OVERLAP_TOL`` (relative
        to sigma^2) and raise :class:`OverlapError`; it costs a few per cent.
    log_collisions : int, default 0
        Record the first ``log_collisions`` collisions (time, velocities before and after, sigma_hat, energy
        change) for inspection (:meth:`collision_log`).
    cell_min, occupancy : float, optional
        Cell-size controls (defaults ``config.MD_CELL_MIN``, ``config.MD_CELL_OCCUPANCY``).
    time : float, default 0
        Initial absolute time.
    images : array_like of int, shape (N, d), optional
        Periodic image counters of the positions (for unwrapped trajectories).
    """

    def __init__(self, positions, velocities, box, *, alpha=1.0, delta=0.0, sigma=1.0, mass=1.0,
                 check_overlaps=False, log_collisions=0, cell_min=None, occupancy=None, time=0.0, images=None,
                 _state=None):
        self.alpha = check_alpha(alpha)
        self.delta = check_delta(delta)
        self.sigma = check_positive(sigma, "sigma")
        self.mass = check_positive(mass, "mass")
        pos = np.asarray(positions, dtype=float)
        vel = np.asarray(velocities, dtype=float)
        if pos.ndim != 2 or pos.shape[1] not in config.SUPPORTED_DIMS:
            raise ValueError(f"positions must have shape (N, d) with d in {config.SUPPORTED_DIMS}, got {pos.shape}")
        if vel.shape != pos.shape:
            raise ValueError(f"velocities must have the shape of positions {pos.shape}, got {vel.shape}")
        n, dim = pos.shape
        if n < 2:
            raise ValueError(f"need at least 2 particles, got {n}")
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))):
            raise ValueError("positions and velocities must be finite")
        self.dim = dim
        self.n = n
        self.box = _as_box(box, dim, self.sigma)
        self.check_overlaps = bool(check_overlaps)
        self._box3 = np.ones(3)
        self._box3[:dim] = self.box
        self.nc = np.ones(3, dtype=np.int64)
        self.nc[:dim] = cell_grid(self.box, n, self.sigma, cell_min, occupancy)
        self._clen = self._box3 / self.nc
        self._offs, self._layers = K.neighbour_offsets(dim)
        P = 1 << max(1, (n - 1).bit_length())
        self._par = np.zeros(K.NPAR)
        self._par[[K.P_ALPHA, K.P_DELTA, K.P_SIGMA, K.P_MASS]] = self.alpha, self.delta, self.sigma, self.mass
        self._par[K.P_OVERLAP_TOL] = config.MD_OVERLAP_TOL
        self._ipar = np.zeros(K.NIPAR, dtype=np.int64)
        self._ipar[K.I_CHECK] = int(self.check_overlaps)
        self._ipar[K.I_COLLAPSE_COUNT] = config.MD_COLLAPSE_COUNT
        self._ipar[K.I_RENORM_EVERY] = max(1, int(config.MD_RENORM_EVENTS_PER_PARTICLE * n))
        self._ipar[K.I_SORT_EVERY] = self._ipar[K.I_RENORM_EVERY] if config.MD_SORT_PARTICLES else 0
        self._log = np.zeros((int(log_collisions), K.NLOG))
        if _state is not None:
            self._restore(_state)
            return
        if n >= 2**31 - 1:
            raise ValueError(f"at most 2^31 - 2 particles, got n = {n}")
        self.R = _aligned_empty((n, K.NREC))
        self.R[:] = 0.0
        self.R[:, :dim] = pos
        self.R[:, 3:3 + dim] = vel
        self.R[:, K.TC] = -np.inf
        self.E = _aligned_empty((n, K.NE), 32, np.float64)
        self.E[:] = np.inf
        self.I = _aligned_empty((n, K.NI), 64, np.int32)
        self.I[:] = -1
        self.I[:, [K.I_COUNT, K.I_FAST, K.I_IX, K.I_IY, K.I_IZ]] = 0
        self.I[:, K.I_ID] = np.arange(n)  # slot -> particle number (slots are re-sorted by cell)
        if images is not None:
            im = np.asarray(images)
            if im.shape != (n, dim):
                raise ValueError(f"images must have shape {(n, dim)}, got {im.shape}")
            self.I[:, K.I_IX:K.I_IX + dim] = im
        self.head = np.full(int(np.prod(self.nc)), -1, dtype=np.int32)
        self.nxt = np.full(n, -1, dtype=np.int32)
        self.T = np.zeros((2 * P, 2))
        self.T[:, 0] = np.inf
        self.F = np.zeros(K.NF)
        self.F[K.F_ORIGIN] = float(time)
        self.F[K.F_MINR] = np.inf
        self.F[K.F_MINC] = np.inf
        self.S = np.zeros(K.NS, dtype=np.int64)
        K.build_cells(self.R, self.I, self.head, self.nxt, self._box3, self._clen, self.nc)
        rmin, i, j = self.min_distance()
        if rmin < 1.0 - config.MD_OVERLAP_TOL:
            raise ValueError(f"positions overlap: particles {i} and {j} are {rmin:.6g} sigma apart")
        self._init_events()

    # ------------------------------------------------------------------------------ construction
    @classmethod
    def from_configuration(cls, conf, **kw):
        """Engine from a :class:`deltagas.md.initial.Configuration` (positions, velocities, box, sigma, mass)."""
        kw.setdefault("sigma", conf.sigma)
        kw.setdefault("mass", conf.mass)
        kw.setdefault("time", conf.time)
        return cls(conf.positions, conf.velocities, conf.box, images=conf.images, **kw)

    def _init_events(self):
        K.init_events(self.R, self.E, self.I, self.head, self.nxt, self._box3, self._clen, self.nc, self._offs,
                      self.T, self._par, self._ipar, self.F)

    _STATE_ARRAYS = ("R", "E", "I", "head", "nxt", "T", "F", "S")

    def state(self) -> dict:
        """Every array of the engine (copies): with :meth:`from_state` the run continues bit for bit."""
        d = {k: getattr(self, k).copy() for k in self._STATE_ARRAYS}
        d["box"] = self.box.copy()
        d["nc"] = self.nc.copy()
        d["params"] = np.array([self.alpha, self.delta, self.sigma, self.mass])
        d["check_overlaps"] = np.array(int(self.check_overlaps))
        return d

    def parameters(self) -> dict:
        return {"n": self.n, "dim": self.dim, "alpha": self.alpha, "delta": self.delta, "sigma": self.sigma,
                "mass": self.mass, "box": self.box.tolist()}

    @classmethod
    def from_state(cls, state: dict, log_collisions=0):
        """Engine continuing exactly from :meth:`state`."""
        R = np.asarray(state["R"])
        box = np.asarray(state["box"], dtype=float)
        dim = box.size
        alpha, delta, sigma, mass = (float(x) for x in state["params"])
        return cls(np.zeros((R.shape[0], dim)), np.zeros((R.shape[0], dim)), box, alpha=alpha, delta=delta, sigma=sigma, mass=mass,
                   check_overlaps=bool(int(state["check_overlaps"])), log_collisions=log_collisions, _state=state)

    def _restore(self, state):
        nc = np.asarray(state["nc"], dtype=np.int64)
        self.nc = nc.copy()
        self._clen = self._box3 / self.nc
        for k in self._STATE_ARRAYS:
            a = np.asarray(state[k])
            b = _aligned_empty(a.shape, 64, a.dtype)
            b[...] = a
            setattr(self, k, b)
        if (self.R.shape != (self.n, K.NREC) or self.E.shape != (self.n, K.NE) or self.I.shape != (self.n, K.NI)
                or self.head.size != int(np.prod(self.nc))):
            raise ValueError("inconsistent engine state")

    def copy(self):
        return EventDrivenMD.from_state(self.state(), log_collisions=self._log.shape[0])

    # ------------------------------------------------------------------------------ dynamics
    def run(self, duration=None, *, events=None) -> int:
        """Advance by ``duration`` (time units) or by ``events`` events, whichever comes first.

        Returns the number of events processed.  Raises :class:`InelasticCollapseError` if the collapse
        guard trips and :class:`OverlapError` if the overlap check (when on) finds one.
        """
        if duration is None and events is None:
            raise ValueError("give duration or events")
        t_stop = np.inf
        if duration is not None:
            duration = float(duration)
            if not duration >= 0.0:
                raise ValueError(f"duration must be >= 0, got {duration}")
            t_stop = duration
        max_events = np.iinfo(np.int64).max if events is None else int(events)
        if max_events < 0:
            raise ValueError(f"events must be >= 0, got {events}")
        v2 = float(np.mean(np.sum(self.R[:, 3:6] ** 2, axis=1)))
        self._par[K.P_COLLAPSE_TAU] = config.MD_COLLAPSE_TIME * self.sigma / math.sqrt(v2) if v2 > 0 else 0.0
        e0 = int(self.S[K.S_EVENTS])
        status = K.run_events(self.R, self.E, self.I, self.head, self.nxt, self.T, self._box3, self._clen, self.nc,
                              self._offs, self._layers, self._par, self._ipar, self.F, self.S, self._log, t_stop,
                              max_events)
        if status == K.ST_COLLAPSE:
            i, j = int(self.S[K.S_BAD_I]), int(self.S[K.S_BAD_J])
            raise InelasticCollapseError(
                f"inelastic collapse at t = {self.time:.6g}: particles {i} and {j} had "
                f"{config.MD_COLLAPSE_COUNT} collisions in a row, each within {self._par[K.P_COLLAPSE_TAU]:.3g} "
                f"of the previous one (alpha = {self.alpha:g}, Delta = {self.delta:g}); exact event-driven "
                f"dynamics cannot continue (Delta > 0 prevents it)")
        if status == K.ST_OVERLAP:
            raise OverlapError(f"overlap beyond tolerance at t = {self.time:.6g} (pair {self.S[K.S_BAD_I]}, "
                               f"{self.S[K.S_BAD_J]}; min (r^2 - sigma^2)/sigma^2 = {self.F[K.F_MINC]:.3g})")
        if self.check_overlaps:
            self.assert_no_overlap()
        return int(self.S[K.S_EVENTS]) - e0

    def rebuild(self):
        """Rebuild cell lists and the calendar from the current positions and velocities (after they were
        edited in place).  Does not check for overlaps (see :meth:`assert_no_overlap`)."""
        K.build_cells(self.R, self.I, self.head, self.nxt, self._box3, self._clen, self.nc)
        self.I[:, K.I_COUNT] += 1  # every stored prediction is stale
        self._init_events()

    def set_velocities(self, velocities):
        """Replace all velocities (e.g. a new Maxwellian) and re-predict every event."""
        vel = np.asarray(velocities, dtype=float)
        if vel.shape != (self.n, self.dim) or not np.all(np.isfinite(vel)):
            raise ValueError(f"velocities must be finite with shape {(self.n, self.dim)}")
        self._close_flights()
        self.R[:, 3:3 + self.dim] = vel[self.ident]
        self.I[:, K.I_COUNT] += 1  # every stored prediction involving anyone is now stale
        self._init_events()

    # ------------------------------------------------------------------------------ observables
    @property
    def time(self) -> float:
        """Absolute time (the engine is always synced between calls)."""
        return float(self.F[K.F_ORIGIN] + self.F[K.F_T])

    @property
    def ident(self) -> np.ndarray:
        """Particle number of each storage slot."""
        return self.I[:, K.I_ID].astype(np.int64)

    @property
    def collision_counts(self) -> np.ndarray:
        """Collisions suffered by each particle (int32 counters, modulo 2^32)."""
        return self._by_particle(self.I[:, K.I_COUNT].astype(np.int64))

    def _by_particle(self, a):
        out = np.empty_like(a)
        out[self.ident] = a
        return out

    @property
    def positions(self) -> np.ndarray:
        """Positions (in the box), row i for particle i (the engine stores them in cell order)."""
        return self._by_particle(self.R[:, :self.dim])

    @property
    def velocities(self) -> np.ndarray:
        return self._by_particle(self.R[:, 3:3 + self.dim])

    @property
    def images(self) -> np.ndarray:
        return self._by_particle(self.I[:, K.I_IX:K.I_IX + self.dim].astype(np.int64))

    def unwrapped_positions(self) -> np.ndarray:
        """Positions continued across the periodic boundaries (for displacements)."""
        return self._by_particle(self.R[:, :self.dim] + self.I[:, K.I_IX:K.I_IX + self.dim] * self.box)

    @property
    def volume(self) -> float:
        return float(np.prod(self.box))

    @property
    def density(self) -> float:
        return self.n / self.volume

    @property
    def packing_fraction(self) -> float:
        d = self.dim
        return self.density * math.pi ** (d / 2) / math.gamma(d / 2 + 1) * (self.sigma / 2) ** d

    def kinetic_energy(self) -> float:
        return 0.5 * self.mass * float(np.sum(self.R[:, 3:6] ** 2))

    def temperature(self) -> float:
        """Granular temperature (2.16), T = m <V^2> / d with V the velocity relative to the mean."""
        v = self.R[:, 3:3 + self.dim]
        u = v.mean(axis=0)
        return self.mass * float(np.sum((v - u) ** 2)) / (self.dim * self.n)

    def momentum(self) -> np.ndarray:
        return self.mass * self.R[:, 3:3 + self.dim].sum(axis=0)

    @property
    def counters(self) -> dict:
        S = self.S
        return {"events": int(S[K.S_EVENTS]), "collisions": int(S[K.S_COLL]), "crossings": int(S[K.S_CROSS]),
                "stale": int(S[K.S_STALE]), "promoted": int(S[K.S_PROMOTE]), "grazing": int(S[K.S_GRAZE]), "renormalisations": int(S[K.S_RENORM]),
                "sorts": int(S[K.S_SORTS])}

    @property
    def n_collisions(self) -> int:
        return int(self.S[K.S_COLL])

    @property
    def n_events(self) -> int:
        return int(self.S[K.S_EVENTS])

    def virial(self) -> np.ndarray:
        """Accumulated collision virial tensor W_ab = sum over collisions of m dv_1,a r_12,b (d x d), with
        dv_1 the velocity change of particle 1 and r_12 = r_1 - r_2 at contact."""
        return self.F[K.F_W:K.F_W + 9].reshape(3, 3)[:self.dim, :self.dim].copy()

    def transfer_sums(self) -> dict:
        """Time-integrated fluxes since the start of the run, for Einstein-Helfand transport coefficients:

        * ``kinetic_stress`` (d x d): sum_i int m v_i,a v_i,b dt (the free flights of every particle);
        * ``collisional_stress`` (d x d): the collision virial sum_coll m dv_1,a r_12,b (:meth:`virial`);
        * ``kinetic_heat`` (d): sum_i int (m v_i^2/2) v_i,a dt;
        * ``collisional_heat`` (d): sum_coll (de_1 - de_2)/2 r_12,a, the energy carried across contact (for
          inelastic collisions the loss de_1 + de_2 is booked at the midpoint, which makes it symmetric).

        The momentum (energy) Helfand moment is the kinetic plus the collisional part; its increments are
        exact, with the minimum-image contact vector (no image jumps).  A particle's flight before its first
        collision is not counted, so differences between two readings are exact once every particle has
        collided (:attr:`all_collided`); :meth:`set_velocities` closes the flights it interrupts."""
        d = self.dim
        F = self.F
        ks = F[K.F_KS:K.F_KS + 9].reshape(3, 3).copy()
        kq = F[K.F_KQ:K.F_KQ + 3].copy()
        # the open flights: from each particle's last collision to now (the clock is synced after run())
        tl = self.R[:, K.TC]
        ok = np.isfinite(tl)
        w = self.mass * (F[K.F_T] - tl[ok])
        v = self.R[ok, 3:6]
        ks += np.einsum("i,ia,ib->ab", w, v, v)
        kq += np.einsum("i,i,ia->a", 0.5 * w, np.sum(v * v, axis=1), v)
        return {"kinetic_stress": ks[:d, :d], "collisional_stress": self.virial(),
                "kinetic_heat": kq[:d], "collisional_heat": F[K.F_CQ:K.F_CQ + 3][:d].copy()}

    @property
    def all_collided(self) -> bool:
        """Whether every particle has collided at least once (transfer-sum differences are exact then)."""
        return bool(np.all(np.isfinite(self.R[:, K.TC])))

    def _close_flights(self):
        """Move the open free flights into the transfer sums and restart them now (before a velocity change
        that is not a collision)."""
        s = self.transfer_sums()
        ks = np.zeros((3, 3))
        ks[:self.dim, :self.dim] = s["kinetic_stress"]
        self.F[K.F_KS:K.F_KS + 9] = ks.ravel()
        self.F[K.F_KQ:K.F_KQ + 3] = 0.0
        self.F[K.F_KQ:K.F_KQ + self.dim] = s["kinetic_heat"]
        ok = np.isfinite(self.R[:, K.TC])
        self.R[ok, K.TC] = self.F[K.F_T]

    @property
    def energy_change(self) -> float:
        """Accumulated kinetic-energy change of all collisions (2.9)."""
        return float(self.F[K.F_DE])

    @property
    def sum_normal_speed(self) -> float:
        """Accumulated |g . sigma_hat| over collisions."""
        return float(self.F[K.F_GN])

    @property
    def min_contact(self) -> float:
        """Smallest |r_12| / sigma met at any collision so far."""
        return float(self.F[K.F_MINR])

    def min_distance(self):
        """(r_min / sigma, i, j): the closest pair now (O(N) through the cell lists)."""
        r, i, j = K.min_distance(self.R, self.I, self.head, self.nxt, self._box3, self.nc, self._offs, self.sigma)
        i, j = sorted((int(self.I[i, K.I_ID]), int(self.I[j, K.I_ID])))
        return float(r), i, j

    def assert_no_overlap(self, tol=None):
        tol = config.MD_OVERLAP_TOL if tol is None else tol
        r, i, j = self.min_distance()
        if r < 1.0 - tol:
            raise OverlapError(f"particles {i} and {j} overlap at t = {self.time:.6g}: distance {r:.12g} sigma")
        return r

    def collision_log(self) -> dict:
        """The recorded collisions (``log_collisions`` of them at most), as arrays: ``t``, ``v1``, ``v2``
        (before), ``v1p``, ``v2p`` (after), ``sigma_hat`` (from particle 2 to particle 1), ``dE``, ``r``,
        and the pair ``i`` < ``j`` (particle 1 is ``i``)."""
        m = int(min(self.S[K.S_NLOG], self._log.shape[0]))
        L = self._log[:m]
        d = self.dim
        return {"t": L[:, K.LOG_T].copy(), "v1": L[:, K.LOG_V1:K.LOG_V1 + d].copy(),
                "v2": L[:, K.LOG_V2:K.LOG_V2 + d].copy(), "sigma_hat": L[:, K.LOG_S:K.LOG_S + d].copy(),
                "v1p": L[:, K.LOG_V1P:K.LOG_V1P + d].copy(), "v2p": L[:, K.LOG_V2P:K.LOG_V2P + d].copy(),
                "dE": L[:, K.LOG_DE].copy(), "r": L[:, K.LOG_R].copy(),
                "i": L[:, K.LOG_I].astype(np.int64), "j": L[:, K.LOG_J].astype(np.int64)}

    def __repr__(self):
        return (f"EventDrivenMD(n={self.n}, dim={self.dim}, phi={self.packing_fraction:.4g}, alpha={self.alpha:g}, "
                f"delta={self.delta:g}, t={self.time:.6g}, cells={tuple(self.nc[:self.dim])})")
