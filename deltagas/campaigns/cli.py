"""``deltagas sweep`` (and, when the simulation layers are present, ``deltagas validate``)."""

from __future__ import annotations


def cmd_sweep(args):
    from .sweep import load_sweep, run_sweep

    spec = load_sweep(args.file)
    executor = client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise ValueError("--scheduler needs dask.distributed: pip install 'dask[distributed]'") from None
        client = executor = Client(args.scheduler)
    try:
        res = run_sweep(spec, args.store, executor, max_workers=args.workers, retries=args.retries,
                        progress=not args.quiet)
    finally:
        if client is not None:
            client.close()
    if args.json:
        print(res.to_json())
    else:
        print(f"{res.name}: {res.total} jobs, {res.skipped} already done, {res.ran} run, {res.failed} failed "
              f"({res.wall_s:.1f} s); table: {res.table}")
        for jid, why in res.failures.items():
            print(f"  failed {jid}: {why}")


def register(sub):
    s = sub.add_parser("sweep", help="run a parameter sweep described by a TOML file")
    s.add_argument("file", help="sweep file (TOML: [sweep] kind/seeds, [parameters], [grid])")
    s.add_argument("--store", default=None, help="results folder (default: the file's store or results/<name>)")
    s.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (tcp://host:port)")
    s.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    s.add_argument("--retries", type=int, default=2, help="runs of a lost or failing job before giving up")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    s.add_argument("--json", action="store_true", help="print the summary as JSON")
    s.set_defaults(func=cmd_sweep)
