"""Command-line pieces of :mod:`deltagas.particles`.

* ``deltagas show FILE [--frame K] [--out FILE.png]`` (registered through :func:`register`);
* the options the MD runs gain (:func:`add_md_arguments`): ``--trajectory FILE.gsd``, ``--trajectory-every T``,
  ``--trajectory-precision``, and for ``md steady`` ``--structure [STEM]``, ``--structure-every K``,
  ``--distribution [STEM]``; :func:`md_observers` builds the observers, :func:`md_outputs` writes what they
  measured;
* ``deltagas dsmc steady --distribution [STEM]`` (:func:`add_dsmc_arguments`, :func:`dsmc_outputs`);
* ``deltagas dsmc viscosity --trajectory FILE.gsd [--trajectory-every T]`` (:func:`add_slab_arguments`,
  :func:`slab_observers`, :func:`trajectory_outputs`).
"""

from __future__ import annotations

import json


def _formats(args):
    fm = tuple(f for f in getattr(args, "figure_formats", "png,pdf").split(",") if f)
    bad = [f for f in fm if f not in ("png", "pdf", "svg")]
    if bad or not fm:
        raise ValueError(f"figure-formats must be a comma-separated list of png, pdf, svg; got {args.figure_formats!r}")
    return fm


def _figure_formats_argument(p):
    p.add_argument("--figure-formats", default="png,pdf", help="formats of the figures (default png,pdf)")


# ------------------------------------------------------------------------------------ MD
def add_trajectory_arguments(p, what="positions, velocities, box, diameter",
                             every="collisions per particle between frames (rounded to whole steps"):
    """``--trajectory FILE.gsd``, ``--trajectory-every T``, ``--trajectory-precision`` (MD and slab DSMC)."""
    p.add_argument("--trajectory", default=None, metavar="FILE.gsd",
                   help=f"write a GSD trajectory (HOOMD format: {what}, the run's parameters); continued without "
                        f"duplicate frames on --resume")
    p.add_argument("--trajectory-every", type=float, default=None, metavar="T",
                   help=f"{every}; default: 100 frames)")
    p.add_argument("--trajectory-precision", default="double", choices=("double", "single"),
                   help="floats in the trajectory (default double: the run's numbers bit for bit)")


def _trajectory(args, cls):
    if getattr(args, "trajectory", None):
        return [cls(args.trajectory, args.trajectory_every, args.trajectory_precision)]
    if getattr(args, "trajectory_every", None) is not None:
        raise ValueError("trajectory-every needs --trajectory FILE.gsd")
    return []


def add_md_arguments(p, steady=True):
    add_trajectory_arguments(p)
    if steady:
        p.add_argument("--structure", nargs="?", const="md_structure", default=None, metavar="STEM",
                       help="measure g(r), g(sigma+) and S(k) (freud); writes STEM_gr.csv, STEM_contact.csv, "
                            "STEM_sk.csv, STEM.png/.pdf and adds chi_contact to the result (default STEM md_structure)")
        p.add_argument("--structure-every", type=int, default=1, metavar="K",
                       help="g(r) at every K-th sample (default 1)")
        p.add_argument("--distribution", nargs="?", const="md_distribution", default=None, metavar="STEM",
                       help="histogram the reduced speed and one velocity component against f_M and the Sonine "
                            "forms: STEM_speed.csv, STEM_component.csv, STEM.png/.pdf (default STEM md_distribution)")
    _figure_formats_argument(p)


def md_observers(args) -> list:
    """The observers the MD options ask for (before the run: a missing package fails here)."""
    from .trajectory import MDTrajectory

    obs = _trajectory(args, MDTrajectory)
    if getattr(args, "structure", None):
        from .structure import StructureObserver

        obs.append(StructureObserver(every=args.structure_every))
    if getattr(args, "distribution", None):
        from .distribution import MDDistribution

        obs.append(MDDistribution())
    if obs:
        _formats(args)
    return obs


def md_outputs(result, args, observers) -> tuple[dict, list[str]]:
    """Write what the observers measured; returns (keys added to the JSON result, lines for the table)."""
    formats = _formats(args) if observers else ()
    extra, lines = trajectory_outputs(observers)
    for ob in observers:
        if ob.name == "structure":
            s = ob.result()
            ref = s.compare(result)
            files = s.write(args.structure, formats)
            extra["chi_contact"] = {"mean": s.chi_contact.mean, "err": s.chi_contact.err}
            extra["structure"] = {"references": ref, "contact_fit": s.contact_fit, "configurations": s.configurations,
                                  "files": [str(f) for f in files]}
            lines.append(f"chi_contact (g(sigma+) from g(r)) {s.chi_contact.mean:.6g} +- {s.chi_contact.err:.2g}; "
                         f"chi from the collision frequency {result.chi.mean:.6g} +- {result.chi.err:.2g}, from the "
                         f"virial {result.chi_virial.mean:.6g} +- {result.chi_virial.err:.2g}, {ref.get('eos')} "
                         f"{ref.get('chi_eos', float('nan')):.6g}; wrote {', '.join(str(f) for f in files)}")
        elif ob.name == "distribution":
            d = ob.result()
            extra["distribution"], text = _distribution_outputs(d, args.distribution, formats)
            lines.append(text)
    return extra, lines


