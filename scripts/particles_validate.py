"""Long checks of deltagas.particles; numbers quoted in docs/particles.md.

    python scripts/particles_validate.py chi [--alpha A] [--out results/particles]  chi_contact from g(r) beside chi
                                                      from the collision frequency and the virial, and the EOS
    python scripts/particles_validate.py contact                                 the contact extrapolation: window
                                                      and degree against chi from the collision frequency
    python scripts/particles_validate.py distribution                            DSMC (and MD) velocity distributions
    python scripts/particles_validate.py report                                  markdown tables of the records

Every point is written to ``<out>/<command>/<point>.json`` as soon as it is done, and points already there are
skipped, so a command can be continued in several holds of the CPU lock.  Runs are sequential (one core).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere, without installing

from deltagas.io import run_record, write_json

CHI_POINTS = [(1.0, d, phi) for d in (2, 3) for phi in (0.1, 0.2, 0.3, 0.4)] + \
             [(0.8, 2, phi) for phi in (0.1, 0.2, 0.3, 0.4)]
DIST_POINTS = [("dsmc", a, d) for a in (0.8, 0.5, 0.9) for d in (2, 3)] + [("md", 0.8, 2)]


def _me(x):
    return {"mean": x.mean, "err": x.err}


def chi(args):
    from deltagas.md import run_steady
    from deltagas.particles.structure import StructureObserver

    for alpha, dim, phi in CHI_POINTS:
        if args.alpha is not None and alpha != args.alpha:
            continue
        path = Path(args.out) / "chi" / f"a{alpha:g}_d{dim}_phi{phi:g}.json"
        if path.exists():
            continue
        t0 = time.perf_counter()
        ob = StructureObserver()
        r = run_steady(alpha, phi, args.n, dim, seed=args.seed, samples=args.samples, observers=[ob])
        s = ob.result()
        ref = s.compare(r)
        s.write(path.with_suffix(""), formats=("png",))
        row = {"alpha": alpha, "dim": dim, "phi": phi, "n": args.n, "samples": args.samples,
               "chi_contact": _me(s.chi_contact), "chi_nu": _me(r.chi), "chi_virial": _me(r.chi_virial),
               "chi_eos": ref["chi_eos"], "sigmas_nu": ref["chi_collision_frequency_sigmas"],
               "sigmas_virial": ref["chi_virial_sigmas"], "S_k_min": s.k[1] if len(s.k) > 1 else None,
               "S_low_k": s.S[1:4], "wall_s": time.perf_counter() - t0, "md_wall_s": r.wall_s}
        write_json(path, run_record("scripts/particles_validate.py chi", vars(args), result=row))
        print(f"alpha={alpha} d={dim} phi={phi}: chi_contact={s.chi_contact:.5f} chi_nu={r.chi:.5f} "
              f"chi_virial={r.chi_virial:.5f} eos={ref['chi_eos']:.5f} ({ref['chi_collision_frequency_sigmas']:+.1f} "
              f"sigma) [{row['wall_s']:.0f} s]", flush=True)


def contact(args):
    """Elastic disks at phi = 0.2, 0.4 (N = 2000, 6000 configurations): g(sigma+) by every (window, degree)
    beside chi from the collision frequency -- the table behind the default ContactFit."""
    import numpy as np

    from deltagas.md import run_steady
    from deltagas.particles.structure import ContactFit, StructureBins, StructureObserver
    from deltagas.stats import block_average

    for phi in (0.2, 0.4):
        path = Path(args.out) / "contact" / f"phi{phi:g}.json"
        if path.exists():
            continue
        ob = StructureObserver(StructureBins(r_max=1.5, contact=ContactFit(window=0.3, dr=0.0025, degree=2),
                                             sk_configurations=1, k_points=100, k_max=2.0, k_bins=5))
        r = run_steady(1.0, phi, args.n, 2, seed=7, samples=6000, observers=[ob])
        rows = []
        for w in (0.05, 0.1, 0.15, 0.2, 0.3):
            m = int(round(w / 0.0025))
            for deg in (1, 2, 3, 4):
                c = ContactFit(window=w, dr=0.0025, degree=deg).coefficients(ob.gc[:, :m], ob.c_edges[:m + 1], 1.0, 2)
                b = block_average(c[:, 0], 16)
                rows.append({"window": w, "degree": deg, "g_contact": _me(b),
                             "sigmas": (b.mean - r.chi.mean) / float(np.hypot(b.err, r.chi.err))})
                print(f"phi={phi} window={w} degree={deg}: {b.mean:.5f} +- {b.err:.5f} "
                      f"({rows[-1]['sigmas']:+.1f} sigma from chi_nu = {r.chi.mean:.5f} +- {r.chi.err:.5f})", flush=True)
        write_json(path, run_record("scripts/particles_validate.py contact", vars(args),
                                    result={"phi": phi, "chi_nu": _me(r.chi), "rows": rows}))


def distribution(args):
    from deltagas.dsmc import steady
    from deltagas.md import run_steady
    from deltagas.particles.distribution import MDDistribution, VelocityDistribution, default_theories

    theories = default_theories()
    for kind, alpha, dim in DIST_POINTS:
        path = Path(args.out) / "distribution" / f"{kind}_a{alpha:g}_d{dim}.json"
        if path.exists():
            continue
        t0 = time.perf_counter()
        if kind == "dsmc":
            r = steady(alpha, dim, n=100_000, replicas=2, seed=args.seed, distribution=True, threads=1)
            d = VelocityDistribution.from_dict(r.distribution)
            extra = {"a2_run": _me(r.a2), "a3_run": _me(r.a3), "a2_theory": r.theory["a2"]}
        else:
            ob = MDDistribution()
            r = run_steady(alpha, 0.02, 10_000, dim, seed=args.seed, samples=2000, observers=[ob])
            d = ob.result()
            extra = {"a2_run": _me(r.a2), "a2_theory": r.theory["a2"], "phi": 0.02}
        files = d.write(path.with_suffix(""), theories, ("png", "pdf"))
        row = {"kind": kind, "alpha": alpha, "dim": dim, "samples": d.samples, "a2": _me(d.a2), "a3": _me(d.a3),
               "verdict": {w: d.verdict(theories, w) for w in ("speed", "component")}, "files": [str(f) for f in files],
               "wall_s": time.perf_counter() - t0, **extra}
        write_json(path, run_record("scripts/particles_validate.py distribution", vars(args), result=row))
        v = row["verdict"]["speed"]
        print(f"{kind} alpha={alpha} d={dim}: {d.samples:.3g} velocities, tail to c = {v['tail_reach']:.2f}; "
              + "; ".join(f"{k}: 3 sigma from {c['c_3sigma']}, 10 % from {c['c_10pct']}" for k, c in v["curves"].items())
              + f" [{row['wall_s']:.0f} s]", flush=True)


def report(args):
    out = Path(args.out)
    rows = [json.loads(p.read_text())["result"] for p in sorted((out / "chi").glob("*.json"))]
    if rows:
        print("| d | alpha | phi | N | chi_contact (g(sigma+)) | chi from nu | chi from virial | chi (EOS) | "
              "(contact - nu) / err |")
        print("|---|---|---|---|---|---|---|---|---|")
        for r in sorted(rows, key=lambda r: (r["dim"], -r["alpha"], r["phi"])):
            f = lambda m: f"{m['mean']:.5f} ± {m['err']:.5f}"  # noqa: E731
            print(f"| {r['dim']} | {r['alpha']:g} | {r['phi']:g} | {r['n']} | {f(r['chi_contact'])} | {f(r['chi_nu'])} | "
                  f"{f(r['chi_virial'])} | {r['chi_eos']:.5f} | {r['sigmas_nu']:+.1f} |")
    rows = [json.loads(p.read_text())["result"] for p in sorted((out / "distribution").glob("*.json"))]
    if rows:
        print()
        print("| run | alpha | d | velocities | a2 | a3 | tail reach (speed) | curve | 3 sigma off from c | "
              "10 % off from c | rel. dev. at c = 2, 3, 3.5 |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            v = r["verdict"]["speed"]
            for k, c in v["curves"].items():
                at = ", ".join(f"{x['rel']:+.3f}" for x in c["rel_at"].values())
                print(f"| {r['kind']} | {r['alpha']:g} | {r['dim']} | {r['samples']:.3g} | {r['a2']['mean']:.5f} | "
                      f"{r['a3']['mean']:.5f} | {v['tail_reach']:.2f} | {k} | {c['c_3sigma']} | {c['c_10pct']} | {at} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", choices=("chi", "contact", "distribution", "report"))
    ap.add_argument("--out", default="results/particles")
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--samples", type=int, default=4000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--alpha", type=float, default=None, help="chi: only the points of this alpha (default all)")
    args = ap.parse_args()
    {"chi": chi, "contact": contact, "distribution": distribution, "report": report}[args.what](args)


if __name__ == "__main__":
    main()
