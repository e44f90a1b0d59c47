"""``deltagas validate``: the standard campaign, theory against particles in one report.

The campaign (:data:`CAMPAIGNS`, ``quick`` or ``full``) is a list of jobs of the kinds of
:mod:`deltagas.campaigns.kinds`:

* DSMC homogeneous steady state, alpha = 0.5 ... 0.95 (d = 2; the full campaign adds d = 3), several seeds;
* DSMC homogeneous hydrodynamics: relaxation from T0/T_st = 10, 3, 0.3, 0.1 (Maxwellian, and shells of
  a2 = -1/2 at 10 and 0.1) for alpha = 0.8 and 0.9, and their collapse onto one a2(Delta*) curve;
* DSMC shear viscosity from the decay of a transverse wave at a few alpha (the elastic gas included),
  extrapolated to k -> 0 (and, in the full campaign at alpha = 0.9 and 1, to dx, dt -> 0);
* dilute event-driven MD (phi = 0.01) steady states (and, in the full campaign, the MD viscosity at phi = 0.05).

The jobs run through :func:`deltagas.campaigns.run_sweep` (local process pool, any Executor or a Dask client)
into the results store ``OUT/store``: a re-run reuses every finished job.  The analysis rebuilds the result
objects from the records, combines seeds, and places every measurement beside the seed's first-Sonine
theory with its relative deviation: ``OUT/report.md`` (with the figures of ``OUT/figures/``),
``OUT/validation.json`` and ``OUT/validation.csv``.
"""

from __future__ import annotations

import math
import os
import platform
import time
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from .._results import ResultMixin, jsonable
from .._version import __version__
from ..dsmc.figures import ELASTIC_ETA_BOLTZMANN_2D
from ..dsmc.heat import heat_k_arm
from ..io import atomic_write_text, run_record, write_csv, write_json
from ..stats import combine
from .kinds import check_params
from .store import Job, Store
from .sweep import run_sweep

#: Relaxation runs of the homogeneous-hydrodynamics test: (T0 / T_st, initial distribution).
RELAX_RUNS = ((10.0, "maxwell"), (10.0, "shell"), (3.0, "maxwell"), (0.3, "maxwell"), (0.1, "maxwell"),
              (0.1, "shell"))

def heat_star(k_arm, waves_lo: float = 1.0, waves_k: float = 1.0, waves_dx: float = 1.0,
              waves_dt: float = 0.5) -> tuple:
    """Design points (k l, dx / l, dt / tau, waves factor) of a heat star (kappa_bar, mu_bar): the k arm
    ``k_arm`` (three k l, :func:`deltagas.dsmc.heat.heat_k_arm`) at (l/4, tau/10), extrapolated linearly in
    (k l)^2, and the cell and time-step arms at k l = 0.2 (their slopes are small and enter the intercept with
    weights dx0^2 / dx^2, dt0^2 / dt^2).  The waves of a point are the spec's ``kicks`` times its factor:
    ``waves_lo`` at the smallest k (it fixes the intercept), ``waves_k`` at the other two, ``waves_dx`` and
    ``waves_dt`` on the cell and time-step arms.  The arm starts above the gap crossover (1.4 k*, k* = z_T / c_s):
    below it, at the waves' amplitude, the density waves leave the linear constitutive relation (docs/dsmc.md,
    "The gap crossover")."""
    from .. import config
    from ..dsmc.inhomogeneous import star_design

    k_arm = tuple(sorted(float(k) for k in k_arm))
    base = (0.2, min(config.DSMC_HEAT_CELLS), min(config.DSMC_HEAT_DTS))
    if len(k_arm) != 3 or base[0] not in k_arm:
        raise ValueError(f"k_arm must hold three k l values, {base[0]:g} (the base of the cell and time-step arms) "
                         f"among them, got {k_arm}")

    def waves(k, dx, dt):
        if dx != base[1]:
            return waves_dx
        if dt != base[2]:
            return waves_dt
        return waves_lo if k == k_arm[0] else waves_k

    return tuple((*p, float(waves(*p))) for p in star_design(k_arm, config.DSMC_HEAT_CELLS, config.DSMC_HEAT_DTS, base))


#: The default heat star: the first k arm (k l = 0.1, 0.15, 0.2, above the gap crossover for alpha >= 0.9 in
#: d = 2 and 3) with twice the waves at k l = 0.1.
HEAT_STAR = heat_star(heat_k_arm(1.0, 2), 2.0)
HEAT_QUICK = ((0.2, 0.25, 0.1), (0.3, 0.25, 0.1))

