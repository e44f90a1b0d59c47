"""kappa_bar and mu_bar of a heat campaign store re-analysed with later window starts (a diagnostic).

Every dsmc.heat record keeps the replica- and wave-averaged series of both wave kinds (n, u_x, T and the heat
flux, over the whole segment after a wave). This script refits them from ``t_skip`` = 5, 6, 8, 10 mean free
times to the stored window's end: method (b) (the regression of q on dT/T, dn/n and i k u_x; both wave kinds
and each alone; and, ``*_transient``, the package's method (b), which fits the kinetic transient
c_w exp(-rate t) beside them) and method (a) (the mode fit, with the store's measured gap). It then extrapolates each to
k, dx, dt -> 0 with the package's ``fit_design``. The means are exact re-analyses, but full-sample ones: the
stored values are bias-corrected jackknife means, which differ by ~0.0005 at 64 replicas. The error bars are
NOT recomputed: the per-replica data are not stored, so each point keeps the jackknife error of its 5-tau
window (a later window has fewer samples, so the true errors are somewhat larger).

Run:  python scripts/heat_window_scan.py STORE --point 1.0,2 [--skips 2 3 5 6 8 10]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from deltagas.dsmc import heat as C  # noqa: E402
from deltagas.dsmc.inhomogeneous import fit_design  # noqa: E402
from deltagas.dsmc.observables import frequency_constant  # noqa: E402
from deltagas.stats import MeanErr  # noqa: E402


def _c(series, q):
    v = series[q]
    return np.array(v["re"]) + 1j * np.array(v["im"]) if isinstance(v, dict) else np.asarray(v, complex)


def load(store, alpha, dim):
    """(heat records' results, {dt: gap z_T}) of one (alpha, d) in a store folder."""
    heat, gaps = [], {}
    for f in sorted(Path(store, "records").glob("*.json")):
        r = json.loads(f.read_text())["results"]
        if r.get("alpha") != alpha or r.get("dim") != dim:
            continue
        if "z_T_decay" in r:
            gaps[r["dt"]] = r["z_T"]["mean"]
        elif "k_l" in r and r.get("series"):
            heat.append(r)
    return heat, gaps


def refit(r, t_skip, z_T):
    """Method (b) (both kinds, temperature waves, density waves) and method (a) from ``t_skip`` on: the plain
    regression, and the package's method (b) with the kinetic transient (``*_transient``)."""
    d, k = r["dim"], r["k"]
    t = np.array(r["t"])
    win = (t >= t_skip - 1e-9) & (t <= r["fit_window"][1] + 1e-9)
    ck = -1j * k * C._units(d)[0]
    s = r["series"]
    kinds = ("temperature", "density")

    def flux(ws):
        cat = lambda q: np.concatenate([_c(s[w], q)[win] for w in ws])  # noqa: E731
        return C._regress(cat("q") / ck, [cat("T"), cat("n"), 1j * k * cat("u")])

    both = flux(kinds)
    trans, rate = C.regress_transient([_c(s[w], "q")[win] / ck for w in kinds],
                                      [[_c(s[w], "T")[win], _c(s[w], "n")[win], 1j * k * _c(s[w], "u")[win]]
                                       for w in kinds], [t[win]] * len(kinds))
    t_red = t / frequency_constant(d) * math.sqrt(r["T"]["mean"] / r["T_ref"])
    tw = t_red[win] - t_red[win][0]
    data = [np.stack([_c(s[w], q)[win] for q in ("n", "u", "T")], axis=1) for w in kinds]
    scale = np.array([np.std(np.concatenate([x[:, j] for x in data]).view(float)) for j in range(3)]) + 1e-300
    ref = C._reference(r["alpha"], d)
    guess = [-(ref.D * k**2 + z_T), -ref.M * k**2, -ref.nu_l * k**2, ref.b]
    p, _ = C.fit_modes(ref, k, tw, data, scale, guess)
    unit = 2.0 / d * C._units(d)[0] * k**2
    return {"kappa_bar_flux_transient": trans[0], "mu_bar_flux_transient": trans[1], "transient_rate": rate,
            "kappa_bar_flux": both[0], "mu_bar_flux": both[1], "kappa_bar_flux_temperature": flux(kinds[:1])[0],
            "kappa_bar_flux_density": flux(kinds[1:])[0], "kappa_bar_modes": -(p[0] + z_T) / unit,
            "mu_bar_modes": -p[1] / unit}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("store")
    p.add_argument("--point", required=True, help="alpha,d")
    p.add_argument("--skips", nargs="+", type=float, default=[2.0, 3.0, 5.0, 6.0, 8.0, 10.0])
    a = p.parse_args(argv)
    alpha, dim = float(a.point.split(",")[0]), int(a.point.split(",")[1])
    heat, gaps = load(a.store, alpha, dim)
    if not heat:
        p.error(f"no dsmc.heat record of alpha = {alpha:g}, d = {dim} with series in {a.store}")
    names = ("kappa_bar_modes", "kappa_bar_flux", "kappa_bar_flux_transient", "mu_bar_modes", "mu_bar_flux",
             "mu_bar_flux_transient", "kappa_bar_flux_temperature", "kappa_bar_flux_density")
    print(f"alpha = {alpha:g}, d = {dim}: {len(heat)} design points, extrapolated to k, dx, dt -> 0 "
          f"(errors of the 5-tau window)")
    print(f"{'t_skip':>7} " + " ".join(f"{n:>26}" for n in names))
    for ts in a.skips:
        fits = [refit(r, ts, 0.0 if alpha == 1.0 else gaps[r["dt"]]) for r in heat]
        row = []
        for n in names:
            pts = [(r["k_l"], r["parameters"].get("cell_asked", r["cell"]), r["cell"], r["dt"],
                    MeanErr(f[n], r[n.replace("_transient", "")]["err"], r[n.replace("_transient", "")]["n"]))
                   for r, f in zip(heat, fits)]
            me, _, chi2 = fit_design(pts)
            row.append(f"{me.mean:.4f} ± {me.err:.4f} ({chi2:.1f})")
        print(f"{ts:>7g} " + " ".join(f"{x:>26}" for x in row))


if __name__ == "__main__":
    main()
