"""Hydrodynamics of the Delta-model: the balance equations (2.17)-(2.19) as a working tool.

Public API
----------
Closure, ClosureValues, ClosureRangeError      constitutive closure eta, kappa, mu, zeta^(0), zeta_1 at local
                                                (n, T) from the normal solutions, with an identified range
viscosity_unit, conductivity_unit               c_eta, c_kappa: reduced eta0, kappa0 (2.32)-(2.33)
reference_state, ReferenceState                 coefficients of the linearised equations at the steady state
linear_modes, LinearModes                       shear, sound+/-, heat modes vs k (eigenvalues, eigenvectors)
longitudinal_matrix, full_matrix, propagate     the linear operator and its evolution
stability_scan, stability_table                 linear-stability verdict over alpha
dispersion_figure                               the dispersion-relation plot
HydroSolver, load_config, run_config, RunResult nonlinear finite-volume solver (periodic 1-D / 2-D)
PositivityError, StabilityError                 its guards
Probe, fit_exponential, fit_complex_exponential, Fourier probes and decay-rate fits (hydro or particle
fit_damped_cosine, fit_replicas,                  data; jackknife over replicas)
mode_amplitudes, mode_fits, linear_prediction
WaveSetup, wave_comparison, particle_probe,     the particle-vs-hydrodynamics comparison harness
shear_record_to_probe, comparison_figure,       (particles against hydrodynamics; dsmc_shear_comparison runs
dsmc_shear_comparison                           deltagas.dsmc.shear_wave against the solver)

Documentation: docs/hydro.md.
"""

from .analysis import (
    Fit,
    Probe,
    fit_complex_exponential,
    fit_damped_cosine,
    fit_exponential,
    fit_replicas,
    linear_prediction,
    mode_amplitudes,
    mode_fits,
)
from .closure import (
    Closure,
    ClosureRangeError,
    ClosureValues,
    IdentifiedRange,
    conductivity_unit,
    identified_range,
    mean_free_path_ratio,
    viscosity_unit,
)
from .compare import (
    WaveSetup,
    comparison_figure,
    dsmc_shear_comparison,
    particle_probe,
    shear_record_to_probe,
    wave_comparison,
)
from .modes import (
    LinearModes,
    ReferenceState,
    dispersion_figure,
    full_matrix,
    linear_modes,
    longitudinal_matrix,
    propagate,
    reference_state,
    stability_scan,
    stability_table,
)
from .solver import HydroSolver, PositivityError, RunResult, StabilityError, load_config, run_config

__all__ = [
    "Closure", "ClosureValues", "ClosureRangeError", "IdentifiedRange", "identified_range",
    "viscosity_unit", "conductivity_unit", "mean_free_path_ratio",
    "ReferenceState", "reference_state", "LinearModes", "linear_modes", "longitudinal_matrix", "full_matrix",
    "propagate", "stability_scan", "stability_table", "dispersion_figure",
    "HydroSolver", "load_config", "run_config", "RunResult", "PositivityError", "StabilityError",
    "Probe", "Fit", "fit_exponential", "fit_complex_exponential", "fit_damped_cosine", "fit_replicas", "mode_amplitudes", "mode_fits",
    "linear_prediction", "WaveSetup", "wave_comparison", "particle_probe", "shear_record_to_probe",
    "comparison_figure", "dsmc_shear_comparison",
]