#: The standard campaigns.  ``viscosity``: alpha -> design points (k l, dx / l, dt / tau) in d = 2
#: (``viscosity_d3``: the same in d = 3); ``heat``: (alpha, d) -> design points (the k = 0 gap runs follow
#: from the time steps), replicas, waves per replica and kind (times the point's factor), gap settings.
CAMPAIGNS: dict[str, dict] = {
    "quick": {
        "steady": {"alphas": (0.5, 0.6, 0.7, 0.8, 0.9, 0.95), "dims": (2,), "n": 50_000, "replicas": 2,
                   "seeds": (1, 2)},
        "relax": {"alphas": (0.8, 0.9), "runs": RELAX_RUNS, "n": 50_000, "replicas": 8, "seed": 11},
        "viscosity": {"points": {a: ((0.2, 0.25, 0.1), (0.3, 0.25, 0.1)) for a in (0.7, 0.9, 1.0)},
                      "replicas": 384, "seed": 21},
        "md_steady": {"alphas": (0.8, 0.9), "phi": 0.01, "n": 4000, "seeds": (1,)},
        "md_viscosity": None,
        "distribution": {"alpha": 0.8, "dims": (2, 3), "n": 100_000, "replicas": 2, "seed": 31},
        "heat": {"points": {(0.8, 2): HEAT_QUICK}, "replicas": 32, "kicks": 8,
                 "gap": {"n": 10_000, "replicas": 16, "kicks": 8}, "seed": 31},
        "md_dense": None,
    },
    "full": {
        "steady": {"alphas": (0.5, 0.6, 0.7, 0.8, 0.9, 0.95), "dims": (2, 3), "n": 200_000, "replicas": 2,
                   "seeds": (1, 2, 3)},
        "relax": {"alphas": (0.8, 0.9), "runs": RELAX_RUNS, "n": 250_000, "replicas": 8, "seed": 11},
        "viscosity": {"points": {
            **{a: ((0.2, 0.25, 0.1), (0.3, 0.25, 0.1)) for a in (0.5, 0.7, 0.8, 0.95)},
            **{a: ((0.15, 0.25, 0.1), (0.2, 0.25, 0.1), (0.3, 0.25, 0.1), (0.45, 0.25, 0.1),
                   (0.3, 0.5, 0.1), (0.3, 1.0, 0.1), (0.3, 0.25, 0.2), (0.3, 0.25, 0.4)) for a in (0.9, 1.0)}},
            "replicas": 384, "seed": 21},
        "md_steady": {"alphas": (0.5, 0.7, 0.8, 0.9, 0.95), "phi": 0.01, "n": 10_000, "seeds": (1,)},
        "md_viscosity": {"alphas": (0.8, 0.9, 1.0), "phi": 0.05, "n": 4000, "modes": (1, 2, 3, 4), "decays": 400,
                         "seeds": (1,)},
        "distribution": {"alpha": 0.8, "dims": (2, 3), "n": 200_000, "replicas": 2, "seed": 31},
        "viscosity_d3": {"points": {0.8: ((0.2, 0.25, 0.1), (0.3, 0.25, 0.1))}, "replicas": 256, "seed": 23},
        # every star's k arm starts above its gap crossover (heat_k_arm: 0.1-0.2 for alpha = 1 and 0.9, 0.15-0.3
        # for 0.8 in d = 2 and 3, 0.2-0.4 for 0.7).  The waves are set by the precision a star must reach
        # (docs/dsmc.md, "The gap crossover"): elastic kappa_bar within 1 % (3x the waves at k l = 0.1), alpha =
        # 0.8 within 1.5 % (two realisations of 12 waves on the k arm, 6 on the others), 0.9 within 2 % (4x at
        # k l = 0.1); 0.7 and d = 3 have no stated target.  The elastic star first: its k l = 0.1 job is the longest.
        "heat": {"points": {(1.0, 2): heat_star(heat_k_arm(1.0, 2), 3.0), (0.7, 2): heat_star(heat_k_arm(0.7, 2)),
                            (0.8, 2): heat_star(heat_k_arm(0.8, 2), 3.0, 3.0, 1.5, 1.5),
                            (0.9, 2): heat_star(heat_k_arm(0.9, 2), 4.0), (0.8, 3): heat_star(heat_k_arm(0.8, 3))},
                 "replicas": 64, "kicks": 4,
                 "gap": {"n": 10_000, "replicas": 32, "kicks": 8}, "seed": 31, "realisations": {(0.8, 2): 2}},
        # dense states (docs/enskog.md): (d, alphas, duration in collision times), N particles
        "md_dense": {"states": ((2, (0.8, 0.9, 1.0), 60000.0), (3, (0.9,), 30000.0)),
                     "phis": (0.05, 0.1, 0.2, 0.3, 0.4), "n": 1000, "seeds": (11,)},
    },
}


def campaign_jobs(name: str = "quick") -> dict[str, list[Job]]:
    """The jobs of a standard campaign, by section (each checked against its kind's signature)."""
    if name not in CAMPAIGNS:
        raise ValueError(f"campaign must be one of {', '.join(CAMPAIGNS)}, got {name!r}")
    c = CAMPAIGNS[name]
    out: dict[str, list[Job]] = {}
    s = c["steady"]
    out["steady"] = [Job.make("dsmc.steady", {"alpha": a, "dim": d, "n": s["n"], "replicas": s["replicas"]}, seed)
                     for d in s["dims"] for a in s["alphas"] for seed in s["seeds"]]
    r = c["relax"]
    # seeds as in deltagas.dsmc.relax_collapse(alpha, runs, seed=r["seed"]): the same runs
    out["relax"] = [Job.make("dsmc.relax", {"alpha": a, "t0_ratio": ratio, "initial": init, "n": r["n"],
                                            "replicas": r["replicas"]}, r["seed"] + 1000 * i)
                    for a in r["alphas"] for i, (ratio, init) in enumerate(r["runs"])]
    v = c["viscosity"]
    # seeds as in deltagas.dsmc.viscosity: design point i gets seed + 7919 i
    out["viscosity"] = [Job.make("dsmc.viscosity", {"alpha": a, "k_l": k, "cell": dx, "dt": dt,
                                                    "replicas": v["replicas"], "delta": 0.0 if a == 1.0 else 1.0},
                                 v["seed"] + 7919 * i)
                        for a, pts in v["points"].items() for i, (k, dx, dt) in enumerate(pts)]
    v3 = c.get("viscosity_d3")
    out["viscosity"] += [Job.make("dsmc.viscosity", {"alpha": a, "k_l": k, "cell": dx, "dt": dt, "dim": 3,
                                                     "replicas": v3["replicas"], "delta": 0.0 if a == 1.0 else 1.0},
                                  v3["seed"] + 7919 * i)
                         for a, pts in v3["points"].items() for i, (k, dx, dt) in enumerate(pts)] if v3 else []
    out["heat"], out["gap"] = heat_jobs(c["heat"]) if c.get("heat") else ([], [])
    m = c["md_steady"]
    out["md_steady"] = [Job.make("md.steady", {"alpha": a, "phi": m["phi"], "n": m["n"], "dim": 2}, seed)
                        for a in m["alphas"] for seed in m["seeds"]] if m else []
    mv = c["md_viscosity"]
    out["md_viscosity"] = [Job.make("md.viscosity", {"alpha": a, "phi": mv["phi"], "n": mv["n"], "dim": 2,
                                                     "modes": list(mv["modes"]), "decays": mv["decays"]}, seed)
                           for a in mv["alphas"] for seed in mv["seeds"]] if mv else []
    dd = c.get("distribution")  # the velocity distribution, one DSMC steady state per dimension
    out["distribution"] = [Job.make("dsmc.steady", {"alpha": dd["alpha"], "dim": d, "n": dd["n"],
                                                    "replicas": dd["replicas"], "distribution": True}, dd["seed"])
                           for d in dd["dims"]] if dd else []
    out["md_dense"] = dense_jobs(c["md_dense"]) if c.get("md_dense") else []
    for jobs in out.values():
        for j in jobs:
            check_params(j.kind, j.parameters)
    return out


def dense_jobs(spec) -> list[Job]:
    """The md.dense jobs of a dense specification (see :data:`CAMPAIGNS`): every (d, alpha, duration) of
    ``states`` at every phi and seed.  ``scripts/md_dense_campaign.py`` takes its Einstein-Helfand points
    from here, so the campaign and ``validate`` describe (and share the records of) the same runs."""
    return [Job.make("md.dense", {"alpha": a, "phi": p, "n": spec["n"], "dim": d, "duration": dur}, seed)
            for d, alphas, dur in spec["states"] for a in alphas for p in spec["phis"] for seed in spec["seeds"]]


