"""Compile the package's numba kernels into their on-disk cache before the tests start (run by conftest).

Every kernel is ``cache=True``: the first process that compiles one writes it, later ones load it in a
fraction of a second.  On a fresh clone the MD engines alone take about two CPU minutes to compile; without
this step each test worker, and each pool or command-line subprocess the tests start before the cache is
written, compiles them again.  ``python tests/warm_cache.py GROUP ...`` compiles the groups named (lists,
cells, dsmc, theory); conftest runs the list and cell engines in one process, DSMC and theory beside it, before
the tests start.  The runs are tiny and their results are thrown away.
"""

import sys


def lists():
    from deltagas.md import EventDrivenMD, random_configuration

    for dim in (2, 3):
        conf = random_configuration(64, 0.2, dim, seed=1)  # melting runs the default (lists) engine
        e = EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.1, engine="lists")
        e.run(events=200)
        e.sort()
        e.run(events=200)


def cells():
    from deltagas.md import EventDrivenMD
    from deltagas.md.initial import lattice_positions, maxwellian_velocities

    for dim in (2, 3):
        pos, box = lattice_positions(64, 0.2, dim, 1.0, 1)  # no melting: this group compiles the cell engine only
        v = maxwellian_velocities(pos.shape[0], dim, 1.0, 1.0, 1, 0)
        e = EventDrivenMD(pos, v, box, alpha=0.9, delta=0.1, engine="cells")
        e.run(events=200)
        e.sort()
        e.run(events=200)


def dsmc():
    from deltagas import dsmc

    for dim in (2, 3):
        dsmc.steady(0.9, dim=dim, n=1000, replicas=1, seed=1, progress=False, max_chunks=1)
    for dim in (2, 3):
        box = dsmc.SlabDSMC(0.9, dim=dim, k_l=0.3, replicas=2)
        box.advance(box.per)
        # a run in chunks writes its records into slices of the run's array: the slab step's other
        # specialisation (non-contiguous records; about 27 s of one core), which the heat and slab tests,
        # the gap runs and the validation's pool processes would otherwise each compile
        box.run(2 * box.per, chunk_steps=box.per)


def theory():
    import deltagas

    for dim in (2, 3):
        deltagas.normal_solutions(0.9, dim=dim)
    deltagas.normal_solutions(0.9, theory=deltagas.SecondSonine())  # the vector march of the Sonine systems


if __name__ == "__main__":
    for name in sys.argv[1:]:
        {"lists": lists, "cells": cells, "dsmc": dsmc, "theory": theory}[name]()
