"""Direct simulation Monte Carlo (DSMC) of the Delta-model Boltzmann equation (2.1)-(2.2).

The solver simulates the N-particle Kac process of the Boltzmann equation exactly (majorant thinning of
the hard-sphere kernel, collision rule (2.7)-(2.8)), in compiled numba kernels with keyed random numbers:
runs are bit-reproducible and independent of thread count, chunking and resumption.  See docs/dsmc.md.

Public API
----------
simulate                       homogeneous run -> Trajectory (T, Delta*, a2, a3, collision sums)
steady                         homogeneous steady state -> SteadyResult (Delta*_st, a2,st, T_st +- err)
relax, relax_collapse, collapse
                               homogeneous hydrodynamics: relaxation from T0 = R T_st, collapse onto a2(Delta*)
cooling                        homogeneous cooling state (Delta = 0): Haff's law, a2 -> CoolingResult
SlabDSMC, Wave, SlabSamples    the inhomogeneous DSMC as a steppable object (periodic box resolved along x,
                               d = 2, 3): waves, probes of the Fourier coefficients of n, u, T, fluxes, source
shear_wave, viscosity, extrapolate
                               shear viscosity from a decaying transverse wave, extrapolated to k, dx, dt -> 0
                               -> ShearWaveRun, ViscosityResult
conductivity, heat_point, gap_run, extrapolate_conductivity
                               kappa_bar and mu_bar from temperature and density waves (the modes; the
                               constitutive relation), extrapolated -> ConductivityResult, HeatRun, GapRun
temperature_relaxation_time    theoretical relaxation time of T to T_st (mean free times)
observables                    units (nu_E, mean free time/path), Sonine coefficients, collision moments
figures                        dsmc_vs_theory, relax_collapse_figure
"""

from . import observables
from .homogeneous import (CollapseResult, CoolingResult, RelaxResult, SteadyResult, Trajectory, collapse, cooling,
                          relax, relax_collapse, simulate, steady, temperature_relaxation_time)
from .heat import (ConductivityResult, GapRun, HeatRun, conductivity, extrapolate_conductivity, gap_run,
                           heat_point)
from .inhomogeneous import ShearWaveRun, ViscosityResult, extrapolate, shear_wave, viscosity
from .slab import SlabDSMC, SlabSamples, Wave

__all__ = [
    "simulate", "steady", "relax", "relax_collapse", "collapse", "cooling", "shear_wave", "viscosity", "extrapolate",
    "temperature_relaxation_time", "observables", "SlabDSMC", "SlabSamples", "Wave", "conductivity", "heat_point",
    "gap_run", "extrapolate_conductivity",
    "Trajectory", "SteadyResult", "RelaxResult", "CollapseResult", "CoolingResult", "ShearWaveRun", "ViscosityResult",
    "ConductivityResult", "HeatRun", "GapRun",
]
