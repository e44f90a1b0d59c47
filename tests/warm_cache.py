"""Compile the package's numba kernels into their on-disk cache before the tests start (run by conftest).

Every kernel is ``cache=True``: the first process that compiles one writes it, later ones load it in a
fraction of a second.  On a fresh clone the MD engines alone take about two CPU minutes to compile; without
this step each test worker, and each pool or command-line subprocess the tests start before the cache is
written, compiles them again.  ``python tests/warm_cache.py md|dsmc|theory`` compiles one group (conftest
runs the groups side by side).  The runs are tiny and their results are thrown away.
"""

import sys


def md():
    from deltagas.md import EventDrivenMD, random_configuration

    for dim in (2, 3):
        conf = random_configuration(64, 0.2, dim, seed=1)  # compiles the default (lists) engine in melting
        for engine in ("lists", "cells"):
            e = EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.1, engine=engine)
            e.run(events=200)
            e.sort()
            e.run(events=200)


def dsmc():
    from deltagas import dsmc

    for dim in (2, 3):
        dsmc.steady(0.9, dim=dim, n=1000, replicas=1, seed=1, progress=False, max_chunks=1)
    box = dsmc.SlabDSMC(0.9, dim=2, k_l=0.3, replicas=2)
    box.advance(box.per)


def theory():
    import deltagas

    for dim in (2, 3):
        deltagas.normal_solutions(0.9, dim=dim)


if __name__ == "__main__":
    for name in sys.argv[1:]:
        {"md": md, "dsmc": dsmc, "theory": theory}[name]()
