"""Particle states users can look at and take elsewhere: trajectories, pictures, structure, distributions.

Modules
-------
trajectory.py    GSD (HOOMD-blue's format) trajectories: :class:`TrajectoryWriter` (any run calls it with its
                 state), :func:`read_frame`, and the writer as an observer of the MD runs (:class:`MDTrajectory`)
                 and of the slab DSMC (:class:`SlabTrajectory`)
structure.py     g(r) and S(k) through freud, the contact value g(sigma+) by a stated extrapolation,
                 :class:`StructureObserver` of the MD runs, CSV and figure
distribution.py  histograms of the reduced speed and of one velocity component with block error bars, beside
                 f_M and the Sonine forms f_M (1 + a2 S2 + a3 S3) of any theory; the DSMC and MD samplers;
                 CSV and figure
show.py          ``deltagas show FILE``: a configuration drawn to scale, a velocity cloud, or hydro fields
observers.py     the observer seam of the MD runs and the slab DSMC (what an observer is, how a run calls it)

``gsd`` and ``freud-analysis`` are optional dependencies (``pip install "deltagas[particles]"``): the package
imports without them, and the functions that need them raise a ValueError naming the missing package.
See ``docs/particles.md``.
"""

from .observers import Observer

__all__ = ["Observer", "require"]


def require(module: str, package: str | None = None, purpose: str = ""):
    """Import and return ``module``; without it raise a ValueError naming the package to install."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        pkg = package or module
        why = f" for {purpose}" if purpose else ""
        raise ValueError(f"the Python package '{pkg}' is needed{why} but is not installed: pip install "
                         f"'{pkg}' (or pip install 'deltagas[particles]')") from None
