"""The host's latency for dependent loads from random cache lines, by working-set size: what a cache miss
costs at each level, the yardstick for how an event-driven MD engine slows down with N.

    python benchmarks/host_latency.py                      # 0.25 MB to 480 MB
    python benchmarks/host_latency.py --sizes 4,40,400     # working sets in MB

A pointer chase: one int64 per 64-byte line holds the index of the next line to read, the lines linked
in one random cycle, so every load waits for the one before (no overlap, no hardware prefetch: each is a
full miss once the set outgrows a cache level).  The chase is compiled with numba and timed in CPU time
after a warm-up pass; it prints nanoseconds per load.  The event loop of the MD engine reads its particle
records at random lines too, but many of them hinted ahead of use; docs/md.md ("How the C code scales
with N, and the host's load latency") sets its slowdown from N = 10^4 to 10^6 against these numbers.
Run it under ``flock /tmp/deltagas-cpu.lock`` on a shared machine.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

LINE = 64  # bytes per cache line
STRIDE = LINE // 8  # int64 entries per line


@njit(cache=True)
def chase(nxt, steps):
    """Follow ``steps`` links from entry 0; returns where it ended (so the loop is not optimised out)."""
    p = 0
    for _ in range(steps):
        p = nxt[p]
    return p


def ring(nbytes, seed=1):
    """Links of one random cycle through the lines of ``nbytes`` bytes (entry ``STRIDE * k`` of line k
    holds the entry of the next line; the rest of each line is unused)."""
    n = max(2, nbytes // LINE)
    order = np.random.default_rng(seed).permutation(n)
    succ = np.empty(n, dtype=np.int64)
    succ[order] = np.roll(order, -1)
    nxt = np.zeros(n * STRIDE, dtype=np.int64)
    nxt[::STRIDE] = succ * STRIDE
    return nxt


def latency_ns(nbytes, steps=2_000_000, seed=1):
    """Nanoseconds per dependent load in a working set of ``nbytes`` bytes."""
    nxt = ring(nbytes, seed)
    chase(nxt, min(steps, nxt.size))  # warm-up: compiled, the set touched once
    t = time.process_time()
    chase(nxt, steps)
    return (time.process_time() - t) / steps * 1e9


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", default="0.25,4,12,40,160,480", help="comma-separated working sets in MB")
    p.add_argument("--steps", type=int, default=2_000_000, help="loads timed per size")
    a = p.parse_args(argv)
    print(f"{'MB':>8} {'ns/load':>8}")
    for mb in (float(x) for x in a.sizes.split(",")):
        print(f"{mb:>8.2f} {latency_ns(int(mb * 2**20), a.steps):>8.1f}", flush=True)


if __name__ == "__main__":
    main()
