"""Figures 1-9 of the seed, regenerated from the equations, with the data behind every curve.

``reproduce(out_dir)`` writes, for each figure, ``figN.png``, ``figN.pdf`` and ``figN.csv`` (tidy: one row
per plotted point: panel, series, x, y, uncertainty), plus ``steady_summary.md``/``.json`` (steady-state
values for alpha = 0.5 ... 1.0, both methods, both formula sets), ``claims.md`` (the seed's qualitative
claims checked for both formula sets) and ``run.json`` (provenance).

Styles follow the captions: alpha = 0.8 red dashed, alpha = 0.9 black solid, blue dots at the steady
states.  Wherever the printed (``formulas="seed"``) and verified closed forms give different curves, the
figure has two panels side by side.  Shaded bands are the identification uncertainty of the normal
solutions (robust method); where a band is wide the normal solution is not well defined.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import config
from ._results import ResultMixin
from ._validation import check_dim
from ._version import __version__
from .io import atomic_write_text, pyplot, run_record, save_figure, write_csv, write_json
from .claims import claims_markdown
from .theory import alpha_scan, coefficient_trajectory, markdown_table, normal_solutions, steady_table

FORMULA_SETS = ("verified", "seed")
PANEL_TITLES = {"verified": "verified closed forms", "seed": "as printed in the seed", "": ""}
ALPHA_STYLE = {0.8: {"color": "red", "ls": "--"}, 0.9: {"color": "black", "ls": "-"}}
COEF_LABEL = {
    "zeta1": r"$\zeta_1$",
    "eta": r"$\overline{\eta}$",
    "kappa": r"$\overline{\kappa}$",
    "mu": r"$\overline{\mu}$",
}
FIGURES = {
    # name: (coefficient, kind, caption)
    "fig1": ("zeta1", "delta", "Euler transport coefficient zeta_1 versus Delta* (d=2)"),
    "fig2": ("eta", "trajectories", "eta_bar versus Delta* for alpha=0.9: trajectories and the normal solution"),
    "fig3": ("eta", "delta", "Shear viscosity eta_bar versus Delta* (d=2)"),
    "fig4": ("kappa", "delta", "Thermal heat conductivity kappa_bar versus Delta* (d=2)"),
    "fig5": ("mu", "delta", "Diffusive heat conductivity mu_bar versus Delta* (d=2)"),
    "fig6": ("zeta1", "alpha", "Steady-state Euler coefficient zeta_1,st versus alpha (d=2)"),
    "fig7": ("eta", "alpha", "Steady-state shear viscosity eta_bar_st versus alpha (d=2)"),
    "fig8": ("kappa", "alpha", "Steady-state heat conductivity kappa_bar_st versus alpha (d=2)"),
    "fig9": ("mu", "alpha", "Steady-state diffusive heat conductivity mu_bar_st versus alpha (d=2)"),
}
#: Where the identification uncertainty exceeds this fraction of a panel's y-range, the curve is drawn
#: faded (not identified) and its band is omitted.
UNRESOLVED_FRACTION = 0.05
#: The seed's Fig. 2 trajectories: (Delta*_0, eta_bar(Delta*_0)).
FIG2_STARTS = ((10.0, 100.0), (10.0, 0.0), (0.005, 10.0))


@dataclass
class Series:
    panel: str  # formula set, or "" when both coincide
    name: str
    x: np.ndarray
    y: np.ndarray
    unc: np.ndarray | None = None
    kind: str = "line"  # line | point | trajectory | vline
    style: dict = field(default_factory=dict)


def _delta_grid(x_max, extra=(), n=301):
    g = np.linspace(0.0, x_max, n)
    return np.unique(np.concatenate([g, [x for x in extra if 0 < x < x_max]]))


def _coefficient_series(coef, dim, formulas, x_max):
    out = []
    for alpha in config.FIGURE_ALPHAS:
        sols = normal_solutions(alpha, dim, formulas)
        x_st = sols.delta_star_st
        x = _delta_grid(x_max, [x_st])
        if coef == "zeta1":
            y, u = sols.zeta1(x), np.array([sols.at(t).uncertainty["zeta1"] for t in x])
        else:
            f = getattr(sols, coef)
            y, u = f(x), f.uncertainty(x)
        style = ALPHA_STYLE.get(alpha, {"color": "gray", "ls": ":"})
        out.append(Series(formulas, f"alpha={alpha:g}", x, y, u, "line", {**style, "label": rf"$\alpha={alpha:g}$"}))
        y_st = sols.zeta1(x_st) if coef == "zeta1" else getattr(sols, coef)(x_st)
        out.append(Series(formulas, f"steady alpha={alpha:g}", np.array([x_st]), np.atleast_1d(y_st), None,
                          "point", {"color": "blue", "marker": "o"}))
    return out


def _trajectory_series(dim, formulas, x_max):
    alpha = 0.9
    sols = normal_solutions(alpha, dim, formulas)
    x_st = sols.delta_star_st
    x = _delta_grid(x_max, [x_st])
    out = []
    for i, (x0, e0) in enumerate(FIG2_STARTS):
        tr = coefficient_trajectory("eta", alpha, x0, e0, dim, formulas)
        lo, hi = sorted((float(np.exp(tr.s[0])), float(np.exp(tr.s[-1]))))
        xt = np.unique(np.concatenate([x[(x >= lo) & (x <= hi)], [lo, min(hi, x_max)] if lo < x_max else []]))
        xt = xt[xt <= x_max]
        if xt.size:
            out.append(Series(formulas, f"trajectory eta({x0:g})={e0:g}", xt, tr(xt), None, "trajectory",
                              {"color": "red", "ls": "--", "label": "trajectories" if i == 0 else None}))
    out.append(Series(formulas, "normal solution", x, sols.eta(x), sols.eta.uncertainty(x), "line",
                      {"color": "black", "ls": "-", "label": "normal solution"}))
    out.append(Series(formulas, "Delta*_st", np.array([x_st]), np.array([np.nan]), None, "vline",
                      {"color": "gray", "ls": ":"}))
    out.append(Series(formulas, "eta_st", np.array([x_st]), np.array([sols.eta(x_st)]), None, "point",
                      {"color": "blue", "marker": "o"}))
    return out


def _alpha_series(coef, dim, formulas, alphas):
    out = []
    for method, style in (("closed", {"color": "black", "ls": "-"}), ("normal", {"color": "tab:blue", "ls": "--"})):
        scan = alpha_scan(alphas, dim, method, formulas)
        label = "closed forms (4.1a)-(4.4) with (4.5)" if method == "closed" else "normal solution of (ap1.14)"
        out.append(Series(formulas, method, scan["alpha"], scan[coef], None, "line", {**style, "label": label}))
    return out


def figure_data(dim: int = 2, x_max: float | None = None, alphas=None) -> dict[str, list[Series]]:
    """Every curve of Figs. 1-9, for both formula sets; panels merged where the sets coincide."""
    dim = check_dim(dim)
    x_max = config.FIGURE_DELTA_STAR_MAX if x_max is None else x_max
    alphas = np.linspace(0.05, 1.0, config.STEADY_ALPHA_GRID) if alphas is None else np.asarray(alphas)
    data = {}
    for name, (coef, kind, _) in FIGURES.items():
        per = {}
        for f in FORMULA_SETS:
            if kind == "delta":
                per[f] = _coefficient_series(coef, dim, f, x_max)
            elif kind == "trajectories":
                per[f] = _trajectory_series(dim, f, config.FIGURE2_DELTA_STAR_MAX)
            else:
                per[f] = _alpha_series(coef, dim, f, alphas)
        if _same(per["verified"], per["seed"]):
            for s in per["verified"]:
                s.panel = ""
            data[name] = per["verified"]
        else:
            data[name] = per["verified"] + per["seed"]
    return data


def _same(a: list[Series], b: list[Series]) -> bool:
    if len(a) != len(b):
        return False
    for s, t in zip(a, b):
        if s.x.shape != t.x.shape or not np.allclose(s.y, t.y, rtol=1e-9, atol=1e-12, equal_nan=True):
            return False
    return True


def _plot(name, series, out_dir, formats):
    plt = pyplot()

    coef, kind, caption = FIGURES[name]
    panels = list(dict.fromkeys(s.panel for s in series))
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.0), squeeze=False, sharey=True)
    # one y-range for all panels (they share the axis)
    ys = [s.y[np.isfinite(s.y)] for s in series if s.kind in ("line", "point")]
    for ax, panel in zip(axes[0], panels):
        mine = [s for s in series if s.panel == panel]
        allv = np.concatenate(ys) if ys else np.array([0.0, 1.0])
        lo, hi = float(np.min(allv)), float(np.max(allv))
        pad = 0.08 * (hi - lo if hi > lo else max(abs(hi), 1e-3))
        ylim = (lo - pad, hi + pad)
        tol = UNRESOLVED_FRACTION * (ylim[1] - ylim[0])
        for s in mine:
            st = {k: v for k, v in s.style.items() if v is not None}
            if s.kind == "line" and s.unc is not None:
                ok = s.unc <= tol
                # well-identified part: solid, with its band; the rest faded (not identified)
                ax.plot(s.x, np.where(ok, s.y, np.nan), **st)
                faded = {**st, "alpha": 0.3, "label": None}
                ax.plot(s.x, np.where(ok, np.nan, s.y), **faded)
                band = np.where(ok, s.unc, np.nan)
                ax.fill_between(s.x, s.y - band, s.y + band, color=st.get("color", "gray"), alpha=0.2, lw=0)
            elif s.kind in ("line", "trajectory"):
                ax.plot(s.x, s.y, **st)
            elif s.kind == "point":
                ax.plot(s.x, s.y, ls="none", ms=6, **st)
            elif s.kind == "vline":
                ax.axvline(s.x[0], **st)
                ax.annotate(r"$\Delta^*_{st}$", (s.x[0], 0.02), xycoords=("data", "axes fraction"), ha="left")
        ax.set_ylim(*ylim)
        ax.set_xlabel(r"$\alpha$" if kind == "alpha" else r"$\Delta^*$")
        if PANEL_TITLES[panel]:
            ax.set_title(PANEL_TITLES[panel], fontsize=10)
        ax.legend(fontsize=8, frameon=False)
    label = COEF_LABEL[coef] + (r"$_{st}$" if kind == "alpha" else "")
    axes[0][0].set_ylabel(label)
    fig.suptitle(f"Fig. {name[3:]}: {caption}", fontsize=9 if len(panels) > 1 else 8)
    fig.tight_layout()
    return save_figure(fig, Path(out_dir) / name, formats)


def write_figure_csv(name, series, out_dir) -> Path:
    rows = []
    for s in series:
        for i in range(s.x.size):
            u = float(s.unc[i]) if s.unc is not None else ""
            rows.append([s.panel or "both", s.name, float(s.x[i]), float(s.y[i]), u])
    return write_csv(Path(out_dir) / f"{name}.csv", ["panel", "series", "x", "y", "uncertainty"], rows)


@dataclass
class ReproduceResult(ResultMixin):
    out_dir: str
    files: list
    differing_figures: list
    wall_s: float
    version: str = __version__


SUMMARY_ALPHAS = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0)


def summary_markdown(dim: int = 2) -> tuple[str, list]:
    rows = steady_table(SUMMARY_ALPHAS, dim)
    text = [f"# Homogeneous steady state, d = {dim}\n",
            "Reduced units of the seed: Delta*_st (4.1), a2,st, eta_bar_st (4.2), kappa_bar_st (4.3), "
            "mu_bar_st (4.4), zeta_1,st (4.1a).  `closed`: a2 and its slope from (4.5); `normal`: from the "
            "normal solution of (ap1.14).  `seed`: closed forms as printed; `verified`: corrected nu_kappa "
            "(ap2.6) and chi (ap3.7).\n",
            markdown_table(rows)]
    # size of the closed-vs-normal difference
    text.append("\n## closed versus normal (relative difference, verified formulas)\n")
    text.append("| alpha | eta | kappa | mu | zeta1 |\n|---|---|---|---|---|\n")
    by = {(r.formulas, r.method, r.alpha): r for r in rows}
    for a in SUMMARY_ALPHAS[:-1]:
        c, n = by[("verified", "closed", a)], by[("verified", "normal", a)]
        rel = lambda k: abs(getattr(n, k) - getattr(c, k)) / max(abs(getattr(n, k)), 1e-300)
        text.append(f"| {a:g} | {rel('eta'):.2e} | {rel('kappa'):.2e} | {rel('mu'):.2e} | {rel('zeta1'):.2e} |\n")
    return "".join(text), rows


def reproduce(out_dir="results", dim: int = 2, formats=("png", "pdf"), progress: bool = True) -> ReproduceResult:
    """Regenerate Figs. 1-9 of the seed, their CSV data and the steady-state summary into ``out_dir``."""
    from tqdm import tqdm

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    bar = tqdm(total=len(FIGURES) + 2, desc="reproduce", disable=not progress, unit="step")
    bar.set_postfix_str("normal solutions")
    data = figure_data(dim)
    bar.update(1)
    differing = []
    for name, series in data.items():
        bar.set_postfix_str(name)
        files += _plot(name, series, out, formats)
        files.append(write_figure_csv(name, series, out))
        if any(s.panel for s in series):
            differing.append(name)
        bar.update(1)
    md, rows = summary_markdown(dim)
    files.append(atomic_write_text(out / "steady_summary.md", md))
    files.append(write_json(out / "steady_summary.json", [r.as_dict() for r in rows]))
    files.append(atomic_write_text(out / "claims.md", claims_markdown(dim)))
    bar.update(1)
    bar.close()
    wall = time.perf_counter() - t0
    res = ReproduceResult(str(out), [str(f) for f in files], differing, wall)
    write_json(out / "run.json", run_record("reproduce", {"dim": dim, "formats": list(formats),
                                                          "delta_star_max": config.FIGURE_DELTA_STAR_MAX},
                                            wall_s=wall, differing_figures=differing))
    res.files.append(str(out / "run.json"))
    return res
