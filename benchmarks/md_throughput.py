"""Throughput of the event-driven MD engines (deltagas.md): collisions and events per second on one core,
the neighbour-list engine (``engine="lists"``, the default from phi = 0.15 in d = 2 and 0.2 in d = 3) against
the cell-list engine (``"cells"``, the earlier one, the default below) measured in the same run.

    python benchmarks/md_throughput.py --quick          # the target rows (20-40 s)
    python benchmarks/md_throughput.py                  # the full table (~1 h: run it in parts, below)
    python benchmarks/md_throughput.py --dims 2 --sizes 1e4,1e5 --phis 0.2 --models delta
    python benchmarks/md_throughput.py --engines lists --dims 3 --sizes 1e6 --phis 0.25   # one engine only
    python benchmarks/md_throughput.py --json out.json  # rows as JSON (appended to if the file exists)
    python benchmarks/md_throughput.py --dims 3 --sizes 32000 --phis 0.25 --models elastic \
        --scan shell=1.3,1.5,1.75,2 --scan calendar=tree,buckets --scan bucket_events=2,8,32   # tuning

Grid: d = 2 (phi = 0.05, 0.2, 0.4; N = 1e4, 1e5, 1e6) and d = 3 (phi = 0.1, 0.25, 0.45; N = 32 000 and 1e6),
elastic (alpha = 1) and Delta-model (alpha = 0.9, Delta at its steady value for T = 1: the steady state,
whose Delta* does not depend on Delta), from a melted lattice.  Each engine is built from the same
configuration, warmed up (``--warm`` events per particle), re-sorted in space (as the periodic re-sort
keeps a long run), then timed ``--repeats`` times over ``--events`` events (default max(1e6, N)); the best
repeat is reported, as CPU time of this process (one core).  "events" counts every processed event:
collisions, stale predictions and shell exits (lists) or cell crossings (cells).

Quiet machine: every timed repeat also records how much CPU the *other* processes used meanwhile (from
/proc/stat, in cores; 0 = quiet; this machine has 2).  Run it under ``flock /tmp/deltagas-cpu.lock`` and
quote rows whose ``other`` stays near 0.

Targets (docs/md.md, "Performance"): 3D elastic spheres, N = 32 000, phi = 0.25:
>= 6e5 collisions/s; 2D Delta-model disks, alpha = 0.9, phi = 0.2: >= 6e5 collisions/s at N = 1e5, and
N = 1e6 no more than 1.5x slower per collision than N = 1e4; the lists engine's arrays at N = 1e6, d = 3:
< 1 GB.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import resource
import sys
import time
from pathlib import Path


sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere without installing

from deltagas import steady_state  # noqa: E402
from deltagas.md import EventDrivenMD, random_configuration  # noqa: E402

PHIS = {2: (0.05, 0.2, 0.4), 3: (0.1, 0.25, 0.45)}
SIZES = {2: (10_000, 100_000, 1_000_000), 3: (32_000, 1_000_000)}
MODELS = {"elastic": 1.0, "delta": 0.9}
QUICK = [(3, 32_000, 0.25, "elastic"), (2, 10_000, 0.2, "delta"), (2, 100_000, 0.2, "delta")]
TARGET_COLL = 6e5


def _busy_seconds():
    """CPU seconds the whole machine has been busy (all cores, from /proc/stat)."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except OSError:
        return math.nan
    return (sum(v) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def _delta(alpha, dim):
    """Delta whose dilute steady temperature is 1 (0 for alpha = 1)."""
    if alpha == 1.0:
        return 0.0
    return float(steady_state(alpha, dim).delta_star) * math.sqrt(2.0)  # Delta* = Delta / (2T/m)^(1/2)


def measure(conf, name, alpha, delta, repeats, events, warm, **tuning):
    e = EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine=name, **tuning)
    nbytes = e.nbytes
    e.run(events=int(warm * e.n))
    e.sort()
    m = int(events or max(1_000_000, e.n))
    best = None
    for _ in range(repeats):
        c0 = e.counters
        b0, t0, w0 = _busy_seconds(), time.process_time(), time.perf_counter()
        e.run(events=m)
        cpu, wall, busy = time.process_time() - t0, time.perf_counter() - w0, _busy_seconds() - b0
        c1 = e.counters
        d = {k: c1[k] - c0[k] for k in c1}
        co = d["collisions"]
        row = {"engine": name, "tuning": tuning, "events": d["events"], "collisions": co, "cpu_s": cpu,
               "events_per_s": d["events"] / cpu, "collisions_per_s": co / cpu,
               "other_cores": max(0.0, (busy - cpu) / wall),
               "stale_per_collision": d["stale"] / co,
               "exits_per_collision": d.get("exits", 0) / co, "crossings_per_collision": d["crossings"] / co,
               "bytes": nbytes, "describe": repr(e)}
        if best is None or row["collisions_per_s"] > best["collisions_per_s"]:
            best = row
    del e
    gc.collect()
    return best


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="only the target rows")
    p.add_argument("--dims", default="2,3")
    p.add_argument("--sizes", default=None, help="comma-separated N (default: the grid's, by dimension)")
    p.add_argument("--phis", default=None, help="comma-separated packing fractions (default: the grid's)")
    p.add_argument("--models", default="elastic,delta")
    p.add_argument("--engines", default="lists,cells", help="engines to time (the ratio needs both)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--events", type=int, default=None, help="events per timed repeat (default max(1e6, N))")
    p.add_argument("--warm", type=float, default=20.0, help="warm-up events per particle (capped at 4e6)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", default=None, help="append the rows to this JSON file")
    p.add_argument("--scan", action="append", default=[], metavar="NAME=V1,V2,...",
                   help="tuning scan of the lists engine (shell, calendar, bucket_events, prefetch): one row per "
                        "value, the others at their defaults (a value may set more: prefetch=1+shell:2); "
                        "repeatable")
    a = p.parse_args(argv)
    if a.scan:
        return _scan(a)
    dims = [int(x) for x in a.dims.split(",")]
    models = a.models.split(",")
    engines = a.engines.split(",")
    if a.quick:
        grid = QUICK
    else:
        grid = []
        for d in dims:
            sizes = [int(float(x)) for x in a.sizes.split(",")] if a.sizes else SIZES[d]
            phis = [float(x) for x in a.phis.split(",")] if a.phis else PHIS[d]
            grid += [(d, n, phi, m) for phi in phis for n in sizes for m in models]
    t_start = time.perf_counter()
    print(f"deltagas.md throughput, best of {a.repeats}; {platform.processor() or platform.machine()}, "
          f"python {platform.python_version()}; CPU-time rates (one core); 'other' = cores used by other "
          f"processes meanwhile")
    head = (f"{'d':>2} {'phi':>5} {'N':>8} {'model':>7} {'engine':>6} {'coll/s':>9} {'events/s':>9} "
            f"{'stale':>6} {'exits':>6} {'cross':>6} {'other':>5} {'MB':>6} {'ratio':>6}")
    print(head)
    rows = []
    for d, n, phi, model in grid:
        alpha = MODELS[model]
        conf = random_configuration(n, phi, d, seed=a.seed, melt=2)
        warm = min(a.warm, 4e6 / conf.n)
        got = {}
        for name in engines:
            r = measure(conf, name, alpha, _delta(alpha, d), a.repeats, a.events, warm)
            r.update({"dim": d, "n": conf.n, "phi": phi, "model": model, "alpha": alpha})
            got[name] = r
            rows.append(r)
        for name, r in got.items():
            ratio = (r["collisions_per_s"] / got["cells"]["collisions_per_s"]
                     if "cells" in got and name != "cells" else math.nan)
            r["ratio_to_cells"] = ratio
            print(f"{d:>2} {phi:>5.2f} {conf.n:>8d} {model:>7} {name:>6} {r['collisions_per_s']:>9.3g} "
                  f"{r['events_per_s']:>9.3g} {r['stale_per_collision']:>6.2f} {r['exits_per_collision']:>6.2f} "
                  f"{r['crossings_per_collision']:>6.2f} {r['other_cores']:>5.2f} {r['bytes'] / 1e6:>6.0f} "
                  f"{'' if math.isnan(ratio) else f'{ratio:6.2f}'}", flush=True)
        del conf
        gc.collect()
    _targets(rows)
    print(f"\npeak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3:.0f} MB; "
          f"total {time.perf_counter() - t_start:.0f} s")
    if a.json:
        _append_json(a.json, rows)
    return rows