# ------------------------------------------------------------------------------------ DSMC
def add_slab_arguments(p):
    """The trajectory options of the slab DSMC commands (``dsmc viscosity``)."""
    add_trajectory_arguments(p, "one replica's positions along x and velocities",
                             "mean free times between frames (rounded to whole sampling intervals")


def slab_observers(args) -> list:
    """The observers the slab DSMC options ask for (before the run: a missing gsd fails here)."""
    from .trajectory import SlabTrajectory

    return _trajectory(args, SlabTrajectory)


def trajectory_outputs(observers) -> tuple[dict, list[str]]:
    """The trajectory's summary (for the JSON result) and its line (for the table)."""
    for ob in observers:
        if ob.name == "trajectory":
            return {"trajectory": ob.summary()}, [f"trajectory: {ob.summary()['frames']} frames in {ob.path}"]
    return {}, []


def add_dsmc_arguments(p):
    p.add_argument("--distribution", nargs="?", const="dsmc_distribution", default=None, metavar="STEM",
                   help="also histogram the reduced speed and one velocity component against f_M and the Sonine "
                        "forms: STEM_speed.csv, STEM_component.csv, STEM.png/.pdf (default STEM dsmc_distribution)")
    _figure_formats_argument(p)


def dsmc_outputs(result, args) -> str | None:
    """Write the distribution of a DSMC steady result (``--distribution``); returns a line for the table."""
    if not getattr(args, "distribution", None) or result.distribution is None:
        return None
    from .distribution import VelocityDistribution

    summary, text = _distribution_outputs(VelocityDistribution.from_dict(result.distribution), args.distribution,
                                          _formats(args))
    result.distribution["verdict"] = summary["verdict"]
    result.distribution["files"] = summary["files"]
    return text


def _distribution_outputs(d, stem, formats):
    from .distribution import default_theories

    theories = default_theories()
    files = d.write(stem, theories, formats)
    verdict = {w: d.verdict(theories, w) for w in ("speed", "component")}
    summary = {"a2": {"mean": d.a2.mean, "err": d.a2.err}, "a3": {"mean": d.a3.mean, "err": d.a3.err},
               "samples": d.samples, "verdict": verdict, "files": [str(f) for f in files]}
    v = verdict["speed"]
    parts = [f"{k}: 3 sigma off from c = {c['c_3sigma']}, 10 % off from c = {c['c_10pct']}"
             for k, c in v["curves"].items()]
    text = (f"velocity distribution ({d.samples:.3g} velocities): a2 = {d.a2.mean:.5f} +- {d.a2.err:.1g}, a3 = "
            f"{d.a3.mean:.5f} +- {d.a3.err:.1g}; speed tail measured (< 20 % error) to c = {v['tail_reach']:.2f}; "
            + "; ".join(parts) + f"; wrote {', '.join(str(f) for f in files)}")
    return summary, text


# ------------------------------------------------------------------------------------ show
def cmd_show(args):
    from .show import show

    out = show(args.file, frame=args.frame, out=args.out, color=args.color, view=args.view, z=args.z,
               dpi=args.dpi)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"wrote {', '.join(out['files'])} ({out['what']})")


def register(subparsers):
    s = subparsers.add_parser("show", help="draw a particle state (GSD trajectory frame, MD checkpoint or configuration, "
                                           "DSMC checkpoint) or hydro fields")
    s.add_argument("file", help="a .gsd trajectory, a deltagas .npz state (md checkpoint or configuration, DSMC "
                                "checkpoint), a hydro fields_*.npz or a hydro output folder")
    s.add_argument("--frame", type=int, default=-1, help="frame of a trajectory or index of hydro fields (default -1: last)")
    s.add_argument("--out", default=None, metavar="FILE", help="output file (.png or .pdf; no suffix: both); default next to FILE")
    s.add_argument("--color", default="energy", choices=("energy", "speed"),
                   help="colour particles by kinetic energy (m V^2 / 2T) or speed (|V| / v0) (default energy)")
    s.add_argument("--view", default="slice", choices=("slice", "projection"),
                   help="spheres: a slice through the box (circles of the cross-sections) or a projection along z "
                        "(default slice)")
    s.add_argument("--z", type=float, default=None, help="height of the slice (default: the box centre)")
    s.add_argument("--dpi", type=int, default=150, help="resolution of PNG output (default 150)")
    s.add_argument("--json", action="store_true", help="print what was written as JSON")
    s.set_defaults(func=cmd_show)
