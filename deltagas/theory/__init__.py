"""Kinetic theory of the Delta-model: theories as objects behind one interface.

A theory (:class:`Theory`) is an approximation to the Chapman-Enskog normal solution; every consumer takes
one, the default being the seed's :class:`FirstSonine`.  New theories subclass :class:`Theory` and
:func:`register_theory` themselves; nothing outside this package needs to change.

Layout
------
base.py          the interface, the result objects, the shared algorithms (total cooling-rate slope,
                 steady state, uncertainty propagation, caches)
first_sonine.py  FirstSonine(formulas="verified" | "seed"): the seed's theory, (ap1.14), (2.28)-(2.30), (ap3.3)
second_sonine.py SecondSonine(truncation, transport): a2, a3 and two Sonine polynomials (docs/second-sonine.md)
sonine_moments.py the exact collision moments of the Sonine theories (generated tables, _sonine_data.py)
enskog.py        Enskog(phi, chi, base): the revised Enskog theory at finite density (docs/enskog.md)
api.py           steady_state, coefficients, normal_solutions, dimensional; the registry of theories
sonine.py        first-Sonine closed forms of the homogeneous problem (ap1.12)-(ap1.18), (4.5)
frequencies.py   first-Sonine collision frequencies (ap2.5)-(ap2.6), (ap3.6)-(ap3.7), printed and verified
normal.py        singular linear ODEs and their normal solutions (generic)
units.py         the reference units eta0, kappa0 (2.32)-(2.33)
gas.py           dilute and dense gas facts the simulations need (mean free path, nu_E, chi(phi), Z)
"""

from . import gas
from .api import (
    THEORIES,
    DimensionalCoefficients,
    alpha_scan,
    coefficients,
    dimensional,
    make_theory,
    markdown_table,
    normal_solutions,
    register_theory,
    resolve_theory,
    steady_state,
    steady_table,
)
from .base import STEADY_METHODS, Coefficients, DerivedFunction, NormalSolutions, SteadyState, Theory
from .enskog import CONTACT_VALUES, Enskog, register_contact_value
from .first_sonine import FirstSonine, closed_forms, coefficient_trajectory, hydrodynamic_a2
from .frequencies import chi, eta_source, kappa_source, nu_eta_bar, nu_kappa_bar, nu_mu_bar, zeta1_bar
from .normal import GridFunction
from .second_sonine import SecondSonine, ThirdSonine
from .sonine import a2_hcs, a2_quasi_steady, zeta0_bar
from .units import conductivity_unit, eta0, kappa0, viscosity_unit

__all__ = [
    "Theory",
    "FirstSonine",
    "SecondSonine",
    "ThirdSonine",
    "Enskog",
    "CONTACT_VALUES",
    "register_contact_value",
    "THEORIES",
    "register_theory",
    "make_theory",
    "resolve_theory",
    "steady_state",
    "coefficients",
    "normal_solutions",
    "dimensional",
    "steady_table",
    "markdown_table",
    "alpha_scan",
    "closed_forms",
    "coefficient_trajectory",
    "hydrodynamic_a2",
    "SteadyState",
    "Coefficients",
    "NormalSolutions",
    "DimensionalCoefficients",
    "DerivedFunction",
    "GridFunction",
    "STEADY_METHODS",
    "zeta0_bar",
    "a2_quasi_steady",
    "a2_hcs",
    "nu_eta_bar",
    "nu_kappa_bar",
    "nu_mu_bar",
    "zeta1_bar",
    "chi",
    "eta_source",
    "kappa_source",
    "eta0",
    "kappa0",
    "viscosity_unit",
    "conductivity_unit",
    "gas",
]

register_theory(SecondSonine)

register_theory(ThirdSonine)
