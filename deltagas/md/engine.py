"""Event-driven molecular dynamics of Delta-model disks (d = 2) and spheres (d = 3) in a periodic box.

:class:`EventDrivenMD` is a thin, validated layer over numba kernels, with two engines behind one API
(``engine=``): ``"lists"`` (the default from phi = 0.005 in d = 2 and 0.02 in d = 3,
``deltagas.md._nlist_kernels``: neighbour lists with a shell, Paul's bucketed O(1) calendar, storage in
Morton order) and ``"cells"`` (``deltagas.md._kernels``: cell lists, a tournament tree; the earlier engine,
the benchmark baseline and the default in very dilute systems, below the densities where the lists engine
was measured faster: :func:`default_engine`).  Both keep one event per
particle with lazy invalidation by collision counters and lazy streaming, renumber the particles in
spatial order from time to time (arrays handed out are always in the original particle order), and share
the collision, its observables and the clock handling.  The dynamics is exact: particles fly freely between binary collisions, which follow
(2.7)-(2.8) with
sigma_hat the unit vector from the centre of the second particle to the centre of the first at contact,
g = v1 - v2, g . sigma_hat < 0, and the outgoing normal relative speed alpha |g . sigma_hat| + 2 Delta.
alpha = 1, Delta = 0 is the elastic hard-sphere fluid.

Units are those of the inputs (sigma, mass, velocities); all times are in the unit length / velocity.
"""

from __future__ import annotations

import math

import numpy as np

from .. import config
from .._prefetch import last_level_cache_bytes
from .._validation import check_alpha, check_delta, check_positive
from ..theory.gas import packing_fraction
from . import _kernels as K
from . import _nlist_kernels as L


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


#: engine name -> code stored in the state (checkpoints without one are "cells" engines)
_ENGINE_CODES = {"cells": 0, "lists": 1}


def _engine_class(name):
    if name not in _ENGINE_CODES:
        raise ValueError(f"engine must be one of {sorted(_ENGINE_CODES) + ['auto']}, got {name!r}")
    return CellListMD if name == "cells" else NeighbourListMD


def default_engine(phi, dim, tuning=()):
    """The engine ``engine=None`` (or ``"auto"``) picks: the one that a tunable in ``tuning`` belongs to
    (``shell`` -> "lists", ``occupancy`` -> "cells"), else ``config.MD_ENGINE`` unless that is "auto", else
    by density: "cells" below ``config.MD_LISTS_MIN_PHI[dim]`` (the lowest density where the neighbour-list
    engine was measured, and faster: docs/md.md, "Choice of engine"), "lists" at and above it."""
    own = {name for name in tuning if name not in set(CellListMD._TUNABLES) & set(NeighbourListMD._TUNABLES)}
    for cls in (NeighbourListMD, CellListMD):
        if own and own <= set(cls._TUNABLES):
            return cls.ENGINE
    if config.MD_ENGINE != "auto":
        return config.MD_ENGINE
    return "cells" if phi < config.MD_LISTS_MIN_PHI[dim] else "lists"


def _auto_engine(args, kw):
    """:func:`default_engine` for the arguments of an :class:`EventDrivenMD` call (positions, velocities,
    box, ..., sigma); "lists" if they are malformed (the constructor then says what is wrong)."""
    try:
        pos = np.asarray(kw["positions"] if "positions" in kw else args[0], dtype=float)
        box = kw["box"] if "box" in kw else args[2]
        n, dim = pos.shape
        sigma = float(kw.get("sigma", 1.0))
        phi = packing_fraction(n / float(np.prod(_as_box(box, dim, sigma))), sigma, dim)
        return default_engine(phi, dim, [k for k in kw if k in _ALL_TUNABLES])
    except (ValueError, TypeError, IndexError, KeyError):
        return "lists"


def max_shell(box_over_sigma):
    """The largest shell (r_list / sigma) a box of side L = ``box_over_sigma`` sigma admits: L/4 + 1/2 (less a
    round-off margin).

    A listed pair is at most r_list apart (in its listed image) at a rebuild, and each particle moves at most
    (r_list - sigma)/2 from its centre before its own rebuild, so the pair stays within 2 r_list - sigma.  Below
    L/2 that image is the nearest one throughout, and it is the one that collides.  Above it the nearest image
    can flip between rebuilds: a rebuild that wraps a particle into the box then finds the same image code in
    the new frame for the other image, keeps the entry as known, and the collision through it is missed
    (seen in a 30-particle box, L = 4.28 sigma, with the 3D shell 2.0; docs/md.md, "Tests")."""
    return (0.25 * float(box_over_sigma) + 0.5) * (1.0 - 1e-9)