def _append_json(path, rows):
    path = Path(path)
    old = json.loads(path.read_text())["rows"] if path.exists() else []
    path.write_text(json.dumps({"rows": old + rows, "platform": platform.platform()}, indent=1))


def _value(v):
    """A --scan value: a number, a boolean (true/false/on/off: ``prefetch=off`` must not be the truthy
    string "off"), or a name."""
    if v.lower() in ("true", "on", "false", "off"):
        return v.lower() in ("true", "on")
    try:
        return float(v)
    except ValueError:
        return v


def _tuning(name, v):
    """The tunables of one --scan value: ``v`` for ``name``, or several joined by "+", each further one
    written NAME:VALUE (``--scan prefetch=1+shell:2`` times the setting prefetch=1, shell=2 in one row)."""
    first, *rest = v.split("+")
    kw = {name: _value(first)}
    for x in rest:
        k, _, w = x.partition(":")
        kw[k] = _value(w)
    return kw


def _scan(a):
    """Rows of the lists engine with one tunable varied at a time (same configuration, interleaved)."""
    dims = [int(x) for x in a.dims.split(",")]
    rows = []
    print(f"lists engine tuning, best of {a.repeats}; CPU-time rates (one core); 'other' = cores used by other "
          f"processes meanwhile")
    print(f"{'d':>2} {'phi':>5} {'N':>8} {'model':>7} {'tunable':>22} {'coll/s':>9} {'events/s':>9} {'stale':>6} "
          f"{'exits':>6} {'other':>5}")
    for d in dims:
        sizes = [int(float(x)) for x in a.sizes.split(",")] if a.sizes else SIZES[d][:1]
        phis = [float(x) for x in a.phis.split(",")] if a.phis else PHIS[d]
        for phi in phis:
            for n in sizes:
                for model in a.models.split(","):
                    alpha = MODELS[model]
                    conf = random_configuration(n, phi, d, seed=a.seed, melt=2)
                    warm = min(a.warm, 4e6 / conf.n)
                    for spec in a.scan:
                        name, _, values = spec.partition("=")
                        for v in values.split(","):
                            kw = _tuning(name, v)
                            r = measure(conf, "lists", alpha, _delta(alpha, d), a.repeats, a.events, warm, **kw)
                            r.update({"dim": d, "n": conf.n, "phi": phi, "model": model, "alpha": alpha})
                            rows.append(r)
                            print(f"{d:>2} {phi:>5.2f} {conf.n:>8d} {model:>7} {f'{name}={v}':>22} "
                                  f"{r['collisions_per_s']:>9.3g} {r['events_per_s']:>9.3g} "
                                  f"{r['stale_per_collision']:>6.2f} {r['exits_per_collision']:>6.2f} "
                                  f"{r['other_cores']:>5.2f}", flush=True)
    if a.json:
        _append_json(a.json, rows)
    return rows


