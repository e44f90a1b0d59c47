"""The relaxation-collapse curve a2(Delta*) of DSMC against the normal solutions of first and second Sonine.

    python scripts/second_sonine_collapse.py [--alpha 0.9 0.7] [--n 100000] [--replicas 4]

Runs :func:`deltagas.dsmc.relax_collapse` (six relaxation runs from T0/T_st = 10, 3, 0.3, 0.1, Maxwellian and
shell starts; the second-Sonine T_st) and prints, per Delta* bin with data after the transients, the DSMC a2
with its error and the normal solutions a2(Delta*) of both theories.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from deltagas import dsmc
from deltagas.theory import FirstSonine, SecondSonine


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--alpha", type=float, nargs="+", default=[0.9, 0.7])
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--replicas", type=int, default=4)
    args = ap.parse_args(argv)
    for alpha in args.alpha:
        t0 = time.perf_counter()
        col = dsmc.relax_collapse(alpha, dim=args.dim, n=args.n, replicas=args.replicas, seed=7,
                                  theory=SecondSonine())
        fs = FirstSonine().normal_solutions(alpha, args.dim).a2
        ss = SecondSonine().normal_solutions(alpha, args.dim).a2
        ok = (col.n_runs > 0) & np.isfinite(col.a2)
        print(f"\nalpha = {alpha}, d = {args.dim}: {ok.sum()} bins, collapse chi2/dof {col.collapse_chi2:.2f} "
              f"({col.collapse_dof} dof), {time.perf_counter() - t0:.0f} s")
        print("| Delta* | a2 DSMC | a2 SS | SS/DSMC - 1 | a2 FS | FS/DSMC - 1 |")
        print("|---|---|---|---|---|---|")
        devs_s, devs_f = [], []
        for x, a, e in zip(col.bins[ok], col.a2[ok], col.a2_err[ok]):
            s, f = float(ss(x)), float(fs(x))
            devs_s.append(s / a - 1)
            devs_f.append(f / a - 1)
            print(f"| {x:.4f} | {a:.5f} +- {e:.5f} | {s:.5f} | {100 * (s / a - 1):+.1f} % | {f:.5f} | "
                  f"{100 * (f / a - 1):+.1f} % |")
        w = np.abs(col.a2[ok]) > 5e-3
        print(f"mean |dev| over bins with |a2| > 5e-3: SS {100 * np.mean(np.abs(np.array(devs_s)[w])):.1f} %, "
              f"FS {100 * np.mean(np.abs(np.array(devs_f)[w])):.1f} %; max SS "
              f"{100 * np.max(np.abs(np.array(devs_s)[w])):.1f} %")


if __name__ == "__main__":
    main()
