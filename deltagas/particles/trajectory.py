"""Trajectories in GSD, the file format of HOOMD-blue (read by OVITO, VMD's gsd plugin, freud and HOOMD).

:class:`TrajectoryWriter` is the one writer: any run hands it its state (positions, velocities, box,
diameter, mass, periodic images, time) at the steps it chooses; :class:`MDTrajectory` and
:class:`SlabTrajectory` are that writer as an observer (:mod:`deltagas.particles.observers`) of the MD runs
and of the slab DSMC (:meth:`deltagas.dsmc.slab.SlabDSMC.run`, :func:`deltagas.dsmc.shear_wave`).
:func:`read_frame`, :func:`frame_count` and :func:`metadata` read the files back.

What a frame holds (HOOMD schema 2.0, written by ``gsd`` >= 5)
---------------------------------------------------------------
* ``configuration/step``: the run's step count when the frame was taken (frames are labelled by it, which
  is what makes resuming safe, below); ``configuration/box`` = [Lx, Ly, Lz, 0, 0, 0] with Lz = 0 and
  ``dimensions`` = 2 for disks.
* ``particles/position``: the centres in HOOMD's convention, the box centred on the origin:
  x_file = x - L/2 for the package's x in [0, L) (in 2-d the z column is 0); ``velocity``; ``image`` (the
  periodic image counters, so that unwrapped trajectories x + image L can be rebuilt); ``diameter`` (sigma),
  ``mass``, one type (``disk`` or ``sphere``).  Floats are double precision by default (the engine's numbers
  bit for bit); ``precision="single"`` stores 36 instead of 60 bytes per particle and frame (of a 3-vector
  position, velocity and image).  The schema stores the box in single precision; ``log/deltagas/box`` keeps
  the exact side lengths, which :func:`read_frame` uses.
* A run that resolves positions along x only (the inhomogeneous DSMC) writes them with
  :meth:`TrajectoryWriter.write_resolved`: the other coordinates at the box centre, ``log/deltagas/resolved_axes``
  = 1.  :class:`SlabTrajectory` writes one replica of the slab DSMC (replica 0 unless asked otherwise) so:
  x in [0, L) with L the box length, the velocities as the run holds them (both in the run's physical units:
  lengths in sigma at the run's density, velocities with the run's mass and temperature), ``diameter`` the
  run's sigma (nominal: the other coordinates are not tracked); per frame ``log/deltagas/time`` in mean free
  times and ``.../temperature`` of that replica (m/d times its mean squared peculiar velocity).
* ``log/deltagas/run``: JSON with the kind of run, its parameters (seed included), the package version, the
  frame interval and the conventions above; ``log/deltagas/time``, ``.../temperature``,
  ``.../collisions``: per-frame scalars.

Safe appending
--------------
Every frame is flushed as soon as it is written, so an interrupted (even a killed) run leaves a readable
file holding every frame written so far.  A resumed run continues the file: :meth:`TrajectoryWriter.resume`
keeps exactly the frames whose step is not beyond the checkpoint's step (frames written after the last
checkpoint, which the resumed run will write again, are dropped by rewriting the file atomically) and
appends after them, so the file never holds a step twice; it refuses a file written by another run (other
parameters), naming the first difference.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._results import jsonable
from .._version import __version__
from ..io import atomic_path
from ..md.initial import Configuration
from . import require
from .observers import Observer

#: Conventions recorded in every file (``log/deltagas/run``).
CONVENTIONS = {
    "position": "x_file = x - L/2 (HOOMD: box centred on the origin); the package's x lies in [0, L)",
    "image": "periodic image counters: the unwrapped position is x_file + L/2 + image * L",
    "step": "configuration/step = steps of the run done when the frame was taken",
    "units": "those of the run (lengths in sigma, velocities as the run's, times in the run's time unit)",
}
PRECISIONS = ("double", "single")
_RUN_KEY = "deltagas/run"


def _gsd():
    require("gsd", "gsd", "GSD trajectories")
    import gsd.fl
    import gsd.hoomd

    return gsd


def _open_file(path, mode):
    g = _gsd()
    if mode == "r":
        return g.fl.open(name=str(path), mode="r")
    return g.fl.open(name=str(path), mode=mode, application=f"deltagas {__version__}", schema="hoomd",
                     schema_version=[2, 0])


def _frame_steps(fl) -> np.ndarray:
    """configuration/step of every frame of an open gsd.fl file (absent chunks: frame 0's value, else 0)."""
    steps = np.zeros(fl.nframes, dtype=np.int64)
    default = 0
    for i in range(fl.nframes):
        if fl.chunk_exists(frame=i, name="configuration/step"):
            steps[i] = int(fl.read_chunk(frame=i, name="configuration/step")[0])
            if i == 0:
                default = steps[0]
        else:
            steps[i] = default
    return steps


def _read_run(fl, frame=0) -> dict:
    name = f"log/{_RUN_KEY}"
    for i in (frame, 0):
        if 0 <= i < fl.nframes and fl.chunk_exists(frame=i, name=name):
            raw = fl.read_chunk(frame=i, name=name)
            if not isinstance(raw, str):  # older files: the characters as a uint8 array
                raw = bytes(np.asarray(raw, dtype=np.uint8)).decode()
            return json.loads(raw.rstrip("\x00"))
    return {}


def _copy_frames(src, dst, n):
    """Copy the first ``n`` frames of ``src`` (path) to a new file ``dst`` chunk by chunk (bit for bit)."""
    with _open_file(src, "r") as fi:
        names = fi.find_matching_chunk_names("")
        with _open_file(dst, "w") as fo:
            for i in range(n):
                for nm in names:
                    if fi.chunk_exists(frame=i, name=nm):
                        fo.write_chunk(name=nm, data=fi.read_chunk(frame=i, name=nm))
                fo.end_frame()
            fo.flush()


def _first_difference(saved: dict, want: dict) -> str | None:
    for k in sorted(set(saved) | set(want)):
        if saved.get(k) != want.get(k):
            return f"{k}={saved.get(k)!r} in the file, {want.get(k)!r} in this run"
    return None


class TrajectoryWriter:
    """Append frames of a particle state to a GSD file (see the module docstring for what a frame holds).

    Parameters
    ----------
    path : path-like
        The ``.gsd`` file.  :meth:`create` starts it afresh; :meth:`resume` continues it.
    dim : int
        2 (disks) or 3 (spheres).
    run : dict
        What the run is (``kind``, ``parameters`` with the seed, anything else worth keeping); stored with
        the package version and the conventions in every frame's ``log/deltagas/run``.
    precision : {"double", "single"}
        Of the floats in the file (default double: the run's numbers bit for bit).
    """

    def __init__(self, path, dim, run: dict, precision="double", _fl=None):
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim!r}")
        self.path = Path(path)
        self.dim = int(dim)
        self.precision = precision
        self.run = jsonable(dict(run, version=__version__, dim=self.dim, precision=precision,
                                 conventions=CONVENTIONS))
        self._run_json = json.dumps(self.run, sort_keys=True)
        g = _gsd()
        self._fl = _fl if _fl is not None else _open_file(self.path, "w")
        self._traj = g.hoomd.HOOMDTrajectory(self._fl, precision=precision)
        self.frames = self._fl.nframes
        self.last_step = None
        self.bytes_written = 0

    # ------------------------------------------------------------------ opening
    @classmethod
    def create(cls, path, dim, run, precision="double"):
        """A new file at ``path`` (an existing one is replaced)."""
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        return cls(path, dim, run, precision)

    @classmethod
    def resume(cls, path, dim, run, after_step, precision="double"):
        """Continue ``path`` after step ``after_step`` (the checkpoint's): frames with a larger step are
        dropped (the file is rewritten atomically when there are any), later frames are appended.  A missing
        file is created.  Raises ValueError if the file was written by another run (its ``run`` record
        differs in ``kind``, ``parameters`` or ``frame_every_steps``, or in ``dim`` or ``precision``)."""
        path = Path(path)
        if not path.exists():
            return cls.create(path, dim, run, precision)
        with _open_file(path, "r") as fl:
            saved = _read_run(fl)
            steps = _frame_steps(fl)
        want = jsonable(dict(run, dim=int(dim), precision=precision))
        for key in ("kind", "parameters", "frame_every_steps", "dim", "precision"):
            if saved.get(key) != want.get(key):
                if key == "parameters" and isinstance(saved.get(key), dict):
                    diff = _first_difference(saved[key], want.get(key) or {})
                else:
                    diff = f"{saved.get(key)!r} in the file, {want.get(key)!r} in this run"
                raise ValueError(f"trajectory {path} was written by another run ({key}: {diff}); give another "
                                 f"--trajectory file or remove it")
        keep = int(np.searchsorted(steps, int(after_step), side="right"))
        if np.any(np.diff(steps) <= 0):
            raise ValueError(f"trajectory {path} has frames out of step order; it cannot be continued")
        if keep < steps.size:
            with atomic_path(path, suffix=".gsd") as tmp:
                _copy_frames(path, tmp, keep)
        w = cls(path, dim, run, precision, _fl=_open_file(path, "r+"))
        w.last_step = int(steps[keep - 1]) if keep else None
        return w

    # ------------------------------------------------------------------ writing
    def write(self, step, positions, velocities, box, *, sigma=1.0, mass=1.0, images=None, time=None, log=None):
        """Append one frame and flush it to disk.

        ``positions`` (N, d) in the package's convention [0, L) (written centred, x - L/2), ``velocities``
        (N, d), ``box`` (d,), ``images`` (N, d) integers or None, ``log``: further per-frame scalars or arrays
        (``log/deltagas/<name>``).  ``step`` must increase from frame to frame.
        """
        g = _gsd()
        step = int(step)
        if self.last_step is not None and step <= self.last_step:
            raise ValueError(f"step must increase from frame to frame: {step} after {self.last_step}")
        pos = np.asarray(positions, dtype=float)
        vel = np.asarray(velocities, dtype=float)
        box = np.asarray(box, dtype=float).reshape(-1)
        n, d = pos.shape
        if d != self.dim or vel.shape != pos.shape or box.shape != (d,):
            raise ValueError(f"positions and velocities must have shape (N, {self.dim}) and box ({self.dim},), got "
                             f"{pos.shape}, {vel.shape}, {box.shape}")
        f = g.hoomd.Frame()
        f.configuration.step = step
        f.configuration.dimensions = d
        f.configuration.box = [box[0], box[1], box[2] if d == 3 else 0.0, 0.0, 0.0, 0.0]
        p3 = np.zeros((n, 3))
        p3[:, :d] = pos - 0.5 * box
        v3 = np.zeros((n, 3))
        v3[:, :d] = vel
        f.particles.N = n
        f.particles.types = ["disk" if d == 2 else "sphere"]
        f.particles.typeid = np.zeros(n, dtype=np.uint32)
        f.particles.position = p3
        f.particles.velocity = v3
        f.particles.diameter = np.full(n, float(sigma))
        f.particles.mass = np.full(n, float(mass))
        if images is not None:
            im = np.zeros((n, 3), dtype=np.int32)
            im[:, :d] = np.asarray(images)
            f.particles.image = im
        f.log[_RUN_KEY] = self._run_json
        f.log["deltagas/box"] = box.copy()  # configuration/box is single precision in the schema
        if time is not None:
            f.log["deltagas/time"] = np.array([float(time)])
        for k, v in (log or {}).items():
            f.log[f"deltagas/{k}"] = np.atleast_1d(np.asarray(v))
        size0 = _size(self.path)
        self._traj.append(f)
        self._traj.flush()
        self.bytes_written += max(0, _size(self.path) - size0)
        self.frames += 1
        self.last_step = step

    def write_resolved(self, step, x, velocities, length, **kw):
        """A frame of a simulation that resolves positions along x only (the inhomogeneous DSMC, periodic in
        x on [0, length)): x in the first column, the unresolved coordinates at the box centre (0 in the
        file), the box a cube of side ``length`` (its other sides are nominal), and ``log/deltagas/resolved_axes``
        = 1 so that readers (:func:`deltagas.particles.show.show`) know.  Other keywords as :meth:`write`."""
        x = np.asarray(x, dtype=float).reshape(-1)
        pos = np.full((x.size, self.dim), 0.5 * float(length))
        pos[:, 0] = x
        log = dict(kw.pop("log", None) or {}, resolved_axes=1)
        self.write(step, pos, velocities, np.full(self.dim, float(length)), log=log, **kw)

    def close(self):
        if self._fl is not None:
            self._fl.close()
            self._fl = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _size(path) -> int:
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


