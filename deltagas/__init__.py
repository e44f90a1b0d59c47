"""deltagas: kinetic theory of the Delta-model of a confined quasi-two-dimensional granular gas.

Seed: J. J. Brey, V. Buzon, P. Maynar, M. I. Garcia de Soria, "Hydrodynamics for a model of a confined
quasi-two-dimensional granular gas" (equation numbers in docstrings refer to it).

Public API
----------
DeltaModel, collide, precollision, energy_change      the model and its collision rule (2.3)-(2.9)
zeta0_bar, a2_quasi_steady, a2_hcs                    first-Sonine cooling and a2 (ap1.13)-(ap1.18), (4.5)
nu_eta_bar, nu_kappa_bar, zeta1_bar, chi              collision frequencies (ap2.5)-(ap2.6), (ap3.6)-(ap3.7)
eta0, kappa0                                          elastic reference coefficients (2.32)-(2.33)
normal_solutions, coefficients, dimensional           normal solutions of (ap1.14), (2.28)-(2.30), (ap3.3)
steady_state                                          the homogeneous steady state (4.1)-(4.4)
Theory, FirstSonine, make_theory                      theories as objects (``theory=`` of every function above)
"""

from ._version import __version__
from .model import DeltaModel, collide, energy_change, precollision
from .theory import (
    Coefficients,
    FirstSonine,
    NormalSolutions,
    SteadyState,
    Theory,
    a2_hcs,
    a2_quasi_steady,
    chi,
    coefficients,
    dimensional,
    eta0,
    kappa0,
    make_theory,
    normal_solutions,
    nu_eta_bar,
    nu_kappa_bar,
    nu_mu_bar,
    steady_state,
    zeta0_bar,
    zeta1_bar,
)

__all__ = [
    "__version__",
    "Theory",
    "FirstSonine",
    "make_theory",
    "DeltaModel",
    "collide",
    "precollision",
    "energy_change",
    "zeta0_bar",
    "a2_quasi_steady",
    "a2_hcs",
    "nu_eta_bar",
    "nu_kappa_bar",
    "nu_mu_bar",
    "zeta1_bar",
    "chi",
    "eta0",
    "kappa0",
    "normal_solutions",
    "coefficients",
    "dimensional",
    "Coefficients",
    "NormalSolutions",
    "steady_state",
    "SteadyState",
]
