#!/usr/bin/env python
"""Full DSMC validation of deltagas (long; the numbers of docs/dsmc.md come from here).

    python scripts/dsmc_validate.py [--out results/dsmc] [--only steady,elastic,hcs,relax,viscosity]
                                    [--quick] [--redo]

Sections (each writes ``<out>/<section>.json`` atomically, with parameters, seeds and the version, and is
skipped on a later call if that file exists, unless ``--redo``):

* ``steady``    d = 2 and 3, alpha = 0.5 ... 0.95: Delta*_st, a2,st, a3, T_st, collision moments vs theory;
* ``elastic``   alpha = 1, Delta = 0 (d = 2, 3): T conservation, a2 -> 0, collision frequency vs Boltzmann;
* ``hcs``       Delta = 0 (d = 2, 3): Haff's law, a2 vs the first-Sonine (van Noije-Ernst) value;
* ``relax``     homogeneous hydrodynamics, alpha = 0.9 and 0.7: six relaxation runs each, their collapse
                onto one a2(Delta*) and the normal solution (figure + CSV);
* ``viscosity`` shear-wave eta_bar: alpha = 1 and 0.9 on a star design in (k l, dx, dt) extrapolated to
                zero; alpha = 0.5, 0.7, 0.8, 0.95 at two k, extrapolated in k with the dx, dt slopes of
                alpha = 0.9;
* ``viscosity_small_k`` two more k (k l = 0.1, 0.15) for alpha = 1 and 0.9 and their star fits redone;
* the figure ``dsmc_vs_theory`` (png, pdf, csv) from whatever sections exist.

``--quick`` shrinks everything (minutes) for a smoke test of the script itself.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from deltagas import dsmc
from deltagas.io import run_record, write_csv, write_json
from deltagas.stats import MeanErr

ALPHAS = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95)


def _save(out, name, payload, params):
    write_json(out / f"{name}.json", run_record(f"scripts/dsmc_validate.py {name}", params, result=payload))


def _load(out, name):
    p = out / f"{name}.json"
    return json.loads(p.read_text())["result"] if p.exists() else None


def section_steady(out, quick):
    n = 20_000 if quick else 200_000
    rows = []
    for dim in (2, 3):
        for i, a in enumerate(ALPHAS):
            r = dsmc.steady(a, dim=dim, n=n, replicas=2, seed=100 + 10 * dim + i, progress=True,
                            **({"t_run": 100, "t_equil": 30} if quick else {}))
            print(r.table(), flush=True)
            rows.append(r.as_dict())
    _save(out, "steady", rows, {"n": n, "replicas": 2, "alphas": ALPHAS})
    return rows


def section_elastic(out, quick):
    n = 20_000 if quick else 100_000
    rows = []
    for dim in (2, 3):
        r = dsmc.steady(1.0, dim=dim, delta=0.0, n=n, replicas=2, seed=7 + dim, t_run=100 if quick else 4000,
                        progress=True)
        print(r.table(), "energy drift", r.energy_drift, flush=True)
        rows.append(r.as_dict())
    _save(out, "elastic", rows, {"n": n})
    return rows


def section_hcs(out, quick):
    n = 20_000 if quick else 200_000
    rows = []
    for dim in (2, 3):
        for i, a in enumerate((0.3, 0.5, 0.7, 0.8, 0.9)):
            r = dsmc.cooling(a, dim=dim, n=n, replicas=2, seed=300 + 10 * dim + i, t_max=40 if quick else 80,
                             transient=15 if quick else 30, progress=True)
            print(r.table(), flush=True)
            rows.append(r.as_dict())
    _save(out, "hcs", rows, {"n": n})
    return rows


def section_relax(out, quick):
    from deltagas.dsmc.figures import relax_collapse_figure

    n = 50_000 if quick else 250_000
    rows = []
    runs = ((100.0, "maxwell"), (10.0, "maxwell"), (10.0, "shell"), (3.0, "maxwell"), (0.3, "maxwell"),
            (0.1, "maxwell"), (0.1, "shell"))
    for a, transient in ((0.9, 15.0), (0.7, 15.0)):  # (8 is too short at alpha = 0.7: chi2/dof 17)
        col = dsmc.relax_collapse(a, runs, n=n, replicas=8, seed=500, t_max=60 if quick else 150,
                                  transient=transient, progress=True)
        print(col.table(), flush=True)
        relax_collapse_figure(col, out, name=f"dsmc_relax_collapse_alpha{a:g}")
        for r in col.runs:
            header, rws = r.csv_rows()
            write_csv(out / f"relax_alpha{a:g}_T0{r.t0_ratio:g}_{r.initial}.csv", header, rws)
        rows.append(col.summary())
    _save(out, "relax", rows, {"n": n, "replicas": 8})
    return rows


def _shared_slope_extrapolation(runs, slopes):
    """eta_bar(k) at fixed (dx, dt) -> k = 0 by a weighted linear fit in (k l)^2, then the dx^2, dt^2 corrections
    with the slopes (value, err) measured elsewhere; errors propagated (independent)."""
    x = np.array([r.k_l**2 for r in runs])
    y = np.array([r.eta_bar.mean for r in runs])
    w = np.array([1.0 / r.eta_bar.err**2 for r in runs])
    A = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * y))
    cell, dt = runs[0].cell, runs[0].dt
    cx, ex = slopes.get("cell^2", (0.0, 0.0))
    ct, et = slopes.get("dt^2", (0.0, 0.0))
    val = coef[0] - cx * cell**2 - ct * dt**2
    err = math.sqrt(cov[0, 0] + (ex * cell**2) ** 2 + (et * dt**2) ** 2)
    return MeanErr(float(val), float(err), len(runs)), (float(coef[1]), float(math.sqrt(cov[1, 1])))


def _visc_row(a, kind, res_or_runs, eta, extra):
    runs = res_or_runs.runs if hasattr(res_or_runs, "runs") else res_or_runs
    return {"alpha": a, "kind": kind, "eta_bar": eta.as_dict(), "eta_bar_theory": runs[0].eta_bar_theory,
            "wall_s": float(sum(r.wall_s for r in runs)), **extra,
            "runs": [{k: v for k, v in r.as_dict().items() if k not in ("t", "amplitude", "amplitude_err", "T_series")}
                     for r in runs]}


def section_viscosity(out, quick):
    """Star design around (k l, dx/l, dt/tau) = (0.3, 0.25, 0.1): the k arm with more replicas (its intercept
    is the answer), the dx and dt arms (large lever arms) with fewer."""
    if quick:
        k_arm, cells, dts, r_main, r_arm, kicks = (0.3, 0.5), (0.5,), (0.2,), 16, 8, 2
    else:
        k_arm, cells, dts, r_main, r_arm, kicks = (0.2, 0.3, 0.45), (0.5, 1.0), (0.2, 0.4), 768, 384, 4
    base_c, base_dt = 0.25, 0.1
    rows = []
    full = {}
    for a in (1.0, 0.9):
        delta = 0.0 if a == 1.0 else 1.0
        runs = []
        seed = 700 + int(100 * a)
        for j, k in enumerate(k_arm):
            runs.append(dsmc.shear_wave(a, k, base_c, base_dt, replicas=r_main, kicks=kicks, delta=delta,
                                        seed=seed + j, progress=True))
            print(runs[-1].table(), flush=True)
        for j, c in enumerate(cells):
            runs.append(dsmc.shear_wave(a, 0.3, c, base_dt, replicas=r_arm, kicks=kicks, delta=delta,
                                        seed=seed + 10 + j, progress=True))
            print(runs[-1].table(), flush=True)
        for j, d in enumerate(dts):
            runs.append(dsmc.shear_wave(a, 0.3, base_c, d, replicas=r_arm, kicks=kicks, delta=delta,
                                        seed=seed + 20 + j, progress=True))
            print(runs[-1].table(), flush=True)
        res = dsmc.extrapolate(runs)
        print(res.table(), flush=True)
        full[a] = res
        rows.append(_visc_row(a, "star design", res, res.eta_bar, {"eta_bar_flux": res.eta_bar_flux.as_dict(),
                                                                  "coefficients": res.coefficients, "chi2": res.chi2}))
        _save(out, "viscosity", rows, {"k_arm": k_arm, "cells": cells, "dts": dts, "replicas": [r_main, r_arm],
                                       "kicks": kicks})
    slopes = full[0.9].coefficients["decay"]
    for i, a in enumerate((0.5, 0.7, 0.8, 0.95) if not quick else (0.7,)):
        runs = [dsmc.shear_wave(a, k, base_c, base_dt, replicas=r_arm, kicks=kicks, seed=900 + 10 * i + j,
                                progress=True) for j, k in enumerate(k_arm[:2])]
        for r in runs:
            print(r.table(), flush=True)
        eta, kslope = _shared_slope_extrapolation(runs, slopes)
        print(f"alpha={a}: eta_bar (k -> 0, dx/dt slopes of alpha = 0.9) = {eta}  theory {runs[0].eta_bar_theory:.5f}",
              flush=True)
        rows.append(_visc_row(a, "k extrapolation + dx, dt slopes of alpha = 0.9", runs, eta, {"k_slope": kslope}))
        _save(out, "viscosity", rows, {"k_arm": k_arm, "cells": cells, "dts": dts, "replicas": [r_main, r_arm],
                                       "kicks": kicks})
    return rows


def section_viscosity_small_k(out, quick):
    """Two more k (k l = 0.1, 0.15 at dx = l/4, dt = tau/10) for alpha = 1 and 0.9 and their star fits redone
    with them (the k -> 0 extrapolation is the largest lever).  Alphas already in the file are kept."""
    from types import SimpleNamespace

    from deltagas.dsmc.inhomogeneous import _extrapolate

    prev = _load(out, "viscosity")
    if not prev:
        raise SystemExit("run the viscosity section first")
    done = _load(out, "viscosity_small_k") or {}
    if "eta_bar" in done:  # the single-alpha layout of an earlier version: alpha = 1
        done = {"1.0": done}
    ks, reps = ((0.3,), 8) if quick else ((0.1, 0.15), 384)
    for a in (1.0, 0.9):
        if f"{a}" in done:
            continue
        star = [v for v in prev if v["alpha"] == a and v["kind"] == "star design"][0]
        new = []
        for j, k in enumerate(ks):
            r = dsmc.shear_wave(a, k, 0.25, 0.1, delta=0.0 if a == 1.0 else 1.0, replicas=reps,
                                kicks=2 if quick else 4, seed=1700 + 10 * int(10 * a) + j, progress=True)
            print(r.table(), flush=True)
            new.append({k2: v for k2, v in r.as_dict().items()
                        if k2 not in ("t", "amplitude", "amplitude_err", "T_series")})

        def ns(d):
            return SimpleNamespace(k_l=d["k_l"], cell=d["cell"], dt=d["dt"], eta_bar=MeanErr(**d["eta_bar"]),
                                   eta_bar_flux=MeanErr(**d["eta_bar_flux"]))

        runs = [ns(d) for d in star["runs"] + new]
        eta, slopes, chi2 = _extrapolate(runs, "eta_bar")
        eta_f, slopes_f, chi2_f = _extrapolate(runs, "eta_bar_flux")
        # the k arm alone (dx = l/4, dt = tau/10): a straight line in (k l)^2 and a parabola
        arm = [r for r in runs if abs(r.cell - 0.25) < 0.01 and r.dt == 0.1]
        x = np.array([r.k_l**2 for r in arm])
        y = np.array([r.eta_bar.mean for r in arm])
        w = np.array([1 / r.eta_bar.err**2 for r in arm])
        fits = {}
        for deg in (1, 2):
            A = np.stack([x**p for p in range(deg + 1)], axis=1)
            cov = np.linalg.inv(A.T @ (A * w[:, None]))
            c = cov @ (A.T @ (w * y))
            chi = float(np.sum(w * (y - A @ c) ** 2)) / max(len(y) - deg - 1, 1)
            fits[f"poly{deg}"] = {"intercept": float(c[0]), "err": float(math.sqrt(cov[0, 0])), "chi2": chi,
                                  "coef": c.tolist()}
        done[f"{a}"] = {"alpha": a, "new_runs": new, "eta_bar": eta.as_dict(), "eta_bar_flux": eta_f.as_dict(),
                        "slopes": slopes, "slopes_flux": slopes_f, "chi2": chi2, "chi2_flux": chi2_f,
                        "k_arm_fits": fits, "eta_bar_theory": star["eta_bar_theory"]}
        print(json.dumps({k: done[f"{a}"][k] for k in ("eta_bar", "eta_bar_flux", "slopes", "chi2", "k_arm_fits")},
                         indent=1), flush=True)
        _save(out, "viscosity_small_k", done, {"k": ks, "replicas": reps})
    return done


def make_figure(out):
    from deltagas.dsmc.figures import dsmc_vs_theory

    steady = _load(out, "steady") or []
    visc = _load(out, "viscosity") or []
    pts = [r for r in steady if r["dim"] == 2]
    vp = [(v["alpha"], v["eta_bar"], "DSMC, extrapolated to k, dx, dt -> 0") for v in visc]
    small_k = _load(out, "viscosity_small_k") or {}
    if "eta_bar" in small_k:
        small_k = {"1.0": small_k}
    # the star-design alphas with the two extra small-k runs; the others re-corrected with the new dx, dt slopes
    if "0.9" in small_k:
        from types import SimpleNamespace

        slopes = small_k["0.9"]["slopes"]
        fixed = []
        for (a, e, lab), v in zip(vp, visc):
            if v.get("kind", "").startswith("k extrapolation"):
                runs = [SimpleNamespace(k_l=r["k_l"], cell=r["cell"], dt=r["dt"], eta_bar=MeanErr(**r["eta_bar"]))
                        for r in v["runs"]]
                e = _shared_slope_extrapolation(runs, slopes)[0].as_dict()
            fixed.append((a, e, lab))
        vp = fixed
    vp = [(a, small_k[f"{a}"]["eta_bar"] if f"{a}" in small_k else e, lab) for a, e, lab in vp]
    files = dsmc_vs_theory(pts, vp, out)
    star = [v for v in visc if v.get("kind") == "star design"]
    if star:
        from deltagas.dsmc.figures import viscosity_extrapolation_figure

        star = [dict(v, runs=v["runs"] + small_k[f"{v['alpha']}"]["new_runs"], eta_bar=small_k[f"{v['alpha']}"]["eta_bar"],
                     coefficients={"decay": small_k[f"{v['alpha']}"]["slopes"]}) if f"{v['alpha']}" in small_k else v
                for v in star]
        files += viscosity_extrapolation_figure(star, out)
    combined = {"steady": pts, "viscosity": [{"alpha": a, "eta_bar": e, "label": lab} for a, e, lab in vp]}
    for a, e, _ in vp:
        print(f"eta_bar_st(alpha={a:g}) = {e['mean']:.4f} +- {e['err']:.4f}")
    write_json(out / "dsmc_vs_theory.json", run_record("scripts/dsmc_validate.py figure", {}, result=combined))
    print("wrote", ", ".join(map(str, files)))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument("--out", default="results/dsmc")
    p.add_argument("--only", default="steady,elastic,hcs,relax,viscosity,viscosity_small_k")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--redo", action="store_true")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sections = {"steady": section_steady, "elastic": section_elastic, "hcs": section_hcs, "relax": section_relax,
                "viscosity": section_viscosity, "viscosity_small_k": section_viscosity_small_k}
    for name in args.only.split(","):
        if not name:
            continue
        if name not in sections:
            sys.exit(f"unknown section {name!r}")
        if (out / f"{name}.json").exists() and not args.redo:
            print(f"[{name}] exists, skipped (--redo to recompute)")
            continue
        t0 = time.perf_counter()
        print(f"[{name}] ...", flush=True)
        sections[name](out, args.quick)
        print(f"[{name}] done in {time.perf_counter() - t0:.0f} s", flush=True)
    make_figure(out)


if __name__ == "__main__":
    main()
