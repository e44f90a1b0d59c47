"""Figures and CSV files of the DSMC validation: ``dsmc_vs_theory`` (Delta*_st, a2,st, eta_bar_st against
alpha: first-Sonine curves from :func:`deltagas.steady_state`, DSMC points with error bars) and
``dsmc_relax_collapse`` (homogeneous hydrodynamics: a2 against Delta* for several initial states, with the
normal solution of (ap1.14)).  Every figure comes with a CSV of what is drawn."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..io import pyplot, save_figure, write_csv
from ..theory import steady_state

#: Shear viscosity of elastic hard disks from the Boltzmann equation beyond first Sonine, in units of (2.32)
#: (the converged Sonine-series value of the literature, ~1.02); drawn for reference only.
ELASTIC_ETA_BOLTZMANN_2D = 1.022
#: Heat conductivity of elastic hard disks from the Boltzmann equation, converged Sonine series, in units of
#: (2.33): 1.02972 (8 polynomials, :func:`deltagas.verify.sonine_series.elastic_sonine_series`; the same code
#: gives the classical hard-sphere values 1.016 and 1.025 and eta = 1.02197 for disks).
ELASTIC_KAPPA_BOLTZMANN_2D = 1.0297


def _me(x):
    """(mean, err) of a MeanErr or of its dict form."""
    if x is None:
        return math.nan, math.nan
    if isinstance(x, dict):
        return float(x["mean"]), float(x["err"])
    return float(x.mean), float(x.err)


def dsmc_vs_theory(steady_points, viscosity_points=(), out_dir="results/dsmc", formats=("png", "pdf"), dim=2,
                   alpha_grid=None, name="dsmc_vs_theory"):
    """Draw ``dsmc_vs_theory``.

    Parameters
    ----------
    steady_points : iterable of SteadyResult (or their ``as_dict()``)
        DSMC steady states (alpha, delta_star, a2 with errors).
    viscosity_points : iterable of (alpha, eta_bar MeanErr-or-dict, label)
        DSMC shear viscosities eta_bar_st (extrapolated, or single runs) with their labels.
    name : str
        File stem (``name.png``, ``name.pdf``, ``name.csv``).
    Returns the list of files written (figures and the CSV).
    """
    plt = pyplot()
    if alpha_grid is None:
        alpha_grid = np.linspace(0.3, 1.0, 71)
    th = [steady_state(a, dim) for a in alpha_grid]
    thn = [steady_state(a, dim, method="normal") for a in alpha_grid]
    pts = [p if isinstance(p, dict) else p.as_dict() for p in steady_points]
    fig, axes = plt.subplots(1, 3, figsize=(14.5, 4.2))
    rows = []
    # Delta*_st
    ax = axes[0]
    ax.plot(alpha_grid, [s.delta_star for s in th], "k-", label="first Sonine (4.1)")
    for s in th:
        rows.append(["delta_star", "theory", s.alpha, s.delta_star, ""])
    a = np.array([p["alpha"] for p in pts])
    for key, ax_i, label in (("delta_star", 0, r"$\Delta^*_{st}$"), ("a2", 1, r"$a_{2,st}$")):
        m = np.array([_me(p[key])[0] for p in pts])
        e = np.array([_me(p[key])[1] for p in pts])
        axes[ax_i].errorbar(a, m, yerr=e, fmt="o", color="C3", ms=5, capsize=3, label="DSMC")
        for ai, mi, ei in zip(a, m, e):
            rows.append([key, "dsmc", float(ai), float(mi), float(ei)])
        axes[ax_i].set_ylabel(label)
    ax.set_xlabel(r"$\alpha$")
    ax.legend(frameon=False, fontsize=8, loc="lower left")
    # relative deviation inset
    if len(pts):
        ins = ax.inset_axes([0.55, 0.55, 0.4, 0.38])
        ref = np.array([steady_state(ai, dim).delta_star for ai in a])
        m = np.array([_me(p["delta_star"])[0] for p in pts])
        e = np.array([_me(p["delta_star"])[1] for p in pts])
        ins.errorbar(a, 100 * (m / ref - 1), yerr=100 * e / ref, fmt="o", color="C3", ms=3, capsize=2)
        ins.axhline(0, color="k", lw=0.8)
        ins.axhspan(-1, 1, color="0.9", zorder=0)
        ins.set_title("DSMC / theory - 1  [%]", fontsize=7)
        ins.tick_params(labelsize=7)
    # a2
    ax = axes[1]
    ax.plot(alpha_grid, [s.a2 for s in th], "k-", label="first Sonine, (4.5)")
    ax.plot(alpha_grid, [s.a2 for s in thn], "k--", lw=0.8, label="first Sonine, normal solution")
    for s, sn in zip(th, thn):
        rows.append(["a2", "theory", s.alpha, s.a2, ""])
        rows.append(["a2", "theory_normal", sn.alpha, sn.a2, ""])
    ax.set_xlabel(r"$\alpha$")
    ax.legend(frameon=False, fontsize=8)
    # eta_bar
    ax = axes[2]
    ax.plot(alpha_grid, [s.eta for s in th], "k-", label="first Sonine (4.2)")
    for s in th:
        rows.append(["eta", "theory", s.alpha, s.eta, ""])
    if dim == 2:
        ax.plot([1.0], [ELASTIC_ETA_BOLTZMANN_2D], "k*", ms=12, mfc="none",
                label=f"hard disks, Boltzmann (all Sonine orders) ~ {ELASTIC_ETA_BOLTZMANN_2D}")
    seen = set()
    for k_pt, (alpha_v, eta_v, label) in enumerate(viscosity_points):
        m, e = _me(eta_v)
        color = "C0" if "extrapolated" in label else "C2"
        ax.errorbar([alpha_v], [m], yerr=[e], fmt="s", color=color, ms=5, capsize=3,
                    label=None if label in seen else label)
        seen.add(label)
        rows.append(["eta", "dsmc:" + label, float(alpha_v), m, e])
    ax.legend(frameon=False, fontsize=8)
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$\bar\eta_{st} = \eta_{st}/\eta_0(T_{st})$")
    fig.suptitle(f"Homogeneous steady state of the Delta-model (d = {dim}): DSMC against the first-Sonine theory",
                 fontsize=10)
    fig.tight_layout()
    out_dir = Path(out_dir)
    files = save_figure(fig, Path(out_dir) / name, formats)
    files.append(write_csv(out_dir / f"{name}.csv", ["quantity", "series", "alpha", "value", "err"], rows))
    return files


def relax_collapse_figure(collapse, out_dir="results/dsmc", formats=("png", "pdf"), name="dsmc_relax_collapse"):
    """a2 against Delta* for every relaxation run of a CollapseResult (transient faded), the binned DSMC
    curve with error bars, and the theory's normal solution a2(Delta*)."""
    from ..theory import normal_solutions

    plt = pyplot()
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11.5, 4.3))
    sols = normal_solutions(collapse.alpha, collapse.dim)
    for i, r in enumerate(collapse.runs):
        c = f"C{i % 10}"
        tr = r.s < r.transient
        lab = f"T0/Tst = {r.t0_ratio:g}, {r.initial}"
        ax.plot(r.delta_star[tr], r.a2[tr], color=c, lw=0.6, alpha=0.35)
        ax.plot(r.delta_star[~tr], r.a2[~tr], color=c, lw=0.9, label=lab)
        ax2.plot(r.t_st, r.T_ratio, color=c, lw=0.9, label=lab)
    ok = collapse.n_runs > 0
    ax.errorbar(collapse.bins[ok], collapse.a2[ok], yerr=collapse.a2_err[ok], fmt="o", color="k", ms=3, capsize=2,
                label="DSMC, binned (after transients)")
    x_hi = float(np.nanmax([r.delta_star[r.s >= r.transient].max() for r in collapse.runs]))
    xs = np.linspace(0.0, 1.15 * x_hi, 400)
    ax.set_xlim(0.0, 1.15 * x_hi)
    ax.plot(xs, sols.a2(xs), "k-", lw=1.6, label="normal solution of (ap1.14)")
    ax.axvline(sols.delta_star_st, color="0.5", ls=":", lw=1)
    ax.set_xlabel(r"$\Delta^*(t)$")
    ax.set_ylabel(r"$a_2(t)$")
    lo = np.nanmin(collapse.a2[ok]) if ok.any() else -0.1
    hi = np.nanmax(collapse.a2[ok]) if ok.any() else 0.0
    pad = 0.6 * (hi - lo + 0.01)
    ax.set_ylim(lo - pad, hi + pad)
    ax.legend(frameon=False, fontsize=7)
    ax.set_title(f"alpha = {collapse.alpha:g}: collapse chi2/dof = {collapse.collapse_chi2:.2f} "
                 f"(with transients {collapse.transient_chi2:.1f})", fontsize=9)
    ax2.set_xscale("log")
    ax2.set_xlabel(r"$t / \tau_{st}$")
    ax2.set_ylabel(r"$T / T_{st}$")
    ax2.set_yscale("log")
    ax2.axhline(1, color="0.5", ls=":")
    fig.tight_layout()
    out_dir = Path(out_dir)
    files = save_figure(fig, Path(out_dir) / name, formats)
    header, rows = collapse.csv_rows()
    files.append(write_csv(out_dir / f"{name}.csv", header, rows))
    return files