# ------------------------------------------------------------------------------------ reading
@dataclass
class ParticleFrame(Configuration):
    """One frame of a particle state in the package's conventions: a
    :class:`deltagas.md.initial.Configuration` (``positions`` (N, d) in [0, L)^d, ``velocities``, ``box``,
    ``sigma``, ``mass``, ``time``, ``images``) with where it came from: ``step``, ``run`` (the run record),
    ``source``, ``frame``, and ``resolved_axes`` (1 for frames of :meth:`TrajectoryWriter.write_resolved`)."""

    step: int = 0
    run: dict = field(default_factory=dict)
    source: str = ""
    frame: int = 0
    resolved_axes: int | None = None


def frame_count(path) -> int:
    """Number of frames of a GSD file."""
    with _open_file(path, "r") as fl:
        return int(fl.nframes)


def metadata(path, frame=0) -> dict:
    """The run record (``log/deltagas/run``) of a GSD file written by this package ({} if none)."""
    with _open_file(path, "r") as fl:
        return _read_run(fl, frame)


def _index(k, n, path):
    if n == 0:
        raise ValueError(f"trajectory {path} has no frames")
    if not -n <= k < n:
        raise ValueError(f"frame must lie in [{-n}, {n - 1}] for {path} ({n} frames), got {k}")
    return k % n


