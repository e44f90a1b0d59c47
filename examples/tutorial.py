"""Tutorial: from (alpha, Delta) to the theory beside a particle simulation, in Python.

    python examples/tutorial.py [--alpha 0.8] [--out results/tutorial] [--quick]

Under a minute on 2 cores (``--quick``: smaller systems and shorter runs, for the tests; the physics is
the same, the error bars larger).  Writes tutorial.png and tutorial.json into ``--out``.  The manual
shows this file cell by cell (``# %%`` lines), with the figure.
"""

# %%
# **Setup.**  ``deltagas`` holds the theory, ``deltagas.dsmc`` the particle simulation, ``deltagas.io``
# writes files atomically with their provenance.  Every call below takes ``dim=3`` as well; we stay with
# the seed's disks.
import argparse
import json
from pathlib import Path

import numpy as np

import deltagas
from deltagas import dsmc
from deltagas.io import pyplot, run_record, save_figure, write_json

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--alpha", type=float, default=0.8, help="restitution coefficient (default 0.8)")
parser.add_argument("--out", default="results/tutorial", help="output folder (default results/tutorial)")
parser.add_argument("--quick", action="store_true", help="small systems and short runs (for the tests)")
args = parser.parse_args()
alpha, out = args.alpha, Path(args.out)
# particles, production run and relaxation run (mean free times), shear-wave replicas and kicks
n, t_run, t_relax, wave_runs = (5_000, 60.0, 60.0, (4, 1)) if args.quick else (100_000, 300.0, 150.0, (32, 4))

# %%
# **1. The steady state of the theory.**  The energy injected by Delta balances the inelastic loss at
# one reduced speed Delta*_st = Delta / v0 (4.1); ``steady_state`` finds it and evaluates the transport
# coefficients there, with a2 either from the closed form (4.5) (``method="closed"``, the seed's Sec. 4)
# or from the normal solution of (ap1.14) (``method="normal"``).
closed = deltagas.steady_state(alpha)
normal = deltagas.steady_state(alpha, method="normal")
print(normal)

# %%
# **2. The transport coefficients away from the steady state.**  Out of the steady state the reduced
# coefficients depend on Delta*; ``normal_solutions`` returns them as functions of Delta* (the normal
# solutions of (2.28)-(2.30), (ap1.14) and (ap3.3)), each with its identification uncertainty.
sols = deltagas.normal_solutions(alpha)
x = np.linspace(0.002, 0.25, 200)
curves = {name: np.asarray(getattr(sols, name)(x)) for name in ("a2", "eta", "kappa", "mu")}

# %%
# **3. Dimensional numbers.**  A concrete gas: Delta = 1 (speed unit), sigma = m = 1.  Its steady
# temperature follows from Delta*_st, and ``dimensional`` turns the reduced coefficients into eta,
# kappa, mu at a density n.
delta = 1.0
T_st = normal.temperature(delta=delta)
model = deltagas.DeltaModel(alpha=alpha, delta=delta, dim=2)
coeffs = deltagas.dimensional(model, density=0.01, temperature=T_st)
print(f"T_st = {T_st:.6g};  at n = 0.01: eta = {coeffs.eta:.6g}, kappa = {coeffs.kappa:.6g}")

# %%
# **4. The same state with particles.**  ``dsmc.steady`` runs the DSMC of the Boltzmann equation (2.1)
# -- no Sonine truncation -- from the theory's T_st, equilibrates, and measures Delta*_st and a2 with
# error bars from block averages over two independent replicas.
steady = dsmc.steady(alpha, n=n, replicas=2, seed=1, delta=delta, t_run=t_run)
print(steady)

# %%
# **5. Relaxation to the steady state.**  Started ten times hotter, the gas cools; after a transient of a
# few mean free times its a2 should follow the normal solution a2(Delta*) of step 2 -- the homogeneous
# hydrodynamics the theory assumes.
relax = dsmc.relax(alpha, 10.0, n=n, replicas=2, seed=2, delta=delta, t_max=t_relax)
after = relax.s >= relax.transient

# %%
# **6. The relaxation the theory predicts.**  A homogeneous gas obeys dT/dt = -zeta^(0) T ((2.19) with
# no gradients); with Delta* = Delta / v0 (ap1.9), the reduced rate (2.34) and time in mean free times
# 1/nu_E(T_st), nu_E = c_d n sigma^(d-1) v0, this is dDelta*/dt = Delta*_st zeta0_bar(Delta*) / (2 c_d),
# with zeta0_bar of (ap1.13) evaluated on the normal solution a2(Delta*).
from scipy.integrate import solve_ivp  # noqa: E402

from deltagas.theory.gas import frequency_constant  # noqa: E402

c_d = frequency_constant(2)


def rate(t, y):
    return [normal.delta_star * deltagas.zeta0_bar(alpha, y[0], float(sols.a2(y[0]))) / (2.0 * c_d)]