#: Seed offset of a repeated realisation of a heat design (``realisations`` in a heat specification):
#: realisation r of design point i gets seed + 7919 i + r * HEAT_REALISATION_SEED.
HEAT_REALISATION_SEED = 10_000_019


def heat_jobs(spec) -> tuple[list[Job], list[Job]]:
    """The dsmc.heat and dsmc.gap jobs of a heat specification (see :data:`CAMPAIGNS`), seeded as in
    :func:`deltagas.dsmc.heat`: design point i gets seed + 7919 i, the gap at the j-th smallest dt
    seed + 1000003 + j.  ``spec["realisations"]`` ((alpha, d) -> count, default 1) repeats a design with
    independent seeds (:data:`HEAT_REALISATION_SEED`); the repeats share the gap runs, and the analysis
    extrapolates every design point of an (alpha, d) together, which pools the realisations."""
    from .. import config
    from ..dsmc.slab import KERNEL_VERSION

    # every parameter that changes what a job runs or how its record is analysed is part of its id: the
    # windows (t_skip and decays set the segment lengths; t_flux and t_plain the estimators) and the kernel
    window = {"t_skip": float(spec.get("t_skip", config.DSMC_HEAT_SKIP)),
              "decays": float(spec.get("decays", config.DSMC_HEAT_DECAYS)),
              "t_flux": float(spec.get("t_flux", config.DSMC_HEAT_FLUX_SKIP)),
              "t_plain": float(spec.get("t_plain", config.DSMC_HEAT_PLAIN_SKIP)), "kernel": KERNEL_VERSION}
    gap_window = {"t_skip": float(spec["gap"].get("t_skip", config.DSMC_GAP_SKIP)), "decays": float(spec["gap"].get("decays", config.DSMC_GAP_DECAYS)),
                  "kernel": KERNEL_VERSION}
    heat, gap = [], []
    realisations = spec.get("realisations", {})
    for (alpha, dim), pts in spec["points"].items():
        delta = 0.0 if alpha == 1.0 else 1.0
        n_real = int(realisations.get((alpha, dim), 1))
        if n_real < 1:
            raise ValueError(f"realisations of {(alpha, dim)} must be >= 1, got {n_real}")
        for r in range(n_real):  # realisation r repeats the design with independent seeds; r = 0 is the plain one
            for i, pt in enumerate(pts):
                k, dx, dt = pt[:3]
                kicks = max(1, int(round(spec["kicks"] * (pt[3] if len(pt) > 3 else 1.0))))
                heat.append(Job.make("dsmc.heat", {"alpha": alpha, "dim": dim, "k_l": k, "cell": dx, "dt": dt,
                                                   "delta": delta, "replicas": spec["replicas"], "kicks": kicks,
                                                   **window}, spec["seed"] + 7919 * i + HEAT_REALISATION_SEED * r))
        if alpha < 1.0:
            for j, dt in enumerate(sorted({pt[2] for pt in pts})):
                gap.append(Job.make("dsmc.gap", {"alpha": alpha, "dim": dim, "dt": dt, "delta": delta,
                                                 **spec["gap"], **gap_window}, spec["seed"] + 1000003 + j))
    return heat, gap


# ---------------------------------------------------------------------------------- comparisons
@dataclass
class Comparison:
    """One measurement beside the theory: ``rel_dev`` = measured / theory - 1, ``sigmas`` =
    (measured - theory) / err; ``criterion`` (text) and ``ok`` where a pass/fail criterion is stated.
    ``theory`` is the value of the first (primary) theory of the campaign; ``alternatives`` maps the name of
    every other theory to its value of the same quantity, and :attr:`closer` names the theory nearest to the
    measurement."""

    section: str
    quantity: str
    alpha: float
    dim: int
    measured: float
    err: float
    theory: float
    reference: str
    criterion: str = ""
    ok: bool | None = None
    note: str = ""
    relative: bool = True  # False for a statistic (chi^2/dof) whose "theory" is its expectation
    alternatives: dict = field(default_factory=dict)
    primary: str = ""  # name of the theory of ``theory``

    @property
    def rel_dev(self) -> float:
        if not self.relative or self.theory in (0.0, None):
            return math.nan
        return self.measured / self.theory - 1.0

    @property
    def sigmas(self) -> float:
        return (self.measured - self.theory) / self.err if self.err and self.err > 0 else math.nan

    @property
    def closer(self) -> str:
        """The theory nearest to the measurement ("" without alternatives)."""
        if not self.alternatives or self.measured is None or not math.isfinite(self.measured):
            return ""
        values = {self.primary or "primary": self.theory, **self.alternatives}
        values = {k: v for k, v in values.items() if v is not None and math.isfinite(v)}
        return min(values, key=lambda k: abs(values[k] - self.measured)) if values else ""

    def as_dict(self) -> dict:
        """Plain JSON types (NaN -> None)."""
        return jsonable({"section": self.section, "quantity": self.quantity, "alpha": self.alpha, "dim": self.dim,
                "measured": self.measured, "err": self.err, "theory": self.theory, "reference": self.reference,
                "rel_dev": self.rel_dev, "sigmas": self.sigmas, "criterion": self.criterion, "ok": self.ok,
                "note": self.note, "primary": self.primary, "alternatives": self.alternatives,
                "closer": self.closer})


class TheorySet:
    """The theories of a campaign: the first is the primary one (its value fills ``Comparison.theory`` and
    the pass/fail criteria); the others give ``Comparison.alternatives``.  Steady states are computed once."""

    def __init__(self, theories=None):
        from ..theory import FirstSonine, resolve_theory

        from ..theory import SecondSonine

        theories = [FirstSonine(), SecondSonine()] if not theories else [resolve_theory(t) for t in theories]
        if len({t.name for t in theories}) != len(theories):
            raise ValueError(f"theories must have distinct names, got {[t.name for t in theories]}")
        self.theories = theories
        self._steady = {}

    @property
    def primary(self):
        return self.theories[0]

    def steady(self, theory, alpha, dim, method="closed"):
        key = (theory, alpha, dim, method)
        if key not in self._steady:
            self._steady[key] = theory.steady_state(alpha, dim, method)
        return self._steady[key]

    def values(self, fn):
        """(primary value, {name: value} of the others) of ``fn(theory)``."""
        vals = [float(fn(t)) for t in self.theories]
        return vals[0], {t.name: v for t, v in zip(self.theories[1:], vals[1:])}

    def compare(self, section, quantity, alpha, dim, measured, err, fn, reference, **kw) -> Comparison:
        """A :class:`Comparison` with every theory's value of ``fn(theory)``."""
        th, alt = self.values(fn)
        return Comparison(section, quantity, alpha, dim, measured, err, th, reference, alternatives=alt,
                          primary=self.primary.name, **kw)


