"""Job kinds: what a campaign can run.

A kind maps to a top-level function ``f(params: dict, seed: int) -> dict`` (importable by worker processes),
registered by name.  :func:`run_job` is the task that executors and Dask workers run.

Built-in kinds: ``theory.steady`` and the simulation kinds of :mod:`deltagas.dsmc` / :mod:`deltagas.md`
where those are installed (see :data:`KINDS`); ``test.echo`` and ``test.crash_once`` exist for the fault
tests (deterministic numbers; a process that dies the first time).
"""

from __future__ import annotations

import importlib
import os
import time
from pathlib import Path

from .._results import jsonable
from .store import Job

#: kind -> "module:function"
KINDS: dict[str, str] = {
    "theory.steady": "deltagas.campaigns.kinds:theory_steady",
    "test.echo": "deltagas.campaigns.kinds:test_echo",
    "test.crash_once": "deltagas.campaigns.kinds:test_crash_once",
}


def register_kind(name: str, target: str) -> None:
    """Register a job kind: ``target`` is ``"package.module:function"``; the function takes
    ``(params: dict, seed: int)`` and returns a JSON-serialisable dict."""
    if ":" not in target:
        raise ValueError(f"target must be 'module:function', got {target!r}")
    KINDS[name] = target


def resolve(kind: str):
    if kind not in KINDS:
        raise ValueError(f"unknown job kind {kind!r}; known: {', '.join(sorted(KINDS))}")
    mod, fn = KINDS[kind].split(":")
    return getattr(importlib.import_module(mod), fn)


def run_job(job: Job, kinds: dict | None = None):
    """Run one job (in a worker): returns (results, timings)."""
    if kinds:  # registrations made in the submitting process
        KINDS.update(kinds)
    fn = resolve(job.kind)
    t0, c0 = time.perf_counter(), time.process_time()
    results = fn(job.parameters, job.seed)
    return jsonable(results), {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


# ----------------------------------------------------------------------------------- built-ins
def theory_steady(params: dict, seed: int) -> dict:
    """The theory's steady state (no randomness; ``seed`` is ignored)."""
    from ..steady import steady_state

    return steady_state(params["alpha"], params.get("dim", 2), params.get("method", "closed"),
                        params.get("formulas")).as_dict()


def test_echo(params: dict, seed: int) -> dict:
    """Deterministic pseudo-results from (params, seed); sleeps ``params['sleep']`` seconds."""
    from .._rng import uniform

    time.sleep(float(params.get("sleep", 0.0)))
    x = float(params.get("x", 0.0))
    return {"value": {"mean": x + uniform(seed, int(1000 * x) % 2**31, 0, 0), "err": 0.1},
            "pid": os.getpid()}


def test_crash_once(params: dict, seed: int) -> dict:
    """Kills its own worker process the first time it runs for a given marker file, then behaves like
    ``test.echo``: a worker lost mid-sweep."""
    marker = Path(params["marker"])
    if not marker.exists():
        marker.write_text("crashed once\n")
        os._exit(13)
    return test_echo({k: v for k, v in params.items() if k != "marker"}, seed)
