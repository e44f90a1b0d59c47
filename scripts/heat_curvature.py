"""The k curvature of the heat-conductivity estimates, from the linear kinetic model (a diagnostic).

For each conductivity star of the full campaign ((alpha, d) of ``deltagas.campaigns.validate``), the fields of
the two-rate BGK model (:mod:`deltagas.dsmc.kinetic_model`; its nu_kappa, nu_eta the second-Sonine values,
``python -m deltagas steady --theory second-sonine``; z_T the linearised equations' gap) go through the
package's estimators (:func:`deltagas.dsmc.heat.estimate_averaged`) at every k of the design; the table gives
the model's exact kappa_bar_st and mu_bar_st (= 0), its finite-k estimates, and the bias that the k -> 0
extrapolation (``fit_design``, linear in (k l)^2, or with ``--add`` k values and the quartic) leaves.  The model
is not the hard-disk gas: its biases measure the mechanism and its size, they are not corrections.

Run:  python scripts/heat_curvature.py [--points 1.0,2 0.8,3] [--add 0.1] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from deltagas import steady_state  # noqa: E402
from deltagas.campaigns.validate import CAMPAIGNS  # noqa: E402
from deltagas.dsmc.heat import estimate_averaged, heat_window  # noqa: E402
from deltagas.dsmc.inhomogeneous import fit_design  # noqa: E402
from deltagas.dsmc.kinetic_model import model_coefficients, model_waves  # noqa: E402
from deltagas.dsmc.observables import mean_free_path  # noqa: E402
from deltagas.hydro.modes import reference_state  # noqa: E402
from deltagas.stats import MeanErr  # noqa: E402

NAMES = ("kappa_bar_flux", "mu_bar_flux", "kappa_bar_modes", "mu_bar_modes")


def model_series(alpha, dim, k_l, nu_kappa, nu_eta, z_T):
    """(k, t, waves): the model's averaged waves at k l, sampled every mean free time over heat_point's window."""
    k = k_l / mean_free_path(1.0, 1.0, dim)
    t = np.arange(1.0, math.floor(heat_window(alpha, dim, k, 10.0, 2.5)[1] + 1e-9) + 1.0)
    return k, t, model_waves(k, dim, t, nu_kappa, nu_eta, z_T)


def model_point(alpha, dim, k_l, nu_kappa, nu_eta, z_T) -> dict:
    """The estimators on the model's waves at k l (the windows of heat_point; samples every mean free time)."""
    k, t, waves = model_series(alpha, dim, k_l, nu_kappa, nu_eta, z_T)
    return estimate_averaged(alpha, dim, k, t, waves, z_T=z_T)


def star(alpha, dim, k_arm, add=()) -> dict:
    st = steady_state(alpha, dim, theory="second-sonine")
    z_T = reference_state(alpha, dim).z_T if alpha < 1.0 else 0.0
    exact = model_coefficients(dim, st.nu_kappa, st.nu_eta, z_T)
    pts = {kl: model_point(alpha, dim, kl, st.nu_kappa, st.nu_eta, z_T) for kl in sorted(set(k_arm) | set(add))}
    out = {"alpha": alpha, "dim": dim, "nu_kappa": st.nu_kappa, "nu_eta": st.nu_eta, "z_T": z_T, "exact": exact,
           "points": pts, "bias": {}}
    designs = [("star, linear", tuple(k_arm), False)]
    if add:
        arm = tuple(sorted(set(k_arm) | set(add)))
        designs += [("+ " + ", ".join(f"{a:g}" for a in add) + ", linear", arm, False),
                    ("+ " + ", ".join(f"{a:g}" for a in add) + ", quartic", arm, True)]
    for label, arm, quartic in designs:
        row = {}
        for name in NAMES:
            p = [(kl, 0.25, 0.25, 0.1, MeanErr(pts[kl][name], 0.01, 64)) for kl in arm]
            if quartic and len(arm) < 4:
                continue
            row[name] = fit_design(p, quartic)[0].mean - exact[name.rsplit("_", 1)[0]]
        out["bias"][label] = row
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--points", nargs="+", help="alpha,d (default: every star of the full campaign)")
    p.add_argument("--add", nargs="*", type=float, default=[0.1], help="k l values added to the k arm")
    p.add_argument("--json", help="write the table here")
    a = p.parse_args(argv)
    spec = CAMPAIGNS["full"]["heat"]["points"]
    keys = [(float(x.split(",")[0]), int(x.split(",")[1])) for x in a.points] if a.points else sorted(spec)
    rows = []
    for alpha, dim in keys:
        design = spec.get((alpha, dim), next(iter(spec.values())))
        k_arm = sorted({q[0] for q in design if q[1] == min(x[1] for x in design) and q[2] == min(x[2] for x in design)})
        r = star(alpha, dim, k_arm, a.add)
        rows.append(r)
        ex = r["exact"]
        print(f"alpha = {alpha:g}, d = {dim}: model kappa_bar_st = {ex['kappa_bar']:.4f}, mu_bar_st = 0 "
              f"(nu_kappa {r['nu_kappa']:.4f}, nu_eta {r['nu_eta']:.4f}, z_T {r['z_T']:.4f})")
        for kl, e in r["points"].items():
            print(f"  k l = {kl:<5g} flux kappa_bar {e['kappa_bar_flux']:.4f} mu_bar {e['mu_bar_flux']:+.4f} "
                  f"beta_u {e['burnett_u']:.3f} rate {e['transient_rate']:.3f}/tau | modes kappa_bar "
                  f"{e['kappa_bar_modes']:.4f} mu_bar {e['mu_bar_modes']:+.4f}")
        for label, b in r["bias"].items():
            print(f"  bias of the k -> 0 extrapolation, {label:<18}: " +
                  "  ".join(f"{n} {v:+.4f}" for n, v in b.items()))
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1, default=float))


if __name__ == "__main__":
    main()