@dataclass
class ValidationReport(ResultMixin):
    """What ``deltagas validate`` did: the comparisons, the files written, timings."""

    campaign: str
    out: str
    report: str
    comparisons: list
    jobs: int
    jobs_run: int
    jobs_reused: int
    failed: dict
    wall_s: float
    cpu_s: float
    files: list = field(default_factory=list)
    version: str = __version__

    @property
    def passed(self) -> bool:
        return not self.failed and all(c.get("ok") is not False for c in self.comparisons)

    def table(self) -> str:
        lines = [f"deltagas validate ({self.campaign}): {self.jobs} jobs ({self.jobs_run} run, {self.jobs_reused} "
                 f"reused), wall {self.wall_s:.0f} s, job CPU {self.cpu_s:.0f} s; report {self.report}"]
        for c in self.comparisons:
            ok = "" if c["ok"] is None else ("  ok" if c["ok"] else "  FAIL")
            dev = f"  {100 * c['rel_dev']:+.2f} %" if c["rel_dev"] is not None and math.isfinite(c["rel_dev"]) else ""
            lines.append(f"  {c['section']:<11} {c['quantity']:<22} a={c['alpha']:<5g} d={c['dim']} "
                         f"{_fmt(c['measured'], c['err'])}  theory {c['theory']:.6g}{dev}{ok}")
        if self.failed:
            lines.append(f"  {len(self.failed)} job(s) failed: " + "; ".join(f"{k}: {v}" for k, v in self.failed.items()))
        return "\n".join(lines)


def _fmt(m, e) -> str:
    if m is None or not math.isfinite(m):
        return "n/a"
    if e is None or not math.isfinite(e) or e <= 0:
        return f"{m:.6g}"
    digits = max(1, 1 - int(math.floor(math.log10(e))) + max(0, int(math.floor(math.log10(abs(m) or 1)))))
    return f"{m:.{min(digits, 8)}g} ± {e:.2g}"


def _records(store: Store, jobs: list[Job]) -> list[dict]:
    out = []
    for j in jobs:
        rec = store.read(j)
        if rec is not None:
            out.append(rec)
    return out


def _analyse_steady(records, theories: TheorySet | None = None) -> tuple[list[Comparison], list[dict]]:
    from ..dsmc import SteadyResult

    ts = theories or TheorySet()
    groups = defaultdict(list)
    for rec in records:
        res = SteadyResult.from_dict(rec["results"])
        groups[(res.alpha, res.dim)].append(res)
    comps, points = [], []
    for (alpha, dim), runs in sorted(groups.items()):
        ds = combine([r.delta_star for r in runs], inflate=True)
        a2 = combine([r.a2 for r in runs], inflate=True)
        T = combine([r.T for r in runs], inflate=True)
        st = lambda t, m="closed": ts.steady(t, alpha, dim, m)  # noqa: E731
        x_st = st(ts.primary).delta_star
        seeds = f"{len(runs)} seed(s), N = {runs[0].n} x {runs[0].replicas}"
        comps.append(ts.compare("DSMC steady", "Delta*_st", alpha, dim, ds.mean, ds.err,
                                lambda t: st(t).delta_star, "(4.1)", criterion="|dev| < 1 %",
                                ok=abs(ds.mean / x_st - 1) < 0.01, note=seeds))
        comps.append(ts.compare("DSMC steady", "a2,st", alpha, dim, a2.mean, a2.err, lambda t: st(t).a2, "(4.5)",
                                note=seeds))
        comps.append(ts.compare("DSMC steady", "a2,st (normal sol.)", alpha, dim, a2.mean, a2.err,
                                lambda t: st(t, "normal").a2, "(ap1.14) normal"))
        a3 = combine([r.a3 for r in runs], inflate=True)
        comps.append(ts.compare("DSMC steady", "a3,st", alpha, dim, a3.mean, a3.err, lambda t: st(t).a3,
                                "0 in first Sonine; (SS.1)"))
        mass = runs[0].parameters.get("mass", 1.0)
        comps.append(ts.compare("DSMC steady", "T_st", alpha, dim, T.mean, T.err,
                                lambda t: st(t).temperature(runs[0].delta, mass), "(ap1.9)",
                                note="Delta = %g" % runs[0].delta))
        root = [r.theory.get("delta_star_with_dsmc_a2") for r in runs]
        root = [x for x in root if x is not None and math.isfinite(x)]
        points.append({"alpha": alpha, "dim": dim, "delta_star": ds.as_dict(), "a2": a2.as_dict(), "a3": a3.as_dict(),
                       "T": T.as_dict(), "delta_star_with_dsmc_a2": sum(root) / len(root) if root else None,
                       "collisions": sum(r.collisions for r in runs)})
    return comps, points


def _analyse_relax(records, fig_dir, formats):
    from ..dsmc import RelaxResult, collapse
    from ..dsmc.figures import relax_collapse_figure

    groups = defaultdict(list)
    for rec in records:
        res = RelaxResult.from_dict(rec["results"])
        groups[(res.alpha, res.dim)].append(res)
    comps, summaries, files = [], [], []
    for (alpha, dim), runs in sorted(groups.items()):
        col = collapse(runs)
        ok = col.n_runs > 0
        ratio = col.a2[ok] / col.a2_normal[ok]
        ratio = ratio[abs(col.a2_normal[ok]) > 5e-3]
        note = (f"{len(runs)} runs, chi2/dof {col.collapse_chi2:.2f} ({col.collapse_dof} dof) about their common "
                f"curve, {col.transient_chi2:.0f} with the transients kept")
        comps.append(Comparison("DSMC relax", "collapse chi2/dof", alpha, dim, col.collapse_chi2, math.nan, 1.0,
                                "one curve a2(Delta*)", "chi2/dof < 3", bool(col.collapse_chi2 < 3.0), note,
                                relative=False))
        if ratio.size:
            comps.append(Comparison("DSMC relax", "a2(Delta*) / normal", alpha, dim, float(ratio.mean()),
                                    float(ratio.std(ddof=1) / math.sqrt(ratio.size)) if ratio.size > 1 else math.nan,
                                    1.0, "(ap1.14) normal",
                                    note=f"mean over {ratio.size} Delta* bins, range {ratio.min():.3f} - {ratio.max():.3f}"))
        files += relax_collapse_figure(col, fig_dir, formats, name=f"relax_collapse_alpha{alpha:g}")
        summaries.append(col.summary())
    return comps, summaries, files


