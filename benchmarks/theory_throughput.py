"""Throughput of the theory layer, with a baseline measured in the same run.

Measures (1) building all normal solutions (a2, eta, kappa, mu, b2) for one alpha with the package's
grid-based exponential integrator, against a baseline that solves the same singular ODEs (cooling branch
only, a2 and eta) with scipy's adaptive Radau through interpolated coefficients - the obvious approach;
(2) one ``coefficients`` call in a fresh process (import included and excluded); (3) ``deltagas reproduce``.

Run:  python benchmarks/theory_throughput.py
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from scipy.integrate import solve_ivp

ROOT = str(Path(__file__).resolve().parents[1])
sys.path.insert(0, ROOT)  # run from anywhere without installing
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([ROOT, os.environ.get("PYTHONPATH", "")])}  # and its subprocesses


def baseline_cooling_branch(alpha, dim=2, formulas="verified"):
    """a2 and eta on the cooling branch with Radau (rtol 1e-10), a2 interpolated into the eta equation."""
    from deltagas.theory import FirstSonine, eta_source, nu_eta_bar, zeta0_bar
    from deltagas.theory.sonine import a2_ode_coefficients, a2_quasi_steady

    th = FirstSonine(formulas)
    x_st = th.normal_solutions(alpha, dim).delta_star_st
    s0, s1 = math.log(1e-7), math.log(0.999 * x_st)

    def f_a2(s, y):
        e, p, q = a2_ode_coefficients(alpha, math.exp(s), dim)
        return [(p + q * y[0]) / e]

    a2s = solve_ivp(f_a2, (s0, s1), [float(a2_quasi_steady(alpha, 0.0, dim))], method="Radau", rtol=1e-10,
                    atol=1e-13, dense_output=True).sol
    c = eta_source(dim)

    def f_eta(s, y):
        x = math.exp(s)
        a2 = float(a2s(s)[0])
        z = zeta0_bar(alpha, x, a2, dim)
        return [2 * (c - (nu_eta_bar(alpha, x, a2, dim) - z / 2) * y[0]) / z]

    eta = solve_ivp(f_eta, (s0, s1), [1.0], method="Radau", rtol=1e-10, atol=1e-13, dense_output=True).sol
    return a2s, eta


def main():
    from deltagas import FirstSonine

    alphas = (0.5, 0.8, 0.9)
    # warm up the compiled kernel
    FirstSonine().build_normal_solutions(0.7, 2, "robust", 10.0)
    t = time.perf_counter()
    for a in alphas:  # uncached: each alpha's a2 solution and its four transport solutions are new
        FirstSonine().build_normal_solutions(a, 2, "robust", 10.0)
    t_pkg = (time.perf_counter() - t) / len(alphas)
    t = time.perf_counter()
    for a in alphas:
        baseline_cooling_branch(a)
    t_base = (time.perf_counter() - t) / len(alphas)
    print("normal solutions for one alpha (d=2)")
    print(f"  package, all 5 coefficients, both branches : {t_pkg * 1e3:8.1f} ms")
    print(f"  baseline Radau, a2 + eta, cooling branch   : {t_base * 1e3:8.1f} ms")
    print(f"  ratio (baseline / package)                 : {t_base / t_pkg:8.1f}x "
          "(the baseline does 2 of 5 coefficients on 1 of 2 branches)")

    code = ("import time; t=time.perf_counter(); import deltagas; t1=time.perf_counter(); "
            "deltagas.coefficients(0.9, 0.05); t2=time.perf_counter(); print(t1-t, t2-t1)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env=ENV).stdout.split()
    print(f"coefficients call in a fresh process: import {float(out[0]):.2f} s, call {float(out[1]):.2f} s")

    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "deltagas", "reproduce", "--out", d, "--quiet"], check=True,
                       capture_output=True, env=ENV)
        print(f"deltagas reproduce (fresh process): {time.perf_counter() - t:.1f} s")


if __name__ == "__main__":
    main()
