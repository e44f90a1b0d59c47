"""Print the tables of docs/second-sonine.md: first Sonine, second Sonine (three truncations) and the
package's DSMC for the steady state (alpha = 0.5 ... 0.95, d = 2 and 3), the free-cooling gas and the elastic
gas; optionally draw the figure ``sonine_orders`` with the DSMC points.

    python scripts/second_sonine_table.py [--figure OUT_DIR]

The DSMC numbers are those of docs/dsmc.md (``python scripts/dsmc_validate.py``: N = 2e5 x 2 replicas) and
the viscosities of its shear-wave star designs; they are typed in here, not recomputed.
"""

from __future__ import annotations

import argparse
import time

from deltagas.theory import FirstSonine, SecondSonine

# docs/dsmc.md, "Steady state of the Delta-model": (Delta*_st, err, a2, err, a3, err)
DSMC_STEADY = {
    (2, 0.5): (0.367492, 2e-5, -0.11575, 1e-4, -0.06892, 9e-5), (2, 0.7): (0.226519, 8e-6, -0.09398, 1e-4, -0.04961, 9e-5),
    (2, 0.8): (0.153371, 1e-5, -0.07368, 1e-4, -0.03454, 1e-4), (2, 0.9): (0.078086, 4e-6, -0.04400, 1e-4, -0.01679, 8e-5),
    (2, 0.95): (0.039446, 1e-6, -0.02420, 7e-5, -0.00770, 6e-5), (3, 0.5): (0.370429, 2e-5, -0.06911, 2e-4, -0.02985, 8e-5),
    (3, 0.7): (0.228116, 1e-5, -0.05332, 1e-4, -0.02024, 1e-4), (3, 0.8): (0.154308, 4e-6, -0.04053, 9e-5, -0.01388, 2e-4),
    (3, 0.9): (0.078394, 2e-6, -0.02307, 7e-5, -0.00653, 5e-5), (3, 0.95): (0.039533, 1e-6, -0.01239, 3e-5, -0.00309, 3e-5),
}
# docs/dsmc.md, "Shear viscosity" (d = 2, k, dx, dt -> 0)
DSMC_ETA = {0.5: (0.909, 0.009), 0.7: (0.963, 0.010), 0.8: (0.969, 0.010), 0.9: (0.997, 0.003), 0.95: (1.013, 0.011),
            1.0: (1.018, 0.005)}
# docs/dsmc.md, "Homogeneous cooling state": (a2, err, a3, err)
DSMC_HCS = {
    (2, 0.5): (0.07356, 5e-4, -0.02762, 6e-4), (2, 0.7): (-0.00230, 5e-4, -0.01054, 4e-4),
    (2, 0.8): (-0.02568, 2e-4, -0.01234, 6e-4), (2, 0.9): (-0.02988, 3e-4, -0.01056, 5e-4),
    (3, 0.5): (0.04771, 3e-4, -0.01399, 5e-4), (3, 0.7): (-0.00100, 3e-4, -0.00556, 2e-4),
    (3, 0.8): (-0.01393, 2e-4, -0.00527, 2e-4), (3, 0.9): (-0.01589, 2e-4, -0.00406, 2e-4),
}


