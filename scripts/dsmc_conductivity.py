"""kappa_bar_st and mu_bar_st by the slab DSMC, as a resumable campaign (every design point and every k = 0
gap run is a job of the results store; a re-run skips the finished ones, so a long production run can be
spread over several sessions).

Run:  python scripts/dsmc_conductivity.py --points 0.8,2 0.9,2 [--replicas 64] [--kicks 4] [--out results/heat]
      [--design star|quick] [--workers 2] [--analyse-only]

``--design star`` (the default) runs each (alpha, d) with the full campaign's design for it
(``CAMPAIGNS["full"]["heat"]`` of :mod:`deltagas.campaigns.validate`; :data:`HEAT_STAR` where the campaign has
none), and the replicas, waves and gap settings default to the campaign's, so the jobs are the campaign's and
share its records.

Writes OUT/conductivity.json (every ConductivityResult without the series), OUT/conductivity.md (the tables
and the verdict) and OUT/figures/conductivity_extrapolation.{png,pdf,csv}.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from deltagas.campaigns import run_sweep  # noqa: E402
from deltagas.campaigns.store import Store  # noqa: E402
from deltagas.campaigns.validate import (CAMPAIGNS, HEAT_QUICK, HEAT_STAR, _heat_summary, analyse_heat,  # noqa: E402
                                         heat_jobs, heat_verdict)
from deltagas.io import atomic_write_text, run_record, write_json  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", nargs="+", default=["0.8,2"], help="alpha,d pairs")
    p.add_argument("--design", choices=("star", "quick"), default="star")
    full = CAMPAIGNS["full"]["heat"]
    p.add_argument("--replicas", type=int, default=full["replicas"])
    p.add_argument("--kicks", type=int, default=full["kicks"], help="waves per replica and kind (times the point's factor)")
    p.add_argument("--gap-n", type=int, default=full["gap"]["n"])
    p.add_argument("--gap-replicas", type=int, default=full["gap"]["replicas"])
    p.add_argument("--gap-kicks", type=int, default=full["gap"]["kicks"])
    p.add_argument("--seed", type=int, default=full["seed"])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="results/heat")
    p.add_argument("--analyse-only", action="store_true", help="analyse what the store holds")
    a = p.parse_args(argv)
    pts = {}
    for s in a.points:
        alpha, dim = s.split(",")
        key = (float(alpha), int(dim))
        pts[key] = full["points"].get(key, HEAT_STAR) if a.design == "star" else HEAT_QUICK
    spec = {"points": pts, "replicas": a.replicas, "kicks": a.kicks, "seed": a.seed,
            "gap": {"n": a.gap_n, "replicas": a.gap_replicas, "kicks": a.gap_kicks}}
    heat, gap = heat_jobs(spec)
    out = Path(a.out)
    store = Store(out / "store")
    t0 = time.perf_counter()
    if not a.analyse_only:
        res = run_sweep(gap + heat, store, max_workers=a.workers)
        print(f"sweep: {res.ran} run, {res.skipped} reused, failures {res.failures}; {time.perf_counter() - t0:.0f} s",
              flush=True)
    recs_h = [r for r in (store.read(j) for j in heat) if r is not None]
    recs_g = [r for r in (store.read(j) for j in gap) if r is not None]
    comps, results = analyse_heat(recs_h, recs_g)
    lines = []
    for r in results:
        lines += ["```", r.table(), "```", ""]
    lines += heat_verdict(results)
    text = "\n".join(lines)
    print(text)
    atomic_write_text(out / "conductivity.md", text + "\n")
    write_json(out / "conductivity.json", run_record("scripts/dsmc_conductivity.py", spec,
                                                     results=[_heat_summary(r) for r in results],
                                                     comparisons=[c.as_dict() for c in comps]))
    if results:
        from deltagas.dsmc.figures import conductivity_extrapolation_figure

        conductivity_extrapolation_figure(results, out / "figures", ("png", "pdf"), name="conductivity_extrapolation")
    print(f"{len(recs_h)} of {len(heat)} heat runs and {len(recs_g)} of {len(gap)} gap runs in the store")


if __name__ == "__main__":
    main()
