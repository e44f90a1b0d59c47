#!/usr/bin/env python
"""Throughput of the homogeneous DSMC kernel: collisions per second per core (d = 2, alpha = 0.9, the
steady state), N = 1e4 ... 1e7, against the same algorithm written with vectorised NumPy, and the scaling
with both cores (independent replicas, one per thread; results do not depend on the thread count).  Then the
inhomogeneous slab kernel (d = 2 and 3) against the shear-wave kernel it replaced (read from git at
SHEAR_BASELINE_COMMIT), on the same set-up, timed alternately.

    python benchmarks/dsmc_throughput.py [--sizes 1e4 1e5 1e6 1e7] [--seconds 3] [--out results/dsmc/benchmark.json]

The NumPy baseline is the same majorant scheme (same bound g_max = 2 max|v|, same acceptance |g|/g_max, same
impact-parameter sampling of the collision vector, same rule (2.7)-(2.8), same stochastic rounding and bound
raises), vectorised the only way the shared-particle conflicts allow: each round draws disjoint candidate
pairs from a random permutation (at most N/2 candidates a round) and collides the accepted ones at once.
Timings on a shared machine are noisy; each number is the best of ``--repeats`` timed runs.
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere without installing

from deltagas import steady_state  # noqa: E402
from deltagas.dsmc import _kernels as K  # noqa: E402
from deltagas.dsmc.observables import beta, frequency_constant  # noqa: E402
from deltagas.io import run_record, write_json  # noqa: E402

ALPHA = 0.9
DIM = 2


def _setup(n, replicas, seed=1):
    st = steady_state(ALPHA, DIM)
    t_st = st.temperature(1.0)
    v = np.empty((replicas, n, DIM))
    K.init_velocities(v, seed, 0, 0)
    v *= math.sqrt(t_st)
    return v, t_st


def _kernel_rate(n, replicas, threads, seconds, repeats):
    numba.set_num_threads(threads)
    v, t_st = _setup(n, replicas)
    pair_rate = beta(DIM) / (n - 1)
    nu_unit = frequency_constant(DIM) * math.sqrt(2.0)
    # warm up into the steady state (2 mean free times) and compile
    rec = np.zeros((replicas, 2, K.N_REC))
    K.homogeneous_chunk(v, 1, 0, 2, 0, ALPHA, 1.0, 1.0, pair_rate, nu_unit, 1.0, 0.0, 64, rec)
    best = 0.0
    step = 2
    for _ in range(repeats):
        steps = max(1, int(seconds * 1.2e7 / (0.5 * n)))  # aim at ~seconds at 1.2e7 collisions/s
        rec = np.zeros((replicas, steps, K.N_REC))
        t0 = time.perf_counter()
        K.homogeneous_chunk(v, 1, step, steps, 0, ALPHA, 1.0, 1.0, pair_rate, nu_unit, 1.0, 0.0, 64, rec)
        wall = time.perf_counter() - t0
        step += steps
        best = max(best, rec[:, :, K.REC_NCOLL].sum() / wall)
    return best


def numpy_dsmc_step(v, dt, pair_rate, alpha, delta, rng):
    """One step of the majorant scheme in vectorised NumPy (see the module docstring).  Returns collisions."""
    n = v.shape[0]
    smax = float(np.sqrt(np.max(np.sum(v * v, axis=1)))) * (1 + 1e-12)
    npair_rate = 0.5 * n * (n - 1) * pair_rate
    rate = npair_rate * 2.0 * smax
    t_rem = dt
    x = rate * t_rem
    remaining = int(math.floor(x)) + (rng.random() < x - math.floor(x))
    ncoll = 0
    while remaining > 0:
        m = min(remaining, n // 2)
        perm = rng.permutation(n)
        i, j = perm[:m], perm[m:2 * m]
        g = v[i] - v[j]
        g2 = np.einsum("ij,ij->i", g, g)
        u = rng.random(m) * 2.0 * smax
        acc = u * u < g2
        i, j, g = i[acc], j[acc], g[acc]
        gg = np.sqrt(g2[acc])
        b = 2.0 * rng.random(len(gg)) - 1.0
        c = np.sqrt(1.0 - b * b)
        ex, ey = g[:, 0] / gg, g[:, 1] / gg
        s = np.stack([-c * ex - b * ey, -c * ey + b * ex], axis=1)
        gn = np.einsum("ij,ij->i", g, s)
        kick = (-0.5 * (1.0 + alpha) * gn + delta)[:, None] * s
        v[i] += kick
        v[j] -= kick
        ncoll += len(gg)
        remaining -= m
        q = np.sqrt(max(np.max(np.einsum("ij,ij->i", v[i], v[i]), initial=0.0),
                        np.max(np.einsum("ij,ij->i", v[j], v[j]), initial=0.0)))
        if q > smax:  # raise the bound; recount the candidates of the remaining time
            t_rem -= m / rate
            smax = q * (1 + 1e-12)
            rate = npair_rate * 2.0 * smax
            x = max(rate * t_rem, 0.0)
            remaining = int(math.floor(x)) + (rng.random() < x - math.floor(x))
        else:
            t_rem -= m / rate
    return ncoll


def _numpy_rate(n, seconds, repeats):
    v, t_st = _setup(n, 1)
    v = v[0].copy()
    rng = np.random.default_rng(5)
    pair_rate = beta(DIM) / (n - 1)
    dt = 1.0 / (frequency_constant(DIM) * math.sqrt(2.0 * t_st))  # one mean free time
    numpy_dsmc_step(v, 0.05 * dt, pair_rate, ALPHA, 1.0, rng)  # warm-up
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        ncoll = 0
        while True:
            ncoll += numpy_dsmc_step(v, 0.5 * dt, pair_rate, ALPHA, 1.0, rng)
            wall = time.perf_counter() - t0
            if wall > seconds:
                break
        best = max(best, ncoll / wall)
    return best


# ------------------------------------------------------------------------------ inhomogeneous
#: The commit whose shear-wave kernel (``shear_chunk``, d = 2) is the baseline of the slab kernel.
SHEAR_BASELINE_COMMIT = "5c1c6ea"


def _baseline_shear_module():
    """The kernels module of SHEAR_BASELINE_COMMIT, read from git and compiled (None without git)."""
    import importlib.util
    import subprocess
    import tempfile
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    try:
        src = subprocess.run(["git", "show", f"{SHEAR_BASELINE_COMMIT}:deltagas/dsmc/_kernels.py"], cwd=root,
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    src = src.replace("from .. import config", "from deltagas import config").replace(
        "from .._rng import", "from deltagas._rng import")
    # a stable path per commit, so that numba's cache of the compiled baseline is reused by later runs
    path = Path(tempfile.gettempdir()) / f"deltagas-baseline-{SHEAR_BASELINE_COMMIT}" / "baseline_shear_kernels.py"
    path.parent.mkdir(exist_ok=True)
    if not path.exists() or path.read_text() != src:
        path.write_text(src)
    spec = importlib.util.spec_from_file_location("baseline_shear_kernels", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # numba's cache finds the module of a cached function by its name
    spec.loader.exec_module(mod)
    return mod


def _slab_setup(n, dim, per_cell=40, cell=0.25, replicas=1):
    from deltagas.dsmc.observables import mean_free_path

    st = steady_state(ALPHA, dim)
    t_st = st.temperature(1.0)
    n_cells = n // per_cell
    length = n_cells * cell * mean_free_path(1.0, 1.0, dim)
    x = np.empty((replicas, n_cells * per_cell))
    v = np.empty((replicas, n_cells * per_cell, dim))
    K.init_positions(x, 1, length, 0)
    K.init_velocities(v, 1, 0, 0)
    v *= math.sqrt(t_st)
    tau = 1.0 / (frequency_constant(dim) * math.sqrt(2.0 * t_st))
    return x, v, length, n_cells, 2 * math.pi / length, beta(dim) / per_cell, 0.1 * tau


def _inhomogeneous_rates(n, dim, seconds, repeats, base, threads=1, replicas=1):
    """Collisions per second of the slab kernel (modes 0..2 probed every 10 steps, dt = tau/10, 40 per cell)
    and, for d = 2, of the baseline shear kernel on the same set-up."""
    numba.set_num_threads(threads)
    x, v, length, n_cells, k, pair_rate, dt = _slab_setup(n, dim, replicas=replicas)
    steps = max(10, 10 * int(seconds * 3e6 / (0.05 * n * replicas) / 10))

    def slab(xx, vv, ns):
        rec = np.zeros((replicas, ns // 10, K.slab_record_width(dim, 2)))
        K.slab_chunk(xx, vv, np.empty_like(xx), np.empty_like(vv), 1, 0, ns, 10, 0, ALPHA, 1.0, length, n_cells,
                     pair_rate, dt, k, 2, 64, rec)
        return rec[:, :, K.SLAB_NCOLL].sum()

    def shear(xx, vv, ns):
        rec = np.zeros((replicas, ns // 10, base.N_SREC))
        base.shear_chunk(xx, vv, np.empty_like(xx), np.empty_like(vv), np.zeros((replicas, n_cells + 1), np.int64),
                         np.zeros((replicas, n_cells + 1), np.int64), 1, 0, ns, 10, 0, ALPHA, 1.0, length, n_cells,
                         pair_rate, dt, k, 64, rec)
        return rec[:, :, base.SREC_NCOLL].sum()

    kernels = {"slab": slab}
    if base is not None and dim == 2:
        kernels["shear"] = shear
    best = {name: 0.0 for name in kernels}
    for f in kernels.values():  # compile, warm up
        f(x.copy(), v.copy(), 10)
    for _ in range(repeats):
        for name, f in kernels.items():  # alternate, so that both see the same machine load
            xx, vv = x.copy(), v.copy()
            t0 = time.perf_counter()
            nc = f(xx, vv, steps)
            best[name] = max(best[name], nc / (time.perf_counter() - t0))
    return best


def main(argv=None):
    p = argparse.ArgumentParser(description="DSMC throughput benchmark")
    p.add_argument("--sizes", type=float, nargs="+", default=[1e4, 1e5, 1e6, 1e7])
    p.add_argument("--seconds", type=float, default=3.0, help="target length of one timed run")
    p.add_argument("--repeats", type=int, default=2, help="timed runs per number (best is kept)")
    p.add_argument("--numpy-max-n", type=float, default=1e7, help="largest N of the NumPy baseline")
    p.add_argument("--out", default="results/dsmc/benchmark.json")
    p.add_argument("--no-inhomogeneous", dest="inhomogeneous", action="store_false",
                   help="skip the slab kernel against the shear-wave baseline")
    p.add_argument("--inhom-sizes", type=float, nargs="+", default=[1e5, 1e6],
                   help="N of the inhomogeneous comparison (default 1e5 1e6)")
    args = p.parse_args(argv)
    cores = numba.config.NUMBA_NUM_THREADS
    rows = []
    print(f"DSMC throughput, d = {DIM}, alpha = {ALPHA} steady state; {cores} cores "
          f"({platform.processor() or platform.machine()}); shared machine, numbers are noisy")
    print(f"{'N':>10} {'kernel 1 core':>16} {'NumPy 1 core':>15} {'ratio':>7} {'kernel 2 cores':>17} {'scaling':>8}")
    for n_f in args.sizes:
        n = int(n_f)
        one = _kernel_rate(n, 1, 1, args.seconds, args.repeats)
        both = _kernel_rate(n, min(2, cores), min(2, cores), args.seconds, args.repeats) if cores > 1 else math.nan
        base = _numpy_rate(n, args.seconds, args.repeats) if n <= args.numpy_max_n else math.nan
        ratio = one / base if base == base else math.nan
        rows.append({"n": n, "kernel_1core": one, "numpy_1core": base, "ratio": ratio, "kernel_2cores": both,
                     "scaling": both / one})
        print(f"{n:>10.0e} {one:>14.3e}/s {base:>13.3e}/s {ratio:>7.1f} {both:>15.3e}/s {both / one:>8.2f}",
              flush=True)
    inhom = []
    if args.inhomogeneous:
        base = _baseline_shear_module()
        print(f"\ninhomogeneous kernels, alpha = {ALPHA} steady state, 40 particles per cell of l/4, dt = tau/10, "
              f"records every 10 steps; baseline: shear_chunk of {SHEAR_BASELINE_COMMIT}"
              + ("" if base is not None else " (not available: no git)"))
        print(f"{'d':>2} {'N':>10} {'slab 1 core':>15} {'shear 1 core':>15} {'ratio':>7} {'slab 2 cores (2 replicas)':>27}")
        for dim in (2, 3):
            for n_f in args.inhom_sizes:
                n = int(n_f)
                one = _inhomogeneous_rates(n, dim, args.seconds, args.repeats, base)
                two = (_inhomogeneous_rates(n, dim, args.seconds, args.repeats, None, threads=min(2, cores),
                                            replicas=2)["slab"] if cores > 1 else math.nan)
                sh = one.get("shear", math.nan)
                inhom.append({"dim": dim, "n": n, "slab_1core": one["slab"], "shear_1core": sh,
                              "ratio": one["slab"] / sh if sh == sh else math.nan, "slab_2cores": two})
                print(f"{dim:>2} {n:>10.0e} {one['slab']:>13.3e}/s {sh:>13.3e}/s {one['slab'] / sh:>7.2f} "
                      f"{two:>25.3e}/s", flush=True)
    numba.set_num_threads(cores)
    write_json(args.out, run_record("benchmarks/dsmc_throughput.py", vars(args), rows=rows, inhomogeneous=inhom,
                                    cores=cores, machine=platform.platform()))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