def default_shell(phi, dim):
    """Neighbour-list radius / sigma of the lists engine at packing fraction phi: ``config.MD_SHELL[dim]``
    interpolated linearly in phi (constant beyond its ends)."""
    pts = config.MD_SHELL[dim]
    pts = ((0.0, float(pts)),) if np.ndim(pts) == 0 else tuple(pts)
    return float(np.interp(phi, [p for p, _ in pts], [s for _, s in pts]))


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
    time : float, default 0
        Initial absolute time.
    images : array_like of int, shape (N, d), optional
        Periodic image counters of the positions (for unwrapped trajectories).
    engine : {"auto", "lists", "cells"}, optional
        The event-driven engine: ``EventDrivenMD(..., engine="cells")`` returns a :class:`CellListMD`,
        ``engine="lists"`` a :class:`NeighbourListMD`; both have this API and the same physics.  None or
        "auto" (the default) picks the faster one for the density, :func:`default_engine`.
    **tuning
        Engine tunables: ``shell``, ``ahead``, ``cell_min``, ``calendar``, ``bucket_events``, ``prefetch`` (lists),
        ``cell_min``, ``occupancy`` (cells); see the engine classes.  Others: ValueError.
    """

    ENGINE = None
    _TUNABLES = ()
    _STATE_ARRAYS = ()

    def __new__(cls, *args, engine=None, **kw):
        if cls is EventDrivenMD:
            cls = _engine_class(_auto_engine(args, kw) if engine in (None, "auto") else engine)
        elif engine not in (None, "auto") and _engine_class(engine) is not cls:
            raise ValueError(f"engine={engine!r} does not match {cls.__name__}")
        return object.__new__(cls)

    def __init__(self, positions, velocities, box, *, alpha=1.0, delta=0.0, sigma=1.0, mass=1.0,
                 check_overlaps=False, log_collisions=0, time=0.0, images=None, engine=None, _state=None,
                 **tuning):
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
        self._offs, self._layers = K.neighbour_offsets(dim)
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
        im = None
        if images is not None:
            im = np.asarray(images)
            if im.shape != (n, dim):
                raise ValueError(f"images must have shape {(n, dim)}, got {im.shape}")
        unknown = sorted(set(tuning) - set(self._TUNABLES))
        if unknown:
            raise ValueError(f"{unknown[0]} is not a tunable of the {self.ENGINE} engine (it takes "
                             f"{', '.join(self._TUNABLES)})")
        self._setup(im, float(time), **tuning)
        rmin, i, j = self.min_distance()
        if rmin < 1.0 - config.MD_OVERLAP_TOL:
            raise ValueError(f"positions overlap: particles {i} and {j} are {rmin:.6g} sigma apart")
        self._init_events()

    def _common_parameters(self, npar, nipar):
        par = np.zeros(npar)
        par[[K.P_ALPHA, K.P_DELTA, K.P_SIGMA, K.P_MASS]] = self.alpha, self.delta, self.sigma, self.mass
        par[K.P_OVERLAP_TOL] = config.MD_OVERLAP_TOL
        ipar = np.zeros(nipar, dtype=np.int64)
        ipar[K.I_CHECK] = int(self.check_overlaps)
        ipar[K.I_COLLAPSE_COUNT] = config.MD_COLLAPSE_COUNT
        ipar[K.I_RENORM_EVERY] = max(1, int(config.MD_RENORM_EVENTS_PER_PARTICLE * self.n))
        ipar[K.I_SORT_EVERY] = ipar[K.I_RENORM_EVERY] if config.MD_SORT_PARTICLES else 0
        return par, ipar

    def _new_I(self, images):
        I = _aligned_empty((self.n, K.NI), 64, np.int32)
        I[:] = -1
        I[:, [K.I_COUNT, K.I_FAST, K.I_IX, K.I_IY, K.I_IZ]] = 0
        I[:, K.I_ID] = np.arange(self.n)  # slot -> particle number (slots are re-sorted in space)
        if images is not None:
            I[:, K.I_IX:K.I_IX + self.dim] = images
        return I

    def _new_F(self, nf, time):
        F = np.zeros(nf)
        F[K.F_ORIGIN] = time
        F[K.F_MINR] = np.inf
        F[K.F_MINC] = np.inf
        return F

    # ------------------------------------------------------------------------------ construction
    @classmethod
    def from_configuration(cls, conf, **kw):
        """Engine from a :class:`deltagas.md.initial.Configuration` (positions, velocities, box, sigma, mass)."""
        kw.setdefault("sigma", conf.sigma)
        kw.setdefault("mass", conf.mass)
        kw.setdefault("time", conf.time)
        return cls(conf.positions, conf.velocities, conf.box, images=conf.images, **kw)

    def state(self) -> dict:
        """Every array of the engine (copies): with :meth:`from_state` the run continues bit for bit."""
        d = {k: getattr(self, k).copy() for k in self._STATE_ARRAYS}
        d["box"] = self.box.copy()
        d["params"] = np.array([self.alpha, self.delta, self.sigma, self.mass])
        d["check_overlaps"] = np.array(int(self.check_overlaps))
        d["engine"] = np.array(_ENGINE_CODES[self.ENGINE])
        d.update(self._state_extra())
        return d

    @property
    def nbytes(self) -> int:
        """Bytes of the engine's arrays (its state: particles, events, lists or cells, calendar)."""
        return int(sum(getattr(self, k).nbytes for k in self._STATE_ARRAYS))

    def parameters(self) -> dict:
        return {"n": self.n, "dim": self.dim, "alpha": self.alpha, "delta": self.delta, "sigma": self.sigma,
                "mass": self.mass, "box": self.box.tolist()}

    @classmethod
    def from_state(cls, state: dict, log_collisions=0):
        """Engine continuing exactly from :meth:`state` (of either engine; a state without an engine code
        is a cell engine's)."""
        code = int(state["engine"]) if "engine" in state else _ENGINE_CODES["cells"]
        names = {v: k for k, v in _ENGINE_CODES.items()}
        if code not in names:
            raise ValueError(f"inconsistent engine state: unknown engine code {code}")
        R = np.asarray(state["R"])
        box = np.asarray(state["box"], dtype=float)
        dim = box.size
        alpha, delta, sigma, mass = (float(x) for x in state["params"])
        z = np.zeros((R.shape[0], dim))
        return cls(z, z, box, alpha=alpha, delta=delta, sigma=sigma, mass=mass, engine=names[code],
                   check_overlaps=bool(int(state["check_overlaps"])), log_collisions=log_collisions, _state=state)

    def _restore_arrays(self, state):
        for k in self._STATE_ARRAYS:
            a = np.asarray(state[k])
            b = _aligned_empty(a.shape, 64, a.dtype)
            b[...] = a
            setattr(self, k, b)
        if self.R.shape != (self.n, K.NREC) or self.I.shape != (self.n, K.NI):
            raise ValueError("inconsistent engine state")

    def copy(self):
        return type(self).from_state(self.state(), log_collisions=self._log.shape[0])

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
        status = self._run_kernel(t_stop, max_events)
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

    def sort(self):
        """Renumber the particles in spatial order now (the engine also does it every
        ``config.MD_RENORM_EVENTS_PER_PARTICLE`` events per particle); changes no physics, only memory order."""
        self._sort()

    def set_velocities(self, velocities):
        """Replace all velocities (e.g. a new Maxwellian) and re-predict every event."""
        vel = np.asarray(velocities, dtype=float)
        if vel.shape != (self.n, self.dim) or not np.all(np.isfinite(vel)):
            raise ValueError(f"velocities must be finite with shape {(self.n, self.dim)}")
        self._close_flights()
        self.R[:, 3:3 + self.dim] = vel[self.ident]
        self._invalidate()  # every stored prediction involving anyone is now stale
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

    def _by_particle(self, a):
        out = np.empty_like(a)
        out[self.ident] = a
        return out

    def _wrapped(self):
        """Stored positions wrapped into the box, and the image shifts that wrapping adds."""
        x = self.R[:, :self.dim]
        s = np.floor(x / self.box)
        w = x - s * self.box
        up = w >= self.box  # x - floor(x / L) L can round up to L
        w[up] -= np.broadcast_to(self.box, w.shape)[up]
        s[up] += 1
        return w, s.astype(np.int64)

    @property
    def positions(self) -> np.ndarray:
        """Positions (in the box), row i for particle i (the engine stores them in spatial order)."""
        return self._by_particle(self._wrapped()[0])

    @property
    def velocities(self) -> np.ndarray:
        return self._by_particle(self.R[:, 3:3 + self.dim])

    @property
    def images(self) -> np.ndarray:
        """Periodic image counters of :attr:`positions` (unwrapped = positions + images * box)."""
        return self._by_particle(self.I[:, K.I_IX:K.I_IX + self.dim].astype(np.int64) + self._wrapped()[1])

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
        """Event counts: ``events`` (everything processed), ``collisions``, ``stale`` (invalidated
        predictions), ``grazing`` (contacts reached receding by round-off), cell ``crossings`` (cells) or
        shell ``exits`` (lists), ``promoted`` (cells: second-best predictions used), ``renormalisations``,
        ``sorts``."""
        S = self.S
        c = {"events": int(S[K.S_EVENTS]), "collisions": int(S[K.S_COLL]), "crossings": int(S[K.S_CROSS]),
             "stale": int(S[K.S_STALE]), "promoted": int(S[K.S_PROMOTE]), "grazing": int(S[K.S_GRAZE]),
             "renormalisations": int(S[K.S_RENORM]), "sorts": int(S[K.S_SORTS])}
        c.update(self._counters_extra())
        return c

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
        tl = self._last_collision_times()
        ok = np.isfinite(tl)
        w = self.mass * (F[K.F_T] - tl[ok])
        v = self.R[ok, 3:6]
        ks += np.einsum("i,ia,ib->ab", w, v, v)
        kq += np.einsum("i,i,ia->a", 0.5 * w, np.sum(v * v, axis=1), v)
        return {"kinetic_stress": ks[:d, :d], "collisional_stress": self.virial(),
                "kinetic_heat": kq[:d], "collisional_heat": F[K.F_CQ:K.F_CQ + 3][:d].copy()}

    def _last_collision_times(self) -> np.ndarray:
        """A writable view of each particle's last collision time on the engine clock (-inf before its
        first), in storage order."""
        raise NotImplementedError

    @property
    def all_collided(self) -> bool:
        """Whether every particle has collided at least once (transfer-sum differences are exact then)."""
        return bool(np.all(np.isfinite(self._last_collision_times())))

    def _close_flights(self):
        """Move the open free flights into the transfer sums and restart them now (before a velocity change
        that is not a collision)."""
        s = self.transfer_sums()
        ks = np.zeros((3, 3))
        ks[:self.dim, :self.dim] = s["kinetic_stress"]
        self.F[K.F_KS:K.F_KS + 9] = ks.ravel()
        self.F[K.F_KQ:K.F_KQ + 3] = 0.0
        self.F[K.F_KQ:K.F_KQ + self.dim] = s["kinetic_heat"]
        tl = self._last_collision_times()
        tl[np.isfinite(tl)] = self.F[K.F_T]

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
        """(r_min / sigma, i, j): the closest pair now, over all periodic images (O(N) through a temporary
        cell grid)."""
        side = max(self.sigma, (self.volume / self.n) ** (1.0 / self.dim)) * (1.0 + 1e-8)
        nc = np.ones(3, dtype=np.int64)
        nc[:self.dim] = np.maximum(1, np.floor(self.box / side))
        r, i, j = K.closest_pair(self.R, self._box3, nc, self.sigma, self.dim)
        if i < 0:
            return math.inf, -1, -1
        i, j = sorted((int(self.I[i, K.I_ID]), int(self.I[j, K.I_ID])))
        return float(r), i, j

    def assert_no_overlap(self, tol=None):
        """The smallest pair distance (in sigma); :class:`OverlapError` if it is below 1 - ``tol``
        (default ``config.MD_OVERLAP_TOL``)."""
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
        return (f"{type(self).__name__}(n={self.n}, dim={self.dim}, phi={self.packing_fraction:.4g}, "
                f"alpha={self.alpha:g}, delta={self.delta:g}, t={self.time:.6g}, {self._describe()})")


