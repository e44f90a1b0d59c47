"""Particles (DSMC) against hydrodynamics for small waves in the steady state.

* shear wave: :func:`deltagas.dsmc.shear_wave` through :func:`deltagas.hydro.compare.dsmc_shear_comparison`;
* density and temperature waves: the slab DSMC :class:`deltagas.dsmc.SlabDSMC` (a wave A cos(kx) imposed on
  the equilibrated steady state, quiet start) and its probes of the Fourier coefficients of density,
  velocity and temperature (:meth:`deltagas.dsmc.SlabSamples.fields`), compared by
  :func:`deltagas.hydro.wave_comparison` with the Navier-Stokes solver and the linear modes.

All rates in 1/tau, tau = l/v0(T_st), l = 1/(n sigma); k in 1/l.  Error bars: jackknife over replicas.

Run:  python scripts/hydro_dsmc_comparison.py [--out results/hydro] [--alphas 0.8,0.9] [--quick]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from deltagas.hydro import WaveSetup, wave_comparison  # noqa: E402
from deltagas.hydro.compare import dsmc_shear_comparison, dsmc_units  # noqa: E402


def dsmc_wave(alpha, kind, k_l=0.2, amplitude=0.1, per_cell=100, cell=0.25, dt=0.1, replicas=32, t_equil=30.0,
              t_run=60.0, sample=1.0, seed=11):
    """Density or temperature wave A cos(kx) imposed on the equilibrated steady state of a periodic DSMC
    box (d = 2); returns (t/tau, c (R, nt, 4): delta n/n, delta u_par/v0, delta u_perp/v0, delta T/T, info)."""
    from deltagas.dsmc import SlabDSMC, Wave

    box = SlabDSMC(alpha, 1.0, 2, k_l=k_l, cell=cell, dt=dt, per_cell=per_cell, replicas=replicas, seed=seed,
                   modes=2, sample_every=sample)
    box.advance(box.steps(t_equil))
    box.perturb(Wave(kind, amplitude, 1))
    t0 = box.step * box.dt
    snaps = [box.probe(), box.advance(box.steps(t_run))]
    f0, f = (s.fields(1) for s in snaps)
    c = np.concatenate([np.stack([g["n"], g["u"][0], g["u"][1], g["T"]], axis=-1) for g in (f0, f)], axis=1)
    ts = np.concatenate([snaps[0].t, snaps[1].t]) - t0
    info = {"n": box.n, "replicas": replicas, "cells": box.n_cells, "cell": box.cell, "dt": dt,
            "T_meas_over_T_st": float(f0["T0"].mean()) / box.T_ref, "k_l_dsmc": k_l, "amplitude": amplitude}
    u = dsmc_units(2)
    return ts * u["time"], c, info


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/hydro")
    p.add_argument("--alphas", default="0.8,0.9")
    p.add_argument("--kinds", default="shear,density,temperature")
    p.add_argument("--k-l", type=float, default=0.2, help="k times the DSMC mean free path")
    p.add_argument("--replicas", type=int, default=None, help="DSMC replicas (default 32; shear: DSMC default)")
    p.add_argument("--quick", action="store_true")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    res = {}
    rows = []
    for alpha in (float(s) for s in a.alphas.split(",")):
        for kind in a.kinds.split(","):
            t0 = time.perf_counter()
            tag = f"{kind}_alpha{alpha:g}_kl{a.k_l:g}"
            if kind == "shear":
                kw = {"replicas": 8, "kicks": 2} if a.quick else ({"replicas": a.replicas} if a.replicas else {})
                r = dsmc_shear_comparison(alpha, a.k_l, figure=out / f"dsmc_{tag}.png", **kw)
                res[tag] = r
                rr = r["rates"]
                rows.append((alpha, kind, "shear", rr["linear"], rr["hydro"], rr["dsmc"], rr["dsmc_err"]))
            else:
                t_d, c, info = dsmc_wave(alpha, kind, a.k_l, replicas=8 if a.quick else (a.replicas or 32),
                                         t_run=60.0 * (0.2 / a.k_l) ** 1.5)
                u = dsmc_units(2)
                setup = WaveSetup(alpha, kind, length=2 * math.pi / (a.k_l / u["length"]), amplitude=info["amplitude"])
                r = wave_comparison(setup, {"t": t_d, "c": c}, cells=64, t_end=float(t_d[-1]),
                                    figure=out / f"dsmc_{tag}.png")
                r["dsmc_info"] = info
                res[tag] = r
                for mode, f in r["particles"]["fits"].items():
                    lam = r["linear_eigenvalues"][mode]
                    fh = r["hydro"]["fits"].get(mode, {})
                    rows.append((alpha, kind, mode, lam[0], fh.get("rate", math.nan), f["rate"], f["rate_err"]))
                    if mode.startswith("sound"):
                        rows.append((alpha, kind, mode + " freq", lam[1], fh.get("frequency", math.nan),
                                     f["frequency"], f["frequency_err"]))
            print(f"[{tag}: {time.perf_counter() - t0:.1f} s]", flush=True)
    print("\n| alpha | wave | mode | linear | Navier-Stokes solver | DSMC | DSMC - linear (sigma) |")
    print("|---|---|---|---|---|---|---|")
    for al, kind, mode, lin, hyd, ds, de in rows:
        print(f"| {al:g} | {kind} | {mode} | {lin:+.5f} | {hyd:+.5f} | {ds:+.5f} +- {de:.5f} | "
              f"{(ds - lin) / de if de > 0 else math.nan:+.2f} |")
    from deltagas.io import write_json

    write_json(out / f"dsmc_comparison_kl{a.k_l:g}.json", {"rows": rows, "runs": res})


if __name__ == "__main__":
    main()
