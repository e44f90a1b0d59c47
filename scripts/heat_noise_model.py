"""Noisy kinetic-model waves through the heat estimators (a diagnostic of the small-k behaviour).

The two-rate BGK model's waves (:mod:`deltagas.dsmc.kinetic_model`; second-Sonine rates, the linearised gap,
exactly known kappa_bar_st) at alpha, d and several k l get independent complex white noise on every averaged field
(n, u, T, q) and time sample, and go through :func:`deltagas.dsmc.heat.estimate_averaged` with the windows of
``heat_point``.  The noise of field f is eps * rms_f(k l = 0.1) * sqrt(k l / 0.1): the absolute noise of a DSMC
average falls as 1/sqrt(N) with N ~ 1/k at fixed replicas and waves.  Printed per k l: median, mean and spread of
method (b), the plain regression, method (a) and the fitted transient rate over the noise draws.  White noise is
not the DSMC's (its fluctuations are correlated in time); the script measures what noise alone does to the
estimators, not the DSMC's error.

Run:  python scripts/heat_noise_model.py [--alpha 0.8] [--dim 2] [--eps 0.05] [--draws 40] [--k-l 0.05 0.075 0.1 0.15]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from deltagas import steady_state  # noqa: E402
from deltagas.dsmc.heat import estimate_averaged  # noqa: E402
from deltagas.dsmc.kinetic_model import model_coefficients  # noqa: E402
from deltagas.hydro.modes import reference_state  # noqa: E402
from heat_curvature import model_series  # noqa: E402  (scripts/, beside this file)

KEYS = ("kappa_bar_flux", "kappa_bar_flux_plain", "kappa_bar_modes", "transient_rate")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--alpha", type=float, default=0.8)
    p.add_argument("--dim", type=int, default=2)
    p.add_argument("--eps", type=float, default=0.05, help="noise relative to a field's rms at k l = 0.1")
    p.add_argument("--draws", type=int, default=40)
    p.add_argument("--k-l", type=float, nargs="+", default=[0.05, 0.075, 0.1, 0.15])
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args(argv)
    st = steady_state(a.alpha, a.dim, theory="second-sonine")
    z_T = reference_state(a.alpha, a.dim).z_T if a.alpha < 1.0 else 0.0
    exact = model_coefficients(a.dim, st.nu_kappa, st.nu_eta, z_T)["kappa_bar"]

    def waves(kl):
        return model_series(a.alpha, a.dim, kl, st.nu_kappa, st.nu_eta, z_T)

    w01 = waves(0.1)[2]
    rms = {q: math.sqrt(np.mean(np.concatenate([np.abs(w01[w][q]) ** 2 for w in w01]))) for q in ("n", "u", "T", "q")}
    rng = np.random.default_rng(a.seed)
    print(f"alpha = {a.alpha:g}, d = {a.dim}: model kappa_bar_st = {exact:.4f}, z_T = {z_T:.4f}, eps = {a.eps:g}, "
          f"{a.draws} draws")
    for kl in a.k_l:
        k, t, w = waves(kl)
        scale = a.eps * math.sqrt(kl / 0.1)
        rows = []
        for _ in range(a.draws):
            noisy = {kind: {q: arr + scale * rms[q] * (rng.standard_normal(arr.shape)
                                                      + 1j * rng.standard_normal(arr.shape)) / math.sqrt(2)
                            for q, arr in f.items()} for kind, f in w.items()}
            rows.append(estimate_averaged(a.alpha, a.dim, k, t, noisy, z_T=z_T))
        clean = estimate_averaged(a.alpha, a.dim, k, t, w, z_T=z_T)
        cells = []
        for key in KEYS:
            v = np.array([r[key] for r in rows])
            cells.append(f"{key}: {clean[key]:.4f} noiseless, {np.median(v):.4f} median, {v.mean():.4f} "
                         f"mean, {v.std():.4f} sd")
        print(f"  k l = {kl:g}\n    " + "\n    ".join(cells))


if __name__ == "__main__":
    main()