def _analyse_viscosity(records, fig_dir, formats, theories: TheorySet | None = None):
    from ..dsmc import ShearWaveRun, extrapolate
    from ..dsmc.figures import viscosity_extrapolation_figure

    ts = theories or TheorySet()
    groups = defaultdict(list)
    for rec in records:
        res = ShearWaveRun.from_dict(rec["results"])
        groups[(res.dim, res.alpha)].append(res)
    comps, rows, points = [], [], []
    for (dim, alpha), runs in sorted(groups.items()):
        v = extrapolate(runs)
        fitted = v.coefficients["decay"]
        design = ", ".join(n for n, key in (("k", "k_l^2"), ("dx", "cell^2"), ("dt", "dt^2")) if key in fitted)
        fixed = [] if "dx" in design else [f"dx = {runs[0].cell:g} l"]
        fixed += [] if "dt" in design else [f"dt = {runs[0].dt:g} tau"]
        note = f"{len(runs)} design points, extrapolated in {design} -> 0" + (
            f" (at {', '.join(fixed)}: not extrapolated)" if fixed else "")
        comps.append(ts.compare("DSMC shear", "eta_bar_st", alpha, dim, v.eta_bar.mean, v.eta_bar.err,
                                lambda t: ts.steady(t, alpha, dim).eta,
                                "(4.2)" if alpha < 1 else "first Sonine (= 1)", note=note))
        if dim == 3:
            continue  # the extrapolation figure and the dsmc_vs_theory points are those of d = 2
        if alpha == 1.0:
            ok = abs(v.eta_bar.mean - ELASTIC_ETA_BOLTZMANN_2D) < 3 * v.eta_bar.err + 0.01
            comps.append(Comparison("DSMC shear", "eta_bar (elastic)", alpha, 2, v.eta_bar.mean, v.eta_bar.err,
                                    ELASTIC_ETA_BOLTZMANN_2D, "Boltzmann, hard disks", "within 3 sigma + 1 %", ok))
        rows.append(v.as_dict())
        points.append((alpha, v.eta_bar, "DSMC, extrapolated"))
    files = viscosity_extrapolation_figure(rows, fig_dir, formats, name="viscosity_extrapolation") if rows else []
    return comps, rows, points, files

def analyse_heat(heat_records, gap_records, theories: TheorySet | None = None):
    """kappa_bar_st and mu_bar_st of every (alpha, d) of the heat runs: each design point takes the gap of its
    dt (:func:`deltagas.dsmc.heat.apply_gap`), the design is extrapolated to k, dx, dt -> 0
    (:func:`deltagas.dsmc.extrapolate_conductivity`).  Every value is compared with both first-Sonine formula
    sets (one row each: the deviation in sigma from each); the campaign's theories other than first Sonine are
    the rows' alternatives.  Returns (comparisons, ConductivityResults)."""
    ts = theories or TheorySet()
    others = [t for t in ts.theories if t.name != "first-sonine"]
    from ..dsmc import GapRun, HeatRun, extrapolate_conductivity
    from ..dsmc.heat import apply_gap, crossover_k_l
    from ..dsmc.figures import ELASTIC_KAPPA_BOLTZMANN_2D

    gaps = defaultdict(dict)
    for rec in gap_records:
        g = GapRun.from_dict(rec["results"])
        gaps[(g.alpha, g.dim)][g.dt] = g
    groups = defaultdict(list)
    for rec in heat_records:
        r = HeatRun.from_dict(rec["results"])
        groups[(r.alpha, r.dim)].append(r)
    comps, results = [], []
    for (alpha, dim), runs in sorted(groups.items()):
        g = gaps.get((alpha, dim), {})
        if alpha < 1.0:
            missing = sorted({r.dt for r in runs} - set(g))
            if missing:
                continue  # the gap runs of these time steps are not done: no honest method (a) yet
            runs = [apply_gap(r, g[r.dt].z_T) for r in runs]
        res = extrapolate_conductivity(runs, [g[dt] for dt in sorted(g)])
        results.append(res)
        fitted = res.slopes["kappa_bar"]
        design = ", ".join(n for n, key in (("k", "k_l^2"), ("dx", "cell^2"), ("dt", "dt^2")) if key in fitted)
        note = f"{len(runs)} design points, extrapolated in {design or 'nothing'} -> 0"
        for q, th_key, eq in (("kappa_bar", "kappa_bar", "(4.3)"), ("mu_bar", "mu_bar", "(4.4)")):
            for m, label in (("", "combined"), ("_modes", "modes (a)"), ("_flux", "flux (b)")):
                me = getattr(res, q + m)
                alt = {t.name: float(getattr(ts.steady(t, alpha, dim), q.split("_")[0])) for t in others}
                for f, fl in (("verified", "verified"), ("seed", "as printed")):
                    th = getattr(res, f"{th_key}_theory_{f}")
                    comps.append(Comparison("DSMC heat", f"{q}_st {label}", alpha, dim, me.mean, me.err, th,
                                            f"{eq} {fl}" if alpha < 1 else "first Sonine",
                                            note=note, relative=q == "kappa_bar", alternatives=alt,
                                            primary=f"first Sonine ({fl})"))
        ws = res.wave_split
        if ws.get("temperature") and ws.get("density"):
            # the constitutive relation (2.27) holds with one kappa_bar for both wave kinds (independent boxes):
            # below the gap crossover the density waves' estimate departs (docs/dsmc.md, "The gap crossover")
            kt, kn = ws["temperature"]["kappa_bar"], ws["density"]["kappa_bar"]
            err = math.hypot(kt["err"], kn["err"])
            arm = sorted({r.k_l for r in runs})
            comps.append(Comparison("DSMC heat", "kappa_bar_st density - temperature waves", alpha, dim,
                                    kn["mean"] - kt["mean"], err, 0.0, "0: one kappa_bar in (2.27)",
                                    "within 3 sigma", abs(kn["mean"] - kt["mean"]) < 3 * err, relative=False,
                                    note=f"k l = {', '.join(f'{k:g}' for k in arm)}; gap crossover k* l = "
                                         f"{crossover_k_l(alpha, dim):.3f}"))
        if alpha == 1.0 and dim == 2:
            k = res.kappa_bar
            comps.append(Comparison("DSMC heat", "kappa_bar (elastic)", alpha, dim, k.mean, k.err,
                                    ELASTIC_KAPPA_BOLTZMANN_2D, "Boltzmann, hard disks", "within 1 % + 2 sigma",
                                    abs(k.mean / ELASTIC_KAPPA_BOLTZMANN_2D - 1) < 0.01 + 2 * k.err))
            mu = res.mu_bar
            comps.append(Comparison("DSMC heat", "mu_bar (elastic)", alpha, dim, mu.mean, mu.err, 0.0,
                                    "exactly 0", "within 2 sigma", abs(mu.mean) < 2 * mu.err, relative=False))
    return comps, results


