"""Chunked driver of the compiled kernels: progress bar, periodic checkpoints, bit-identical resume.

A run is a fixed number of steps of a kernel whose random numbers are keyed by (seed, step, ...), so the
state after step k is a pure function of the parameters and k.  The driver advances the state in chunks;
the *dynamic* arrays (velocities, positions) are double-buffered, so that at every instant one complete,
consistent snapshot (arrays at step k) exists: an interrupt (Ctrl-C, or a simulated one from a callback)
during a chunk loses that chunk only, and the snapshot is what the checkpoint stores.  Records (per-step
observables) live in preallocated arrays indexed by the global step; rows beyond the snapshot's step are
simply rewritten on resume.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import config
from ..checkpoint import CheckpointError, load_checkpoint, save_checkpoint

try:  # tqdm is a dependency; keep the solver importable without it
    from tqdm import tqdm
except ImportError:  # pragma: no cover
    tqdm = None


@dataclass
class RunStatus:
    """Where a chunked run stands after a call of :func:`run_chunked`."""

    step: int  # steps done (the snapshot's step)
    n_steps: int  # steps of the complete run
    complete: bool
    wall_s: float  # accumulated over every call that contributed (resumes included)
    chunks: int  # chunks done in this call
    resumed_from: int | None  # the checkpoint's step, if this call resumed one


class _Snapshot:
    __slots__ = ("arrays", "step")

    def __init__(self, arrays, step):
        self.arrays = arrays
        self.step = step


def _save(path, kind, parameters, snap, wall_s, n_steps):
    state = dict(snap.arrays)
    state["_step"] = np.int64(snap.step)
    state["_wall_s"] = np.float64(wall_s)
    save_checkpoint(path, kind, parameters, state, extra={"step": snap.step, "n_steps": n_steps,
                                                          "complete": snap.step >= n_steps})


def run_chunked(kind, parameters, n_steps, chunk_steps, init, advance, dynamic, *, checkpoint=None,
                resume=False, checkpoint_every_s=None, max_chunks=None, progress=False, desc="dsmc",
                callback=None):
    """Drive ``advance`` from step 0 (or a checkpoint) to ``n_steps``.

    Parameters
    ----------
    kind, parameters
        Identify the run in its checkpoint (a resume with other parameters is refused, naming the first
        differing one).
    n_steps, chunk_steps : int
        Length of the run and of one chunk (steps per kernel call); results do not depend on chunk_steps.
    init : callable () -> dict[str, ndarray]
        The state at step 0 (dynamic arrays and record arrays).
    advance : callable (arrays, step0, n) -> None
        Advances the dynamic arrays in place by n steps from step0, writing the records of those steps.
    dynamic : sequence of str
        Names of the arrays ``advance`` changes in place (double-buffered).
    checkpoint : path, optional
        Checkpoint file, written every ``checkpoint_every_s`` seconds (default
        ``config.DSMC_CHECKPOINT_SECONDS``), on Ctrl-C, and at the end of the call.
    resume : bool
        Continue from ``checkpoint`` (which must exist and match ``kind`` and ``parameters``).
    max_chunks : int, optional
        Stop after this many chunks (the run is then incomplete; resume it later).
    callback : callable (step, n_steps) -> None, optional
        Called after every chunk (a KeyboardInterrupt raised there is handled like Ctrl-C).

    Returns
    -------
    (arrays, RunStatus)
    """
    if resume and checkpoint is None:
        raise ValueError("resume requires a checkpoint path (checkpoint=...)")
    if chunk_steps < 1:
        raise ValueError(f"chunk_steps must be >= 1, got {chunk_steps}")
    if checkpoint_every_s is None:
        checkpoint_every_s = config.DSMC_CHECKPOINT_SECONDS
    wall_prev = 0.0
    resumed_from = None
    if resume:
        if not Path(checkpoint).exists():
            raise CheckpointError(f"checkpoint {checkpoint} does not exist (run without resume to start)")
        state, _ = load_checkpoint(checkpoint, kind, parameters)
        step = int(state.pop("_step"))
        wall_prev = float(state.pop("_wall_s"))
        fresh = init()
        for name, arr in fresh.items():
            if name not in state or state[name].shape != arr.shape or state[name].dtype != arr.dtype:
                raise CheckpointError(f"checkpoint {checkpoint} does not hold a valid array {name!r}")
        arrays = {name: np.ascontiguousarray(state[name]).copy() for name in fresh}
        resumed_from = step
    else:
        arrays = init()
        step = 0
    buf_a = arrays
    buf_b = {name: (arr.copy() if name in dynamic else arr) for name, arr in arrays.items()}
    snap = _Snapshot(buf_a, step)
    t0 = time.perf_counter()
    last_ckpt = t0
    chunks = 0
    bar = None
    if progress and tqdm is not None:
        bar = tqdm(total=n_steps, initial=step, desc=desc, unit="step", file=sys.stderr, leave=False,
                   dynamic_ncols=True)
    try:
        while snap.step < n_steps:
            if max_chunks is not None and chunks >= max_chunks:
                break
            n = min(chunk_steps, n_steps - snap.step)
            work = buf_b if snap.arrays is buf_a else buf_a
            for name in dynamic:
                np.copyto(work[name], snap.arrays[name])
            advance(work, snap.step, n)
            snap = _Snapshot(work, snap.step + n)  # one assignment: the new consistent state
            chunks += 1
            if bar is not None:
                bar.update(n)
            if callback is not None:
                callback(snap.step, n_steps)
            if checkpoint is not None and time.perf_counter() - last_ckpt >= checkpoint_every_s:
                _save(checkpoint, kind, parameters, snap, wall_prev + time.perf_counter() - t0, n_steps)
                last_ckpt = time.perf_counter()
    except KeyboardInterrupt:
        if checkpoint is not None:
            _save(checkpoint, kind, parameters, snap, wall_prev + time.perf_counter() - t0, n_steps)
            if bar is not None:
                bar.close()
                bar = None
            print(f"interrupted at step {snap.step} of {n_steps}; checkpoint {checkpoint} written "
                  f"(resume with --resume)", file=sys.stderr)
        raise
    finally:
        if bar is not None:
            bar.close()
    wall = wall_prev + time.perf_counter() - t0
    if checkpoint is not None:
        _save(checkpoint, kind, parameters, snap, wall, n_steps)
    status = RunStatus(step=snap.step, n_steps=n_steps, complete=snap.step >= n_steps, wall_s=wall,
                       chunks=chunks, resumed_from=resumed_from)
    return snap.arrays, status