def read_frame(path, frame=-1) -> ParticleFrame:
    """Frame ``frame`` (negative: from the end) of a GSD file, in the package's conventions (positions in
    [0, L)); files of other programs work too (their box must be orthorhombic)."""
    g = _gsd()
    with g.hoomd.open(str(path), "r") as traj:
        k = _index(int(frame), len(traj), path)
        f = traj[k]
        run = _read_run(traj.file, k)
        d = int(f.configuration.dimensions)
        box = np.asarray(f.configuration.box, dtype=float)
        if np.any(box[3:] != 0):
            raise ValueError(f"{path}: only orthorhombic boxes are supported (tilt factors {box[3:].tolist()})")
        exact = f.log.get("deltagas/box")
        L = np.asarray(exact, dtype=float) if exact is not None and np.size(exact) == d else box[:d]
        pos = np.asarray(f.particles.position, dtype=float)[:, :d] + 0.5 * L
        vel = np.asarray(f.particles.velocity, dtype=float)[:, :d]
        im = f.particles.image
        images = np.asarray(im)[:, :d].astype(np.int64) if im is not None else None
        diam = np.asarray(f.particles.diameter, dtype=float)
        mass = np.asarray(f.particles.mass, dtype=float)
        t = f.log.get("deltagas/time")
        ra = f.log.get("deltagas/resolved_axes")
        return ParticleFrame(pos, vel, L, float(diam[0]) if diam.size else 1.0, float(mass[0]) if mass.size else 1.0,
                             float(t[0]) if t is not None else None, images, step=int(f.configuration.step), run=run,
                             source=str(path), frame=k, resolved_axes=int(ra[0]) if ra is not None else None)


