"""The event-driven MD engine of this tree against the same engine at another git commit, in ONE process:
engines of both versions on the same configuration, timed in alternating chunks of events (A B, then B A, ...).

    python benchmarks/md_versus.py --against 26f03a4                    # the target rows, 8 rounds
    python benchmarks/md_versus.py --against main --rows 2:1e6:0.2:delta --rounds 4 --chunk 1e6
    python benchmarks/md_versus.py --against HEAD --tuning bucket_events=8   # a tuning against the default

The host's speed drifts (up to 1.8x between runs a minute apart on the shared 2-core machines), which hides
effects of a few per cent between two separate runs of ``md_throughput.py``.  Here both versions see the
same drift: each round times one chunk of each engine, the order reversed every other round, and the ratio
is total collisions over total CPU time of this process, with every round's ratio printed.  The other
version's package is read with ``git archive`` into a fixed folder per commit under the temporary directory
(so numba's cache of it is reused) and imported under another name.  At the end the two engines' positions,
velocities and event counts are compared: "same trajectory" means a change that should be exact is.

``--control`` adds a second engine of the baseline to the same rounds: its ratio to the first shows how far
two identical engines drift apart in one process, the floor below which a ratio means nothing.

Rows are ``d:N:phi:model`` (model ``elastic``, alpha = 1, or ``delta``, alpha = 0.9 at its steady Delta),
by default the three target rows of ``md_throughput.py --quick``.  Run it under ``flock
/tmp/deltagas-cpu.lock``.
"""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from anywhere without installing
sys.path.insert(0, str(Path(__file__).resolve().parent))

from md_throughput import MODELS, QUICK, _busy_seconds, _delta, _value  # noqa: E402

from deltagas.io import run_record, write_json  # noqa: E402
from deltagas.md import EventDrivenMD, random_configuration  # noqa: E402


#: The counters of the events themselves (the calendar's own book-keeping, e.g. bucket advances, may differ
#: between versions that process the same events).
EVENT_COUNTERS = ("events", "collisions", "crossings", "stale", "promoted", "grazing", "exits")


def package_at(ref: str):
    """``deltagas.md`` of git commit ``ref`` (its package imported as ``deltagas_<sha>``) and the commit's
    short hash; ValueError if git does not know ``ref``."""
    try:
        sha = subprocess.run(["git", "rev-parse", "--short=10", f"{ref}^{{commit}}"], cwd=ROOT, check=True,
                             capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError) as err:
        raise ValueError(f"--against: git does not know the commit {ref!r} in {ROOT}") from err
    name = f"deltagas_{sha}"
    base = Path(tempfile.gettempdir()) / "deltagas-versus"
    if not (base / name / "__init__.py").exists():
        base.mkdir(exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=base))
        archive = subprocess.run(["git", "archive", "--format=tar", f"--prefix={name}/", f"{sha}:deltagas"],
                                 cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(tmp)], input=archive, check=True)
        (tmp / name).rename(base / name)  # atomic: a half-written copy is never imported
        tmp.rmdir()
    if str(base) not in sys.path:
        sys.path.insert(0, str(base))
    return importlib.import_module(f"{name}.md"), sha


def _row(spec):
    try:
        d, n, phi, model = spec.split(":")
        out = (int(d), int(float(n)), float(phi), model)
    except ValueError:
        raise SystemExit(f"--rows: {spec!r} is not d:N:phi:model (e.g. 3:32000:0.25:elastic)") from None
    if out[0] not in (2, 3) or model not in MODELS:
        raise SystemExit(f"--rows: {spec!r}: d must be 2 or 3 and the model one of {', '.join(MODELS)}")
    return out


