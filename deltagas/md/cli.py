"""``deltagas md ...``: event-driven MD from the command line.

    deltagas md steady --alpha A --phi F --n N [--dim D] [--delta DEL] [--samples M] ... [--json]
    deltagas md viscosity --alpha A --phi F --n N [--dim D] [--modes 1,2,3,4] [--decays K] ... [--json]
    deltagas md dense --alpha A --phi F1,F2,... [--n N] [--dim D] [--duration K] [--out DIR] ... [--json]
    deltagas md init --phi F --n N [--dim D] [--temperature T0] --out CONF.npz

``--checkpoint PATH`` writes checkpoints during a run and ``--resume`` continues from one (bit-identical to an
uninterrupted run).  Progress bars go to stderr (``--quiet`` turns them off).  ``--trajectory FILE.gsd``,
``--structure [STEM]`` and ``--distribution [STEM]`` add what :mod:`deltagas.particles` measures
(:func:`deltagas.particles.cli.md_observers`).
"""

from __future__ import annotations

import json

from .. import config


def _common(p):
    p.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    p.add_argument("--phi", type=float, required=True, help="packing fraction, > 0 (dilute: phi << 0.1)")
    p.add_argument("--n", type=int, required=True, help="number of particles, >= 2")
    p.add_argument("--dim", type=int, default=2, help="dimension d (2: disks, 3: spheres; default 2)")
    p.add_argument("--delta", type=float, default=None,
                   help="the speed Delta (default: the Delta whose dilute steady temperature is 1; 0 for alpha = 1)")
    p.add_argument("--seed", type=int, default=0, help="key of the initial configuration (default 0)")
    p.add_argument("--equil", type=float, default=None,
                   help=f"equilibration in collisions per particle (default {config.MD_EQUIL_COLLISIONS:g})")
    p.add_argument("--blocks", type=int, default=None, help=f"blocks of the error analysis (default {config.MD_BLOCKS} for steady, "
                   f"{config.MD_VISC_BLOCKS} for viscosity)")
    p.add_argument("--config", default=None, metavar="FILE",
                   help="start from a configuration written by 'deltagas md init' (default: a new one, --seed)")
    p.add_argument("--checkpoint", default=None, metavar="FILE", help="checkpoint file (.npz) written during the run")
    p.add_argument("--checkpoint-every", type=int, default=None, help="steps between checkpoints (default: 5 %% of the run)")
    p.add_argument("--resume", action="store_true", help="continue from --checkpoint")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")


def _configuration(args):
    if args.config is None:
        return None
    from .initial import load_configuration

    return load_configuration(args.config)


def _call(fn, args, **kw):
    from ..particles.cli import md_observers
    from .engine import InelasticCollapseError, OverlapError

    observers = md_observers(args)
    try:
        return fn(**kw, observers=observers), observers
    except (InelasticCollapseError, OverlapError) as exc:
        raise ValueError(str(exc)) from None
    finally:
        for ob in observers:
            getattr(ob, "close", lambda: None)()


def _emit(result, args, command, params, observers=()):
    from ..io import run_record
    from ..particles.cli import md_outputs

    extra, lines = md_outputs(result, args, observers)
    if args.json:
        d = result.as_dict()
        d.update(extra)
        d["record"] = run_record(command, params)
        print(json.dumps(d, indent=2))
    else:
        print("\n".join([result.table(), *lines]))


def cmd_steady(args):
    from ..io import write_csv
    from .runs import run_steady

    kw = dict(alpha=args.alpha, phi=args.phi, n=args.n, dim=args.dim, delta=args.delta, seed=args.seed,
              equilibration=args.equil, samples=args.samples, sample_every=args.every, blocks=args.blocks,
              msd=args.msd, progress=not args.quiet, checkpoint=args.checkpoint,
              checkpoint_every=args.checkpoint_every, resume=args.resume, configuration=_configuration(args))
    res, observers = _call(run_steady, args, **kw)
    if args.series:
        s = res.series()
        write_csv(args.series, ["t", "T", "a2", "nu", "P"], zip(*(s[k].tolist() for k in ("t", "T", "a2", "nu", "P"))))
    _emit(res, args, "md steady", {k: v for k, v in kw.items() if k != "configuration"}, observers)


