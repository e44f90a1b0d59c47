"""One runner for long runs: chunks, checkpoints (on time, on Ctrl-C, at the end), bit-identical resume,
a progress bar, stop-after-N-chunks and wall-clock accounting.

A simulation hands the runner a *stepper* (see :class:`Stepper`): an object that can advance itself by one
chunk and describe its state.  Everything else -- when to save, how to resume, the progress bar, what an
interrupt does -- lives here once, for the DSMC (homogeneous and inhomogeneous), the event-driven MD and the
hydrodynamic solver.

Guarantees
----------
* **Consistent snapshots.**  After every chunk the runner asks the stepper for a snapshot of its state (a
  cheap closure: the stepper guarantees that the chunks that follow do not change what it refers to, e.g.
  by double-buffering its arrays, see :class:`BufferedArrays`).  A checkpoint always writes the last
  snapshot, so an interrupt (Ctrl-C, or a ``KeyboardInterrupt`` raised by the callback) in the middle of a
  chunk loses that chunk only, never leaves a half-advanced state on disk.
* **Bit-identical resume.**  A stepper whose chunks are pure functions of its state (keyed random numbers,
  deterministic arithmetic) continues from a checkpoint exactly as without the interruption; the runner
  restores the state, its chunk count and the accumulated wall-clock time.
* **Safe files.**  Checkpoints go through :func:`deltagas.checkpoint.save_checkpoint` (atomic, checksummed,
  refused on resume if the kind or a parameter differs, naming it).

Checkpoints are written every ``every_s`` seconds of wall clock and/or every ``every_chunks`` chunks
(counted from the start of the run, resumes included), on Ctrl-C, and at the end of every call (also when
``max_chunks`` stops it early).  ``kill_after`` (tests) stops after that many chunks *without* the final
save, as a killed process would.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Callable
from typing import Protocol

import numpy as np

from .checkpoint import CheckpointError, load_checkpoint, save_checkpoint


class Stepper(Protocol):
    """What a simulation provides to :func:`run`.

    Attributes
    ----------
    kind : str
        Identifies the kind of run in its checkpoints (e.g. ``"dsmc.steady"``).
    parameters : dict
        What defines the run; a resume with other parameters is refused, naming the first that differs.
    position, total : int or float
        Progress so far and at completion, in the units of the progress bar (steps, or simulated time).
    """

    kind: str
    parameters: dict
    position: float
    total: float

    def done(self) -> bool:
        """True when the run is complete."""

    def advance_chunk(self) -> None:
        """Advance by one chunk (its length is the stepper's business; results must not depend on it)."""

    def snapshot(self) -> Callable[[], dict]:
        """A closure returning the current state as a dict of arrays (and scalars).  It is called later, when
        a checkpoint is written, and must then still return the state of the moment it was made."""

    def restore(self, state: dict) -> None:
        """Continue from a state written by :meth:`snapshot` (raise CheckpointError if it does not fit)."""


@dataclass
class RunStatus:
    """Where a run stands after a call of :func:`run`."""

    position: float  # progress done (the last snapshot's)
    total: float  # progress of the complete run
    complete: bool
    wall_s: float  # accumulated over every call that contributed (resumes included)
    chunks: int  # chunks done in this call
    resumed_from: float | None  # the checkpoint's position, if this call resumed one

    @property
    def step(self) -> int:
        """The position as a whole number of steps (steppers that count steps)."""
        return int(self.position)

    @property
    def n_steps(self) -> int:
        return int(self.total)


def _progress_bar(total, initial, desc, unit, bar_format, leave):
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    kw = {"bar_format": bar_format} if bar_format else {}
    return tqdm(total=total, initial=initial, desc=desc, unit=unit, file=sys.stderr, leave=leave,
                dynamic_ncols=True, **kw)


def run(stepper, *, checkpoint=None, resume=False, every_s=None, every_chunks=None, max_chunks=None,
        kill_after=None, progress=False, desc=None, unit="step", bar_format=None, leave=False, callback=None,
        on_interrupt_message=True) -> RunStatus:
    """Drive ``stepper`` (a :class:`Stepper`) chunk by chunk until it is done.

    Parameters
    ----------
    checkpoint : path, optional
        Checkpoint file.  Without it nothing is saved (and no snapshots are taken).
    resume : bool
        Continue from ``checkpoint`` (which must exist and match the stepper's kind and parameters).
    every_s : float, optional
        Save at most every this many seconds of wall clock.
    every_chunks : int, optional
        Save whenever the run's chunk count (resumes included) is a multiple of this.
    max_chunks : int, optional
        Stop after this many chunks of this call (the run is then incomplete; resume it later).
    kill_after : int, optional
        Tests: stop after this many chunks of this call without the final save (a killed process).
    progress, desc, unit, bar_format, leave
        The tqdm progress bar (on stderr) and its appearance.
    callback : callable (position, total) -> None, optional
        Called after every chunk; a KeyboardInterrupt raised there is handled like Ctrl-C.
    on_interrupt_message : bool
        Print one line on stderr naming the checkpoint when an interrupt was saved.
    """
    if resume and checkpoint is None:
        raise ValueError("resume requires a checkpoint path (checkpoint=...)")
    for name, value in (("every_chunks", every_chunks), ("max_chunks", max_chunks), ("kill_after", kill_after)):
        if value is not None and int(value) < 0:
            raise ValueError(f"{name} must be >= 0, got {value}")
    wall_prev = 0.0
    chunks_total = 0
    resumed_from = None
    if resume:
        if not Path(checkpoint).exists():
            raise CheckpointError(f"checkpoint {checkpoint} does not exist (run without resume to start)")
        state, header = load_checkpoint(checkpoint, stepper.kind, stepper.parameters)
        stepper.restore(state)
        extra = header.get("extra", {})
        wall_prev = float(extra.get("wall_s", 0.0))
        chunks_total = int(extra.get("chunks", 0))
        resumed_from = stepper.position
    saving = checkpoint is not None

    def take():
        return (stepper.snapshot(), stepper.position, chunks_total) if saving else None

    def save(snap, wall):
        state_of, pos, nch = snap
        save_checkpoint(checkpoint, stepper.kind, stepper.parameters, state_of(),
                        extra={"step": pos, "total": stepper.total, "complete": bool(pos >= stepper.total),
                               "chunks": nch, "wall_s": wall})

    snap = take()
    t0 = time.perf_counter()
    last_save = t0
    chunks = 0
    killed = False
    bar = _progress_bar(stepper.total, stepper.position, desc, unit, bar_format, leave) if progress else None
    try:
        while not stepper.done():
            if max_chunks is not None and chunks >= max_chunks:
                break
            if kill_after is not None and chunks >= kill_after:
                killed = True
                break
            before = stepper.position
            stepper.advance_chunk()
            chunks += 1
            chunks_total += 1
            snap = take()  # the new consistent state
            if bar is not None:
                bar.update(stepper.position - before)
            if callback is not None:
                callback(stepper.position, stepper.total)
            if saving:
                now = time.perf_counter()
                due = ((every_s is not None and now - last_save >= every_s)
                       or (every_chunks and chunks_total % every_chunks == 0))
                if due and not stepper.done():
                    save(snap, wall_prev + now - t0)
                    last_save = time.perf_counter()
    except KeyboardInterrupt:
        if saving:
            save(snap, wall_prev + time.perf_counter() - t0)
            if bar is not None:
                bar.close()
                bar = None
            if on_interrupt_message:
                print(f"interrupted at {unit} {snap[1]:g} of {stepper.total:g}; checkpoint {checkpoint} written "
                      f"(resume with --resume)", file=sys.stderr)
        raise
    finally:
        if bar is not None:
            bar.close()
    wall = wall_prev + time.perf_counter() - t0
    if saving and not killed:
        save(snap, wall)
    return RunStatus(position=stepper.position, total=stepper.total, complete=bool(stepper.done()), wall_s=wall,
                     chunks=chunks, resumed_from=resumed_from)


# ------------------------------------------------------------------------- arrays advanced in place
class BufferedArrays:
    """A stepper over a dict of arrays that a compiled kernel advances in place, step by step.

    ``advance(arrays, step0, n)`` advances the *dynamic* arrays by ``n`` steps from step ``step0`` (writing
    the records of those steps into the other arrays, indexed by the global step).  The dynamic arrays are
    double-buffered: a chunk copies the current buffer into the other one and advances that, so the buffer
    of the last snapshot is never touched by the chunk that follows.  Record arrays are shared; their rows
    beyond the snapshot's step are rewritten on resume.

    Parameters
    ----------
    kind, parameters
        Of the checkpoints.
    n_steps, chunk_steps : int
        Length of the run and of one chunk.
    init : callable () -> dict of arrays
        The state at step 0 (also the shapes a checkpoint must have).
    advance : callable (arrays, step0, n) -> None
    dynamic : sequence of str
        The arrays ``advance`` changes in place.
    """

    def __init__(self, kind, parameters, n_steps, chunk_steps, init, advance, dynamic):
        if chunk_steps < 1:
            raise ValueError(f"chunk_steps must be >= 1, got {chunk_steps}")
        self.kind = kind
        self.parameters = parameters
        self.total = int(n_steps)
        self.chunk_steps = int(chunk_steps)
        self._init = init
        self._advance = advance
        self.dynamic = tuple(dynamic)
        self._set(init(), 0)

    def _set(self, arrays, step):
        self.arrays = arrays
        self._other = {name: (arr.copy() if name in self.dynamic else arr) for name, arr in arrays.items()}
        self.position = int(step)

    def done(self) -> bool:
        return self.position >= self.total

    def advance_chunk(self) -> None:
        n = min(self.chunk_steps, self.total - self.position)
        work = self._other
        for name in self.dynamic:
            np.copyto(work[name], self.arrays[name])
        self._advance(work, self.position, n)
        self._other, self.arrays = self.arrays, work  # the new consistent state
        self.position += n

    def snapshot(self):
        arrays, step = self.arrays, self.position

        def state():
            out = dict(arrays)
            out["_step"] = np.int64(step)
            return out

        return state

    def restore(self, state: dict) -> None:
        fresh = self._init()
        for name, arr in fresh.items():
            if name not in state or state[name].shape != arr.shape or state[name].dtype != arr.dtype:
                raise CheckpointError(f"checkpoint does not hold a valid array {name!r}")
        if "_step" not in state:
            raise CheckpointError("checkpoint does not hold the step of its state")
        self._set({name: np.ascontiguousarray(state[name]).copy() for name in fresh}, int(state["_step"]))


def run_arrays(kind, parameters, n_steps, chunk_steps, init, advance, dynamic, **run_kw):
    """:class:`BufferedArrays` driven by :func:`run`; returns ``(arrays, RunStatus)`` (the arrays of the last
    snapshot).  ``run_kw`` are the keywords of :func:`run`."""
    stepper = BufferedArrays(kind, parameters, n_steps, chunk_steps, init, advance, dynamic)
    status = run(stepper, **run_kw)
    return stepper.arrays, status