def _heat_summary(res) -> dict:
    """A ConductivityResult without the runs' series (JSON-sized)."""
    d = res.as_dict()
    for r in d["runs"]:
        r.pop("series", None)
        r.pop("loo", None)
    for g in d["gaps"]:
        for key in ("t", "decay", "decay_err"):
            g.pop(key, None)
    return d


def heat_verdict(results) -> list[str]:
    """One sentence per inelastic (alpha, d): which formula set of kappa_bar_st the particles support."""
    lines = []
    for r in results:
        if r.alpha == 1.0:
            continue
        k = r.kappa_bar
        sv, ss = r.sigmas["kappa_bar_verified"], r.sigmas["kappa_bar_seed"]
        better = "verified" if abs(sv) < abs(ss) else "as printed"
        gap = abs(r.kappa_bar_theory_verified - r.kappa_bar_theory_seed) / k.err if k.err > 0 else math.nan
        lines.append(f"alpha = {r.alpha:g}, d = {r.dim}: kappa_bar_st = {_fmt(k.mean, k.err)} "
                     f"({100 * k.err / abs(k.mean):.1f} %) lies {sv:+.1f} sigma from the verified (4.3), "
                     f"{r.kappa_bar_theory_verified:.4f}, and {ss:+.1f} sigma from the printed one, "
                     f"{r.kappa_bar_theory_seed:.4f} (the two forms are {gap:.1f} sigma apart): the particles "
                     f"support the {better} form; mu_bar_st = {_fmt(r.mu_bar.mean, r.mu_bar.err)} (verified "
                     f"{r.mu_bar_theory_verified:.4f}, {r.sigmas['mu_bar_verified']:+.1f} sigma; printed "
                     f"{r.mu_bar_theory_seed:.4f}, {r.sigmas['mu_bar_seed']:+.1f} sigma); methods (a) - (b): "
                     f"{r.agreement['kappa_bar']:+.1f} sigma (kappa), {r.agreement['mu_bar']:+.1f} sigma (mu).")
    return lines



def _analyse_md(records, viscosity_records):
    from ..md import MDSteadyResult, MDViscosityResult

    comps = []
    groups = defaultdict(list)
    for rec in records:
        r = MDSteadyResult.from_dict(rec["results"])
        groups[(r.alpha, r.dim, r.phi)].append(r)
    for (alpha, dim, phi), runs in sorted(groups.items()):
        th = runs[0].theory
        note = f"phi = {phi:g}, N = {runs[0].n}"
        ds = combine([r.delta_star for r in runs], inflate=True)
        comps.append(Comparison("MD steady", "Delta*_st", alpha, dim, ds.mean, ds.err, th["delta_star"],
                                "(4.1), dilute", "|dev| < 1 %", abs(ds.mean / th["delta_star"] - 1) < 0.01, note))
        a2 = combine([r.a2 for r in runs], inflate=True)
        comps.append(Comparison("MD steady", "a2,st", alpha, dim, a2.mean, a2.err, th["a2"], "(4.5)", note=note))
        Z = combine([r.Z for r in runs], inflate=True)
        if th.get("Z_enskog") is not None:
            comps.append(Comparison("MD steady", "Z = p/(nT)", alpha, dim, Z.mean, Z.err, th["Z_enskog"],
                                    "Enskog + Delta term", note=note))
    for rec in viscosity_records:
        r = MDViscosityResult.from_dict(rec["results"])
        note = f"phi = {r.phi:g}, N = {r.n}, k -> 0"
        comps.append(Comparison("MD shear", "eta_bar_st", r.alpha, r.dim, r.eta_bar.mean, r.eta_bar.err,
                                r.theory["eta"], "(4.2), dilute", note=note))
        if r.theory.get("eta_enskog") is not None:
            comps.append(Comparison("MD shear", "eta_bar_st (Enskog)", r.alpha, r.dim, r.eta_bar.mean,
                                    r.eta_bar.err, r.theory["eta_enskog"], "(4.2) x Enskog factor", note=note))
    return comps


def _analyse_md_dense(records, fig_dir, formats):
    """The dense states beside the Enskog theory at their packing fraction (primary) and the dilute one."""
    from ..md import MDDenseResult
    from ..md.dense import dense_figures

    comps, rows = [], []
    for rec in records:
        r = MDDenseResult.from_dict(rec["results"])
        note = f"phi = {r.phi:g}, N = {r.n}, {r.collisions:.3g} collisions"
        for row in r.comparison():
            if row["quantity"] == "Delta*_st" or (row["quantity"] == "T_st" and r.alpha == 1.0):
                continue  # Delta*_st follows T_st; at alpha = 1 the energy (T) is conserved, not measured
            crit, ok = "", None
            if r.phi <= 0.3:
                limit = {"Z": 0.005, "T_st": 0.01, "eta_bar": 0.05}.get(row["quantity"])
                if limit is not None:
                    crit, ok = f"|dev| < {100 * limit:g} %", abs(row["dev_enskog"]) < limit
            comps.append(Comparison("MD dense", f"{row['quantity']} (phi = {r.phi:g})", r.alpha, r.dim,
                                    row["measured"], row["err"], row["enskog"], "Enskog (docs/enskog.md)", crit, ok,
                                    note, alternatives={} if row["dilute"] is None else {"first-sonine": row["dilute"]},
                                    primary="enskog"))
            rows.append({"alpha": r.alpha, "phi": r.phi, "dim": r.dim, **row})
    files = [f for f in dense_figures(rows, fig_dir, formats) if f.suffix != ".csv"] if rows else []
    return comps, rows, files


