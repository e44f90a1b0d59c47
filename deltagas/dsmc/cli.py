"""``deltagas dsmc ...``: the DSMC subcommands (registered by :mod:`deltagas.cli`).

    deltagas dsmc steady    --alpha A [--dim D] [--n N] [--seed S] [--json]   homogeneous steady state
    deltagas dsmc relax     --alpha A --t0-ratio R [R ...]                     homogeneous hydrodynamics
    deltagas dsmc cool      --alpha A                                          homogeneous cooling (Delta = 0)
    deltagas dsmc viscosity --alpha A [--k-l K ...] [--cell C ...] [--dt T ...] shear-wave viscosity
    deltagas dsmc viscosity ... --trajectory FILE.gsd [--trajectory-every T]   GSD frames of one replica
    deltagas dsmc conductivity --alpha A [--k-l K ...] [--cell C ...] [--dt T ...]  kappa_bar, mu_bar
    deltagas dsmc figure    [--from RESULTS.json] [--out-dir DIR]              the dsmc_vs_theory figure

Every subcommand takes ``--dim 2`` or ``--dim 3``.

Long runs show a progress bar (``--quiet`` hides it), write ``--checkpoint PATH`` periodically and on
Ctrl-C, and continue with ``--resume`` to the same result as an uninterrupted run with the same seed.
``--out PATH`` writes the result with its parameters, seed and the package version (atomically).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .. import config


def _common(p, dim=True):
    if dim:
        p.add_argument("--dim", type=int, default=2, help="dimension d (2 or 3; default 2)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0); equal seeds give equal runs")
    p.add_argument("--threads", type=int, default=None,
                   help="numba threads (default: all cores; results do not depend on it)")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--out", default=None, metavar="FILE",
                   help="also write the result as JSON, with parameters, seed and version, to this file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--checkpoint", default=None, metavar="FILE",
                   help="checkpoint file (written periodically and on Ctrl-C)")
    p.add_argument("--resume", action="store_true", help="continue from --checkpoint")
    p.add_argument("--max-chunks", type=int, default=None, help=argparse.SUPPRESS)  # stop early (tests)
    p.add_argument("--chunk-steps", type=int, default=None, help=argparse.SUPPRESS)  # chunk length (tests)


def _run_kw(args):
    kw = {"checkpoint": args.checkpoint, "resume": args.resume, "progress": not args.quiet,
          "threads": args.threads, "max_chunks": args.max_chunks}
    if args.chunk_steps is not None:
        kw["chunk_steps"] = args.chunk_steps
    return kw


def _check_resume(args):
    if args.resume and not args.checkpoint:
        raise ValueError("--resume needs --checkpoint PATH")


def _emit(args, command, result, parameters, extra=None, lines=()):
    from ..io import run_record, write_json

    d = result.as_dict() if hasattr(result, "as_dict") else result
    if extra:
        d = dict(d, **extra)
    if args.out:
        write_json(args.out, run_record(command, parameters, result=d))
    if args.json:
        print(json.dumps(d, indent=2))
    else:
        print(result.table() if hasattr(result, "table") else json.dumps(d, indent=2))
        for line in lines:
            print(line)
    complete = d.get("complete", True) if isinstance(d, dict) else True
    if not complete:
        print("run incomplete (stopped early); continue with --resume", file=sys.stderr)


# ----------------------------------------------------------------------------------------- steady
def cmd_steady(args):
    from .homogeneous import steady

    _check_resume(args)
    delta = args.delta if args.delta is not None else (0.0 if args.alpha == 1.0 else 1.0)
    from ..particles.cli import dsmc_outputs

    res = steady(args.alpha, dim=args.dim, n=args.n, replicas=args.replicas, seed=args.seed, delta=delta,
                 dtau=args.dtau, t_equil=args.t_equil, t_run=args.t_run, n_blocks=args.blocks,
                 temperature=args.temperature, distribution=bool(args.distribution), **_run_kw(args))
    line = dsmc_outputs(res, args)
    _emit(args, "dsmc steady", res, res.parameters)
    if line and not args.json:
        print(line)


def cmd_cool(args):
    from .homogeneous import cooling

    _check_resume(args)
    res = cooling(args.alpha, dim=args.dim, n=args.n, replicas=args.replicas, seed=args.seed, dtau=args.dtau,
                  t_max=args.t_max, transient=args.transient, **_run_kw(args))
    _emit(args, "dsmc cool", res, res.parameters)


def _indexed(path, i, many):
    if path is None or not many:
        return path
    p = Path(path)
    return str(p.with_name(f"{p.stem}.{i}{p.suffix or '.npz'}"))


def cmd_relax(args):
    from ..io import write_csv
    from .homogeneous import collapse, relax

    _check_resume(args)
    ratios = args.t0_ratio
    initials = args.initial if len(args.initial) == len(ratios) else [args.initial[0]] * len(ratios)
    if len(args.initial) not in (1, len(ratios)):
        raise ValueError("--initial takes one value or one per --t0-ratio")
    kw = _run_kw(args)
    common = dict(dim=args.dim, n=args.n, seed=args.seed, delta=args.delta, dtau=args.dtau, t_max=args.t_max,
                  transient=args.transient)
    if len(ratios) == 1:
        res = relax(args.alpha, ratios[0], replicas=args.replicas, initial=initials[0], **common, **kw)
        if args.out_dir:
            from ..io import run_record, write_json

            stem = f"relax_alpha{args.alpha:g}_T0{ratios[0]:g}_{initials[0]}"
            header, rows = res.csv_rows()
            write_csv(Path(args.out_dir) / f"{stem}.csv", header, rows)
            write_json(Path(args.out_dir) / f"{stem}.json", run_record("dsmc relax", res.parameters,
                                                                      result=res.summary()))
        _emit(args, "dsmc relax", res, res.parameters)
        return
    # several runs: the collapse onto one a2(Delta*) curve; checkpoints PATH.i.npz per run
    runs = []
    for i, (r, ini) in enumerate(zip(ratios, initials)):
        ck = _indexed(args.checkpoint, i, True)
        kw_i = dict(kw, checkpoint=ck, resume=bool(args.resume and ck and Path(ck).exists()))
        runs.append(relax(args.alpha, r, replicas=args.replicas, initial=ini, **common, **kw_i))
    col = collapse(runs, n_bins=args.bins)
    if args.out_dir:
        from ..io import run_record, write_json
        from .figures import relax_collapse_figure

        relax_collapse_figure(col, args.out_dir, name=f"dsmc_relax_collapse_alpha{args.alpha:g}")
        write_json(Path(args.out_dir) / f"dsmc_relax_collapse_alpha{args.alpha:g}.json",
                   run_record("dsmc relax", {"alpha": args.alpha, "runs": list(zip(ratios, initials)), **common,
                                             "replicas": args.replicas, "seed": args.seed}, result=col.summary()))
        for res in runs:
            header, rows = res.csv_rows()
            write_csv(Path(args.out_dir) / f"relax_alpha{args.alpha:g}_T0{res.t0_ratio:g}_{res.initial}.csv",
                      header, rows)
    summary = col.summary()
    _emit(args, "dsmc relax", _Summary(summary, col.table()), {"alpha": args.alpha, "runs": list(zip(ratios, initials)),
                                                               **common, "replicas": args.replicas})


class _Summary:
    def __init__(self, d, text):
        self.d, self.text = d, text

    def as_dict(self):
        return self.d

    def table(self):
        return self.text


# -------------------------------------------------------------------------------------- viscosity
def cmd_viscosity(args):
    from ..particles.cli import slab_observers, trajectory_outputs
    from .inhomogeneous import shear_wave, viscosity

    _check_resume(args)
    delta = args.delta if args.delta is not None else (0.0 if args.alpha == 1.0 else 1.0)
    kw = _run_kw(args)
    common = dict(per_cell=args.per_cell, u0=args.u0, replicas=args.replicas, delta=delta, kicks=args.kicks,
                  dim=args.dim)
    single = len(args.k_l) == len(args.cell) == len(args.dt) == 1
    if not single and (args.checkpoint or args.resume or args.trajectory):
        raise ValueError("--checkpoint/--resume/--trajectory apply to a single (k-l, cell, dt) point; give one "
                         "value each")
    if single:
        observers = slab_observers(args)
        try:
            res = shear_wave(args.alpha, args.k_l[0], args.cell[0], args.dt[0], seed=args.seed, observers=observers,
                             **common, **kw)
        finally:
            for ob in observers:
                ob.close()
        _emit(args, "dsmc viscosity", res, res.parameters, *trajectory_outputs(observers))
        return
    for key in ("checkpoint", "resume", "max_chunks", "chunk_steps"):
        kw.pop(key, None)
    res = viscosity(args.alpha, args.k_l, args.cell, args.dt, seed=args.seed, **common, **kw)
    _emit(args, "dsmc viscosity", res, {"alpha": args.alpha, "k_l": args.k_l, "cell": args.cell, "dt": args.dt,
                                        "seed": args.seed, **common})


# ----------------------------------------------------------------------------------- conductivity
def cmd_conductivity(args):
    from .heat import conductivity, heat_k_arm

    if args.checkpoint or args.resume:
        raise ValueError("--checkpoint/--resume: a conductivity design is many runs; run it as a campaign "
                         "(deltagas sweep with the dsmc.heat and dsmc.gap kinds, resumable job by job)")
    delta = args.delta if args.delta is not None else (0.0 if args.alpha == 1.0 else 1.0)
    gap = {k: v for k, v in (("n", args.gap_n), ("replicas", args.gap_replicas), ("kicks", args.gap_kicks)) if v}
    args.k_l = list(heat_k_arm(args.alpha, args.dim)) if args.k_l is None else args.k_l
    res = conductivity(args.alpha, args.dim, args.k_l, args.cell, args.dt, replicas=args.replicas, kicks=args.kicks,
                       amplitude=args.amplitude, seed=args.seed, delta=delta, per_cell=args.per_cell, gap=gap,
                       quartic=args.quartic, progress=not args.quiet, threads=args.threads)
    _emit(args, "dsmc conductivity", res, {"alpha": args.alpha, "dim": args.dim, "k_l": args.k_l, "cell": args.cell,
                                           "dt": args.dt, "seed": args.seed, "replicas": args.replicas,
                                           "kicks": args.kicks, "amplitude": args.amplitude})


# ----------------------------------------------------------------------------------------- figure
def cmd_figure(args):
    from .figures import dsmc_vs_theory
    from .homogeneous import steady
    from .inhomogeneous import shear_wave

    from .._validation import check_dim
    from ..io import check_formats

    formats = check_formats(args.formats)
    dim = check_dim(args.dim)
    if args.source:
        data = json.loads(Path(args.source).read_text())
        data = data.get("result", data)
        steady_pts = data["steady"]
        visc = [(v["alpha"], v["eta_bar"], v.get("label", "DSMC")) for v in data.get("viscosity", [])]
    else:
        steady_pts = [steady(a, dim=dim, n=args.n, replicas=args.replicas, seed=args.seed + i,
                             progress=not args.quiet, threads=args.threads) for i, a in enumerate(args.alphas)]
        visc = []
        if args.viscosity:
            for i, a in enumerate(args.alphas):
                r = shear_wave(a, args.k_l, replicas=args.viscosity_replicas, seed=args.seed + 100 + i,
                               delta=0.0 if a == 1.0 else 1.0, dim=dim, progress=not args.quiet,
                               threads=args.threads)
                visc.append((a, r.eta_bar, f"DSMC k l = {args.k_l:g} (not extrapolated)"))
    files = dsmc_vs_theory(steady_pts, visc, args.out_dir, formats, dim=dim,
                           name="dsmc_vs_theory" if dim == 2 else f"dsmc_vs_theory_d{dim}")
    if args.json:
        print(json.dumps({"files": [str(f) for f in files]}, indent=2))
    else:
        print("wrote " + ", ".join(str(f) for f in files))


# --------------------------------------------------------------------------------------- register
def register(subparsers):
    """Add ``dsmc`` and its subcommands to the ``deltagas`` parser."""
    p = subparsers.add_parser("dsmc", help="direct simulation Monte Carlo of the Delta-model Boltzmann equation")
    sub = p.add_subparsers(dest="dsmc_command", required=True, parser_class=type(p))

    s = sub.add_parser("steady", help="homogeneous steady state: Delta*_st, a2, T_st with error bars")
    s.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    s.add_argument("--delta", type=float, default=None,
                   help="the speed Delta (default 1; 0 for alpha = 1, the elastic gas)")
    s.add_argument("--n", type=int, default=None, help=f"particles per replica (default {config.DSMC_N})")
    s.add_argument("--replicas", type=int, default=None, help=f"independent replicas (default {config.DSMC_REPLICAS})")
    s.add_argument("--dtau", type=float, default=None, help=f"step, mean free times (default {config.DSMC_DTAU})")
    s.add_argument("--t-equil", type=float, default=None,
                   help=f"equilibration, mean free times (default: the larger of {config.DSMC_EQUIL_MFT:g} and "
                        f"{config.DSMC_EQUIL_RELAX:g} relaxation times of T)")
    s.add_argument("--t-run", type=float, default=None,
                   help=f"production, mean free times (default: the larger of {config.DSMC_RUN_MFT:g} and "
                        f"{config.DSMC_RUN_RELAX:g} relaxation times of T)")
    s.add_argument("--blocks", type=int, default=None, help=f"blocks per replica (default {config.DSMC_BLOCKS})")
    s.add_argument("--temperature", type=float, default=1.0,
                   help="temperature of the elastic gas (alpha = 1, Delta = 0; default 1)")
    _common(s)
    from ..particles.cli import add_dsmc_arguments

    add_dsmc_arguments(s)
    s.set_defaults(func=cmd_steady)

    r = sub.add_parser("relax", help="homogeneous hydrodynamics: relaxation from T0 = R T_st onto a2(Delta*)")
    r.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha < 1")
    r.add_argument("--t0-ratio", type=float, nargs="+", required=True, help="T0 / T_st (one or several)")
    r.add_argument("--initial", nargs="+", default=["maxwell"], choices=("maxwell", "shell"),
                   help="initial distribution(s), one or one per --t0-ratio: maxwell (a2 = 0, the default) or "
                        "shell (all speeds equal)")
    r.add_argument("--delta", type=float, default=1.0, help="the speed Delta (default 1)")
    r.add_argument("--n", type=int, default=None, help=f"particles per replica (default {config.DSMC_N})")
    r.add_argument("--replicas", type=int, default=8, help="independent replicas (default 8)")
    r.add_argument("--dtau", type=float, default=None, help=f"step, mean free times (default {config.DSMC_DTAU})")
    r.add_argument("--t-max", type=float, default=None,
                   help=f"run length, mean free times at the current temperature (default {config.DSMC_RELAX_MFT:g})")
    r.add_argument("--transient", type=float, default=None,
                   help=f"excluded transient, mean free times (default {config.DSMC_TRANSIENT_MFT:g})")
    r.add_argument("--bins", type=int, default=24, help="Delta* bins of the collapse (default 24)")
    r.add_argument("--out-dir", default=None, metavar="DIR",
                   help="write CSV series (and the collapse figure) into this folder (default: none)")
    _common(r)
    r.set_defaults(func=cmd_relax)

    c = sub.add_parser("cool", help="homogeneous cooling state (Delta = 0): Haff's law and a2")
    c.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha < 1")
    c.add_argument("--n", type=int, default=None, help=f"particles per replica (default {config.DSMC_N})")
    c.add_argument("--replicas", type=int, default=None, help=f"independent replicas (default {config.DSMC_REPLICAS})")
    c.add_argument("--dtau", type=float, default=None, help=f"step, mean free times (default {config.DSMC_DTAU})")
    c.add_argument("--t-max", type=float, default=None,
                   help=f"run length, mean free times at the current temperature (default {config.DSMC_HCS_MFT:g})")
    c.add_argument("--transient", type=float, default=None,
                   help=f"excluded transient, mean free times (default {config.DSMC_HCS_TRANSIENT:g})")
    _common(c)
    c.set_defaults(func=cmd_cool)

    v = sub.add_parser("viscosity", help="shear viscosity from the decay of a transverse wave (d = 2, 3)")
    v.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    v.add_argument("--delta", type=float, default=None, help="the speed Delta (default 1; 0 for alpha = 1)")
    v.add_argument("--k-l", type=float, nargs="+", default=[0.2],
                   help="k times the mean free path, one or several (default 0.2; several: extrapolated to k -> 0)")
    v.add_argument("--cell", type=float, nargs="+", default=[config.DSMC_SHEAR_CELL],
                   help=f"cell width, mean free paths (default {config.DSMC_SHEAR_CELL})")
    v.add_argument("--dt", type=float, nargs="+", default=[config.DSMC_SHEAR_DT],
                   help=f"time step, mean free times (default {config.DSMC_SHEAR_DT})")
    v.add_argument("--per-cell", type=int, default=None, help=f"particles per cell (default {config.DSMC_SHEAR_PER_CELL})")
    v.add_argument("--u0", type=float, default=None, help=f"wave amplitude / v0 (default {config.DSMC_SHEAR_U0})")
    v.add_argument("--replicas", type=int, default=None, help=f"replicas (default {config.DSMC_SHEAR_REPLICAS})")
    v.add_argument("--kicks", type=int, default=None, help=f"waves per replica (default {config.DSMC_SHEAR_KICKS})")
    _common(v)
    from ..particles.cli import add_slab_arguments

    add_slab_arguments(v)
    v.set_defaults(func=cmd_viscosity)

    h = sub.add_parser("conductivity", help="kappa_bar and mu_bar from temperature and density waves: the "
                                            "hydrodynamic modes and the constitutive relation, extrapolated")
    h.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    h.add_argument("--delta", type=float, default=None, help="the speed Delta (default 1; 0 for alpha = 1)")
    h.add_argument("--k-l", type=float, nargs="+", default=None,
                   help="k times the mean free path (default: the first arm of "
                        f"{' / '.join(' '.join(map(str, a)) for a in config.DSMC_HEAT_K_ARMS)} above "
                        f"{config.DSMC_HEAT_CROSSOVER:g} times the gap crossover k* = z_T / c_s)")
    h.add_argument("--cell", type=float, nargs="+", default=list(config.DSMC_HEAT_CELLS),
                   help=f"cell widths, mean free paths (default {' '.join(map(str, config.DSMC_HEAT_CELLS))})")
    h.add_argument("--dt", type=float, nargs="+", default=list(config.DSMC_HEAT_DTS),
                   help=f"time steps, mean free times (default {' '.join(map(str, config.DSMC_HEAT_DTS))})")
    h.add_argument("--per-cell", type=int, default=None, help=f"particles per cell (default {config.DSMC_SHEAR_PER_CELL})")
    h.add_argument("--replicas", type=int, default=None, help=f"replicas, even (default {config.DSMC_HEAT_REPLICAS})")
    h.add_argument("--kicks", type=int, default=None, help=f"waves per replica and kind (default {config.DSMC_HEAT_KICKS})")
    h.add_argument("--amplitude", type=float, default=None,
                   help=f"wave amplitude dT/T, dn/n (default {config.DSMC_HEAT_AMPLITUDE})")
    h.add_argument("--gap-n", type=int, default=None, help=f"particles of the k = 0 runs (default {config.DSMC_GAP_N})")
    h.add_argument("--gap-replicas", type=int, default=None, help="replicas of the k = 0 runs")
    h.add_argument("--gap-kicks", type=int, default=None, help="waves per replica of the k = 0 runs")
    h.add_argument("--quartic", action="store_true", help="add a (k l)^4 term to the k extrapolation (>= 4 k values)")
    _common(h)
    h.set_defaults(func=cmd_conductivity)

    f = sub.add_parser("figure", help="the dsmc_vs_theory figure (Delta*_st, a2,st, eta_bar_st against alpha)")
    f.add_argument("--from", dest="source", default=None,
                   help="a results JSON of scripts/dsmc_validate.py (else the points are computed now)")
    f.add_argument("--out-dir", default="results/dsmc", metavar="DIR", help="output folder (default results/dsmc)")
    f.add_argument("--formats", default="png,pdf", help="figure formats (default png,pdf)")
    f.add_argument("--alphas", type=float, nargs="+", default=[0.5, 0.6, 0.7, 0.8, 0.9, 0.95],
                   help="restitution coefficients of the steady runs (default 0.5 0.6 0.7 0.8 0.9 0.95)")
    f.add_argument("--n", type=int, default=None, help=f"particles per replica of the steady runs (default {config.DSMC_N})")
    f.add_argument("--replicas", type=int, default=None,
                   help=f"replicas of the steady runs (default {config.DSMC_REPLICAS})")
    f.add_argument("--viscosity", action="store_true", help="also run one shear wave per alpha")
    f.add_argument("--k-l", type=float, default=0.2, help="k l of those shear waves (default 0.2)")
    f.add_argument("--viscosity-replicas", type=int, default=None,
                   help=f"replicas of those shear waves (default {config.DSMC_SHEAR_REPLICAS})")
    f.add_argument("--dim", type=int, default=2, help="dimension d of the computed points (2 or 3; default 2)")
    f.add_argument("--seed", type=int, default=0, help="random seed (default 0); equal seeds give equal runs")
    f.add_argument("--threads", type=int, default=None,
                   help="numba threads (default: all cores; results do not depend on it)")
    f.add_argument("--quiet", action="store_true", help="no progress bars")
    f.add_argument("--json", action="store_true", help="print the list of files as JSON")
    f.set_defaults(func=cmd_figure)
