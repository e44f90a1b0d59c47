"""Parameter sweeps on a local process pool, any ``concurrent.futures.Executor``, or a Dask cluster.

A sweep file (TOML) describes a grid of jobs::

    [sweep]
    name = "steady-alpha"
    kind = "dsmc.steady"         # see deltagas.campaigns.kinds
    seeds = [1, 2, 3]            # or: n_seeds = 3 (seeds 0, 1, 2)
    store = "results/steady"     # default: results/<name>

    [parameters]                 # the same for every job
    dim = 2
    n = 10000

    [grid]                       # Cartesian product
    alpha = [0.5, 0.7, 0.9]

:func:`run_sweep` skips jobs whose record is already in the store (a restarted sweep continues where it
stopped; a corrupt or partial record is detected and its job re-run), runs the others on the executor,
writes each record as soon as its job finishes, retries jobs lost with a worker, and writes the tidy
table.  The library never starts a cluster: without an executor it uses a local process pool; with a
``dask.distributed.Client`` it submits to whatever cluster that client is connected to.
"""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import multiprocessing as mp
import os
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .._results import ResultMixin
from .kinds import KINDS, check_params, resolve, run_job
from .store import Job, Store

SWEEP_KEYS = {"name", "kind", "seeds", "n_seeds", "store"}


@dataclass
class SweepSpec:
    """A parameter sweep: fixed ``parameters``, a Cartesian ``grid`` and ``seeds`` for one job ``kind``."""

    name: str
    kind: str
    parameters: dict = field(default_factory=dict)
    grid: dict = field(default_factory=dict)
    seeds: list = field(default_factory=lambda: [0])
    store: str | None = None

    def __post_init__(self):
        resolve(self.kind)  # unknown kinds fail here, with the list of known ones
        for k, v in self.grid.items():
            if not isinstance(v, list) or not v:
                raise ValueError(f"grid.{k} must be a non-empty list, got {v!r}")
            if k in self.parameters:
                raise ValueError(f"parameter {k!r} is both fixed and on the grid")
        if not self.seeds or any(not isinstance(s, int) or s < 0 for s in self.seeds):
            raise ValueError(f"seeds must be non-negative integers, got {self.seeds!r}")
        check_params(self.kind, {**self.parameters, **{k: v[0] for k, v in self.grid.items()}})

    def jobs(self) -> list[Job]:
        names = list(self.grid)
        out = []
        for values in itertools.product(*(self.grid[n] for n in names)):
            params = {**self.parameters, **dict(zip(names, values))}
            out.extend(Job.make(self.kind, params, s) for s in self.seeds)
        return out

    @property
    def store_path(self) -> Path:
        return Path(self.store or Path("results") / self.name)


