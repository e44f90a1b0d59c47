"""Long validations of the event-driven MD (deltagas.md); numbers quoted in docs/md.md.

    python scripts/md_validate.py eos        [--out results/md]   elastic disks/spheres: Z vs Henderson/CS, nu vs Enskog
    python scripts/md_validate.py dilute                          Delta-model, phi = 0.01, 0.02, d = 2: Delta*_st vs theory
    python scripts/md_validate.py density                         Delta-model T_st (Delta*_st) at phi = 0.05 ... 0.4
    python scripts/md_validate.py viscosity                       eta of the steady state at phi = 0.05 from the current
    python scripts/md_validate.py report                          markdown tables of the records in --out

Each writes ``<out>/<name>.json`` (with the run record) and prints a table.  ``--quick`` shrinks every run
~10x for a smoke test.  Runs are sequential (one core).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from deltagas.io import run_record, write_json
from deltagas.md import run_steady, run_viscosity


def _me(x):
    return {"mean": x.mean, "err": x.err}


def eos(args):
    rows = []
    for dim, phis, n in ((2, (0.1, 0.2, 0.3, 0.4, 0.5), 2000), (3, (0.1, 0.2, 0.3, 0.4, 0.45), 2000)):
        for phi in phis:
            r = run_steady(1.0, phi, n // args.shrink, dim, seed=args.seed, equilibration=200 / args.shrink,
                           samples=max(64, 4000 // args.shrink), sample_every=1.0, blocks=16)
            row = {"dim": dim, "phi": phi, "n": r.n, "Z": _me(r.Z), "Z_eos": r.theory["Z_eos"],
                   "Z_dev": r.Z.mean / r.theory["Z_eos"] - 1, "chi_nu": _me(r.chi), "chi_virial": _me(r.chi_virial),
                   "chi_eos": r.theory["chi_eos"], "nu": _me(r.collision_frequency),
                   "nu_enskog": r.theory["collision_frequency_enskog"],
                   "nu_dev": r.collision_frequency.mean / r.theory["collision_frequency_enskog"] - 1,
                   "collisions": r.collisions, "wall_s": r.wall_s}
            rows.append(row)
            print(f"d={dim} phi={phi:<5} N={r.n:5d}  Z={r.Z:.5f}  eos={r.theory['Z_eos']:.5f} "
                  f"({100 * row['Z_dev']:+.2f}%)  chi_nu={r.chi:.4f} chi_P={r.chi_virial:.4f} chi_eos={r.theory['chi_eos']:.4f} "
                  f"nu/nu_E-1={100 * row['nu_dev']:+.2f}%  [{r.wall_s:.0f}s]", flush=True)
    return rows


def dilute(args):
    rows = []
    for alpha in (0.8, 0.9):
        for phi in (0.01, 0.02):
            r = run_steady(alpha, phi, 4000 // args.shrink, 2, seed=args.seed, equilibration=300 / args.shrink,
                           samples=max(64, 4000 // args.shrink), sample_every=1.0, blocks=16)
            th = r.theory["delta_star"]
            row = {"alpha": alpha, "phi": phi, "n": r.n, "delta_star": _me(r.delta_star), "theory": th,
                   "dev": r.delta_star.mean / th - 1, "T": _me(r.T), "T_theory": r.theory["T"], "a2": _me(r.a2),
                   "a2_theory": r.theory["a2"], "chi": _me(r.chi), "Z": _me(r.Z), "wall_s": r.wall_s}
            rows.append(row)
            print(f"alpha={alpha} phi={phi} N={r.n}  Delta*_st={r.delta_star:.5f}  theory={th:.5f} "
                  f"({100 * row['dev']:+.2f}%)  a2={r.a2:.4f} (theory {r.theory['a2']:.4f})  [{r.wall_s:.0f}s]", flush=True)
    return rows


def density(args):
    rows = []
    for alpha in (0.8, 0.9):
        for phi in (0.05, 0.1, 0.2, 0.3, 0.4):
            r = run_steady(alpha, phi, 2000 // args.shrink, 2, seed=args.seed, equilibration=300 / args.shrink,
                           samples=max(64, 3000 // args.shrink), sample_every=1.0, blocks=16)
            row = {"alpha": alpha, "phi": phi, "n": r.n, "T": _me(r.T), "T_theory": r.theory["T"],
                   "T_ratio": r.T.mean / r.theory["T"], "delta_star": _me(r.delta_star),
                   "delta_star_theory": r.theory["delta_star"], "a2": _me(r.a2), "a2_theory": r.theory["a2"],
                   "Z": _me(r.Z), "Z_enskog": r.theory["Z_enskog"], "chi_nu": _me(r.chi), "chi_virial": _me(r.chi_virial),
                   "chi_eos": r.theory["chi_eos"], "wall_s": r.wall_s}
            rows.append(row)
            print(f"alpha={alpha} phi={phi:<4} N={r.n}  T_st={r.T:.5f}  dilute={r.theory['T']:.5f} "
                  f"(ratio {row['T_ratio']:.4f})  Delta*={r.delta_star:.5f}  a2={r.a2:.4f}  Z={r.Z:.4f} "
                  f"(Enskog {r.theory['Z_enskog']:.4f})  chi_nu={r.chi:.4f} chi_P={r.chi_virial:.4f} "
                  f"chi_eos={r.theory['chi_eos']:.4f}  [{r.wall_s:.0f}s]", flush=True)
    return rows


def viscosity(args):
    rows = []
    for alpha in args.alphas:
        r = run_viscosity(alpha, 0.05, args.n // args.shrink, 2, seed=args.seed, decays=args.decays / args.shrink,
                          modes=tuple(args.modes), equilibration=200 / args.shrink,
                          blocks=16 if args.shrink == 1 else 4, progress=True)
        row = {"alpha": alpha, "phi": 0.05, "n": r.n, "eta_bar": _me(r.eta_bar), "eta": _me(r.eta),
               "eta_bar_k": r.eta_bar_k, "k": r.k, "k_lambda": [k * r.mean_free_path for k in r.k],
               "eta_k": r.eta_k, "eta_k_err": r.eta_k_err, "T": _me(r.T), "delta_star": _me(r.delta_star),
               "theory_eta_bar": r.theory["eta"], "theory_eta_bar_enskog": r.theory["eta_enskog"],
               "enskog_factor": r.theory["enskog_factor"], "collisions": r.collisions, "wall_s": r.wall_s}
        rows.append(row)
        print(r.table(), flush=True)
    return rows


def report(args):
    """Markdown tables of the JSON records in --out (as quoted in docs/md.md)."""
    out = Path(args.out)

    def rows(name):
        f = out / f"{name}.json"
        return json.loads(f.read_text())["rows"] if f.exists() else []

    def pm(x, digits=None):
        """mean ± err with two significant digits of the error."""
        m, e = x["mean"], x["err"]
        if not e > 0:
            return f"{m:.6g}"
        dec = max(0, 1 - int(math.floor(math.log10(e))))
        return f"{m:.{dec}f} ± {e:.{dec}f}"

    lines = []
    r = rows("eos")
    if r:
        lines += ["| d | φ | N | Z (MD) | Z (Henderson / CS) | dev. | χ from ν | χ from P | χ (EOS) | ν / (χ_EOS ν_B) − 1 |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for x in r:
            lines.append(f"| {x['dim']} | {x['phi']} | {x['n']} | {pm(x['Z'])} | {x['Z_eos']:.4f} | "
                         f"{100 * x['Z_dev']:+.2f} % | {pm(x['chi_nu'])} | {pm(x['chi_virial'])} | {x['chi_eos']:.4f} | "
                         f"{100 * x['nu_dev']:+.2f} % |")
        lines.append("")
    r = rows("dilute")
    if r:
        lines += ["| α | φ | N | Δ*_st (MD) | Δ*_st (theory) | dev. | a₂ (MD) | a₂ (theory) |", "|---|---|---|---|---|---|---|---|"]
        for x in r:
            lines.append(f"| {x['alpha']} | {x['phi']} | {x['n']} | {pm(x['delta_star'], 5)} | {x['theory']:.5f} | "
                         f"{100 * x['dev']:+.2f} % | {pm(x['a2'])} | {x['a2_theory']:.4f} |")
        lines.append("")
    r = rows("density")
    if r:
        lines += ["| α | φ | T_st / T_st(dilute) | Δ*_st | a₂ | Z (MD) | Z (Enskog + Δ term) | χ from ν | χ from P | χ (EOS) |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for x in r:
            t = {"mean": x["T"]["mean"] / x["T_theory"], "err": x["T"]["err"] / x["T_theory"]}
            lines.append(f"| {x['alpha']} | {x['phi']} | {pm(t)} | {pm(x['delta_star'], 5)} | {pm(x['a2'])} | {pm(x['Z'])} | "
                         f"{x['Z_enskog']:.4f} | {pm(x['chi_nu'])} | {pm(x['chi_virial'])} | {x['chi_eos']:.4f} |")
        lines.append("")
    r = rows("viscosity")
    if r:
        lines += ["| α | N | Δ*_st | η̄(k) at kλ = ... | η̄ = η/η₀(T), k → 0 | η̄_st (seed, dilute) | × Enskog factor |",
                  "|---|---|---|---|---|---|---|"]
        for x in r:
            ks = ", ".join(f"{e:.3f}({1000 * de / (x['eta']['mean'] / x['eta_bar']['mean']):.0f}) at {kl:.2f}"
                           for e, de, kl in zip(x["eta_bar_k"], x["eta_k_err"], x["k_lambda"]))
            lines.append(f"| {x['alpha']} | {x['n']} | {pm(x['delta_star'], 5)} | {ks} | {pm(x['eta_bar'], 3)} | "
                         f"{x['theory_eta_bar']:.4f} | {x['theory_eta_bar_enskog']:.4f} |")
        lines.append("")
    print("\n".join(lines))
    return lines


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("eos", "dilute", "density", "viscosity", "report"))
    p.add_argument("--out", default="results/md")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--quick", action="store_true", help="runs ~10x shorter (smoke test)")
    p.add_argument("--n", type=int, default=4000, help="viscosity: particles")
    p.add_argument("--decays", type=float, default=400, help="viscosity: run length in slowest decay times")
    p.add_argument("--modes", type=int, nargs="+", default=[1, 2, 3, 4], help="viscosity: wave numbers m")
    p.add_argument("--alphas", type=float, nargs="+", default=[1.0, 0.9, 0.8],
                   help="viscosity: alphas (1 = the elastic control of the method)")
    args = p.parse_args(argv)
    args.shrink = 10 if args.quick else 1
    if args.what == "report":
        return report(args)
    t0 = time.time()
    rows = {"eos": eos, "dilute": dilute, "density": density, "viscosity": viscosity}[args.what](args)
    rec = run_record(f"scripts/md_validate.py {args.what}", vars(args), wall_s=time.time() - t0, rows=rows)
    out = Path(args.out) / f"{args.what}{'_quick' if args.quick else ''}.json"
    write_json(out, rec)
    print(f"wrote {out} ({time.time() - t0:.0f} s)")
    return rec


if __name__ == "__main__":
    main()
