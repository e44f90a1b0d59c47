"""Throughput of the event-driven MD engine (deltagas.md): events and collisions per second on one core.

    python benchmarks/md_throughput.py                 # N = 1e3, 1e4, 1e5; phi = 0.05, 0.25, 0.45; d = 2, 3 (~3-4 min)
    python benchmarks/md_throughput.py --big           # also N = 1e6 (several more minutes, ~1 GB)
    python benchmarks/md_throughput.py --sizes 32000 --dims 3 --phis 0.25
    python benchmarks/md_throughput.py --json out.json
    python benchmarks/md_throughput.py --sizes 100000,1000000 --dims 2 --phis 0.2 --alpha 0.9 --no-targets
                                       # the dense Delta-model (Delta of dilute T_st = 1), docs/enskog.md

Elastic hard disks/spheres (alpha = 1, Delta = 0) from a melted lattice.  Each configuration is warmed up
(particles re-sorted in cell order, as in a long run), then timed ``--repeats`` times; the best repeat is
reported (on a shared machine the best is the least disturbed), as CPU time of this process (one core)
and wall time.  "events" counts every processed event: collisions, cell crossings and stale predictions.

Baseline measured in the same run: the brute-force O(N^2) reference engine of the tests (all pairs, all
images, NumPy-vectorised) against this engine at the same small N; the ratio is printed.

Targets: >= 1e6 events/s at N = 1e4 in d = 2; >= 3.7e5 collisions/s for elastic spheres at N = 32 000,
phi = 0.25, d = 3.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

from deltagas.md import EventDrivenMD, random_configuration

TARGETS = [  # (dim, n, phi, quantity, value)
    (2, 10_000, None, "events", 1.0e6),
    (3, 32_000, 0.25, "collisions", 3.7e5),
]


def measure(dim, n, phi, repeats, events=None, seed=1, alpha=1.0):
    conf = random_configuration(n, phi, dim, seed=seed, melt=2)
    delta = 0.0
    if alpha < 1.0:
        from deltagas import steady_state

        delta = steady_state(alpha, dim).delta_star * 2**0.5  # T_st = 1
    eng = EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta)
    eng.run(events=min(60 * n, 4_000_000))  # warm-up: past the first re-sort, away from the lattice
    m = int(events or max(1_000_000, 2 * n))
    best = None
    for _ in range(repeats):
        c0 = eng.counters
        t0, w0 = time.process_time(), time.perf_counter()
        eng.run(events=m)
        cpu, wall = time.process_time() - t0, time.perf_counter() - w0
        c1 = eng.counters
        ev, co = c1["events"] - c0["events"], c1["collisions"] - c0["collisions"]
        row = {"dim": dim, "n": n, "phi": phi, "alpha": alpha, "events": ev, "collisions": co,
               "events_per_s": ev / cpu, "collisions_per_s": co / cpu,
               "events_per_s_wall": ev / wall, "collisions_per_s_wall": co / wall,
               "cells": [int(x) for x in eng.nc[:dim]], "stale_fraction": (c1["stale"] - c0["stale"]) / ev,
               "crossing_fraction": (c1["crossings"] - c0["crossings"]) / ev}
        if best is None or row["events_per_s"] > best["events_per_s"]:
            best = row
    return best


def baseline(n=100, dim=2, phi=0.25, collisions=300):
    """The O(N^2) reference engine and this engine at the same small N: collisions per second."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from naive_md import NaiveMD

    conf = random_configuration(n, phi, dim, seed=1, melt=5)
    ref = NaiveMD(conf.positions, conf.velocities, conf.box)
    t0 = time.process_time()
    ref.run(collisions)
    naive = collisions / (time.process_time() - t0)
    eng = EventDrivenMD.from_configuration(conf)
    eng.run(events=1000)
    c0 = eng.n_collisions
    t0 = time.process_time()
    eng.run(events=1_000_000)
    ours = (eng.n_collisions - c0) / (time.process_time() - t0)
    return {"n": n, "dim": dim, "phi": phi, "naive_collisions_per_s": naive, "collisions_per_s": ours,
            "ratio": ours / naive}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", default="1000,10000,100000", help="comma-separated N (default 1e3,1e4,1e5)")
    p.add_argument("--big", action="store_true", help="add N = 1e6")
    p.add_argument("--phis", default="0.05,0.25,0.45")
    p.add_argument("--dims", default="2,3")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--events", type=int, default=None, help="events per timed repeat (default max(1e6, 2N))")
    p.add_argument("--no-targets", action="store_true", help="skip the extra target configurations")
    p.add_argument("--json", default=None, help="write the results to this file")
    p.add_argument("--alpha", type=float, default=1.0, help="restitution coefficient (default 1: elastic); "
                   "< 1 runs the Delta-model with the Delta of dilute T_st = 1")
    a = p.parse_args(argv)
    sizes = [int(float(x)) for x in a.sizes.split(",")] + ([1_000_000] if a.big else [])
    phis = [float(x) for x in a.phis.split(",")]
    dims = [int(x) for x in a.dims.split(",")]
    t_start = time.perf_counter()
    kind = "elastic" if a.alpha == 1.0 else f"Delta-model alpha = {a.alpha:g}"
    print(f"deltagas.md throughput, {kind}, best of {a.repeats}; {platform.processor() or platform.machine()}, "
          f"python {platform.python_version()}; CPU-time rates (one core), wall in brackets")
    print(f"{'d':>2} {'phi':>5} {'N':>8} {'cells':>14} {'events/s':>10} {'coll/s':>10} {'(wall ev/s)':>12} "
          f"{'stale':>6} {'cross':>6}")
    rows = []
    configs = [(d, n, phi) for d in dims for phi in phis for n in sizes]
    if not a.no_targets:
        for d, n, phi, _, _ in TARGETS:
            if phi is not None and (d, n, phi) not in configs:
                configs.append((d, n, phi))
    for d, n, phi in configs:
        r = measure(d, n, phi, a.repeats, a.events, alpha=a.alpha)
        rows.append(r)
        print(f"{d:>2} {phi:>5.2f} {n:>8d} {'x'.join(map(str, r['cells'])):>14} {r['events_per_s']:>10.3g} "
              f"{r['collisions_per_s']:>10.3g} {r['events_per_s_wall']:>12.3g} {r['stale_fraction']:>6.2f} "
              f"{r['crossing_fraction']:>6.2f}", flush=True)
    base = baseline()
    print(f"\nbaseline (same run): O(N^2) reference engine at N = {base['n']}, d = {base['dim']}, phi = {base['phi']}: "
          f"{base['naive_collisions_per_s']:.3g} collisions/s; this engine {base['collisions_per_s']:.3g}/s "
          f"(x{base['ratio']:.0f})")
    print("\ntargets:")
    for d, n, phi, q, v in TARGETS:
        got = [r for r in rows if r["dim"] == d and r["n"] == n and (phi is None or r["phi"] == phi)]
        for r in got:
            val = r[f"{q}_per_s"]
            print(f"  d={d} N={n} phi={r['phi']}: {q}/s = {val:.3g} (target {v:.3g}) "
                  f"{'met' if val >= v else 'NOT met'}")
    print(f"\ntotal {time.perf_counter() - t_start:.0f} s")
    if a.json:
        Path(a.json).write_text(json.dumps({"rows": rows, "baseline": base, "repeats": a.repeats,
                                            "platform": platform.platform()}, indent=2))
    return rows, base


if __name__ == "__main__":
    main()