class CellListMD(EventDrivenMD):
    """The cell-list engine (``engine="cells"``; ``deltagas.md._kernels``): cubic cells of side >=
    ``cell_min`` sigma (default ``config.MD_CELL_MIN``) enlarged in dilute systems to hold about
    ``occupancy`` particles (``config.MD_CELL_OCCUPANCY``); events are collisions, cell crossings and stale
    predictions, kept (two best predictions per particle) in a tournament tree.  The earlier engine, kept
    as the benchmark baseline of :class:`NeighbourListMD`."""

    ENGINE = "cells"
    _TUNABLES = ("cell_min", "occupancy")
    _STATE_ARRAYS = ("R", "E", "I", "head", "nxt", "T", "F", "S")

    def _setup(self, images, time, *, cell_min=None, occupancy=None):
        n, dim = self.n, self.dim
        self.nc = np.ones(3, dtype=np.int64)
        self.nc[:dim] = cell_grid(self.box, n, self.sigma, cell_min, occupancy)
        self._clen = self._box3 / self.nc
        self._par, self._ipar = self._common_parameters(K.NPAR, K.NIPAR)
        self.R[:, K.TC] = -np.inf
        self.E = _aligned_empty((n, K.NE), 32, np.float64)
        self.E[:] = np.inf
        self.I = self._new_I(images)
        self.head = np.full(int(np.prod(self.nc)), -1, dtype=np.int32)
        self.nxt = np.full(n, -1, dtype=np.int32)
        P = 1 << max(1, (n - 1).bit_length())
        self.T = np.zeros((2 * P, 2))
        self.T[:, 0] = np.inf
        self.F = self._new_F(K.NF, time)
        self.S = np.zeros(K.NS, dtype=np.int64)
        K.build_cells(self.R, self.I, self.head, self.nxt, self._box3, self._clen, self.nc)

    def _state_extra(self):
        return {"nc": self.nc.copy()}

    def _restore(self, state):
        self._par, self._ipar = self._common_parameters(K.NPAR, K.NIPAR)
        self.nc = np.asarray(state["nc"], dtype=np.int64).copy()
        self._clen = self._box3 / self.nc
        self._restore_arrays(state)
        if self.E.shape != (self.n, K.NE) or self.head.size != int(np.prod(self.nc)):
            raise ValueError("inconsistent engine state")

    def _init_events(self):
        K.init_events(self.R, self.E, self.I, self.head, self.nxt, self._box3, self._clen, self.nc, self._offs,
                      self.T, self._par, self._ipar, self.F)

    def _run_kernel(self, t_stop, max_events):
        return K.run_events(self.R, self.E, self.I, self.head, self.nxt, self.T, self._box3, self._clen, self.nc,
                            self._offs, self._layers, self._par, self._ipar, self.F, self.S, self._log, t_stop,
                            max_events)

    def _invalidate(self):
        self.I[:, K.I_COUNT] += 1

    def _sort(self):
        K.sort_particles(self.R, self.E, self.I, self.head, self.nxt)
        K.renormalise(0.0, self.R, self.E, self.T, self.F, self.S)

    def rebuild(self):
        """Rebuild cell lists and the calendar from the current positions and velocities (after they were
        edited in place).  Does not check for overlaps (see :meth:`assert_no_overlap`)."""
        K.build_cells(self.R, self.I, self.head, self.nxt, self._box3, self._clen, self.nc)
        self._invalidate()  # every stored prediction is stale
        self._init_events()

    def _last_collision_times(self) -> np.ndarray:
        return self.R[:, K.TC]

    @property
    def collision_counts(self) -> np.ndarray:
        """Collisions suffered by each particle (int32 counters, modulo 2^32)."""
        return self._by_particle(self.I[:, K.I_COUNT].astype(np.int64))

    def _predicted_collisions(self):
        """Each particle's best predicted collision time (absolute; inf if none), by particle."""
        return self._by_particle(self.E[:, K.E_T1] + self.F[K.F_ORIGIN])

    def _counters_extra(self):
        return {}

    def _describe(self):
        return f"engine='cells', cells={tuple(self.nc[:self.dim])}"


