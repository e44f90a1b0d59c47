"""A test-only theory: the Maxwellian approximation (first Sonine with a2 = 0 everywhere).

It is one class, written against the public :class:`deltagas.theory.Theory` interface only, to show that a
new theory runs through ``steady_state``, ``coefficients``, the hydrodynamic closure and ``modes`` without
touching them.  Its cooling rate is written out independently (the Maxwellian average of the energy
change (2.9)); the collision frequencies are the public first-Sonine ones at a2 = 0.
"""

from __future__ import annotations

import math

import numpy as np

from deltagas.theory import NormalSolutions, Theory, eta_source, kappa_source, nu_eta_bar, nu_kappa_bar
from deltagas.theory import DerivedFunction
from deltagas.theory.normal import SingularLinearODE, solve_normal


class _Zero:
    """a2 = 0 as a function of Delta*."""

    nodes: list = []

    def __init__(self, x_max):
        self.x_max = x_max

    def __call__(self, x):
        x = np.asarray(x)
        return 0.0 if x.ndim == 0 else np.zeros(x.shape)

    derivative_s = derivative = uncertainty = __call__


class Maxwellian(Theory):
    name = "maxwellian"
    moment_names = ("a2",)
    methods = ("robust",)

    def __init__(self, formulas=None):
        self._formulas = formulas

    # zeta0_bar = 2^(3/2) pi^((d-1)/2)/(Gamma(d/2) d) [(1 - alpha^2)/2 - alpha (pi/2)^(1/2) x - x^2]
    def _c(self, dim):
        return 2**1.5 * math.pi ** ((dim - 1) / 2) / (math.gamma(dim / 2) * dim)

    def zeta0_bar(self, alpha, x, moments, dim):
        return self._c(dim) * (0.5 * (1 - alpha**2) - alpha * math.sqrt(math.pi / 2) * x - x * x)

    def zeta0_bar_partials(self, alpha, x, moments, dim):
        return self._c(dim) * (-alpha * math.sqrt(math.pi / 2) * x - 2 * x * x), {"a2": 0.0 * x}

    def quasi_steady_moments(self, alpha, x, dim):
        return {"a2": 0.0 * x}

    def moment_solutions(self, alpha, dim, x_max):
        return {"a2": _Zero(x_max)}

    def collision_frequencies(self, alpha, x, moments, dim):
        x = np.asarray(x, dtype=float)
        return {"nu_eta": nu_eta_bar(alpha, x, 0.0, dim),
                "nu_kappa": nu_kappa_bar(alpha, x, 0.0, dim, self.formulas)}

    def steady_coefficients(self, alpha, dim, x, moments, moment_slopes):
        f = self.collision_frequencies(alpha, x, moments, dim)
        dz = self.zeta0_bar_partials(alpha, x, moments, dim)[0]
        return {"zeta0": float(self.zeta0_bar(alpha, x, moments, dim)), "nu_eta": float(f["nu_eta"]),
                "nu_kappa": float(f["nu_kappa"]), "eta": float(eta_source(dim) / f["nu_eta"]),
                "kappa": float(kappa_source(dim) / (f["nu_kappa"] + 0.5 * dz)), "mu": 0.0, "zeta1": 0.0,
                "b2": 0.0}

    def build_normal_solutions(self, alpha, dim, method, x_max):
        z = lambda x: self.zeta0_bar(alpha, x, {}, dim)  # noqa: E731
        zs = lambda x: self.zeta0_bar_partials(alpha, x, {}, dim)[0]  # noqa: E731
        nue = lambda x: self.collision_frequencies(alpha, x, {}, dim)["nu_eta"]  # noqa: E731
        nuk = lambda x: self.collision_frequencies(alpha, x, {}, dim)["nu_kappa"]  # noqa: E731
        ce, ck = eta_source(dim), kappa_source(dim)
        eta = solve_normal(SingularLinearODE("eta", lambda x: 0.5 * z(x), lambda x: ce + 0 * x,
                                             lambda x: -(nue(x) - 0.5 * z(x))), x_max)  # (2.28)
        kappa = solve_normal(SingularLinearODE("kappa", lambda x: 0.5 * z(x), lambda x: ck + 0 * x,
                                               lambda x: -(nuk(x) + 0.5 * zs(x) - 2 * z(x))), x_max)  # (2.29)
        mu = solve_normal(SingularLinearODE("mu", lambda x: 0.5 * z(x), lambda x: z(x) * kappa(x),
                                            lambda x: -(nuk(x) - 1.5 * z(x))), x_max)  # (2.30)
        zero = _Zero(x_max)
        return NormalSolutions(self, alpha, dim, method, x_max, self.moments(alpha, dim, x_max), eta, kappa,
                               mu, DerivedFunction("zeta1", zero, zero))