def load_sweep(path) -> SweepSpec:
    """Read a sweep file; unknown or missing keys raise ValueError naming them."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"sweep file {path} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"sweep file {path} is not valid TOML: {exc}") from None
    unknown = set(data) - {"sweep", "parameters", "grid"}
    if unknown:
        raise ValueError(f"unknown section(s) in {path}: {', '.join(sorted(unknown))}")
    sw = data.get("sweep")
    if not isinstance(sw, dict) or "kind" not in sw:
        raise ValueError(f"{path}: [sweep] with a 'kind' is required")
    bad = set(sw) - SWEEP_KEYS
    if bad:
        raise ValueError(f"{path}: unknown key(s) in [sweep]: {', '.join(sorted(bad))}")
    seeds = sw.get("seeds", list(range(int(sw.get("n_seeds", 1)))))
    return SweepSpec(sw.get("name", path.stem), sw["kind"], data.get("parameters", {}), data.get("grid", {}),
                     list(seeds), sw.get("store"))


@dataclass
class SweepResult(ResultMixin):
    """What a sweep did: counts, failures, wall time and where the table is."""

    name: str
    store: str
    total: int
    skipped: int
    ran: int
    failed: int
    retried: int
    failures: dict
    wall_s: float
    table: str


def _is_dask(executor) -> bool:
    return type(executor).__module__.split(".")[0] == "distributed"


def run_sweep(spec, store=None, executor=None, *, max_workers: int | None = None, retries: int = 2,
              progress: bool = True) -> SweepResult:
    """Run every job of ``spec`` that the store does not already hold.

    Parameters
    ----------
    spec : SweepSpec or list of Job
    store : Store or path, default ``spec.store_path``
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where jobs run.  Default: a local ``ProcessPoolExecutor`` with ``max_workers`` processes (all
        cores; started with "spawn", so a script calling this needs the usual ``if __name__ ==
        "__main__":`` guard), created and shut down here.  A Dask client is used as given (its cluster is the user's).
    retries : int
        How many times a job lost with its worker (or raising) is run again before it counts as failed.
    progress : bool
        Show a progress bar over jobs.
    """
    from tqdm import tqdm

    jobs = spec.jobs() if isinstance(spec, SweepSpec) else list(spec)
    name = spec.name if isinstance(spec, SweepSpec) else "jobs"
    if store is None:
        store = spec.store_path if isinstance(spec, SweepSpec) else Path("results") / name
    store = store if isinstance(store, Store) else Store(store)
    if retries < 0:
        raise ValueError(f"retries must be >= 0, got {retries}")
    if max_workers is not None and (isinstance(max_workers, bool) or int(max_workers) != max_workers
                                    or max_workers < 1):
        raise ValueError(f"max_workers (--workers) must be an integer >= 1, got {max_workers!r}")
    t0 = time.perf_counter()
    todo = [j for j in dict.fromkeys(jobs) if not store.done(j)]
    skipped = len(set(jobs)) - len(todo)
    bar = tqdm(total=len(set(jobs)), initial=skipped, desc=name, unit="job", disable=not progress)
    failures: dict = {}
    retried = 0
    kinds = dict(KINDS)
    try:
        if executor is not None and _is_dask(executor):
            retried = _run_dask(executor, todo, store, retries, kinds, failures, bar)
        else:
            retried = _run_futures(executor, todo, store, retries, kinds, failures, bar, max_workers)
    finally:
        bar.close()
    table = store.write_table()
    ran = len(todo) - len(failures)
    return SweepResult(name, str(store.root), len(set(jobs)), skipped, ran, len(failures), retried,
                       failures, time.perf_counter() - t0, str(table))


def _run_futures(executor, todo, store, retries, kinds, failures, bar, max_workers):
    own = executor is None
    attempts = {j: 0 for j in todo}
    pending = list(todo)
    retried = 0
    while pending:
        # "spawn": a forked worker of a process that has run a parallel numba kernel (OpenMP) dies
        pool = (cf.ProcessPoolExecutor(max_workers or os.cpu_count(), mp_context=mp.get_context("spawn"))
                if own else executor)
        futs = {pool.submit(run_job, j, kinds): j for j in pending}
        pending = []
        broken = False
        try:
            for fut in cf.as_completed(futs):
                job = futs[fut]
                try:
                    results, timings = fut.result()
                except cf.process.BrokenProcessPool:
                    broken = True
                    attempts[job] += 1
                    if attempts[job] > retries:
                        failures[job.id] = "worker process died"
                    else:
                        pending.append(job)
                    continue
                except Exception as exc:  # the job itself raised
                    attempts[job] += 1
                    if attempts[job] > retries:
                        failures[job.id] = f"{exc.__class__.__name__}: {exc}"
                    else:
                        pending.append(job)
                    continue
                store.write(job, results, timings)
                bar.update(1)
        except BaseException:
            for f in futs:
                f.cancel()
            if own:
                pool.shutdown(wait=False, cancel_futures=True)
            raise
        if own:
            pool.shutdown(wait=True)
        elif broken and pending:
            raise RuntimeError(
                f"the executor's worker pool broke; {len(pending)} job(s) not finished (their records are "
                "absent, so running the sweep again will run just those)"
            )
        retried += len(pending)
    return retried


def _run_dask(client, todo, store, retries, kinds, failures, bar):
    from distributed import as_completed

    futs = {}
    for j in todo:
        # the key is the job id: the same job is never run twice at once on the cluster
        f = client.submit(run_job, j, kinds, key=f"deltagas-{j.id}", retries=retries, pure=False)
        futs[f.key] = (f, j)
    done = 0
    try:
        for f in as_completed([f for f, _ in futs.values()]):
            job = futs[f.key][1]
            try:
                results, timings = f.result()
            except Exception as exc:
                failures[job.id] = f"{exc.__class__.__name__}: {exc}"
                continue
            store.write(job, results, timings)
            done += 1
            bar.update(1)
    except BaseException:
        for f, _ in futs.values():
            f.cancel()
        raise
    return 0
