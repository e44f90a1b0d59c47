"""Slow, obvious references for the fast code paths (loops, textbook formulas, generic solvers)."""

from __future__ import annotations

import math

from scipy.integrate import solve_ivp


def collide_pair(v1, v2, n, alpha, delta):
    """One collision, written out component by component, (2.7)-(2.8)."""
    d = len(v1)
    gn = sum((v1[i] - v2[i]) * n[i] for i in range(d))
    a = [v1[i] - 0.5 * (1 + alpha) * gn * n[i] + delta * n[i] for i in range(d)]
    b = [v2[i] + 0.5 * (1 + alpha) * gn * n[i] - delta * n[i] for i in range(d)]
    return a, b


def a2_left_branch_radau(alpha, dim, x_end, x0=1e-6):
    """a2 on the cooling branch by scipy's Radau on (ap1.14) as printed, started at the Delta* = 0 value
    (the van Noije-Ernst a2 written independently below)."""
    s2p = math.sqrt(math.pi / 2)
    al, d = alpha, dim

    def rhs(x, a):
        A0 = (d + 2) * ((1 - al**2) / 2 - s2p * al * x - x * x)
        A1 = (d + 2) / 16 * (1.5 * (1 - al**2) + x * x)
        B0 = (math.sqrt(2 * math.pi) * (1 + 2 * d + 3 * al**2 + 4 * x * x) * al * x - 3 + 4 * x**4 + al**2
              + 2 * al**4 - 2 * d * (1 - al**2 - 2 * x * x) + 2 * x * x * (1 + 6 * al**2))
        B1 = s2p * (2 - 2 * d * (1 - al) + 7 * al + 3 * al**3) * x - (
            85 + 4 * x**4 - 18 * (3 + 2 * al**2) * x * x - (32 + 87 * al + 30 * al**3) * al
            - 2 * d * (6 * x * x - (1 + al) * (31 - 15 * al))) / 16
        return [(4 / x + (4 * A1 + B1) / (A0 * x)) * a[0] + 4 / x + B0 / (A0 * x)]

    sol = solve_ivp(rhs, (x0, x_end), [a2_van_noije_ernst(alpha, dim)], method="Radau", rtol=1e-11,
                    atol=1e-14, dense_output=True)
    return sol.sol


def a2_van_noije_ernst(alpha, d):
    """First-Sonine a2 of the homogeneous cooling state (van Noije and Ernst 1998)."""
    return 16 * (1 - alpha) * (1 - 2 * alpha**2) / (9 + 24 * d - alpha * (41 - 8 * d) + 30 * alpha**2 * (1 - alpha))


def brey_cubero_hcs(alpha, d):
    """First-Sonine Navier-Stokes coefficients of the homogeneous cooling state of inelastic hard
    disks/spheres (Brey, Dufty, Kim, Santos 1998; Brey and Cubero 2001), in units eta0, kappa0, T kappa0/n:
    eta* = 1/(nu_eta* - zeta*/2), kappa* = (d-1)/d (1 + 2 a2)/(nu_kappa* - 2 zeta*),
    mu* = 2 zeta* [kappa* + (d-1) a2 / (d zeta*)] / (2 nu_kappa* - 3 zeta*), with zeta* = (d+2)(1-alpha^2)
    (1 + 3 a2/16)/(4d), nu_eta* = (3 - 3 alpha + 2d)(1+alpha)(1 - a2/32)/(4d) and nu_kappa* = (1+alpha)/d
    [(d-1)/2 + 3(d+8)(1-alpha)/16 + (4 + 5d - 3(4-d) alpha) a2/512]; frequencies in nT/eta0."""
    a2 = a2_van_noije_ernst(alpha, d)
    zeta = (d + 2) * (1 - alpha**2) * (1 + 3 * a2 / 16) / (4 * d)
    nu_eta = (3 - 3 * alpha + 2 * d) * (1 + alpha) * (1 - a2 / 32) / (4 * d)
    nu_kappa = (1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16
                                  + (4 + 5 * d - 3 * (4 - d) * alpha) * a2 / 512)
    eta = 1 / (nu_eta - zeta / 2)
    kappa = (d - 1) / d * (1 + 2 * a2) / (nu_kappa - 2 * zeta)
    mu = 2 * (zeta * kappa + (d - 1) * a2 / d) / (2 * nu_kappa - 3 * zeta)
    return {"a2": a2, "eta": eta, "kappa": kappa, "mu": mu}


def elastic_reference(d):
    """Textbook first-Sonine elastic coefficients: (eta0, kappa0) prefactors of sqrt(mT)/sigma^(d-1) and
    sqrt(T/m)/sigma^(d-1)."""
    if d == 2:
        return 0.5 / math.sqrt(math.pi), 2.0 / math.sqrt(math.pi)
    return 5.0 / (16.0 * math.sqrt(math.pi)), 75.0 / (64.0 * math.sqrt(math.pi))


