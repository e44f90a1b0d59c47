"""Independent numerical evaluation of the seed's collision integrals.

The seed's closed forms -- zeta0_bar (ap1.13), A0, A1, B0, B1 (ap1.15)-(ap1.18), nu_eta_bar (ap2.5),
nu_kappa_bar (ap2.6), zeta1_bar (ap3.6) and chi (ap3.7) -- are checked against the collision integrals
that define them, evaluated straight from the collision rule (2.7)-(2.8) (:func:`deltagas.model.collide`)
by deterministic quadrature and by Monte Carlo.

* :mod:`.integrals`   -- the definitions: integrands, normalisations, closed forms (registry ``QUANTITIES``);
* :mod:`.quadrature`  -- :func:`quadrature` (Gauss-Legendre x Gauss-Hermite, error |Q(n) - Q(2n)|);
* :mod:`.montecarlo`  -- :func:`montecarlo` (reproducible streams, standard errors);
* :mod:`.report`      -- :func:`verify_seed` and :class:`VerificationReport`.
"""

from ._common import IntegralResult
from .integrals import AUXILIARY, INTEGRANDS, QUANTITIES, SEED_QUANTITIES, Quantity, closed_forms, get_quantity
from .montecarlo import montecarlo
from .quadrature import quadrature, quadrature_all
from .report import QuantitySummary, VerificationReport, VerificationRow, verify_seed

__all__ = [
    "AUXILIARY",
    "INTEGRANDS",
    "IntegralResult",
    "QUANTITIES",
    "Quantity",
    "QuantitySummary",
    "SEED_QUANTITIES",
    "VerificationReport",
    "VerificationRow",
    "closed_forms",
    "get_quantity",
    "montecarlo",
    "quadrature",
    "quadrature_all",
    "verify_seed",
]