# ---------------------------------------------------------------------------------------- report
_SECTION_TEXT = {
    "DSMC steady": (
        "## DSMC: homogeneous steady state\n\n"
        "Homogeneous DSMC of the Boltzmann equation (2.1)-(2.2) with the rule (2.7)-(2.8), started at the "
        "theory's T_st, equilibrated, then block-averaged; seeds combined by inverse variance (errors scaled "
        "up when the seeds disagree). Theory: first-Sonine Delta*_st from zeta0_bar = 0 (4.1) with a2 from "
        "(4.5), and a2 of the normal solution of (ap1.14). Criterion: Delta*_st within 1 %. "
        "(a2 < 0 here: a positive deviation means a more negative a2 than the theory's.)"),
    "DSMC relax": (
        "## DSMC: homogeneous hydrodynamics\n\n"
        "Relaxation runs from T0/T_st = 10, 3, 0.3, 0.1 (Maxwellian; shells with a2 = -1/2 at 10 and 0.1), "
        "binned in Delta*(t) after a transient of 15 local mean free times. If a normal (hydrodynamic) "
        "solution exists, every run falls on one curve a2(Delta*) (chi2/dof about 1.4 is what 8 replicas "
        "give for consistent data); the theory's curve is the normal solution of (ap1.14)."),
    "DSMC shear": (
        "## DSMC: shear viscosity\n\n"
        "Decay of a transverse wave u_y = u0 sin(kx) in the steady state (d = 2, and 3 where marked), eta_bar = eta/eta0(T) with "
        "eta0 from (2.32), jackknife errors over replicas, extrapolated linearly in (k l)^2 (and in (dx/l)^2, "
        "(dt/tau)^2 where the design varies them). Theory: first-Sonine eta_bar_st (4.2); for the elastic "
        "gas the Boltzmann value beyond first Sonine, 1.022."),
    "DSMC heat": (
        "## DSMC: heat conductivity kappa_bar and diffusive conductivity mu_bar\n\n"
        "Temperature and density waves (delta T/T, delta n/n = +-0.2 cos kx, quiet starts) in the steady state of "
        "the slab DSMC, at k l above 1.4 times the gap crossover k* = z_T / c_s (below it the density waves leave the "
        "linear constitutive relation; docs/dsmc.md, 'The gap crossover'): (a) the heat and sound modes from 10 "
        "mean free times after the wave, the "
        "fitted linearised Navier-Stokes matrix L(k) with the k = 0 gap z_T measured by uniform temperature "
        "changes, kappa_bar = -(L33 + z_T)/((2/d) c_kappa k^2); (b) the constitutive relation (2.27) from 2 mean "
        "free times, the measured heat flux (kinetic + collisional transfer) against the measured gradients "
        "with the kinetic transient of the wave's local-equilibrium start, c exp(-rate t), fitted beside them "
        "(the plain regression from 10 mean free times is the cross-check; docs/dsmc.md); combined with "
        "their jackknife covariance; every design point extrapolated to k, dx, dt -> 0. Theory: first-Sonine "
        "(4.3), (4.4) with the verified and with the printed nu_kappa (ap2.6); deviation in sigma from each. "
        "Elastic disks: the converged Boltzmann kappa_bar = 1.0297 (Sonine series, deltagas.verify), mu_bar = 0. "
        "The row 'density - temperature waves' tests (2.27) itself: method (b) on each wave kind alone, "
        "extrapolated, must give one kappa_bar."),
    "MD steady": (
        "## Event-driven MD: dilute steady state\n\n"
        "Exact event-driven dynamics of Delta-model hard disks at packing fraction 0.01 (the Boltzmann limit "
        "up to the Enskog factor chi ~ 1.02). Theory: the dilute first-Sonine steady state; Z against the "
        "Enskog equation of state with the Delta term."),
    "MD dense": (
        "## Event-driven MD: the dense Delta-model\n\n"
        "Dense states (phi = 0.05 ... 0.4) by event-driven MD: Z from the collision virial, T_st, a2, and the shear "
        "viscosity by the Einstein-Helfand route with the collisional momentum transfer (kappa for the elastic "
        "gas), against the revised Enskog theory of docs/enskog.md at the same packing fraction (primary) and the "
        "dilute first-Sonine theory. Criteria of the dense comparison for phi <= 0.3: Z within 0.5 %, T_st within "
        "1 %, eta_bar within 5 %; a failure there is a measured departure from Enskog, reported as a result."),
    "MD shear": (
        "## Event-driven MD: shear viscosity\n\n"
        "Transverse-current autocorrelation, extrapolated to k -> 0, against the dilute first-Sonine eta_bar_st "
        "(4.2) and the same times the elastic Enskog factor."),
}


def _md_table(comps: list[Comparison]) -> str:
    others = list(dict.fromkeys(k for c in comps for k in c.alternatives))
    primary = next((c.primary for c in comps if c.primary), "")
    head_th = f"theory ({primary})" if others and primary else "theory"
    extra = "".join(f" {o} | dev. {o} |" for o in others) + (" closer |" if others else "")
    lines = [f"| quantity | alpha | d | measured | {head_th} | reference | deviation | (meas - th)/err |{extra}"
             " check | note |",
             "|" + "---|" * (10 + 2 * len(others) + (1 if others else 0))]
    for c in comps:
        ok = "" if c.ok is None else ("pass" if c.ok else "**FAIL**")
        crit = f"{ok} ({c.criterion})" if c.criterion else ok
        sig = f"{c.sigmas:+.1f}" if math.isfinite(c.sigmas) else ""
        dev = f"{100 * c.rel_dev:+.3f} %" if math.isfinite(c.rel_dev) else ""
        cells = ""
        for o in others:
            v = c.alternatives.get(o)
            if v is None or not math.isfinite(v):
                cells += "  |  |"
                continue
            d = f"{100 * (c.measured / v - 1):+.3f} %" if c.relative and v != 0 else ""
            cells += f" {v:.6g} | {d} |"
        if others:
            cells += f" {c.closer} |"
        lines.append(f"| {c.quantity} | {c.alpha:g} | {c.dim} | {_fmt(c.measured, c.err)} | {c.theory:.6g} | "
                     f"{c.reference} | {dev} | {sig} |{cells} {crit} | {c.note} |")
    return "\n".join(lines)