def _dev(th, ref):
    return f"{100 * (th / ref - 1):+.2f} %"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--figure", metavar="OUT_DIR", help="also draw sonine_orders.{png,pdf,csv} there")
    args = ap.parse_args(argv)
    fs = FirstSonine()
    ss = {t: SecondSonine(t) for t in ("linear", "quadratic", "full")}
    t0 = time.perf_counter()
    print("## Steady state (closed forms at zeta0_bar = 0; second Sonine: linear truncation, two polynomials)\n")
    print("| d | alpha | Delta*_st FS | SS | DSMC | a2,st FS | SS | DSMC | a3,st SS | DSMC | eta_st FS | SS | DSMC |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (d, a), (x, ex, a2, ea2, a3, ea3) in DSMC_STEADY.items():
        f, s = fs.steady_state(a, d), ss["linear"].steady_state(a, d)
        eta = DSMC_ETA.get(a) if d == 2 else None
        eta_s = f"{eta[0]:.3f} +- {eta[1]:.3f}" if eta else "--"
        print(f"| {d} | {a} | {f.delta_star:.6f} ({_dev(f.delta_star, x)}) | {s.delta_star:.6f} ({_dev(s.delta_star, x)}) "
              f"| {x:.6f} +- {ex:.0e} | {f.a2:.5f} ({_dev(f.a2, a2)}) | {s.a2:.5f} ({_dev(s.a2, a2)}) | {a2:.5f} +- {ea2:.0e} "
              f"| {s.a3:.5f} ({_dev(s.a3, a3)}) | {a3:.5f} +- {ea3:.0e} | {f.eta:.4f} | {s.eta:.4f}"
              f"{' (' + _dev(s.eta, eta[0]) + ')' if eta else ''} | {eta_s} |")
    print("\n## The truncations of (SS.1): a2,st and a3,st against DSMC\n")
    print("| d | alpha | a2 linear | a2 quadratic | a2 full | a3 linear | a3 quadratic | a3 full |")
    print("|---|---|---|---|---|---|---|---|")
    for (d, a), (x, ex, a2, ea2, a3, ea3) in DSMC_STEADY.items():
        st = {k: t.steady_state(a, d) for k, t in ss.items()}
        print(f"| {d} | {a} | " + " | ".join(_dev(st[k].a2, a2) for k in ss) + " | "
              + " | ".join(_dev(st[k].a3, a3) for k in ss) + " |")
    print("\n## Sonine order: a2,st and eta_bar_st (d = 2; DSMC beside)\n")
    print("| alpha | a2 order 1 | a2 order 2 | a2 DSMC | eta order 1 (FS) | eta order 2, one polynomial | eta order 2, two | eta DSMC |")
    print("|---|---|---|---|---|---|---|---|")
    one = SecondSonine(transport="one")
    for a in (0.5, 0.7, 0.8, 0.9, 0.95, 1.0):
        f, s, o = fs.steady_state(a, 2), ss["linear"].steady_state(a, 2), one.steady_state(a, 2)
        dref = DSMC_STEADY.get((2, a))
        e = DSMC_ETA[a]
        print(f"| {a} | {f.a2:.5f} | {s.a2:.5f} | {dref[2] if dref else 0.0:.5f} | {f.eta:.4f} | {o.eta:.4f} | "
              f"{s.eta:.4f} | {e[0]:.3f} +- {e[1]:.3f} |")
    print("\n## Free cooling (Delta* = 0): the regular start of the normal solutions against `dsmc cool`\n")
    print("| d | alpha | a2 FS (van Noije-Ernst) | a2 SS | a2 DSMC | a3 SS | a3 DSMC | eta(0) FS | eta(0) SS | kappa(0) FS | kappa(0) SS |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (d, a), (a2, ea2, a3, ea3) in DSMC_HCS.items():
        q = ss["linear"].quasi_steady_moments(a, 0.0, d)
        cf, cs = fs.coefficients(a, 0.0, d), ss["linear"].coefficients(a, 0.0, d)
        print(f"| {d} | {a} | {cf.a2:.5f} | {float(q['a2']):.5f} | {a2:.5f} +- {ea2:.0e} | {float(q['a3']):.5f} "
              f"| {a3:.5f} +- {ea3:.0e} | {cf.eta:.4f} | {cs.eta:.4f} | {cf.kappa:.4f} | {cs.kappa:.4f} |")
    print("\n## Elastic gas (alpha = 1): second approximation / first\n")
    for d in (2, 3):
        s = ss["linear"].steady_state(1.0, d)
        print(f"d = {d}: eta2/eta1 = {s.eta:.15g}, kappa2/kappa1 = {s.kappa:.15g}")
    print(f"\n({time.perf_counter() - t0:.1f} s)")
    if args.figure:
        from deltagas.dsmc.figures import sonine_orders_figure

        pts = [{"alpha": a, "dim": d, "a2": {"mean": v[2], "err": v[3]}, "a3": {"mean": v[4], "err": v[5]}}
               for (d, a), v in DSMC_STEADY.items()]
        visc = [(a, {"mean": m, "err": e}, "DSMC") for a, (m, e) in DSMC_ETA.items()]
        for f in sonine_orders_figure(pts, visc, args.figure):
            print("wrote", f)


if __name__ == "__main__":
    main()
