"""Command-line subcommands of deltagas.hydro: ``modes`` and ``hydro run`` / ``hydro check``.

Registered by :mod:`deltagas.cli` through :func:`register`.
"""

from __future__ import annotations

import json
import math

import numpy as np

from .. import config
from ..cli import add_theory_arguments, theory_from_args


def _modes(args):
    from .modes import default_k_grid, dispersion_figure, linear_modes, stability_scan, stability_table

    if args.scan:
        alphas = None if args.alpha is None else [args.alpha]
        rows = stability_scan(args.dim, alphas, default_k_grid(args.k_max, args.nk), method=args.method,
                              theory=theory_from_args(args))
        if args.json:
            print(json.dumps([r.as_dict() for r in rows], indent=2))
        else:
            print(f"linear stability of the homogeneous steady state, d = {args.dim}, k l in "
                  f"[1e-4, {args.k_max or config.HYDRO_MODES_K_MAX:g}]\n")
            print(stability_table(rows))
            print("\nverdict: " + ("every alpha STABLE" if all(r.stable for r in rows) else
                                   "UNSTABLE for alpha = " + ", ".join(f"{r.alpha:g}" for r in rows if not r.stable)))
        return
    if args.alpha is None:
        raise ValueError("--alpha is required (or use --scan)")
    ks = default_k_grid(args.k_max, args.nk)
    if args.k:
        for k in args.k:
            if not (k > 0 and math.isfinite(k)):
                raise ValueError(f"k must be > 0, got {k:g}")
        ks = np.unique(np.concatenate([default_k_grid(max(max(args.k), ks[-1]), args.nk), args.k]))
    theory = theory_from_args(args)
    lm = linear_modes(args.alpha, args.dim, ks, method=args.method, theory=theory)
    if args.plot:
        elastic = linear_modes(1.0, args.dim, ks, method=args.method, theory=theory)
        dispersion_figure(lm, args.plot, elastic)
    if args.json:
        d = lm.as_dict()
        if args.k:
            d["requested"] = {str(k): {n: [v.real, v.imag] for n, v in lm.at(k).items()} for k in args.k}
        print(json.dumps(d, indent=2))
    else:
        print(lm.table())
        if args.k:
            print("\nrequested k:")
            for k in args.k:
                vals = lm.at(k)
                print(f"  k = {k:g}: " + ", ".join(f"{n} {v.real:+.6e}{v.imag:+.6e}j" for n, v in vals.items()))
        if args.plot:
            print(f"\nwrote {args.plot}")


def _run(args):
    from .solver import load_config, run_config

    cfg = load_config(args.config)
    if args.out:
        cfg["output"]["dir"] = args.out
    res = run_config(cfg, cfg["output"]["dir"], resume=args.resume, progress=not args.quiet,
                     max_steps=args.max_steps)
    s = res.summary
    if args.json:
        print(json.dumps({"out_dir": cfg["output"]["dir"], "summary": s, "files": res.files}, indent=2))
        return
    print(f"{'completed' if res.completed else 'stopped'} at t = {res.t:.6g} tau after {res.steps} steps "
          f"({s['wall_s']:.1f} s); output in {cfg['output']['dir']}")
    c = s["conservation"]
    print(f"conservation: mass {c['mass_rel_change']:.2e} (relative), momentum {c['momentum_x_change']:.2e}, "
          f"{c['momentum_y_change']:.2e}; energy {c['energy_rel_change']:.2e}")
    for p in s["probes"]:
        for name, m in p["modes"].items():
            f = m["fit"]
            print(f"k = {p['k']:.5g} ({'/'.join(map(str, p['mode']))}) {name:7s}: rate {f['rate']:+.6e} "
                  f"(linear {m['linear']['rate']:+.6e}, rel. diff {m['rel_err_rate']:+.2e}); "
                  f"frequency {f['frequency']:+.6e} (linear {m['linear']['frequency']:+.6e})")


def _check(args):
    from .solver import HydroSolver, load_config

    cfg = load_config(args.config)
    s = HydroSolver(cfg)
    _, prim = s.rhs(s.U, 0.0)
    lim, parts = s.stability_limit(prim)
    info = {
        "units": s.units.__dict__,
        "steady_reference": s.steady,
        "closure": repr(s.closure),
        "temperature_range": list(s.closure.temperature_range),
        "grid": {"cells": list(s.shape), "h": list(s.h)},
        "dt_limit": lim, "dt_limit_parts": parts,
        "dt": s.fixed_dt if s.fixed_dt is not None else s.cfl * lim,
        "probes": [{"mode": list(p.mode), "k": p.k} for p in s.probes],
    }
    if s.fixed_dt is not None and s.fixed_dt > lim:
        raise ValueError(f"time.dt = {s.fixed_dt:.6g} exceeds the stability limit {lim:.6g} of the initial state")
    if args.json:
        from .._results import jsonable

        print(json.dumps(jsonable(info), indent=2))
    else:
        for k, v in info.items():
            print(f"{k:18s} {v}")


def register(sub):
    """Add ``modes`` and ``hydro`` to the deltagas command line."""
    m = sub.add_parser("modes", help="linear modes (dispersion relations) and stability of the homogeneous steady state")
    m.add_argument("--alpha", type=float, default=None, help="restitution coefficient, 0 < alpha <= 1")
    m.add_argument("--dim", type=int, default=2, help="dimension d (2 or 3; default 2)")
    add_theory_arguments(m)
    m.add_argument("--method", default="normal", choices=("normal", "closed"),
                   help="steady-state coefficients from the normal solutions (default, as the solver) or Sec. 4")
    m.add_argument("--k", type=float, nargs="+", default=None, help="also print the modes at these k (1/l)")
    m.add_argument("--k-max", type=float, default=None,
                   help=f"largest k of the grid in 1/l (default {config.HYDRO_MODES_K_MAX:g})")
    m.add_argument("--nk", type=int, default=None, help=f"grid points (default {config.HYDRO_MODES_NK})")
    m.add_argument("--plot", default=None, help="write the dispersion-relation figure to this file (png/pdf)")
    m.add_argument("--scan", action="store_true",
                   help="stability verdict over alpha (config.HYDRO_STABILITY_ALPHAS, or --alpha only)")
    m.add_argument("--json", action="store_true", help="print JSON instead of a table")
    m.set_defaults(func=_modes)

    h = sub.add_parser("hydro", help="nonlinear Navier-Stokes solver: hydro run CONFIG.toml, hydro check CONFIG.toml")
    hs = h.add_subparsers(dest="hydro_command", required=True, parser_class=type(h))
    r = hs.add_parser("run", help="run a configuration (TOML; see examples/hydro_*.toml and docs/hydro.md)")
    r.add_argument("config", help="configuration file (TOML)")
    r.add_argument("--resume", action="store_true", help="continue from the checkpoint in the output directory")
    r.add_argument("--out", default=None, help="output directory (default: output.dir of the configuration)")
    r.add_argument("--max-steps", type=int, default=None, help="stop (with a checkpoint) after this many steps")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--json", action="store_true", help="print the summary as JSON")
    r.set_defaults(func=_run)
    c = hs.add_parser("check", help="validate a configuration and print units, closure range and time-step limit")
    c.add_argument("config", help="configuration file (TOML)")
    c.add_argument("--json", action="store_true", help="print JSON")
    c.set_defaults(func=_check)
