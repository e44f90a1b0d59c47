"""Checkpoints of long runs: atomic, self-describing, verified on load.

A checkpoint is a NumPy ``.npz`` archive holding the state arrays and a JSON header (``kind``, the run's
parameters, the package version, the time, and a SHA-256 digest of every array).  It is written to a
temporary file and renamed into place, so an interrupted write never replaces a good checkpoint.
:func:`load_checkpoint` raises :class:`CheckpointError` (a ``ValueError``) with a one-line reason for a
missing, truncated or corrupt file, a different kind of run, or parameters that differ from the run
being resumed (naming the parameter).
"""

from __future__ import annotations

import hashlib
import json
import time
import zipfile
from pathlib import Path

import numpy as np

from ._results import jsonable
from ._version import __version__
from .io import atomic_path

_HEADER = "__checkpoint__"


class CheckpointError(ValueError):
    """A checkpoint that cannot be used to resume a run."""


def _digest(arr: np.ndarray) -> str:
    a = np.ascontiguousarray(arr)
    return hashlib.sha256(a.dtype.str.encode() + str(a.shape).encode() + a.tobytes()).hexdigest()


def save_checkpoint(path, kind: str, parameters: dict, state: dict, extra: dict | None = None) -> Path:
    """Write ``state`` (name -> array or scalar) atomically to ``path`` with its header.

    Parameters
    ----------
    path : path-like
        Target file (``.npz``).
    kind : str
        What produced it (e.g. ``"dsmc.steady"``); checked on load.
    parameters : dict
        The parameters that define the run (checked on load, so that a run never resumes someone
        else's state).
    state : dict
        Arrays (or scalars) needed to continue the run bit for bit.
    extra : dict, optional
        Anything else worth keeping (progress, partial results), JSON-serialisable.
    """
    path = Path(path)
    arrays = {k: np.asarray(v) for k, v in state.items()}
    if _HEADER in arrays:
        raise ValueError(f"state may not contain the key {_HEADER!r}")
    header = {
        "kind": kind,
        "parameters": jsonable(parameters),
        "version": __version__,
        "time": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "digests": {k: _digest(v) for k, v in arrays.items()},
        "extra": jsonable(extra or {}),
    }
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays, **{_HEADER: np.array(json.dumps(header))})
    return path


def load_checkpoint(path, kind: str | None = None, parameters: dict | None = None):
    """Read and verify a checkpoint; returns ``(state, header)``.

    Raises
    ------
    CheckpointError
        If the file is missing, not a checkpoint, truncated or corrupt, of another ``kind``, or written
        with different ``parameters`` (the message names the first differing parameter).
    """
    path = Path(path)
    if not path.exists():
        raise CheckpointError(f"checkpoint {path} does not exist")
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise CheckpointError(f"{path} is not a deltagas checkpoint (not an .npz archive)")
        with data:
            if _HEADER not in data.files:
                raise CheckpointError(f"{path} is not a deltagas checkpoint (no header)")
            header = json.loads(str(data[_HEADER]))
            state = {k: data[k] for k in data.files if k != _HEADER}
    except CheckpointError:
        raise
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"checkpoint {path} is corrupt or truncated ({exc.__class__.__name__})") from None
    digests = header.get("digests", {})
    if set(digests) != set(state):
        raise CheckpointError(f"checkpoint {path} is incomplete: arrays {sorted(set(digests) ^ set(state))}")
    for k, v in state.items():
        if _digest(v) != digests[k]:
            raise CheckpointError(f"checkpoint {path} is corrupt: array {k!r} fails its checksum")
    if kind is not None and header.get("kind") != kind:
        raise CheckpointError(f"checkpoint {path} holds a {header.get('kind')!r} run, not {kind!r}")
    if parameters is not None:
        saved = header.get("parameters", {})
        want = jsonable(parameters)
        for name in sorted(set(saved) | set(want)):
            if saved.get(name) != want.get(name):
                raise CheckpointError(
                    f"checkpoint {path} was written with {name}={saved.get(name)!r}, this run has "
                    f"{name}={want.get(name)!r}"
                )
    return state, header