def compare(engines, rounds, chunk):
    """Time ``engines`` (name -> engine) in alternating chunks of ``chunk`` events; per engine: collisions
    per CPU second over all rounds and per round."""
    names = list(engines)
    cpu = dict.fromkeys(names, 0.0)
    coll = dict.fromkeys(names, 0)
    per = {k: [] for k in names}
    other = []
    for r in range(rounds):
        for k in (names if r % 2 == 0 else names[::-1]):
            e = engines[k]
            c0 = e.counters["collisions"]
            b0, t0, w0 = _busy_seconds(), time.process_time(), time.perf_counter()
            e.run(events=chunk)
            dt, wall = time.process_time() - t0, time.perf_counter() - w0
            other.append(max(0.0, (_busy_seconds() - b0 - dt) / wall))
            dc = e.counters["collisions"] - c0
            cpu[k] += dt
            coll[k] += dc
            per[k].append(dc / dt)
    return {k: {"collisions_per_s": coll[k] / cpu[k], "per_round": per[k]} for k in names}, max(other)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--against", required=True, help="git commit (hash, branch, tag) of the baseline engine")
    p.add_argument("--rows", default=None, help="comma-separated d:N:phi:model (default: the target rows)")
    p.add_argument("--rounds", type=int, default=8, help="rounds of one chunk per engine (default 8)")
    p.add_argument("--chunk", type=float, default=5e5, help="events per chunk (default 5e5)")
    p.add_argument("--warm", type=float, default=4.0, help="warm-up events per particle (default 4)")
    p.add_argument("--tuning", action="append", default=[], metavar="NAME=VALUE",
                   help="lists-engine tuning of this tree's engine (shell, ahead, calendar, bucket_events, prefetch)")
    p.add_argument("--control", action="store_true",
                   help="a second engine of the baseline in the same rounds: its ratio to the first is the noise "
                        "floor of the comparison")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", default=None, help="write the rows to this JSON file")
    a = p.parse_args(argv)
    if a.rounds < 1 or a.chunk < 1:
        raise SystemExit("--rounds and --chunk must be >= 1")
    rows = [_row(s) for s in a.rows.split(",")] if a.rows else QUICK
    tuning = {}
    for t in a.tuning:
        k, _, v = t.partition("=")
        tuning[k] = _value(v)
    try:
        old, sha = package_at(a.against)
    except ValueError as err:
        raise SystemExit(str(err)) from None
    print(f"deltagas.md, this tree against {a.against} ({sha}) in one process: {a.rounds} rounds of "
          f"{a.chunk:.3g} events per engine, CPU-time rates (one core)"
          + (f"; this tree's tuning {tuning}" if tuning else ""))
    print(f"{'d':>2} {'phi':>5} {'N':>8} {'model':>7} {'old coll/s':>11} {'new coll/s':>11} {'ratio':>6} "
          f"{'control':>7} {'other':>5} {'same':>5}  ratio per round")
    out = []
    for d, n, phi, model in rows:
        alpha = MODELS[model]
        delta = _delta(alpha, d)
        conf = random_configuration(n, phi, d, seed=a.seed, melt=2)
        engines = {"old": old.EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine="lists"),
                   "new": EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine="lists",
                                                           **tuning)}
        if a.control:
            engines["control"] = old.EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine="lists")
        for e in engines.values():
            e.run(events=int(a.warm * e.n))
            e.sort()
        got, other = compare(engines, a.rounds, int(a.chunk))
        eo, en = engines["old"], engines["new"]
        same = (all(eo.counters.get(c) == en.counters.get(c) for c in EVENT_COUNTERS)
                and np.array_equal(eo.positions, en.positions)
                and np.array_equal(eo.velocities, en.velocities))
        ratio = got["new"]["collisions_per_s"] / got["old"]["collisions_per_s"]
        control = got["control"]["collisions_per_s"] / got["old"]["collisions_per_s"] if a.control else None
        rounds = [x / y for x, y in zip(got["new"]["per_round"], got["old"]["per_round"])]
        print(f"{d:>2} {phi:>5.2f} {conf.n:>8d} {model:>7} {got['old']['collisions_per_s']:>11.4g} "
              f"{got['new']['collisions_per_s']:>11.4g} {ratio:>6.3f} {'' if control is None else f'{control:.3f}':>7} "
              f"{other:>5.2f} {str(same):>5}  "
              + " ".join(f"{x:.3f}" for x in rounds), flush=True)
        out.append({"dim": d, "n": conf.n, "phi": phi, "model": model, "alpha": alpha, "old": got["old"],
                    "new": got["new"], "ratio": ratio, "ratio_per_round": rounds, "control_ratio": control,
                    "other_cores": other, "same_trajectory": bool(same)})
        del engines, conf
    if a.json:
        write_json(a.json, run_record("benchmarks/md_versus.py", vars(a), against=sha, rows=out))
    return out


if __name__ == "__main__":
    main()