def write_report(out: Path, campaign: str, comps: list[Comparison], figures: list[Path], info: dict,
                 notes: dict | None = None) -> Path:
    """Write ``report.md``: run information, a summary of every comparison, one section per measurement
    (``notes``: section -> paragraphs written after its table)."""
    by_section = defaultdict(list)
    for c in comps:
        by_section[c.section].append(c)
    checks = [c for c in comps if c.ok is not None]
    lines = [f"# deltagas validation report ({campaign})", "",
             f"deltagas {__version__}; {info['time']}; {info['host']} ({info['cpus']} cores, Python "
             f"{info['python']}).", "",
             f"Wall time {info['wall_s']:.0f} s for {info['jobs']} jobs ({info['jobs_run']} run now, "
             f"{info['jobs_reused']} reused from the store `{info['store']}`); job CPU time {info['cpu_s']:.0f} s. "
             f"Command: `{info['command']}`.", "",
             f"**{sum(bool(c.ok) for c in checks)} of {len(checks)} stated criteria pass**"
             + (f"; {len(info['failed'])} job(s) failed: {info['failed']}" if info["failed"] else "") + ". "
             "Every other row is a measurement beside the theory, reported whatever the difference; error bars "
             "are one standard error. Deviation = measured / theory - 1.", ""]
    for section, rows in by_section.items():
        lines += [_SECTION_TEXT.get(section, f"## {section}"), "", _md_table(rows), ""]
        for para in (notes or {}).get(section, ()):
            lines += [para, ""]
        for f in figures:
            if f.suffix == ".png" and _figure_section(f.name) == section:
                lines += [f"![{f.stem}](figures/{f.name})", ""]
    lines += ["## Files", "",
              "`validation.json` (every comparison, the steady-state points, collapse, viscosity and heat summaries), "
              "`validation.csv` (the comparisons), `store/table.csv` (one row per job), `store/records/` (the "
              "job records with their series), `figures/` (PNG, PDF and the CSV of every plotted curve).", ""]
    return atomic_write_text(out / "report.md", "\n".join(lines))


def _figure_section(name: str) -> str:
    if name.startswith(("dsmc_vs_theory", "velocity_distribution")):
        return "DSMC steady"
    if name.startswith("relax_collapse"):
        return "DSMC relax"
    if name.startswith("viscosity"):
        return "DSMC shear"
    if name.startswith("conductivity"):
        return "DSMC heat"
    if name.startswith("dense_"):
        return "MD dense"
    return ""


def run_validation(out="results/validate", quick: bool = False, executor=None, *, max_workers=None, retries=2,
                   progress=True, formats=("png", "pdf"), campaign: str | None = None,
                   command: str = "deltagas validate", theories=None) -> ValidationReport:
    """Run (or complete) the standard campaign and write the report.

    Parameters
    ----------
    out : path
        Output folder: ``store/`` (the job records), ``figures/``, ``report.md``, ``validation.json/.csv``.
    quick : bool
        The quick campaign (about 5 minutes on 2 cores) instead of the full one (about 2 hours).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Where the jobs run (default: a local process pool of ``max_workers`` processes).
    campaign : str, optional
        A key of :data:`CAMPAIGNS` (overrides ``quick``).
    theories : sequence of Theory or str, optional
        The theories placed beside every measurement (default: first and second Sonine); the first is the primary one
        (its value is the "theory" column and the criteria use it), each other adds a column.
    """
    from ..dsmc.figures import dsmc_vs_theory, sonine_orders_figure

    start = time.perf_counter()
    name = campaign or ("quick" if quick else "full")
    sections = campaign_jobs(name)
    out = Path(out)
    store = Store(out / "store")
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    # longest jobs first, so that the pool ends with short ones
    order = ("md_dense", "heat", "viscosity", "md_viscosity", "relax", "gap", "distribution", "md_steady", "steady")
    jobs = [j for s in order for j in sections[s]]
    sweep = run_sweep(jobs, store, executor, max_workers=max_workers, retries=retries, progress=progress)
    recs = {s: _records(store, sections[s]) for s in sections}
    files = []
    ts = TheorySet(theories)
    c_st, points = _analyse_steady(recs["steady"], ts)
    c_rel, collapses, f_rel = _analyse_relax(recs["relax"], fig_dir, formats)
    c_vis, visc_rows, visc_points, f_vis = _analyse_viscosity(recs["viscosity"], fig_dir, formats, ts)
    c_md = _analyse_md(recs["md_steady"], recs["md_viscosity"])
    c_heat, heat_results = analyse_heat(recs["heat"], recs["gap"], ts)
    c_dense, dense_rows, f_dense = _analyse_md_dense(recs["md_dense"], fig_dir, formats)
    comps = c_st + c_rel + c_vis + c_heat + c_md + c_dense
    verdict = heat_verdict(heat_results)
    if heat_results:
        from ..dsmc.figures import conductivity_extrapolation_figure

        files += conductivity_extrapolation_figure(heat_results, fig_dir, formats, name="conductivity_extrapolation")
    if points:
        for dim in sorted({p["dim"] for p in points}):
            pts = [p for p in points if p["dim"] == dim]
            stem = "dsmc_vs_theory" if dim == 2 else f"dsmc_vs_theory_d{dim}"
            files += dsmc_vs_theory(pts, visc_points if dim == 2 else (), fig_dir, formats, dim=dim, name=stem)
        files += sonine_orders_figure(points, visc_points, fig_dir, formats)
    files += f_rel + f_vis + f_dense
    from ..particles.distribution import validation_figures

    files += validation_figures(recs["distribution"], fig_dir, formats, ts.theories)
    all_recs = [r for rs in recs.values() for r in rs]
    cpu = sum(r["timings"].get("cpu_s", 0.0) for r in all_recs)
    wall = time.perf_counter() - start
    info = {"time": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "host": platform.node(), "cpus": os.cpu_count(),
            "python": platform.python_version(), "wall_s": wall, "jobs": sweep.total, "jobs_run": sweep.ran,
            "jobs_reused": sweep.skipped, "store": str(store.root), "cpu_s": cpu, "failed": sweep.failures,
            "command": command}
    report = write_report(out, name, comps, files, info, notes={"DSMC heat": verdict})
    rows = [c.as_dict() for c in comps]
    header = list(rows[0]) if rows else ["section"]
    files.append(write_csv(out / "validation.csv", header, [[r[k] for k in header] for r in rows]))
    files.append(write_json(out / "validation.json", run_record(
        command, {"campaign": name, "definition": CAMPAIGNS[name], "theories": [t.describe() for t in ts.theories]},
        comparisons=rows, steady_points=points,
        collapse=collapses, viscosity=visc_rows, heat=[_heat_summary(r) for r in heat_results], heat_verdict=verdict, dense=dense_rows,
        info=info)))
    return ValidationReport(name, str(out), str(report), rows, sweep.total, sweep.ran, sweep.skipped,
                            sweep.failures, wall, cpu, [str(f) for f in files])
