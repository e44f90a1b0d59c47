#!/usr/bin/env python
"""Where the CPU time of a campaign heat job goes: one ``dsmc.heat`` job run through its job kind (as a sweep
worker runs it: one thread, and BLAS on one thread, :func:`deltagas._threads.blas_threads`), with the
CPU seconds of the slab kernel, the quiet waves and the fits, and the collisions per CPU second.  With
``--blas-default`` the job runs with the BLAS libraries' own thread count instead (the baseline of the
one-thread limit), in the same process, alternating.

    python benchmarks/heat_job.py [--alpha 0.8] [--delta 1.0] [--k-l 0.2] [--replicas 8] [--kicks 2] [--repeats 1]
        [--blas-default]

The full campaign's jobs are ``deltagas.campaigns.validate.campaign_jobs("full")["heat"]`` (64 replicas, 12
waves per kind at the centre of the star); a short job has the same shares of kernel and perturbations per
replica and wave, and a larger share of fits (65 fits per 64 x 12 replica-waves in the campaign).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere without installing

import deltagas.dsmc.heat as H  # noqa: E402
import deltagas.dsmc.slab as S  # noqa: E402
from deltagas.campaigns import kinds  # noqa: E402

TIMES = {"kernel": 0.0, "perturb": 0.0, "fits": 0.0}


def _timed(owner, name, key):
    """Wrap owner.name so that its CPU time adds to TIMES[key]."""
    f = getattr(owner, name)

    def g(*a, **k):
        t = time.process_time()
        try:
            return f(*a, **k)
        finally:
            TIMES[key] += time.process_time() - t

    setattr(owner, name, g)


def run(params, seed, blas_default):
    """One job: (CPU s, wall s, collisions, dict of the CPU s per part)."""
    for key in TIMES:
        TIMES[key] = 0.0
    limit = contextlib.nullcontext()
    if blas_default:  # the kind's BLAS limit lifted: a blas_threads that limits nothing
        limit = _no_blas_limit()
    with limit:
        t0, w0 = time.process_time(), time.perf_counter()
        r = kinds.dsmc_heat(params, seed)
        cpu, wall = time.process_time() - t0, time.perf_counter() - w0
    return cpu, wall, r["collisions"], dict(TIMES)


@contextlib.contextmanager
def _no_blas_limit():
    """Both holders of the limit (the job kind, and the heat functions' ``threads``) limit nothing."""
    from deltagas import _threads

    orig = kinds.blas_threads, _threads.blas_threads
    kinds.blas_threads = _threads.blas_threads = lambda n: contextlib.nullcontext()
    try:
        yield
    finally:
        kinds.blas_threads, _threads.blas_threads = orig


def main(argv=None):
    p = argparse.ArgumentParser(description="CPU time of one campaign heat job, by part")
    job = {"alpha": 0.8, "delta": 1.0, "dim": 2, "k-l": 0.2, "cell": 0.25, "dt": 0.1, "replicas": 8, "kicks": 2,
           "repeats": 1}  # the job's parameters (defaults: the centre of the campaign's star, shortened)
    for name, default in job.items():
        p.add_argument(f"--{name}", type=type(default), default=default)
    p.add_argument("--blas-default", action="store_true", help="also time the job with BLAS's own thread count")
    a = p.parse_args(argv)
    _timed(S.SlabDSMC, "advance_arrays", "kernel")
    _timed(S.SlabDSMC, "perturb", "perturb")
    _timed(H, "fit_averaged", "fits")
    params = dict(alpha=a.alpha, dim=a.dim, k_l=a.k_l, cell=a.cell, dt=a.dt, delta=a.delta, replicas=a.replicas,
                  kicks=a.kicks)
    kinds.dsmc_heat(dict(params, replicas=4, kicks=1, t_equil=1.0), 5)  # compile / load the caches
    variants = [("BLAS 1 thread", False)] + ([("BLAS default", True)] if a.blas_default else [])
    for _ in range(a.repeats):
        for name, flag in variants:
            cpu, wall, coll, parts = run(params, 31, flag)
            print(f"{name:<14} alpha={a.alpha:g} delta={a.delta:g} d={a.dim} k_l={a.k_l:g} replicas={a.replicas} "
                  f"kicks={a.kicks}: {cpu:.2f} CPU s ({wall:.2f} s wall), {coll} collisions, {coll / cpu:.3e} /CPU s;"
                  f" kernel {parts['kernel']:.2f} s ({coll / parts['kernel']:.3e} /s), fits {parts['fits']:.2f} s, "
                  f"waves {parts['perturb']:.2f} s", flush=True)


if __name__ == "__main__":
    main()
