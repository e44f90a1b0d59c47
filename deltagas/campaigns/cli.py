"""``deltagas sweep`` and ``deltagas validate``."""

from __future__ import annotations

import contextlib


@contextlib.contextmanager
def _client(address):
    """A client of the user's running Dask scheduler at ``address`` (None: no client, local pool)."""
    if not address:
        yield None
        return
    try:
        from distributed import Client
    except ImportError:
        raise ValueError("--scheduler needs dask.distributed: pip install 'dask[distributed]'") from None
    client = Client(address)
    try:
        yield client
    finally:
        client.close()


def cmd_sweep(args):
    from .sweep import load_sweep, run_sweep

    spec = load_sweep(args.file)
    with _client(args.scheduler) as executor:
        res = run_sweep(spec, args.store, executor, max_workers=args.workers, retries=args.retries,
                        progress=not args.quiet)
    if args.json:
        print(res.to_json())
    else:
        print(f"{res.name}: {res.total} jobs, {res.skipped} already done, {res.ran} run, {res.failed} failed "
              f"({res.wall_s:.1f} s); table: {res.table}")
        for jid, why in res.failures.items():
            print(f"  failed {jid}: {why}")


def cmd_validate(args):
    import sys

    from ..theory import make_theory
    from .validate import run_validation

    with _client(args.scheduler) as executor:
        rep = run_validation(args.out, args.quick, executor, max_workers=args.workers, retries=args.retries,
                             progress=not args.quiet, command="deltagas " + " ".join(sys.argv[1:]),
                             theories=[make_theory(name) for name in args.theory])
    print(rep.to_json() if args.json else rep.table())
    return 0 if rep.passed else 1


def _executor_options(s):
    s.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of a running Dask scheduler, tcp://host:port (default: a local process pool)")
    s.add_argument("--workers", type=int, default=None, help="local worker processes, >= 1 (default: all cores)")
    s.add_argument("--retries", type=int, default=2, help="runs of a lost or failing job before giving up (default 2)")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.add_argument("--json", action="store_true", help="print the summary as JSON")


def register(sub):
    from ..theory import THEORIES

    s = sub.add_parser("sweep", help="run a parameter sweep described by a TOML file")
    s.add_argument("file", help="sweep file (TOML: [sweep] kind/seeds, [parameters], [grid])")
    s.add_argument("--store", default=None, metavar="DIR",
                   help="results folder (default: the file's store, else results/<name>)")
    _executor_options(s)
    s.set_defaults(func=cmd_sweep)

    v = sub.add_parser("validate", help="the standard campaign: DSMC and MD against the theory, in one report",
                       description="Run the standard validation campaign (DSMC steady states, relaxation collapse, "
                       "shear viscosity, dilute MD) and write OUT/report.md with figures. Finished jobs are kept "
                       "in OUT/store and reused by a re-run. Exit status 1 if a stated criterion fails.")
    v.add_argument("--quick", action="store_true",
                   help="the quick campaign (37 jobs, about 5 minutes on 2 cores; default: the full one, 158 jobs, "
                        "about 2 hours)")
    v.add_argument("--out", default="results/validate", metavar="DIR", help="output folder (default results/validate)")
    v.add_argument("--theory", nargs="+", default=["first-sonine", "second-sonine"], choices=tuple(THEORIES),
                   help="theories beside the particles, the first the primary one (default first-sonine "
                        "second-sonine)")
    _executor_options(v)
    v.set_defaults(func=cmd_validate)