path = solve_ivp(rate, (0.0, relax.t_st[-1]), [relax.delta_star[0]], dense_output=True, rtol=1e-8, atol=1e-10)
delta_star_theory = path.sol(relax.t_st)[0]

# %%
# **7. A transport coefficient with particles.**  ``dsmc.shear_wave`` imposes a transverse wave
# u_y = u0 sin(kx) on the steady gas (one wave number, k l = 0.2) and measures the shear viscosity from
# its decay; ``dsmc.viscosity`` would extrapolate k, cell size and time step to zero (docs/dsmc.md).
wave = dsmc.shear_wave(alpha, k_l=0.2, replicas=wave_runs[0], kicks=wave_runs[1], seed=3, delta=delta)
print(wave)

# %%
# **8. Theory beside particles.**  Left: a2 against Delta*: the normal solution, the relaxation run (after
# its transient) and the steady points.  Middle: Delta* of the relaxation run in time, beside the path of
# step 6.  Right: the reduced transport coefficients of the theory against Delta*, the steady state marked,
# and the DSMC shear viscosity of step 7.
plt = pyplot()
fig, ax = plt.subplots(1, 3, figsize=(13, 3.9), layout="constrained")
ax[0].plot(x, curves["a2"], "k-", label="normal solution (ap1.14)")
ax[0].plot(relax.delta_star[after], relax.a2[after], "-", lw=0.8, color="tab:blue",
           label=r"DSMC, relaxation from $10\,T_{st}$")
ax[0].errorbar(steady.delta_star.mean, steady.a2.mean, xerr=steady.delta_star.err, yerr=steady.a2.err,
               fmt="o", color="tab:red", ms=6, capsize=3, label="DSMC steady state")
ax[0].plot(closed.delta_star, closed.a2, "s", mfc="none", color="k", label="theory, (4.5)")
ax[0].set(xlabel=r"$\Delta^*$", ylabel=r"$a_2$", title=rf"$\alpha = {alpha:g}$, $d = 2$")
ax[0].set_xlim(0.25 * normal.delta_star, 1.25 * normal.delta_star)
ax[0].legend(fontsize=7)

ax[1].plot(relax.t_st, relax.delta_star, color="tab:blue", lw=2.5, alpha=0.6, label="DSMC")
ax[1].plot(relax.t_st, delta_star_theory, "k-", lw=1, label="theory, step 6")
ax[1].axhline(normal.delta_star, color="k", ls="--", lw=0.8, label=r"theory $\Delta^*_{st}$")
ax[1].set(xlabel=r"time (mean free times at $T_{st}$)", ylabel=r"$\Delta^*$", title="relaxation",
          xlim=(0.0, min(relax.t_st[-1], 60.0)))
ax[1].legend(fontsize=7)

for name, style in (("eta", "-"), ("kappa", "--"), ("mu", ":")):
    ax[2].plot(x, curves[name], "k" + style, label=rf"$\bar\{name}$")
    ax[2].plot(normal.delta_star, getattr(normal, name), "o", color="tab:red", ms=4)
ax[2].errorbar(normal.delta_star, wave.eta_bar.mean, yerr=wave.eta_bar.err, fmt="D", color="tab:blue", ms=5,
               capsize=3, label=r"DSMC $\bar\eta$, $k\ell = 0.2$")
ax[2].axvline(normal.delta_star, color="0.6", lw=0.8)
ax[2].set(xlabel=r"$\Delta^*$", ylabel="reduced coefficient", title="transport coefficients")
ax[2].legend(fontsize=7)

out.mkdir(parents=True, exist_ok=True)
save_figure(fig, out / "tutorial.png", dpi=110)

# %%
# **9. The numbers.**  The DSMC Delta*_st agrees with the theory to a fraction of a per cent and the
# relaxation follows the predicted path, while a2 lies measurably below the first-Sonine value and the
# viscosity a few per cent above it: the seed's theory gets the temperature right, the shape of the
# distribution and the transport only roughly (docs/dsmc.md has the long runs).
summary = {
    "alpha": alpha, "n": n, "quick": args.quick,
    "delta_star": {"theory": normal.delta_star, "dsmc": steady.delta_star.mean, "err": steady.delta_star.err},
    "a2": {"theory_closed": closed.a2, "theory_normal": normal.a2, "dsmc": steady.a2.mean, "err": steady.a2.err},
    "relax_a2_deviation_max": relax.a2_deviation_max,
    "relax_delta_star_deviation_max": float(np.max(np.abs(relax.delta_star - delta_star_theory))),
    "eta_bar": {"theory": normal.eta, "dsmc_k_l_0.2": wave.eta_bar.mean, "err": wave.eta_bar.err},
    "kappa_bar_st": normal.kappa, "mu_bar_st": normal.mu,
}
write_json(out / "tutorial.json", {**summary, "record": run_record("examples/tutorial.py", vars(args))})
print(json.dumps(summary, indent=2))