def garzo_dufty_enskog_hcs(alpha, d, phi, chi):
    """Enskog coefficients of inelastic hard disks/spheres in the homogeneous cooling state, standard first
    Sonine (Garzo and Dufty, PRE 59, 5895 (1999), d = 3; the general-d forms of Garzo's later work), with the
    kurtosis written as a2 (their c = 2 a2) and the dilute frequencies of :func:`brey_cubero_hcs` times chi:

        eta   = eta_k [1 + 2^(d-1)/(d+2) phi chi (1+alpha)] + d/(d+2) eta_b
        eta_b = 2^(2d+1)/(pi (d+2)) phi^2 chi (1+alpha)(1 - a2/16)                     (units eta0)
        eta_k = [1 - 2^(d-2)/(d+2) (1+alpha)(1-3alpha) phi chi] / (chi (nu_eta* - zeta*/2))
        kappa = kappa_k [1 + 3 2^(d-2)/(d+2) phi chi (1+alpha)]
                + 2^(2d+1)(d-1)/((d+2)^2 pi) phi^2 chi (1+alpha)(1 + 7 a2/16)            (units kappa0)
        kappa_k = (d-1)/d {1 + 2 a2 + 3 2^(d-3)/(d+2) phi chi (1+alpha)^2 [2alpha - 1 + a2(1+alpha)]}
                  / (chi (nu_kappa* - 2 zeta*))
        zeta_U0 = -3 2^(d-2)/d phi chi (1 - alpha^2),   p/(nT) = 1 + 2^(d-2) (1+alpha) phi chi.

    The units of the frequencies are n T/eta0 (so the factors (d-1)/d and 1 below are those units)."""
    bc = brey_cubero_hcs(alpha, d)
    a2 = bc["a2"]
    zeta = (d + 2) * (1 - alpha**2) * (1 + 3 * a2 / 16) / (4 * d)
    nu_eta = (3 - 3 * alpha + 2 * d) * (1 + alpha) * (1 - a2 / 32) / (4 * d)
    nu_kappa = (1 + alpha) / d * ((d - 1) / 2 + 3 * (d + 8) * (1 - alpha) / 16
                                  + (4 + 5 * d - 3 * (4 - d) * alpha) * a2 / 512)
    pc = phi * chi
    eta_b = 2 ** (2 * d + 1) / (math.pi * (d + 2)) * phi * pc * (1 + alpha) * (1 - a2 / 16)
    eta_k = (1 - 2 ** (d - 2) / (d + 2) * (1 + alpha) * (1 - 3 * alpha) * pc) / (chi * (nu_eta - zeta / 2))
    eta = eta_k * (1 + 2 ** (d - 1) / (d + 2) * pc * (1 + alpha)) + d / (d + 2) * eta_b
    kappa_k = ((d - 1) / d * (1 + 2 * a2 + 3 * 2 ** (d - 3) / (d + 2) * pc * (1 + alpha) ** 2
                              * (2 * alpha - 1 + a2 * (1 + alpha))) / (chi * (nu_kappa - 2 * zeta)))
    kappa = (kappa_k * (1 + 3 * 2 ** (d - 2) / (d + 2) * pc * (1 + alpha))
             + 2 ** (2 * d + 1) * (d - 1) / ((d + 2) ** 2 * math.pi) * phi * pc * (1 + alpha) * (1 + 7 * a2 / 16))
    return {"a2": a2, "eta": eta, "eta_bulk": eta_b, "kappa": kappa, "zeta_u0": -3 * 2 ** (d - 2) / d * pc * (1 - alpha**2),
            "z": 1 + 2 ** (d - 2) * (1 + alpha) * pc}


def enskog_elastic(d, phi, chi):
    """Standard Enskog theory of elastic hard disks/spheres, first Sonine (Chapman and Cowling for spheres,
    Gass 1971 for disks), in units of the dilute eta0, kappa0:
    eta/eta0 = (1/chi)[1 + 2^d phi chi/(d+2)]^2 + 2^(2d+2) d phi^2 chi/(pi (d+2)^2)   (d = 3: 1/chi + 3.2 phi + 12.34 phi^2 chi;
                                                                                    d = 2: 1/chi + 2 phi + (1 + 8/pi) phi^2 chi),
    kappa/kappa0 = (1/chi)[1 + 3 2^(d-1) phi chi/(d+2)]^2 + 2^(2d+2)(d-1) phi^2 chi/(pi (d+2)^2)
                                                                                    (d = 2: 1/chi + 3 phi + (9/4 + 4/pi) phi^2 chi),
    eta_b/eta0 = 2^(2d+2) phi^2 chi/(pi (d+2))  (d = 3: 256/(5 pi), d = 2: 16/pi), p/(nT) = 1 + 2^(d-1) phi chi."""
    return {"eta": (1 + 2**d * phi * chi / (d + 2)) ** 2 / chi + 2 ** (2 * d + 2) * d * phi**2 * chi / (math.pi * (d + 2) ** 2),
            "kappa": (1 + 3 * 2 ** (d - 1) * phi * chi / (d + 2)) ** 2 / chi
            + 2 ** (2 * d + 2) * (d - 1) * phi**2 * chi / (math.pi * (d + 2) ** 2),
            "eta_bulk": 2 ** (2 * d + 2) * phi**2 * chi / (math.pi * (d + 2)),
            "z": 1 + 2 ** (d - 1) * phi * chi}