def cmd_viscosity(args):
    from ..io import write_csv
    from .runs import run_viscosity

    tokens = [t for arg in args.modes or () for t in arg.split(",") if t.strip()]
    try:
        modes = tuple(int(m) for m in tokens) if tokens else None
    except ValueError:
        raise ValueError(f"modes must be positive integers (space- or comma-separated), got {' '.join(args.modes)!r}") from None
    kw = dict(alpha=args.alpha, phi=args.phi, n=args.n, dim=args.dim, delta=args.delta, modes=modes, seed=args.seed,
              equilibration=args.equil, decays=args.decays, samples_per_decay=args.samples_per_decay,
              blocks=args.blocks, progress=not args.quiet, checkpoint=args.checkpoint,
              checkpoint_every=args.checkpoint_every, resume=args.resume, configuration=_configuration(args))
    res, observers = _call(run_viscosity, args, **kw)
    if args.correlation:
        c = res.correlation()
        write_csv(args.correlation, ["t"] + [f"C_k{q}" for q in range(len(res.k))],
                  zip(c["t"].tolist(), *(row.tolist() for row in c["C"])))
    _emit(res, args, "md viscosity", {k: v for k, v in kw.items() if k != "configuration"}, observers)


def _floats(text, name):
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"{name} must be a comma-separated list of numbers, got {text!r}") from None


def cmd_dense(args):
    from pathlib import Path

    from ..io import write_json
    from .dense import MDDenseResult, run_dense

    phis = _floats(args.phi, "phi")
    if not phis:
        raise ValueError("phi must list at least one packing fraction")
    window = tuple(_floats(args.eh_window, "eh-window")) if args.eh_window else None
    out = Path(args.out) if args.out else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    results = []
    for phi in phis:
        tag = f"dense_a{args.alpha:g}_phi{phi:g}_d{args.dim}_n{args.n}_s{args.seed}"
        done = out / f"{tag}.json" if out else None
        if done is not None and done.exists() and not args.force:
            import json as _json

            results.append(MDDenseResult.from_dict(_json.loads(done.read_text())["result"]))
            continue
        kw = dict(alpha=args.alpha, phi=phi, n=args.n, dim=args.dim, delta=args.delta, seed=args.seed,
                  equilibration=args.equil, duration=args.duration, sample_every=args.every, blocks=args.blocks,
                  eh_window=window, progress=not args.quiet,
                  checkpoint=str(out / f"{tag}.ckpt.npz") if out else args.checkpoint,
                  checkpoint_every=args.checkpoint_every,
                  resume=bool(out and (out / f"{tag}.ckpt.npz").exists()) or args.resume)
        res = _call(run_dense, **kw)
        if done is not None:
            write_json(done, {"result": res.as_dict(), "parameters": kw})
        results.append(res)
    if args.json:
        print(json.dumps([r.as_dict() for r in results], indent=2))
    else:
        print("\n\n".join(r.table() for r in results))


def cmd_init(args):
    from .initial import random_configuration

    conf = random_configuration(args.n, args.phi, args.dim, args.temperature, seed=args.seed, melt=args.melt)
    conf.save(args.out)
    info = {"out": args.out, "n": conf.n, "dim": conf.dim, "phi": conf.packing_fraction, "box": conf.box.tolist(),
            "temperature": conf.temperature()}
    print(json.dumps(info, indent=2) if args.json else
          f"wrote {conf.n} particles (d = {conf.dim}, phi = {conf.packing_fraction:.6g}) to {args.out}")


