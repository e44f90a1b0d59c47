"""Job kinds: what a campaign can run.

A kind maps to a top-level function ``f(params: dict, seed: int) -> dict`` (importable by worker processes),
registered by name.  :func:`run_job` is the task that executors and Dask workers run.

Built-in kinds (see :data:`KINDS`; the parameters are the keywords of the function named):

=================  =====================================  ===========================================
kind               runs                                   required parameters
=================  =====================================  ===========================================
theory.steady      :func:`deltagas.steady_state`          alpha
dsmc.steady        :func:`deltagas.dsmc.steady`           alpha
dsmc.relax         :func:`deltagas.dsmc.relax`            alpha, t0_ratio
dsmc.viscosity     :func:`deltagas.dsmc.shear_wave`       alpha (one design point k_l, cell, dt)
dsmc.heat          :func:`deltagas.dsmc.heat_point`       alpha (one design point k_l, cell, dt)
dsmc.gap           :func:`deltagas.dsmc.gap_run`          alpha (the k = 0 heat mode at one dt)
md.steady          :func:`deltagas.md.run_steady`         alpha, phi, n
md.viscosity       :func:`deltagas.md.run_viscosity`      alpha, phi, n
md.dense           :func:`deltagas.md.run_dense`          alpha, phi, n
=================  =====================================  ===========================================

A simulation job runs on one thread (``threads=1``, and its BLAS calls on one thread: a worker process per
core is the parallelism of a sweep; results never depend on the thread count), without progress bars,
seeded by the job's seed, and returns the result object's ``as_dict()`` (rebuild it with
``ResultClass.from_dict``).  Parameters are
checked against the function's signature when the sweep is built (:func:`check_params`), so a typo fails
before anything runs.

Other kinds: :func:`register_kind` (a name for a ``module:function``), or the ``module:function`` itself
as the kind of a sweep (the module must be importable by the workers).
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import time

from .._results import jsonable
from .._threads import blas_threads
from .store import Job

#: kind -> "module:function"
KINDS: dict[str, str] = {
    "theory.steady": "deltagas.campaigns.kinds:theory_steady",
    "dsmc.steady": "deltagas.campaigns.kinds:dsmc_steady",
    "dsmc.relax": "deltagas.campaigns.kinds:dsmc_relax",
    "dsmc.viscosity": "deltagas.campaigns.kinds:dsmc_viscosity",
    "dsmc.heat": "deltagas.campaigns.kinds:dsmc_heat",
    "dsmc.gap": "deltagas.campaigns.kinds:dsmc_gap",
    "md.steady": "deltagas.campaigns.kinds:md_steady",
    "md.viscosity": "deltagas.campaigns.kinds:md_viscosity",
    "md.dense": "deltagas.campaigns.kinds:md_dense",
}


def register_kind(name: str, target: str) -> None:
    """Register a job kind: ``target`` is ``"package.module:function"``; the function takes
    ``(params: dict, seed: int)`` and returns a JSON-serialisable dict."""
    if ":" not in target:
        raise ValueError(f"target must be 'module:function', got {target!r}")
    KINDS[name] = target


def resolve(kind: str):
    """The function of a job kind: a registered name, or a ``module:function`` path."""
    target = KINDS.get(kind, kind if ":" in kind else None)
    if target is None:
        raise ValueError(f"unknown job kind {kind!r}; known: {', '.join(sorted(KINDS))} (or 'module:function')")
    mod, fn = target.split(":")
    try:
        return getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"job kind {kind!r}: cannot import {target!r} ({exc})") from None


def check_params(kind: str, params: dict) -> None:
    """Raise ValueError if ``params`` cannot be passed to ``kind`` (unknown names, missing required ones).
    Kinds without a declared target function (``fn.target``) accept anything."""
    fn = resolve(kind)
    path = getattr(fn, "target", None)
    if path is None:
        return
    sig = inspect.signature(_target_of(path))
    fixed = set(getattr(fn, "fixed", ()))
    allowed = [n for n, p in sig.parameters.items() if not n.startswith("_") and n not in fixed
               and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(f"job kind {kind!r} has no parameter(s) {', '.join(map(repr, unknown))}; "
                         f"it takes: {', '.join(allowed)}")
    missing = [n for n, p in sig.parameters.items() if p.default is p.empty and n not in fixed
               and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and n not in params]
    if missing:
        raise ValueError(f"job kind {kind!r} needs parameter(s) {', '.join(map(repr, missing))}")


def run_job(job: Job, kinds: dict | None = None):
    """Run one job (in a worker): returns (results, timings)."""
    if kinds:  # registrations made in the submitting process
        KINDS.update(kinds)
    fn = resolve(job.kind)
    t0, c0 = time.perf_counter(), time.process_time()
    results = fn(job.parameters, job.seed)
    return jsonable(results), {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0}


# ----------------------------------------------------------------------------------- built-ins
def _target_of(path: str):
    mod, name = path.split(":")
    return getattr(importlib.import_module(mod), name)


def _simulation(path: str, exclude=(), **fixed):
    """A kind that calls ``path`` (``module:function``, imported when the job runs) with the job's
    parameters, ``seed=`` the job's seed and the keywords ``fixed`` (one thread, no progress bar; BLAS then
    on one thread too, :func:`blas_threads`), and returns the result's ``as_dict()``.  ``exclude``: keywords
    of the target a sweep may not set."""
    def kind(params: dict, seed: int) -> dict:
        with blas_threads(fixed["threads"]) if fixed.get("threads") else contextlib.nullcontext():
            return _target_of(path)(**params, seed=seed, **fixed).as_dict()

    kind.__doc__ = f"Job kind running :func:`{path.replace(':', '.')}` (see the module docstring)."
    kind.target = path
    kind.fixed = ("seed", *fixed, *exclude)
    return kind


dsmc_steady = _simulation("deltagas.dsmc:steady", progress=False, threads=1)
dsmc_relax = _simulation("deltagas.dsmc:relax", exclude=("normal",), progress=False, threads=1)
dsmc_viscosity = _simulation("deltagas.dsmc:shear_wave", progress=False, threads=1)  # one design point
dsmc_heat = _simulation("deltagas.dsmc:heat_point", exclude=("z_T",), progress=False, threads=1)  # one point
dsmc_gap = _simulation("deltagas.dsmc:gap_run", progress=False, threads=1)
md_steady = _simulation("deltagas.md:run_steady", progress=False)
md_viscosity = _simulation("deltagas.md:run_viscosity", progress=False)
md_dense = _simulation("deltagas.md:run_dense", progress=False)


def theory_steady(params: dict, seed: int) -> dict:
    """The theory's steady state (no randomness; ``seed`` is ignored)."""
    from ..theory import steady_state

    return steady_state(params["alpha"], params.get("dim", 2), params.get("method", "closed"),
                        params.get("formulas"), params.get("theory")).as_dict()


theory_steady.target = "deltagas.theory:steady_state"
theory_steady.fixed = ()