# ------------------------------------------------------------------------------------ observers
class _Trajectory(Observer):
    """The trajectory as an observer: one file, one frame every ``stride`` steps, opened by ``begin`` (created
    at step 0, continued without duplicate frames after a checkpoint's step).  Subclasses say what one unit
    of ``every`` is (``tau`` of ``bind``, :attr:`time_unit`) and how a frame is written (:meth:`_write`)."""

    name = "trajectory"
    time_unit = "collision_times"

    def __init__(self, path, every=None, precision="double"):
        if every is not None:
            every = float(every)
            if not (every > 0 and np.isfinite(every)):
                raise ValueError(f"trajectory every must be > 0 {self.time_unit.replace('_', ' ')}, got {every!r}")
        if precision not in PRECISIONS:
            raise ValueError(f"trajectory precision must be one of {PRECISIONS}, got {precision!r}")
        _gsd()  # fail before the run starts if gsd is missing
        self.path = Path(path)
        self.every = every
        self.precision = precision
        self.writer = None

    def _stride(self) -> int:
        if self.every is None:
            return max(1, self.total // 100)
        return max(1, int(round(self.every * self.tau / self.dt)))

    def bind(self, run, tau):
        super().bind(run, tau)
        self.stride = self._stride()
        self.record = {"kind": self.run_kind, "parameters": self.run_parameters, "frame_every_steps": self.stride,
                       "step_time": self.dt, f"{self.time_unit[:-1]}": self.tau,
                       f"frame_every_{self.time_unit}": self.stride * self.dt / self.tau}

    def begin(self, engine, step):
        self.close()
        if step <= 0:
            self.writer = TrajectoryWriter.create(self.path, engine.dim, self.record, self.precision)
        else:
            self.writer = TrajectoryWriter.resume(self.path, engine.dim, self.record, step, self.precision)

    def observe(self, engine, step, sampling):
        if self.writer is None:  # a run that does not call begin: it started at the step before this one
            self.begin(engine, step - 1)
        if step % self.stride == 0:
            self._write(engine, step)
        if step >= self.total:
            self.close()

    def _write(self, engine, step):
        raise NotImplementedError

    def close(self):
        if self.writer is not None:
            self.writer.close()
            self.writer = None

    def summary(self) -> dict:
        """What was written: path, frames, interval, size."""
        return {"path": str(self.path), "frames": frame_count(self.path) if self.path.exists() else 0,
                "frame_every_steps": getattr(self, "stride", None), "precision": self.precision,
                "bytes": _size(self.path)}


class MDTrajectory(_Trajectory):
    """A GSD trajectory of an MD run (``observers=[MDTrajectory(path)]`` of :func:`deltagas.md.run_steady` or
    :func:`deltagas.md.run_viscosity`).

    A frame is written every ``every`` collision times (collisions per particle, the unit of the runs'
    ``--every``; rounded to a whole number >= 1 of the run's steps; default: 100 frames over the whole run,
    equilibration included), after the step that completes it.  The file is the observer's state: a
    resumed run keeps the frames up to its checkpoint's step and appends the rest (see the module
    docstring), so frames never repeat.
    """

    def _write(self, engine, step):
        self.writer.write(step, engine.positions, engine.velocities, engine.box, sigma=engine.sigma,
                          mass=engine.mass, images=engine.images, time=engine.time,
                          log={"temperature": engine.temperature(), "collisions": engine.n_collisions})


class SlabTrajectory(_Trajectory):
    """A GSD trajectory of a slab DSMC run (``observers=[SlabTrajectory(path)]`` of
    :meth:`deltagas.dsmc.slab.SlabDSMC.run` or :func:`deltagas.dsmc.shear_wave`): frames of
    :meth:`TrajectoryWriter.write_resolved` holding replica ``replica`` (positions along x, velocities).

    A frame is written every ``every`` mean free times (rounded to a whole number >= 1 of the run's sampling
    intervals; default: 100 frames over the whole run, equilibration included), after the step that
    completes it; the run stops there (which does not change its numbers: its random numbers are keyed by
    step).  Resuming: as :class:`MDTrajectory`, the file keeps the frames up to the checkpoint's step.
    """

    time_unit = "mean_free_times"

    def __init__(self, path, every=None, precision="double", replica=0):
        super().__init__(path, every, precision)
        if isinstance(replica, bool) or int(replica) != replica or replica < 0:
            raise ValueError(f"trajectory replica must be an integer >= 0, got {replica!r}")
        self.replica = int(replica)

    def bind(self, run, tau):
        self.sample_steps = int(getattr(run, "sample_steps", 1))
        super().bind(run, tau)
        if self.replica >= int(run.params.get("replicas", self.replica + 1)):
            raise ValueError(f"trajectory replica = {self.replica} does not exist (the run has "
                             f"{run.params.get('replicas')} replicas)")
        self.record["replica"] = self.replica

    def _stride(self) -> int:
        per = self.sample_steps  # the slab run records (and can stop) at multiples of its sampling interval
        return per * max(1, int(round(super()._stride() / per)))

    def _write(self, state, step):
        r = self.replica
        v = state.v[r]
        w = v - v.mean(axis=0)
        box = state.box
        self.writer.write_resolved(step, state.x[r], v, box.length, sigma=box.sigma, mass=box.mass,
                                   time=state.time,
                                   log={"temperature": box.mass * float(np.mean(np.sum(w * w, axis=1))) / box.dim})