def viscosity_extrapolation_figure(rows, out_dir="results/dsmc", formats=("png", "pdf"),
                                   name="dsmc_viscosity_extrapolation"):
    """eta_bar of every shear-wave run against (k l)^2, (dx/l)^2 and (dt/tau)^2 with the fitted plane
    eta_bar + c_k (k l)^2 + c_x (dx/l)^2 + c_t (dt/tau)^2 and its intercept.

    ``rows``: dicts with ``alpha``, ``eta_bar`` ({mean, err}), ``coefficients`` ({"decay": {name: (c, err)}})
    and ``runs`` (dicts with k_l, cell, dt, eta_bar) -- the star-design rows of scripts/dsmc_validate.py.
    """
    plt = pyplot()
    arms = [(var, key, lab) for var, key, lab in (
        ("k_l", "k_l^2", r"$(k\ell)^2$"), ("cell", "cell^2", r"$(\Delta x/\ell)^2$"),
        ("dt", "dt^2", r"$(\Delta t/\tau)^2$")) if any(key in row["coefficients"]["decay"] for row in rows)]
    fig, axes = plt.subplots(1, len(arms), figsize=(4.7 * len(arms), 4.2), sharey=False, squeeze=False)
    axes = axes[0]
    csv_rows = []
    for i, row in enumerate(rows):
        c = f"C{i}"
        runs = row["runs"]
        slopes = row["coefficients"]["decay"]
        eta0, err0 = _me(row["eta_bar"])
        coef = {key: slopes.get(key, (0.0, 0.0))[0] for _, key, _ in arms}
        label = f"alpha = {row['alpha']:g}"
        for ax, (var, key, _) in zip(axes, arms):
            # the runs, shifted to the other variables' zero with the fitted slopes (a variable a row does
            # not fit has slope 0 there)
            x = np.array([r[var] ** 2 for r in runs])
            y = np.array([_me(r["eta_bar"])[0] - sum(coef[k2] * r[v2] ** 2 for v2, k2, _ in arms if k2 != key)
                          for r in runs])
            e = np.array([_me(r["eta_bar"])[1] for r in runs])
            ax.errorbar(x, y, yerr=e, fmt="o", color=c, ms=4, capsize=2, label=label)
            xs = np.linspace(0, 1.05 * x.max(), 50)
            ax.plot(xs, eta0 + coef[key] * xs, "-", color=c, lw=1)
            ax.errorbar([0.0], [eta0], yerr=[err0], fmt="*", color=c, ms=10, capsize=3)
            for xi, yi, ei in zip(x, y, e):
                csv_rows.append([row["alpha"], key, float(xi), float(yi), float(ei)])
            csv_rows.append([row["alpha"], key + " intercept", 0.0, eta0, err0])
    for ax, (_, _, lab) in zip(axes, arms):
        ax.set_xlabel(lab)
        ax.axhline(1.0, color="0.7", lw=0.8, ls=":")
        ax.axhline(ELASTIC_ETA_BOLTZMANN_2D, color="k", lw=0.8, ls="--")
    axes[0].set_ylabel(r"$\bar\eta$, other variables shifted to 0")
    axes[0].legend(frameon=False, fontsize=8)
    fig.suptitle(r"Shear-wave DSMC (d = 2): $\bar\eta(k,\Delta x,\Delta t)$ and its extrapolation (stars); dashed: "
                 f"elastic Boltzmann {ELASTIC_ETA_BOLTZMANN_2D}", fontsize=10)
    fig.tight_layout()
    out_dir = Path(out_dir)
    files = save_figure(fig, Path(out_dir) / name, formats)
    files.append(write_csv(out_dir / f"{name}.csv", ["alpha", "variable", "x", "eta_bar_shifted", "err"], csv_rows))
    return files