def _targets(rows):
    def pick(d, n, phi, model, engine="lists"):
        got = [r for r in rows if (r["dim"], r["phi"], r["model"], r["engine"]) == (d, phi, model, engine)
               and abs(r["n"] - n) <= 0.01 * n]
        return got[0] if got else None

    lines = []
    r = pick(3, 32_000, 0.25, "elastic")
    if r:
        lines.append(f"3D elastic N=32000 phi=0.25: {r['collisions_per_s']:.3g} collisions/s "
                     f"(target {TARGET_COLL:.0e}) {'met' if r['collisions_per_s'] >= TARGET_COLL else 'NOT met'}")
    r = pick(2, 100_000, 0.2, "delta")
    if r:
        lines.append(f"2D Delta-model N=1e5 phi=0.2: {r['collisions_per_s']:.3g} collisions/s "
                     f"(target {TARGET_COLL:.0e}) {'met' if r['collisions_per_s'] >= TARGET_COLL else 'NOT met'}")
    r4, r6 = pick(2, 10_000, 0.2, "delta"), pick(2, 1_000_000, 0.2, "delta")
    if r4 and r6:
        s = r4["collisions_per_s"] / r6["collisions_per_s"]
        lines.append(f"2D Delta-model phi=0.2: N=1e6 is {s:.2f}x slower per collision than N=1e4 (target <= 1.5) "
                     f"{'met' if s <= 1.5 else 'NOT met'}")
    big = [r for r in rows if r["dim"] == 3 and r["n"] >= 990_000 and r["engine"] == "lists"]
    for r in big:
        lines.append(f"lists engine arrays at N=1e6, d=3, phi={r['phi']}: {r['bytes'] / 1e9:.2f} GB (target < 1) "
                     f"{'met' if r['bytes'] < 1e9 else 'NOT met'}")
    if lines:
        print("\ntargets:\n  " + "\n  ".join(lines))


if __name__ == "__main__":
    main()
