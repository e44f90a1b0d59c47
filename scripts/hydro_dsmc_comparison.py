"""Particles (DSMC) against hydrodynamics for small waves in the steady state.

* shear wave: the public DSMC API :func:`deltagas.dsmc.shear_wave` through
  :func:`deltagas.hydro.compare.dsmc_shear_comparison`;
* density and temperature waves: the DSMC package offers no inhomogeneous run for them (its shear-wave
  run perturbs and records only v_y).  This script therefore drives the DSMC *kernel*
  (``deltagas.dsmc._kernels.shear_chunk``: free streaming along x, cell sorting, Delta-model collisions)
  directly with its own initial condition and measures the Fourier coefficients of density, momentum and
  energy from the particle snapshots (:func:`deltagas.hydro.particle_probe`).  EXPERIMENTAL: it depends on
  a private kernel under development and may need adapting when that changes.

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

from deltagas._results import jsonable  # noqa: E402
from deltagas.hydro import WaveSetup, particle_probe, wave_comparison  # noqa: E402
from deltagas.hydro.compare import dsmc_shear_comparison, dsmc_units  # noqa: E402


def dsmc_wave(alpha, kind, k_l=0.2, amplitude=0.1, per_cell=100, cell=0.25, dt=0.1, replicas=32, t_equil=30.0,
              t_run=60.0, sample=1.0, seed=11):
    """Density or temperature wave A cos(kx) imposed on the equilibrated steady state of a periodic DSMC
    box (d = 2, homogeneous in y); returns (t/tau, c (R, nt, 4), info)."""
    from deltagas.dsmc import _kernels as K
    from deltagas.dsmc.observables import beta, frequency_constant, mean_free_path
    from deltagas import steady_state

    dim, density, sigma, mass, delta = 2, 1.0, 1.0, 1.0, 1.0
    st = steady_state(alpha, dim)
    T_ref = st.temperature(delta, mass)
    ell_E = mean_free_path(density, sigma, dim)
    tau_E = 1.0 / (frequency_constant(dim) * density * sigma * math.sqrt(2.0 * T_ref / mass))
    length = 2.0 * math.pi / k_l * ell_E
    k = 2.0 * math.pi / length
    n_cells = max(1, int(round(length / (cell * ell_E))))
    n = n_cells * per_cell
    pair_rate = density * beta(dim) * sigma / per_cell
    per = max(1, int(round(sample / dt)))
    x = np.empty((replicas, n))
    v = np.empty((replicas, n, dim))
    K.init_positions(x, seed, length, 0)
    K.init_velocities(v, seed, 0, 0)
    v *= math.sqrt(T_ref / mass)
    xb, vb = np.empty_like(x), np.empty_like(v)
    counts = np.zeros((replicas, n_cells + 1), np.int64)
    offsets = np.zeros((replicas, n_cells + 1), np.int64)
    step = 0

    def advance(n_steps):
        nonlocal step
        rec = np.zeros((replicas, n_steps // per, K.N_SREC))
        K.shear_chunk(x, v, xb, vb, counts, offsets, seed, step, n_steps, per, 0, alpha, delta, length, n_cells,
                      pair_rate, dt * tau_E, k, 64, rec)
        step += n_steps

    n_eq = per * int(math.ceil(t_equil / (dt * per)))
    advance(n_eq)
    T_meas = float(mass * np.mean(np.sum((v - v.mean(axis=1, keepdims=True)) ** 2, axis=2)) / dim)
    rng = np.random.default_rng(seed)
    if kind == "density":  # positions redrawn from n(x) ~ 1 + A cos kx (velocities independent of x)
        for r in range(replicas):
            xs = []
            while sum(a.size for a in xs) < n:
                cand = rng.uniform(0, length, 2 * n)
                xs.append(cand[rng.uniform(0, 1 + amplitude, cand.size) < 1 + amplitude * np.cos(k * cand)])
            x[r] = np.concatenate(xs)[:n]
    elif kind == "temperature":  # peculiar velocities scaled to T(x) = T (1 + A cos kx)
        for r in range(replicas):
            w = v[r].mean(axis=0)
            v[r] = w + (v[r] - w) * np.sqrt(1 + amplitude * np.cos(k * x[r]))[:, None]
    else:
        raise ValueError(kind)
    v0 = math.sqrt(2.0 * T_meas / mass)
    u = dsmc_units(dim)
    ts, cs = [0.0], [[particle_probe(x[r], v[r], length, 1, v0, T_meas, mass) for r in range(replicas)]]
    for j in range(int(math.ceil(t_run / (dt * per)))):
        advance(per)
        ts.append((j + 1) * per * dt)
        cs.append([particle_probe(x[r], v[r], length, 1, v0, T_meas, mass) for r in range(replicas)])
    c = np.transpose(np.array(cs), (1, 0, 2))
    info = {"n": n, "replicas": replicas, "cells": n_cells, "cell": cell, "dt": dt, "T_meas_over_T_st": T_meas / T_ref,
            "k_l_dsmc": k_l, "amplitude": amplitude}
    return np.array(ts) * u["time"], c, info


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

    write_json(out / f"dsmc_comparison_kl{a.k_l:g}.json", jsonable({"rows": rows, "runs": res}))


if __name__ == "__main__":
    main()