def register(subparsers):
    from ..particles.cli import add_md_arguments

    md = subparsers.add_parser("md", help="event-driven molecular dynamics of Delta-model disks and spheres")
    sub = md.add_subparsers(dest="md_command", required=True, parser_class=type(md))

    s = sub.add_parser("steady", help="homogeneous steady (or equilibrium) state: T, Delta*, a2, pressure, chi")
    _common(s)
    s.add_argument("--samples", type=int, default=None, help=f"number of samples (default {config.MD_SAMPLES})")
    s.add_argument("--every", type=float, default=None,
                   help=f"collisions per particle between samples (default {config.MD_SAMPLE_COLLISIONS:g})")
    s.add_argument("--msd", action="store_true", help="also measure the mean-square displacement and D")
    s.add_argument("--series", default=None, metavar="FILE",
                   help="write the time series T(t), a2(t), nu(t), P(t) to this CSV (default: none)")
    add_md_arguments(s, steady=True)
    s.set_defaults(func=cmd_steady)

    v = sub.add_parser("viscosity", help="shear viscosity from the transverse current autocorrelation")
    _common(v)
    v.add_argument("--modes", nargs="+", default=None, metavar="M",
                   help="wave numbers k = 2 pi m / L: the integers m, space- or comma-separated "
                        f"(default {' '.join(map(str, config.MD_VISC_MODES))})")
    v.add_argument("--decays", type=float, default=None,
                   help=f"run length in decay times of the slowest mode (default {config.MD_VISC_DECAYS:g})")
    v.add_argument("--samples-per-decay", type=int, default=None,
                   help=f"samples per decay time of the fastest mode (default {config.MD_VISC_SAMPLES_PER_DECAY})")
    v.add_argument("--correlation", default=None, metavar="FILE",
                   help="write the normalised C(k, t) to this CSV (default: none)")
    add_md_arguments(v, steady=False)
    v.set_defaults(func=cmd_viscosity)

    dn = sub.add_parser("dense", help="dense states: Z, T_st, a2, Einstein-Helfand eta (and kappa at alpha = 1) "
                                      "beside the Enskog and the dilute theories")
    dn.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    dn.add_argument("--phi", required=True, help="packing fractions, comma-separated (e.g. 0.05,0.1,0.2,0.3)")
    dn.add_argument("--n", type=int, default=2000, help="number of particles (default 2000)")
    dn.add_argument("--dim", type=int, default=2, help="dimension d (default 2)")
    dn.add_argument("--delta", type=float, default=None, help="the speed Delta (default: dilute T_st = 1)")
    dn.add_argument("--seed", type=int, default=0, help="key of the initial configuration (default 0)")
    dn.add_argument("--equil", type=float, default=None,
                    help=f"equilibration in collision times (default {config.MD_DENSE_EQUIL:g})")
    dn.add_argument("--duration", type=float, default=None,
                    help=f"sampled run in collision times (default {config.MD_DENSE_DURATION:g})")
    dn.add_argument("--every", type=float, default=None,
                    help=f"collision times between samples (default {config.MD_DENSE_SAMPLE:g})")
    dn.add_argument("--blocks", type=int, default=None, help=f"blocks (default {config.MD_DENSE_BLOCKS})")
    dn.add_argument("--eh-window", default=None, help="lags t1,t2 (collision times) of the Einstein-Helfand slope "
                    f"(default {','.join(f'{w:g}' for w in config.MD_DENSE_EH_WINDOW)})")
    dn.add_argument("--out", default=None, help="folder for one result file and one checkpoint per packing "
                    "fraction: finished points are reused, interrupted ones resumed")
    dn.add_argument("--force", action="store_true", help="recompute points already in --out")
    dn.add_argument("--checkpoint", default=None, help="checkpoint file (one packing fraction, without --out)")
    dn.add_argument("--checkpoint-every", type=int, default=None, help="steps between checkpoints")
    dn.add_argument("--resume", action="store_true", help="continue from --checkpoint")
    dn.add_argument("--quiet", action="store_true", help="no progress bar")
    dn.add_argument("--json", action="store_true", help="print JSON instead of a table")
    dn.set_defaults(func=cmd_dense)

    i = sub.add_parser("init", help="write a random non-overlapping configuration (lattice + melt)")
    i.add_argument("--phi", type=float, required=True, help="packing fraction, > 0")
    i.add_argument("--n", type=int, required=True, help="number of particles, >= 2")
    i.add_argument("--dim", type=int, default=2, help="dimension d (2: disks, 3: spheres; default 2)")
    i.add_argument("--temperature", type=float, default=1.0, help="temperature T0 of the velocities (default 1)")
    i.add_argument("--seed", type=int, default=0, help="key of the configuration (default 0)")
    i.add_argument("--melt", type=float, default=None,
                   help=f"elastic collisions per particle to melt the lattice (default {config.MD_MELT_COLLISIONS:g})")
    i.add_argument("--out", required=True, metavar="FILE", help="output file (.npz; then --config FILE)")
    i.add_argument("--json", action="store_true", help="print JSON instead of a line of text")
    i.set_defaults(func=cmd_init)
