#!/usr/bin/env python
"""Where the time of a slab-DSMC step goes: each stage of :func:`deltagas.dsmc._kernels.slab_chunk` timed
alone on the set-up of benchmarks/dsmc_throughput.py (alpha = 0.9 steady state, 40 particles per cell of l/4,
dt = tau/10, modes 0..2 recorded every 10 steps), and the whole kernel for comparison.

    python benchmarks/slab_profile.py [--n 1e6] [--dims 2 3] [--repeats 5]

Stages (ms per step; the sampled stages are divided by the 10 steps of a sample period):
  stream+sort    free streaming and the counting sort (_stream_sort_periodic)
  cell bound     mean velocity and exact speed bound of every cell (_cell_bound)
  collide, k=0   _collide_cells without the Fourier book-keeping (bound + candidates + collisions)
  per-cell fixed "collide, k=0" of the cells with (almost) no candidates (dt -> 1e-9 dt), less the cell bound
  cand.+coll.    the rest of "collide, k=0" (the candidates, collisions and bound raises; the raw "dt x 2",
                 twice the candidates and collisions, checks that this part is linear)
  transfer       _collide_cells with k minus without (the book-keeping of every collision)
  phases, probe  cos/sin of k x (_phases) and the pre/post-collision sums (_probe), per sample / 10, each as a
                 pass over all particles (the kernel runs them group of cells by group of cells, around the
                 group's collisions, while the group is in cache)
Every number is the best of --repeats runs of one step on the same state (copied back between runs), in CPU
time of the process (--wall: wall time).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dsmc_throughput import ALPHA, _baseline_shear_module, _slab_setup  # noqa: E402

from deltagas import config  # noqa: E402
from deltagas.dsmc import _kernels as K  # noqa: E402

MODES = 2
SAMPLE_EVERY = 10
#: the clock of the stage timings: CPU time of the process (the machine is shared; the CPU time of a stage is
#: much less disturbed by other work than its wall time).  --wall switches to wall time.
CLOCK = time.process_time


@njit(cache=True)
def _bounds(vr, off, wsum, n_cells):
    s = 0.0
    for c in range(n_cells):
        if off[c + 1] - off[c] >= 2:
            wx, wy, wz, smax = K._cell_bound(vr, off[c], off[c + 1] - off[c], wsum, c, vr.shape[1])
            s += wx + smax
    return s


def _best(f, repeats, reset=None):
    best = float("inf")
    for _ in range(repeats):
        if reset is not None:
            reset()
        t0 = CLOCK()
        f()
        best = min(best, CLOCK() - t0)
    return best


def profile(n, dim, repeats):
    numba.set_num_threads(1)
    x, v, length, n_cells, k, pair_rate, dt = _slab_setup(n, dim)
    rec = np.zeros((1, 2, K.slab_record_width(dim, MODES)))
    K.slab_chunk(x, v, np.empty_like(x), np.empty_like(v), 1, 0, 20, SAMPLE_EVERY, 0, ALPHA, 1.0, length, n_cells,
                 pair_rate, dt, k, MODES, 64, rec)  # compile; relax the initial state a little
    xr, vr = x[0], v[0]
    N = xr.shape[0]
    xo, vo = np.empty_like(xr), np.empty_like(vr)
    cell_of = np.empty(N, np.int32)
    wsum = np.empty((n_cells, dim))
    cnt = np.zeros(n_cells + 1, np.int64)
    off = np.zeros(n_cells + 1, np.int64)
    K._stream_sort_periodic(xr, vr, xo, vo, cell_of, cnt, off, wsum, 0.0, length, n_cells / length, n_cells)
    xr, vr = xo.copy(), vo.copy()  # sorted, with the cell offsets of off
    dx = length / n_cells
    cph = np.empty((n_cells, MODES, 2))
    for c in range(n_cells):
        for m in range(MODES):
            cph[c, m] = np.cos((m + 1) * k * (c + 0.5) * dx), -np.sin((m + 1) * k * (c + 0.5) * dx)
    tacc = np.zeros((MODES + 1, dim + 2, 2))
    bi, bj, bu = np.empty(64, np.int64), np.empty(64, np.int64), np.empty(192)
    acc = np.zeros(K.N_ACC)
    vw = vr.copy()
    vflat = vw.reshape(-1)
    cs, sn = np.empty(N), np.empty(N)
    out = np.zeros(rec.shape[2])

    def reset():
        vw[:] = vr

    def collide(kk, time_factor=1.0):
        return lambda: K._collide_cells(vw, vflat, xr, off, wsum, 0, n_cells, pair_rate, dt * time_factor, ALPHA, 1.0, 1, 0,
                                        21, bi, bj, bu, acc, kk, dx, cph, tacc, config.DSMC_IN_CACHE_BYTES)

    xs, vs, xs2, vs2, c2, n2, o2, w2 = xr.copy(), vr.copy(), np.empty_like(xr), np.empty_like(vr), cell_of.copy(), \
        cnt.copy(), off.copy(), wsum.copy()
    # compile everything once
    for f in (collide(0.0), collide(k)):
        reset()
        f()
    _bounds(vr, off, wsum, n_cells)
    acc[:] = 0.0
    reset()
    collide(0.0)()
    n_coll, n_cand, n_raise = acc[K.ACC_NCOLL], acc[K.ACC_NCAND], acc[K.ACC_NRAISE]
    t = {}
    t["stream+sort"] = _best(lambda: K._stream_sort_periodic(xs, vs, xs2, vs2, c2, n2, o2, w2, dt, length,
                                                             n_cells / length, n_cells), repeats,
                             lambda: (xs.__setitem__(slice(None), xr), vs.__setitem__(slice(None), vr)))
    t["cell bound"] = _best(lambda: _bounds(vr, off, wsum, n_cells), repeats)
    t["collide, k=0"] = _best(collide(0.0), repeats, reset)
    t["collide, k"] = _best(collide(k), repeats, reset)
    t["dt -> 0"] = _best(collide(0.0, 1e-9), repeats, reset)
    t["dt x 2"] = _best(collide(0.0, 2.0), repeats, reset)
    pp = np.empty((K.PROBE_ROWS, 2 * K.PROBE_BLOCK))
    t["phases"] = _best(lambda: K._phases(xr, k, cs, sn, 0, N), repeats) / SAMPLE_EVERY
    t["probe pre"] = _best(lambda: K._probe(vr, cs, sn, out, MODES, True, 0, N, pp), repeats) / SAMPLE_EVERY
    t["probe post"] = _best(lambda: K._probe(vr, cs, sn, out, MODES, False, 0, N, pp), repeats) / SAMPLE_EVERY
    xf, vf = x.copy(), v.copy()
    steps = 2 * SAMPLE_EVERY
    rec = np.zeros((1, steps // SAMPLE_EVERY, rec.shape[2]))
    t["whole kernel"] = _best(lambda: K.slab_chunk(xf, vf, np.empty_like(xf), np.empty_like(vf), 1, 40, steps,
                                                   SAMPLE_EVERY, 0, ALPHA, 1.0, length, n_cells, pair_rate, dt, k,
                                                   MODES, 64, rec), max(1, repeats // 2),
                              lambda: (xf.__setitem__(slice(None), x), vf.__setitem__(slice(None), v))) / steps
    base = _baseline_shear_module() if dim == 2 else None
    if base is not None:
        srec = np.zeros((1, steps // SAMPLE_EVERY, base.N_SREC))
        cnt1, off1 = np.zeros((1, n_cells + 1), np.int64), np.zeros((1, n_cells + 1), np.int64)

        def shear():
            base.shear_chunk(xf, vf, np.empty_like(xf), np.empty_like(vf), cnt1, off1, 1, 40, steps, SAMPLE_EVERY, 0,
                             ALPHA, 1.0, length, n_cells, pair_rate, dt, k, 64, srec)

        reset_f = lambda: (xf.__setitem__(slice(None), x), vf.__setitem__(slice(None), v))  # noqa: E731
        reset_f()
        shear()  # compile
        t["shear kernel"] = _best(shear, max(1, repeats // 2), reset_f) / steps
    parts = {"stream+sort": t["stream+sort"], "cell bound": t["cell bound"],
             "per-cell fixed": t["dt -> 0"] - t["cell bound"], "candidates+collisions": t["collide, k=0"] - t["dt -> 0"],
             "transfer": t["collide, k"] - t["collide, k=0"], "phases": t["phases"], "probe pre": t["probe pre"],
             "probe post": t["probe post"]}
    total = sum(parts.values())
    print(f"\nd = {dim}, N = {N}, {n_cells} cells, one step: {n_coll:.0f} collisions, {n_cand:.0f} candidates, "
          f"{n_raise:.0f} bound raises")
    for name, val in parts.items():
        print(f"  {name:<26} {1e3 * val:8.3f} ms/step {100 * val / total:6.1f} %  "
              f"{1e9 * val / n_coll:7.1f} ns/collision")
    print(f"  {'sum of the stages':<26} {1e3 * total:8.3f} ms/step;  whole kernel {1e3 * t['whole kernel']:8.3f} ms/step"
          f" = {n_coll / t['whole kernel']:.3e} collisions/s")
    if "shear kernel" in t:
        print(f"  shear-wave kernel (the baseline) {1e3 * t['shear kernel']:8.3f} ms/step; slab/shear speed "
              f"{t['shear kernel'] / t['whole kernel']:.3f}")
    print("  raw:", {key: round(1e3 * val, 3) for key, val in t.items()})
    return parts, t


def main(argv=None):
    p = argparse.ArgumentParser(description="stage profile of the slab DSMC kernel")
    p.add_argument("--n", type=float, default=1e6)
    p.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--wall", action="store_true", help="time in wall-clock seconds instead of CPU seconds")
    args = p.parse_args(argv)
    if args.wall:
        global CLOCK
        CLOCK = time.perf_counter
    for dim in args.dims:
        profile(int(args.n), dim, args.repeats)


if __name__ == "__main__":
    main()
