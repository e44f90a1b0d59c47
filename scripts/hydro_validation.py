"""Validation of deltagas.hydro: the numbers quoted in docs/hydro.md.

Parts (each prints a Markdown table; everything goes to OUT/validation.json):

  modes        transverse identity from the full operator, elastic textbook limit, alpha -> 1, sensitivity
               of the modes to mu, zeta_1 and z_T
  stability    verdict over alpha for d = 2, 3 (verified and printed formula sets)
  convergence  decay rates of small waves from the nonlinear solver against the linear modes, N = 8 ... 256
               (1-D) and 16 ... 64 (2-D oblique), with the observed orders; time-step order
  conservation mass / momentum / energy drifts of nonlinear 2-D runs
  compare      hydro vs linear theory for the shear, density and temperature waves of point 4 at
               alpha = 0.8, 0.9 (figures); the particle side is added when deltagas.dsmc provides it

Run:  python scripts/hydro_validation.py [--out results/hydro] [--parts modes,stability,...] [--quick]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from deltagas import DeltaModel  # noqa: E402
from deltagas._results import jsonable  # noqa: E402
from deltagas.hydro import (  # noqa: E402
    Closure,
    HydroSolver,
    WaveSetup,
    full_matrix,
    linear_modes,
    reference_state,
    stability_scan,
    stability_table,
    wave_comparison,
)


def md(rows, cols, fmt="{:.4g}"):
    out = ["| " + " | ".join(cols) + " |", "|" + "|".join("---" for _ in cols) + "|"]
    for r in rows:
        out.append("| " + " | ".join(fmt.format(r[c]) if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    return "\n".join(out)


# ------------------------------------------------------------------------------------ modes
def part_modes():
    res = {}
    rng = np.random.default_rng(0)
    worst = 0.0
    for dim in (2, 3):
        for a in (0.1, 0.5, 0.8, 0.9, 0.99):
            model = DeltaModel(a, 1.0, dim)
            cl = Closure(model)
            n, T = 1.0, cl.steady_temperature
            ref = reference_state(a, dim)
            for _ in range(5):
                kv = rng.normal(size=dim) * 0.1
                k = np.linalg.norm(kv)
                ev = np.linalg.eigvals(full_matrix(kv, ref))
                lam = -float(cl(n, T).eta) * k**2 / (model.mass * n) / math.sqrt(2 * T)
                d = np.sort(np.abs(ev - lam) / abs(lam))[: dim - 1]
                worst = max(worst, float(d.max()))
    res["transverse_max_rel_dev"] = worst
    print(f"transverse mode = -eta k^2/(m n): max relative deviation over 50 random wave vectors {worst:.2e}")
    # elastic textbook
    rows = []
    s2p = math.sqrt(2 * math.pi)
    for dim in (2, 3):
        lm = linear_modes(1.0, dim, [1e-3, 1e-2, 1e-1])
        # textbook dilute hard disks / spheres in units l, v0 = (2T/m)^(1/2): eta/(m n v0 l), kappa/(n v0 l)
        eta, kap = (1 / (2 * s2p), 2 / s2p) if dim == 2 else (5 / (16 * s2p), 75 / (64 * s2p))
        gamma = (dim + 2) / dim
        chi = kap / ((dim + 2) / 2)
        Gam = 0.5 * (2 * (dim - 1) / dim * eta + (gamma - 1) * chi)
        for i, k in enumerate(lm.k):
            s = lm.eigenvalues["sound+"][i]
            h = lm.eigenvalues["heat"][i]
            rows.append({"d": dim, "k": float(k), "c_s": float(s.imag / k), "textbook c_s": math.sqrt(gamma / 2),
                         "Gamma": float(-s.real / k**2), "textbook Gamma": Gam,
                         "chi": float(-h.real / k**2), "textbook chi": chi})
    print("\nelastic gas (alpha = 1): exact eigenvalues / k, / k^2 against the textbook O(k^2) forms (reduced units)")
    print(md(rows, list(rows[0])))
    res["elastic"] = rows
    # alpha -> 1
    rows = []
    el = linear_modes(1.0, 2, [0.05])
    for eps in (1e-1, 1e-2, 1e-3, 1e-4):
        lm = linear_modes(1 - eps, 2, [1e-5, 0.05])
        rows.append({"1-alpha": eps, "z_T": lm.reference.z_T,
                     "|d lambda| at k=0.05": float(max(abs(lm.eigenvalues[n][1] - el.eigenvalues[n][0])
                                                         for n in ("shear", "sound+", "heat"))),
                     "c(k=1e-5)": float(lm.eigenvalues["sound+"][0].imag / 1e-5)})
    print("\nalpha -> 1 (d = 2): z_T -> 0, modes at fixed k -> elastic; sound isothermal for k << z_T")
    print(md(rows, list(rows[0])))
    res["alpha_to_one"] = rows
    # sensitivity: drop mu, zeta_1, or use the partial derivative in z_T
    from dataclasses import replace

    from deltagas import FirstSonine

    rows = []
    for dim in (2, 3):
        for a in (0.5, 0.9):
            ref = reference_state(a, dim)
            zt_partial = -0.5 * float(FirstSonine().zeta0_bar_partials(a, ref.delta_star, {"a2": ref.a2}, dim)[0])
            variants = {"mu = 0": replace(ref, M=0.0), "zeta1 = 0": replace(ref, b=2.0 / dim),
                        "z_T partial": replace(ref, z_T=zt_partial)}
            for k in (0.05, 0.2):
                base = {n: complex(linear_modes(None, dim, np.geomspace(1e-4, k, 40), reference=ref).eigenvalues[n][-1])
                        for n in ("sound+", "heat")}
                row = {"d": dim, "alpha": a, "k": k}
                for name, r2 in variants.items():
                    lm2 = linear_modes(None, dim, np.geomspace(1e-4, k, 40), reference=r2)
                    row[name] = float(max(abs(lm2.eigenvalues[n][-1] - base[n]) / abs(base[n]) for n in base))
                rows.append(row)
    print("\nrelative change of the sound/heat eigenvalues when one ingredient is dropped")
    print(md(rows, list(rows[0])))
    res["sensitivity"] = rows
    return res


# -------------------------------------------------------------------------------- stability
def part_stability():
    res = {}
    for formulas in ("verified", "seed"):
        for dim in (2, 3):
            rows = stability_scan(dim, formulas=formulas)
            print(f"\nlinear stability, d = {dim}, {formulas} formulas (k l in [1e-4, 1])")
            print(stability_table(rows))
            # heat mode: its least negative value over k
            extra = []
            for r in rows:
                if r.alpha == 1.0:
                    continue
                lm = linear_modes(r.alpha, dim, formulas=formulas)
                h = lm.eigenvalues["heat"].real
                i = int(np.argmax(h))
                extra.append({"alpha": r.alpha, "heat max Re": float(h[i]), "at k": float(lm.k[i]),
                              "z_T": lm.reference.z_T})
            print(md(extra, list(extra[0])))
            res[f"d{dim}_{formulas}"] = {"rows": [r.as_dict() for r in rows], "heat": extra}
    return res


# ------------------------------------------------------------------------------ convergence
def _rate_err(cfg, mode):
    r = HydroSolver(cfg).run()
    m = r.summary["probes"][0]["modes"][mode]
    return m["rel_err_rate"], m.get("rel_err_frequency"), r.steps


def part_convergence(quick=False):
    res = {}
    Ns = (8, 16, 32, 64, 128) if quick else (8, 16, 32, 64, 128, 256)
    rows = []
    for dim in (2, 3):
        for alpha in (0.8, 0.9):
            for mode in ("shear", "sound+", "heat"):
                errs, ferrs = [], []
                for N in Ns:
                    cfg = {"model": {"alpha": alpha, "dim": dim}, "domain": {"cells": [N], "length": [32.0]},
                           "initial": {"waves": [{"kind": mode, "mode": [1], "amplitude": 1e-5}]},
                           "time": {"t_end": 20.0, "output_every": 20.0}}
                    e, f, _ = _rate_err(cfg, mode)
                    errs.append(e)
                    ferrs.append(f)
                orders = [math.log2(abs(errs[i] / errs[i + 1])) for i in range(len(Ns) - 1)]
                row = {"d": dim, "alpha": alpha, "mode": mode}
                for N, e in zip(Ns, errs):
                    row[f"N={N}"] = e
                row["orders"] = " ".join(f"{o:.2f}" for o in orders)
                if mode == "sound+":
                    row["freq err (finest)"] = ferrs[-1]
                    row["freq orders"] = " ".join(f"{math.log2(abs(ferrs[i] / ferrs[i + 1])):.2f}"
                                                  for i in range(len(Ns) - 1))
                rows.append(row)
                print(row, flush=True)
    res["1d"] = rows
    print("\n1-D (L = 32 l, k l = 0.196, amplitude 1e-5): relative error of the decay rate, observed orders")
    print(md(rows, ["d", "alpha", "mode"] + [f"N={N}" for N in Ns] + ["orders"], "{:+.3e}"))
    # 2-D oblique waves
    rows2 = []
    for mode in ("shear", "sound+", "heat"):
        errs = []
        Ns2 = (16, 32, 64) if not quick else (16, 32)
        for N in Ns2:
            cfg = {"model": {"alpha": 0.9, "dim": 2}, "domain": {"cells": [N, N], "length": [32.0, 32.0]},
                   "initial": {"waves": [{"kind": mode, "mode": [1, 1], "amplitude": 1e-5}]},
                   "time": {"t_end": 15.0, "output_every": 15.0}}
            errs.append(_rate_err(cfg, mode)[0])
        row = {"mode": mode}
        for N, e in zip(Ns2, errs):
            row[f"N={N}x{N}"] = e
        row["orders"] = " ".join(f"{math.log2(abs(errs[i] / errs[i + 1])):.2f}" for i in range(len(errs) - 1))
        rows2.append(row)
    print("\n2-D oblique wave k = 2 pi (1, 1)/32 (alpha = 0.9, d = 2)")
    print(md(rows2, list(rows2[0]), "{:+.3e}"))
    res["2d"] = rows2
    # time-step order at fixed grid (heat mode, the stiffest)
    rows3 = []
    base = {"model": {"alpha": 0.8, "dim": 2}, "domain": {"cells": [64], "length": [32.0]},
            "initial": {"waves": [{"kind": "heat", "mode": [1], "amplitude": 1e-5}]},
            "time": {"t_end": 20.0, "output_every": 20.0}}
    s = HydroSolver(base)
    _, prim = s.rhs(s.U, 0.0)
    lim, _ = s.stability_limit(prim)
    ref_err = _rate_err(dict(base, time=dict(base["time"], dt=lim / 16)), "heat")[0]
    for f in (1, 2, 4, 8):
        e = _rate_err(dict(base, time=dict(base["time"], dt=lim / f)), "heat")[0]
        rows3.append({"dt/dt_limit": 1 / f, "rate err": e, "minus finest": e - ref_err})
    print("\ntime-step convergence (heat mode, N = 64): error relative to dt_limit/16")
    print(md(rows3, list(rows3[0]), "{:+.3e}"))
    res["dt"] = rows3
    return res


# ----------------------------------------------------------------------------- conservation
def part_conservation():
    rows = []
    for label, model, state in (("alpha=0.8, d=3", {"alpha": 0.8, "dim": 3}, {}),
                                ("elastic, d=2", {"alpha": 1.0, "delta": 0.0, "dim": 2}, {"temperature": 1.0})):
        cfg = {"model": model, "state": state, "domain": {"cells": [48, 48], "length": [96.0, 96.0]},
               "initial": {"noise": 0.2, "noise_modes": 3, "seed": 1}, "time": {"t_end": 150.0, "output_every": 150.0}}
        t0 = time.perf_counter()
        r = HydroSolver(cfg).run()
        S = r.series
        rows.append({"run": label, "steps": r.steps, "wall s": time.perf_counter() - t0,
                     "max |dM|/M": float(np.max(np.abs(S[:, 1] / S[0, 1] - 1))),
                     "max |dPx|/M v0": float(np.max(np.abs(S[:, 2] - S[0, 2])) / S[0, 1]),
                     "max |dPy|/M v0": float(np.max(np.abs(S[:, 3] - S[0, 3])) / S[0, 1]),
                     "max |dE|/E": float(np.max(np.abs(S[:, 4] / S[0, 4] - 1))),
                     "n range": f"{S[:, 5].min():.3f}-{S[:, 6].max():.3f}",
                     "T/T_ref range": f"{S[:, 7].min():.3f}-{S[:, 8].max():.3f}"})
    print("\nconservation in nonlinear 2-D runs (48 x 48, 20 % random initial perturbation)")
    print(md(rows, list(rows[0]), "{:.3g}"))
    return {"rows": rows}


# ---------------------------------------------------------------------------------- compare
def part_compare(out: Path):
    rows = []
    res = {}
    for alpha in (0.8, 0.9):
        for kind in ("shear", "density", "temperature"):
            s = WaveSetup(alpha, kind, length=32.0, amplitude=0.02)
            r = wave_comparison(s, cells=64, figure=out / f"compare_{kind}_alpha{alpha:g}.png")
            res[f"{kind}_{alpha}"] = {"fits": r["hydro"]["fits"], "linear": r["linear_eigenvalues"],
                                      "max_dev": r["hydro_max_deviation_from_linear"]}
            for mode, f in r["hydro"]["fits"].items():
                lam = r["linear_eigenvalues"][mode]
                rows.append({"alpha": alpha, "wave": kind, "mode": mode, "linear rate": lam[0],
                             "hydro rate": f["rate"], "+-": f["rate_err"], "linear freq": lam[1],
                             "hydro freq": f["frequency"]})
    print("\npoint 4, hydrodynamic side: waves of amplitude 0.02 in a box of 32 l (k l = 0.196), 64 cells "
          "(particles: scripts/hydro_dsmc_comparison.py)")
    print(md(rows, list(rows[0]), "{:+.5g}"))
    res["rows"] = rows
    return res


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/hydro")
    p.add_argument("--parts", default="modes,stability,convergence,conservation,compare")
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    res = {}
    if (out / "validation.json").exists():  # keep the parts not rerun
        import json

        res = json.loads((out / "validation.json").read_text())
    t0 = time.perf_counter()
    for part in a.parts.split(","):
        print(f"\n===== {part} =====", flush=True)
        t = time.perf_counter()
        if part == "modes":
            res[part] = part_modes()
        elif part == "stability":
            res[part] = part_stability()
        elif part == "convergence":
            res[part] = part_convergence(a.quick)
        elif part == "conservation":
            res[part] = part_conservation()
        elif part == "compare":
            res[part] = part_compare(out)
        else:
            raise SystemExit(f"unknown part {part}")
        print(f"[{part}: {time.perf_counter() - t:.1f} s]", flush=True)
    res["wall_s"] = time.perf_counter() - t0
    from deltagas.io import write_json

    write_json(out / "validation.json", jsonable(res))
    print(f"\nwrote {out / 'validation.json'} ({res['wall_s']:.0f} s)")


if __name__ == "__main__":
    main()