def _prefetch_choice(prefetch):
    """``prefetch`` (None: ``config.MD_PREFETCH``) as True, False or "auto"; anything else: ValueError."""
    choice = config.MD_PREFETCH if prefetch is None else prefetch
    if isinstance(choice, str):
        if choice != "auto":
            raise ValueError(f"prefetch must be True, False or 'auto', got {choice!r}")
        return choice
    return bool(choice)


class NeighbourListMD(EventDrivenMD):
    """The neighbour-list engine (``engine="lists"``, the default above a packing fraction, see
    :func:`default_engine`; ``deltagas.md._nlist_kernels``).

    Each particle's events are its collisions with the particles listed within r_list = ``shell`` sigma
    (default :func:`default_shell`, from ``config.MD_SHELL``) of its shell centre and the moment it is
    delta = (r_list - sigma)/2 from that centre (then its list is rebuilt around a new centre, ``ahead``
    delta along its velocity, default ``config.MD_SHELL_AHEAD``: fewer exits for the same lists); Paul's
    bucketed calendar (``calendar="buckets"``, about ``bucket_events`` events per bucket; ``"tree"`` uses
    the cell engine's tournament tree instead); the shell centres are binned in cells of side
    >= max(r_list, ``cell_min`` sigma) scanned only at rebuilds; storage re-sorted in Morton order.
    ``prefetch`` (True, False, default ``config.MD_PREFETCH`` "auto": only when the arrays,
    :attr:`nbytes`, exceed ``config.MD_PREFETCH_CACHE_FRACTION[d]`` of the last-level cache) hints the next
    events' records into the caches; it changes no number.  In
    small boxes the shell is reduced to :func:`max_shell`, so that every listed pair keeps one nearest
    image between rebuilds.
    """

    ENGINE = "lists"
    _TUNABLES = ("shell", "ahead", "cell_min", "calendar", "bucket_events", "prefetch")
    _STATE_ARRAYS = ("R", "E", "I", "NB", "CP", "CN", "T", "HK", "HI", "CQ", "BH", "F", "S")
    _PAR_LISTS = (L.P_SHELL, L.P_RLIST2, L.P_BUCKET_EVENTS, L.P_AHEAD)  # saved with the state

    def _setup(self, images, time, *, shell=None, ahead=None, cell_min=None, calendar=None, bucket_events=None,
               prefetch=None):
        n, dim = self.n, self.dim
        if n >= 1 << (31 - L.CODE_SHIFT):
            raise ValueError(f"the lists engine takes at most 2^{31 - L.CODE_SHIFT} - 1 particles, got n = {n}")
        shell = default_shell(self.packing_fraction, dim) if shell is None else shell
        shell = check_positive(shell, "shell")
        if not shell > 1.0:
            raise ValueError(f"shell (neighbour-list radius / sigma) must be > 1, got {shell:g}")
        shell = min(shell, max_shell(float(self.box.min()) / self.sigma))
        ahead = config.MD_SHELL_AHEAD[dim] if ahead is None else float(ahead)
        if not 0.0 <= ahead < 1.0:
            raise ValueError(f"ahead (the shell centre's lead, a fraction of the shell's half-width) must be in "
                             f"[0, 1), got {ahead:g}")
        _prefetch_choice(prefetch)  # a bad value fails before the lists are built
        calendar = config.MD_CALENDAR if calendar is None else calendar
        if calendar not in ("buckets", "tree"):
            raise ValueError(f"calendar must be 'buckets' or 'tree', got {calendar!r}")
        bucket_events = config.MD_CALENDAR_EVENTS_PER_BUCKET if bucket_events is None else bucket_events
        bucket_events = check_positive(bucket_events, "bucket_events")
        cell_min = max(shell, 1.0 if cell_min is None else float(cell_min))
        self.nc = np.ones(3, dtype=np.int64)
        self.nc[:dim] = cell_grid(self.box, n, self.sigma, cell_min, 0.0)
        self._clen = self._box3 / self.nc
        self._par, self._ipar = self._common_parameters(L.NPAR_L, L.NIPAR_L)
        self._par[L.P_SHELL] = 0.5 * (shell - 1.0) * self.sigma
        self._par[L.P_RLIST2] = (shell * self.sigma * (1.0 + 1e-9)) ** 2
        self._par[L.P_BUCKET_EVENTS] = bucket_events
        self._par[L.P_AHEAD] = ahead * self._par[L.P_SHELL]
        self._ipar[L.I_TREE] = int(calendar == "tree")
        self.E = _aligned_empty((n, L.NEV), 64, np.float64)
        self.E[:] = 0.0
        self.E[:, [L.EV_T, L.TCOL, L.T2]] = np.inf
        self.E[:, L.TLAST] = -np.inf
        self.I = self._new_I(images)
        self.I[:, L.I_TYPE] = L.EV_NONE
        self.F = self._new_F(L.NF_L, time)
        self.S = np.zeros(L.NS_L, dtype=np.int64)
        self._alloc_calendar()
        self._fill_cells()
        self._build_lists()
        self._ipar[L.I_PREFETCH] = self._hints(prefetch)

    def _hints(self, prefetch=None):
        """Whether the event loop hints the next events' records into the caches: ``prefetch`` (True or
        False), or, for None or "auto" with ``config.MD_PREFETCH`` "auto", only when the engine's arrays
        exceed ``config.MD_PREFETCH_CACHE_FRACTION[d]`` of the last-level cache (below, the records are
        cached and the hints are only instructions: docs/md.md, "Hints only where the arrays leave the
        cache").  A hint changes no number."""
        choice = _prefetch_choice(prefetch)
        if choice == "auto":
            return int(self.nbytes > config.MD_PREFETCH_CACHE_FRACTION[self.dim] * last_level_cache_bytes())
        return int(choice)

    def _alloc_calendar(self):
        n = self.n
        if self._ipar[L.I_TREE]:
            P = 1 << max(1, (n - 1).bit_length())
            self.T = np.zeros((2 * P, 2))
            self.T[:, 0] = np.inf
            m = 0
        else:
            self.T = np.zeros((2, 2))
            m = n
        nb = 1 << max(4, math.ceil(math.log2(max(1.0, config.MD_CALENDAR_HORIZON * n
                                                     / self._par[L.P_BUCKET_EVENTS]))))
        self.S[L.S_NB] = nb if m else 16
        self.BH = np.full(int(self.S[L.S_NB]) + 1, -1, dtype=np.int32)
        self.HK = np.zeros(m + 1)
        self.HI = np.zeros(m + 1, dtype=np.int32)
        self.CQ = np.full((n, L.NQ), -1, dtype=np.int32)

    def _fill_cells(self, cap=4):
        """Positions wrapped into the box = shell centres, binned into the cells (widening as needed)."""
        self.CN = np.zeros(int(np.prod(self.nc)), dtype=np.int32)
        while True:
            self.CP = _aligned_empty((self.CN.size, cap, 4), 64, np.float64)
            self.CP[:] = 0.0  # unused slots too: states compare bit for bit
            most = L.fill_cells(self.R, self.E, self.I, self.CP, self.CN, self._box3, self._clen, self.nc)
            if most <= cap:
                return
            cap = 2 * math.ceil((most + 2) / 2)

    def _build_lists(self, cap=None):
        """Shell centres at the current positions, every list from scratch (widening as needed)."""
        cap = int(cap or 16)
        self._SH = L.shift_table(self._box3)
        while True:
            self.NB = _aligned_empty((self.n, cap), 64, np.int32)
            self.NB[:] = 0
            TMP = np.empty(cap, dtype=np.int32)
            longest = 1 + L.build_lists(self.R, self.E, self.I, self.NB, self.CP, self.CN, self._box3, self.nc,
                                    self._offs, self._par[L.P_RLIST2], TMP)
            if longest <= cap:
                break
            cap = self._wider(longest)

    @staticmethod
    def _wider(need):
        return 16 * math.ceil((need * 1.25 + 4) / 16)

    def _state_extra(self):
        return {"nc": self.nc.copy(), "par_lists": self._par[list(self._PAR_LISTS)].copy(),
                "tree": np.array(int(self._ipar[L.I_TREE]))}

    def _restore(self, state):
        self._par, self._ipar = self._common_parameters(L.NPAR_L, L.NIPAR_L)
        par = np.asarray(state["par_lists"], dtype=float)  # a state saved before the centre lead: 3, lead 0
        if par.shape not in ((3,), (len(self._PAR_LISTS),)):
            raise ValueError("inconsistent engine state")
        self._par[list(self._PAR_LISTS[:par.size])] = par
        self._ipar[L.I_TREE] = int(state["tree"])
        self.nc = np.asarray(state["nc"], dtype=np.int64).copy()
        self._clen = self._box3 / self.nc
        self._SH = L.shift_table(self._box3)
        self._restore_arrays(state)
        if (self.E.shape != (self.n, L.NEV) or self.CN.size != int(np.prod(self.nc))
                or self.CQ.shape != (self.n, L.NQ) or self.S.size != L.NS_L):
            raise ValueError("inconsistent engine state")
        self._ipar[L.I_PREFETCH] = self._hints()

    def _init_events(self):
        L.init_events(self.R, self.E, self.I, self.NB, self._SH, self.T, self.HK, self.HI, self.CQ, self.BH,
                      self._par, self._ipar, self.F, self.S)

    def _run_kernel(self, t_stop, max_events):
        t_end = self.time + t_stop if t_stop < np.inf else np.inf
        e_end = int(self.S[K.S_EVENTS]) + max_events if max_events < np.iinfo(np.int64).max else None
        while True:
            status = L.run_events(self.R, self.E, self.I, self.NB, self.CP, self.CN, self._SH, self.T, self.HK,
                                  self.HI, self.CQ, self.BH, self._box3, self._clen, self.nc, self._offs,
                                  self._par, self._ipar, self.F, self.S, self._log, t_stop, max_events, self.dim)
            if status != L.ST_GROW:
                return status
            self._widen()
            if t_end < np.inf:
                t_stop = max(0.0, t_end - self.time)
            if e_end is not None:
                max_events = max(0, e_end - int(self.S[K.S_EVENTS]))

    def _widen(self):
        """Neighbour lists or cells one step wider (same entries), as the failed rebuild asked."""
        if self.S[L.S_GROW] == L.GROW_LISTS:
            nb = _aligned_empty((self.n, self._wider(self.NB.shape[1] + 1)), 64, np.int32)
            nb[:] = 0
            nb[:, :self.NB.shape[1]] = self.NB
            self.NB = nb
        else:
            c = self.CP.shape[1]
            cp = _aligned_empty((self.CN.size, c + 2, 4), 64, np.float64)
            cp[:] = 0.0
            cp[:, :c] = self.CP
            self.CP = cp

    def _invalidate(self):
        self.R[:, L.CNT] += 1.0

    def _sort(self):
        L.sort_particles(self.R, self.E, self.I, self.NB, self.CP, self.CN, self.dim)
        L.renormalise(0.0, self.R, self.E, self.T, self.HK, self.HI, self.CQ, self.BH, self._par, self._ipar, self.F,
                      self.S)

    def rebuild(self):
        """Rebuild shell centres, lists and the calendar from the current positions and velocities (after
        they were edited in place).  Does not check for overlaps (see :meth:`assert_no_overlap`)."""
        self._fill_cells(self.CP.shape[1])
        self._build_lists(self.NB.shape[1])
        self._invalidate()
        self._init_events()

    def _last_collision_times(self) -> np.ndarray:
        return self.E[:, L.TLAST]

    @property
    def collision_counts(self) -> np.ndarray:
        """Collisions suffered by each particle."""
        return self._by_particle(self.R[:, L.CNT].astype(np.int64))

    def _predicted_collisions(self):
        """Each particle's best predicted collision time (absolute; inf if none; it may come after its next
        event, a shell exit)."""
        return self._by_particle(self.E[:, L.TCOL] + self.F[K.F_ORIGIN])

    @property
    def shell(self) -> float:
        """Neighbour-list radius / sigma in use."""
        return 1.0 + 2.0 * float(self._par[L.P_SHELL]) / self.sigma

    def _counters_extra(self):
        S = self.S
        c = {"crossings": 0, "exits": int(S[L.S_EXIT]), "calendar_builds": int(S[L.S_BUILDS])}
        if not self._ipar[L.I_TREE]:
            c.update({"bucket_advances": int(S[L.S_ADVANCE]), "bucket_moved": int(S[L.S_MOVED]),
                      "overflow": int(S[L.S_OVERFLOW])})
        return c

    def _describe(self):
        return f"engine='lists', shell={self.shell:.4g}, cells={tuple(self.nc[:self.dim])}"


_ALL_TUNABLES = set(CellListMD._TUNABLES) | set(NeighbourListMD._TUNABLES)