def sonine_orders_figure(steady_points, viscosity_points=(), out_dir="results/dsmc", formats=("png", "pdf"),
                         dims=(2, 3), alpha_grid=None, name="sonine_orders"):
    """a2,st(alpha), a3,st(alpha) and eta_bar_st(alpha) of first Sonine, second Sonine and DSMC, one row per
    dimension (DSMC viscosities, d = 2 only, from ``viscosity_points`` as in :func:`dsmc_vs_theory`).

    ``steady_points``: dicts (or results) with ``alpha``, ``dim``, ``a2`` and ``a3`` (mean/err).  Returns the
    files written (figures and the CSV of every drawn value)."""
    from ..theory import FirstSonine, SecondSonine

    plt = pyplot()
    if alpha_grid is None:
        alpha_grid = np.linspace(0.4, 1.0, 61)
    pts = [p if isinstance(p, dict) else p.as_dict() for p in steady_points]
    theories = (("first Sonine", FirstSonine(), "k-"), ("second Sonine", SecondSonine(), "C0--"))
    fig, axes = plt.subplots(len(dims), 3, figsize=(14.5, 4.0 * len(dims)), squeeze=False)
    rows = []
    for r, dim in enumerate(dims):
        for label, th, style in theories:
            sts = [th.steady_state(a, dim) for a in alpha_grid]
            for c, key in enumerate(("a2", "a3", "eta")):
                y = [getattr(s, key) for s in sts]
                axes[r, c].plot(alpha_grid, y, style, label=label)
                rows += [[dim, key, label, float(a), float(v), ""] for a, v in zip(alpha_grid, y)]
        mine = [p for p in pts if p.get("dim") == dim]
        for c, key in enumerate(("a2", "a3")):
            ok = [p for p in mine if p.get(key) is not None]
            if ok:
                a = np.array([p["alpha"] for p in ok])
                m = np.array([_me(p[key])[0] for p in ok])
                e = np.array([_me(p[key])[1] for p in ok])
                axes[r, c].errorbar(a, m, yerr=e, fmt="o", color="C3", ms=5, capsize=3, label="DSMC")
                rows += [[dim, key, "dsmc", float(ai), float(mi), float(ei)] for ai, mi, ei in zip(a, m, e)]
        if dim == 2:
            for alpha, eta, lab in viscosity_points:
                m, e = _me(eta)
                axes[r, 2].errorbar([alpha], [m], yerr=[e], fmt="s", color="C3", ms=5, capsize=3)
                rows.append([dim, "eta", f"dsmc ({lab})", float(alpha), m, e])
            axes[r, 2].plot([1.0], [ELASTIC_ETA_BOLTZMANN_2D], "*", color="C2", ms=9, label="Boltzmann, elastic")
        for c, lab in enumerate((r"$a_{2,st}$", r"$a_{3,st}$", r"$\bar\eta_{st}$")):
            axes[r, c].set_ylabel(f"{lab}   (d = {dim})")
            axes[r, c].set_xlabel(r"$\alpha$")
        axes[r, 0].legend(frameon=False, fontsize=8)
        axes[r, 2].legend(frameon=False, fontsize=8)
    fig.tight_layout()
    out_dir = Path(out_dir)
    files = save_figure(fig, out_dir / name, formats)
    files.append(write_csv(out_dir / f"{name}.csv", ["dim", "quantity", "source", "alpha", "value", "err"], rows))
    return files


