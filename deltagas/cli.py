"""The ``deltagas`` command line.

Subcommands: ``reproduce``, ``steady``, ``coefficients``, ``verify-seed``, plus those registered by the
modules in :data:`PLUGIN_MODULES`.  Bad input exits with status 2 and a one-line message naming the
parameter; ``--json`` prints machine-readable output.
"""

from __future__ import annotations

import argparse
import json
import sys

from . import config
from ._version import __version__


#: Modules that contribute subcommands through a ``register(subparsers)`` function, if present.
PLUGIN_MODULES = ("deltagas.dsmc.cli", "deltagas.md.cli", "deltagas.hydro.cli", "deltagas.campaigns.cli",
                  "deltagas.particles.cli")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit status 2)."""

    def error(self, message):  # pragma: no cover - exercised through main()
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_theory_arguments(p, phi=True):
    """``--theory NAME``, ``--formulas SET`` and (``phi=True``) ``--phi F``, ``--chi``: the theory object of a
    subcommand (:func:`theory_from_args`)."""
    from .theory import THEORIES

    p.add_argument("--theory", default=None, choices=tuple(THEORIES),
                   help="theory of the coefficients (default first-sonine, the seed's; enskog when --phi > 0)")
    p.add_argument("--formulas", default=config.DEFAULT_FORMULAS, choices=config.FORMULA_SETS,
                   help="closed forms: verified (default) or exactly as printed in the seed")
    if phi:
        p.add_argument("--phi", type=float, default=0.0,
                       help="packing fraction of the state (default 0: the dilute theory; > 0: the Enskog theory)")
        p.add_argument("--chi", default=None,
                       help="pair correlation at contact for --phi: eos (default: Henderson for d = 2, "
                            "Carnahan-Starling for d = 3), henderson, carnahan-starling, or a number")


def _chi_option(text):
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        return text


def theory_from_args(args):
    """The theory object meant by ``--theory``, ``--formulas``, ``--phi`` and ``--chi`` (one object, built at the
    edge): ``--phi`` > 0 without ``--theory`` means the Enskog theory; a theory without a packing fraction
    refuses ``--phi``."""
    from .theory import make_theory

    phi = getattr(args, "phi", 0.0) or 0.0
    chi = _chi_option(getattr(args, "chi", None))
    name = args.theory or ("enskog" if phi or chi is not None else "first-sonine")
    opts = {"formulas": args.formulas}
    if phi:
        opts["phi"] = phi
    if chi is not None:
        opts["chi"] = chi
    return make_theory(name, **opts)


def _add_common(p, formulas=True, dim=True):
    if dim:
        p.add_argument("--dim", type=int, default=2, help="dimension d (2 or 3; default 2)")
    if formulas:
        add_theory_arguments(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")


def _print(result, as_json):
    if as_json:
        print(json.dumps(result.as_dict(), indent=2))
    else:
        print(result.table())


def cmd_reproduce(args):
    from .figures import reproduce

    res = reproduce(args.out, dim=args.dim, formats=args.formats, progress=not args.quiet)
    if args.json:
        print(res.to_json())
    else:
        print(f"wrote {len(res.files)} files to {res.out_dir} in {res.wall_s:.1f} s")
        if res.differing_figures:
            print("printed and verified closed forms differ in: " + ", ".join(res.differing_figures))


def cmd_steady(args):
    from .theory import steady_state

    _print(steady_state(args.alpha, args.dim, args.method, theory=theory_from_args(args)), args.json)


def cmd_coefficients(args):
    from .theory import coefficients

    _print(coefficients(args.alpha, args.delta_star, args.dim, method=args.method,
                        delta_star_max=args.delta_star_max, theory=theory_from_args(args)), args.json)


def cmd_verify_seed(args):
    from .verify import verify_seed

    kw = {"method": args.method, "dims": tuple(args.dims)}
    if args.samples is not None:
        kw["samples"] = args.samples
    if args.seed is not None:
        kw["seed"] = args.seed
    report = verify_seed(**kw)
    if args.json:
        print(json.dumps(report.as_dict(), indent=2))
    else:
        print(report.table())


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="deltagas", description="Kinetic theory and simulation of the Delta-model of a confined "
                "quasi-two-dimensional granular gas.",
                epilog="Every subcommand has its own --help (deltagas dsmc steady --help).  Bad input exits with "
                "status 2 and one line naming the parameter.  The manual: README.md, docs/ (python -m sphinx -b "
                "html docs build/manual).")
    p.add_argument("--version", action="version", version=f"deltagas {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    r = sub.add_parser("reproduce", help="regenerate Figs. 1-9 of the seed, their data and a summary table")
    r.add_argument("--out", default="results", metavar="DIR", help="output folder (default results/)")
    r.add_argument("--dim", type=int, default=2, help="dimension d (default 2, as in the seed)")
    r.add_argument("--formats", default="png,pdf", help="comma-separated figure formats (default png,pdf)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--json", action="store_true", help="print the list of files as JSON")
    r.set_defaults(func=cmd_reproduce)

    s = sub.add_parser("steady", help="coefficients of the homogeneous steady state")
    s.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    s.add_argument("--method", default="closed", choices=("closed", "normal"),
                   help="a2 from (4.5) (closed, the default: the seed's Sec. 4) or from the normal solution "
                        "of (ap1.14) (normal)")
    _add_common(s)
    s.set_defaults(func=cmd_steady)

    c = sub.add_parser("coefficients", help="normal-solution coefficients at one Delta*")
    c.add_argument("--alpha", type=float, required=True, help="restitution coefficient, 0 < alpha <= 1")
    c.add_argument("--delta-star", type=float, required=True, help="reduced speed Delta* = Delta/v0 >= 0")
    c.add_argument("--method", default="robust", choices=("robust", "paper"),
                   help="identification of the normal solution (default robust)")
    c.add_argument("--delta-star-max", type=float, default=None,
                   help=f"upper end of the Delta* range (default {config.DELTA_STAR_MAX:g})")
    _add_common(c)
    c.set_defaults(func=cmd_coefficients)

    v = sub.add_parser("verify-seed", help="check the printed collision integrals against an independent evaluation")
    v.add_argument("--method", default="quadrature", choices=("quadrature", "montecarlo", "both"),
                   help="independent evaluation: deterministic quadrature (default), Monte Carlo, or both")
    v.add_argument("--samples", type=int, default=None,
                   help=f"Monte Carlo samples per integral and point (default {config.MC_SAMPLES})")
    v.add_argument("--seed", type=int, default=None, help="Monte Carlo seed (default 0); equal seeds give equal runs")
    v.add_argument("--dims", type=int, nargs="+", default=[2, 3], help="dimensions (default 2 3)")
    v.add_argument("--json", action="store_true", help="print JSON instead of a table")
    v.set_defaults(func=cmd_verify_seed)

    # simulation and workflow subpackages add their own subcommands: module.register(subparsers)
    import importlib
    import importlib.util

    for name in PLUGIN_MODULES:
        if importlib.util.find_spec(name.rsplit(".", 1)[0]) is not None and importlib.util.find_spec(name):
            importlib.import_module(name).register(sub)
    return p


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        rc = args.func(args)  # None, or an exit status (e.g. validate: 1 when a criterion fails)
    except ValueError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
        print(f"deltagas: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover
        print("deltagas: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (deltagas ... | head): no traceback
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # nothing left to flush at exit
        return 0
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
