"""What the DSMC steady distribution shows beyond a2, a3: the fourth Sonine coefficient a4 and the
high-energy tail, from velocity snapshots of homogeneous steady-state runs.

    python scripts/dsmc_sonine_tail.py [--alpha 0.5 0.9] [--dim 2 3] [--n 200000] [--seeds 4]

Each seed runs ``replicas`` = 2 replicas from the second-Sonine T_st for 40 mean free times (the relaxation of
T takes a few) and keeps the final velocities; a_p = <S_p(c^2)> / <S_p^2>_M (S_p the Laguerre polynomials
L_p^(d/2-1), the DSMC's convention for a2, a3); errors are the scatter of the snapshots / sqrt(snapshots).
The tail: the probability of c^2 > 4, 6, 8 against the Maxwellian and against the second-Sonine f.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from deltagas import dsmc
from deltagas.theory import SecondSonine
from deltagas.theory.sonine_moments import laguerre, maxwell_u_moment


def sonine_norm(p, dim):
    # <S_p^2>_M = Gamma(d/2 + p) / (Gamma(d/2) p!)
    return float(maxwell_u_moment(p, dim)) / math.factorial(p)


def poly(coef, u):
    return sum(float(c) * u**i for i, c in enumerate(coef))


def measure(alpha, dim, n, seeds):
    th = SecondSonine()
    st = th.steady_state(alpha, dim)
    temp = 1.0 / (2.0 * st.delta_star**2)  # Delta = 1: T_st = Delta^2 / (2 Delta*_st^2) (m = 1)
    snaps = []
    for seed in range(seeds):
        traj = dsmc.simulate(alpha, delta=1.0, dim=dim, n=n, replicas=2, seed=1000 + seed, temperature=temp, t_max=40.0)
        for v in traj._final_velocities:
            v = v - v.mean(axis=0)
            u = np.sum(v * v, axis=1) / (2.0 * np.mean(np.sum(v * v, axis=1)) / dim)  # c^2 with v0^2 = 2T/m
            a = [np.mean(poly(laguerre(p, dim), u)) / sonine_norm(p, dim) for p in (2, 3, 4)]
            tail = [np.mean(u > t) for t in (4.0, 6.0, 8.0)]
            snaps.append(a + tail)
    s = np.array(snaps)
    return st, s.mean(axis=0), s.std(axis=0, ddof=1) / math.sqrt(len(s))


def tail_theory(dim, a2, a3, t):
    """P(c^2 > t) of f_M [1 + a2 S2 + a3 S3] (numerical quadrature in u)."""
    u = np.linspace(t, t + 60.0, 200001)
    w = u ** (dim / 2 - 1) * np.exp(-u) / math.gamma(dim / 2)
    f = w * (1 + a2 * poly(laguerre(2, dim), u) + a3 * poly(laguerre(3, dim), u))
    return float(np.trapezoid(f, u)), float(np.trapezoid(w, u))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.5, 0.9])
    ap.add_argument("--dim", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--n", type=int, default=200_000)
    ap.add_argument("--seeds", type=int, default=4)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    print("| d | alpha | a2 DSMC | a2 SS | a3 DSMC | a3 SS | a4 DSMC | P(c^2>4) DSMC / M / SS | P(c^2>6) | P(c^2>8) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for dim in args.dim:
        for alpha in args.alpha:
            st, m, e = measure(alpha, dim, args.n, args.seeds)
            cells = []
            for i, t in enumerate((4.0, 6.0, 8.0)):
                ss, mx = tail_theory(dim, st.a2, st.a3, t)
                cells.append(f"{m[3 + i]:.3e} +- {e[3 + i]:.1e} / {mx:.3e} / {ss:.3e}")
            print(f"| {dim} | {alpha} | {m[0]:.4f} +- {e[0]:.4f} | {st.a2:.4f} | {m[1]:.4f} +- {e[1]:.4f} | "
                  f"{st.a3:.4f} | {m[2]:.4f} +- {e[2]:.4f} | " + " | ".join(cells) + " |")
    print(f"({time.perf_counter() - t0:.0f} s; N = {args.n} x 2 replicas x {args.seeds} seeds, snapshots after 40 "
          "mean free times)")


if __name__ == "__main__":
    main()
