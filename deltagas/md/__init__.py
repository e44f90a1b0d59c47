"""Event-driven molecular dynamics of Delta-model hard disks (d = 2) and spheres (d = 3).

Exact event-driven dynamics in a periodic box with the collision rule (2.7)-(2.8) of the seed (alpha = 1,
Delta = 0: elastic hard spheres), two engines behind one API: neighbour lists with a shell, Paul's bucketed
O(1) calendar and Morton-ordered storage (the default, ``deltagas.md._nlist_kernels``), or cell lists and
a tournament tree (``engine="cells"``, ``deltagas.md._kernels``); one event per particle with lazy
invalidation by collision counters, lazy streaming, all in numba.  See ``docs/md.md`` for the algorithm,
units, round-off strategy, validation and performance.

Public API
----------
EventDrivenMD, InelasticCollapseError, OverlapError        the engine (engine.py); EventDrivenMD(...,
NeighbourListMD, CellListMD                                engine="lists" | "cells") builds one of these
Configuration, random_configuration, lattice_positions,    initial states, save/load (initial.py)
maxwellian_velocities, save_configuration, load_configuration, box_side
run_steady, MDSteadyResult                                 steady/equilibrium state: T, Delta*, a2, P, chi
run_viscosity, MDViscosityResult                           eta(k) -> eta from the transverse current
run_dense, MDDenseResult                                   dense states: Z, T_st, a2, Einstein-Helfand eta,
                                                           kappa, beside the Enskog and the dilute theories
run_shear_response, MDShearResponseResult                  eta as a response: decay of imposed transverse
                                                           waves (antithetic replicas from the steady state)
observables                                                moments, EOS references, currents, MSD
"""

from . import observables
from .engine import CellListMD, EventDrivenMD, InelasticCollapseError, NeighbourListMD, OverlapError
from .initial import (Configuration, box_side, lattice_positions, load_configuration,
                      maxwellian_velocities, random_configuration, save_configuration)
from .dense import MDDenseResult, run_dense
from .response import MDShearResponseResult, run_shear_response
from .runs import MDSteadyResult, MDViscosityResult, run_steady, run_viscosity

__all__ = [
    "EventDrivenMD", "NeighbourListMD", "CellListMD", "InelasticCollapseError", "OverlapError",
    "Configuration", "random_configuration", "lattice_positions", "maxwellian_velocities", "save_configuration",
    "load_configuration", "box_side",
    "run_steady", "MDSteadyResult", "run_viscosity", "MDViscosityResult", "run_dense", "MDDenseResult",
    "run_shear_response", "MDShearResponseResult",
    "observables",
]
