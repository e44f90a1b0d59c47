"""Event-driven molecular dynamics of Delta-model hard disks (d = 2) and spheres (d = 3).

Exact event-driven dynamics in a periodic box with the collision rule (2.7)-(2.8) of the seed (alpha = 1,
Delta = 0: elastic hard spheres): cell lists, a one-event-per-particle tournament-tree calendar with lazy
invalidation by collision counters, lazy streaming, all in numba (:mod:`deltagas.md._kernels`).  See
``docs/md.md`` for the algorithm, units, round-off strategy and validation.

Public API
----------
EventDrivenMD, InelasticCollapseError, OverlapError        the engine (engine.py)
Configuration, random_configuration, lattice_positions,    initial states, save/load (initial.py)
maxwellian_velocities, save_configuration, load_configuration, box_side
run_steady, MDSteadyResult                                 steady/equilibrium state: T, Delta*, a2, P, chi
run_viscosity, MDViscosityResult                           eta(k) -> eta from the transverse current
run_dense, MDDenseResult                                   dense states: Z, T_st, a2, Einstein-Helfand eta,
                                                           kappa, beside the Enskog and the dilute theories
observables                                                moments, EOS references, currents, MSD
"""

from . import observables
from .engine import EventDrivenMD, InelasticCollapseError, OverlapError
from .initial import (Configuration, box_side, lattice_positions, load_configuration,
                      maxwellian_velocities, random_configuration, save_configuration)
from .dense import MDDenseResult, run_dense
from .runs import MDSteadyResult, MDViscosityResult, run_steady, run_viscosity

__all__ = [
    "EventDrivenMD", "InelasticCollapseError", "OverlapError",
    "Configuration", "random_configuration", "lattice_positions", "maxwellian_velocities", "save_configuration",
    "load_configuration", "box_side",
    "run_steady", "MDSteadyResult", "run_viscosity", "MDViscosityResult", "run_dense", "MDDenseResult",
    "observables",
]