def conductivity_extrapolation_figure(results, out_dir="results/dsmc", formats=("png", "pdf"),
                                      name="dsmc_conductivity_extrapolation"):
    """kappa_bar and mu_bar of every heat design point against (k l)^2, (dx/l)^2 and (dt/tau)^2 -- methods (a)
    (modes, open symbols) and (b) (flux, filled) -- shifted to the other variables' zero with the fitted
    slopes of the combination, with the fitted lines, the extrapolated values (stars) and the first-Sonine
    theory (dashed: verified, dotted: as printed).  One row of panels per quantity, one colour per (alpha, d).

    ``results``: :class:`deltagas.dsmc.ConductivityResult` objects (or their ``as_dict()``).
    """
    plt = pyplot()
    rows = [r.as_dict() if hasattr(r, "as_dict") else r for r in results]
    arms = [(var, key, lab) for var, key, lab in (
        ("k_l", "k_l^2", r"$(k\ell)^2$"), ("cell", "cell^2", r"$(\Delta x/\ell)^2$"),
        ("dt", "dt^2", r"$(\Delta t/\tau)^2$")) if any(key in row["slopes"]["kappa_bar"] for row in rows)] or [
        ("k_l", "k_l^2", r"$(k\ell)^2$")]
    fig, axes = plt.subplots(2, len(arms), figsize=(4.6 * len(arms), 7.4), squeeze=False)
    csv_rows = []
    for i, row in enumerate(rows):
        c = f"C{i}"
        label = f"alpha = {row['alpha']:g}, d = {row['dim']}"
        for j, q in enumerate(("kappa_bar", "mu_bar")):
            for m, mk, fill in (("_modes", "o", "none"), ("_flux", "s", c)):
                slopes = row["slopes"][q + m]
                coef = {key: slopes.get(key, (0.0, 0.0))[0] for _, key, _ in arms}
                v0, e0 = _me(row[q + m])
                for ax, (var, key, _) in zip(axes[j], arms):
                    runs = row["runs"]
                    x = np.array([r[var] ** 2 for r in runs])
                    y = np.array([_me(r[q + m])[0] - sum(coef[k2] * r[v2] ** 2 for v2, k2, _ in arms if k2 != key)
                                  for r in runs])
                    e = np.array([_me(r[q + m])[1] for r in runs])
                    ax.errorbar(x, y, yerr=e, fmt=mk, color=c, mfc=fill, ms=4, capsize=2,
                                label=f"{label}, {'modes' if m == '_modes' else 'flux'}")
                    xs = np.linspace(0, 1.05 * x.max(), 50)
                    ax.plot(xs, v0 + coef[key] * xs, "-" if m == "_flux" else "--", color=c, lw=0.9)
                    ax.errorbar([0.0], [v0], yerr=[e0], fmt="*", color=c, mfc=fill, ms=10, capsize=3)
                    for xi, yi, ei in zip(x, y, e):
                        csv_rows.append([row["alpha"], row["dim"], q + m, key, float(xi), float(yi), float(ei)])
                    csv_rows.append([row["alpha"], row["dim"], q + m, key + " intercept", 0.0, v0, e0])
            for ax in axes[j]:
                ax.axhline(row[f"{q}_theory_verified"], color=c, lw=0.8, ls="--")
                ax.axhline(row[f"{q}_theory_seed"], color=c, lw=0.8, ls=":")
    for j, q in enumerate((r"$\bar\kappa$", r"$\bar\mu$")):
        for ax, (_, _, lab) in zip(axes[j], arms):
            ax.set_xlabel(lab)
        axes[j][0].set_ylabel(q + ", other variables shifted to 0")
    axes[0][0].legend(frameon=False, fontsize=7)
    fig.suptitle("Heat-mode DSMC: methods (a) modes (open) and (b) flux (filled), extrapolated (stars); "
                 "theory: dashed verified, dotted as printed", fontsize=10)
    fig.tight_layout()
    out_dir = Path(out_dir)
    files = save_figure(fig, Path(out_dir) / name, formats)
    files.append(write_csv(out_dir / f"{name}.csv", ["alpha", "dim", "quantity", "variable", "x", "value_shifted",
                                                      "err"], csv_rows))
    return files
