"""Simulation job kinds of the campaigns and ``deltagas validate`` (on a tiny campaign)."""

import json
import math

import pytest

from deltagas import dsmc, md
from deltagas.campaigns import Job, Store, SweepSpec, run_sweep
from deltagas.campaigns import validate as V
from deltagas.cli import main
from deltagas.stats import combine

STEADY = {"alpha": 0.9, "n": 600, "replicas": 2, "t_run": 60.0, "t_equil": 10.0}


def _strip(results: dict) -> dict:
    """Results without the timings (wall_s differs between runs)."""
    return {k: v for k, v in results.items() if k not in ("wall_s", "events_per_s")}


@pytest.mark.parametrize("kind,params,bad", [
    ("dsmc.steady", {"alpha": 0.9, "nn": 100}, "nn"),
    ("dsmc.steady", {"alpha": 0.9, "seed": 3}, "seed"),  # the seed is the job's, not a parameter
    ("dsmc.relax", {"alpha": 0.9}, "t0_ratio"),
    ("md.steady", {"alpha": 0.9, "phi": 0.01}, "'n'"),
    ("dsmc.viscosity", {"alpha": 0.9, "kl": 0.2}, "kl"),
])
def test_kind_parameters_are_checked_before_anything_runs(kind, params, bad):
    with pytest.raises(ValueError, match=bad):
        SweepSpec("x", kind, params, {}, [0])


def test_simulation_kinds_give_the_direct_call_results(tmp_path):
    """A job run in a worker process returns exactly what the direct call with the job's seed returns,
    and its record rebuilds the result object (from_dict)."""
    jobs = [Job.make("dsmc.steady", STEADY, 7),
            Job.make("dsmc.relax", {"alpha": 0.9, "t0_ratio": 10.0, "n": 400, "replicas": 3, "t_max": 12.0,
                                    "transient": 4.0}, 8),
            Job.make("dsmc.viscosity", {"alpha": 1.0, "delta": 0.0, "k_l": 0.5, "replicas": 3, "kicks": 1,
                                        "per_cell": 10}, 9),
            Job.make("md.steady", {"alpha": 0.9, "phi": 0.01, "n": 64, "samples": 64, "blocks": 4,
                                   "equilibration": 5.0}, 10)]
    res = run_sweep(jobs, tmp_path / "store", max_workers=2, progress=False)
    assert res.ran == 4 and res.failed == 0
    store = Store(tmp_path / "store")
    recs = {j.kind: store.read(j)["results"] for j in jobs}

    st = dsmc.SteadyResult.from_dict(recs["dsmc.steady"])
    direct = dsmc.steady(**STEADY, seed=7)
    assert st.delta_star == direct.delta_star and st.a2 == direct.a2 and st.collisions == direct.collisions

    rel = dsmc.RelaxResult.from_dict(recs["dsmc.relax"])
    direct = dsmc.relax(0.9, 10.0, n=400, replicas=3, t_max=12.0, transient=4.0, seed=8)
    assert (rel.a2_replicas == direct.a2_replicas).all() and rel.a2_replicas.shape == (3, len(rel.s))

    sw = dsmc.ShearWaveRun.from_dict(recs["dsmc.viscosity"])
    direct = dsmc.shear_wave(1.0, 0.5, delta=0.0, replicas=3, kicks=1, per_cell=10, seed=9)
    assert sw.eta_bar == direct.eta_bar and (sw.amplitude == direct.amplitude).all()

    m = md.MDSteadyResult.from_dict(recs["md.steady"])
    direct = md.run_steady(0.9, 0.01, 64, samples=64, blocks=4, equilibration=5.0, seed=10)
    assert m.delta_star == direct.delta_star and m.collisions == direct.collisions

    # the tidy table holds the scalars, not the series
    import csv

    rows = list(csv.DictReader(open(tmp_path / "store" / "table.csv")))
    assert len(rows) == 4 and "delta_star" in rows[0] and "delta_star_err" in rows[0]
    assert not any(k in ("a2_replicas", "amplitude") for k in rows[0])


@pytest.mark.slow  # a second Dask cluster; the default suite starts one (test_campaigns.py)
def test_dask_cluster_runs_dsmc_jobs_bit_identically(tmp_path):
    distributed = pytest.importorskip("distributed")
    jobs = [Job.make("dsmc.steady", {**STEADY, "alpha": a}, 3) for a in (0.8, 0.9)]
    local = run_sweep(jobs, tmp_path / "pool", max_workers=2, progress=False)
    assert local.ran == 2
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        remote = run_sweep(jobs, tmp_path / "dask", client, progress=False)
    assert remote.ran == 2
    for j in jobs:
        a = Store(tmp_path / "pool").read(j)["results"]
        b = Store(tmp_path / "dask").read(j)["results"]
        assert _strip(a) == _strip(b)


TINY = {
    "steady": {"alphas": (0.8, 0.9), "dims": (2, 3), "n": 2000, "replicas": 2, "seeds": (1, 2)},
    "relax": {"alphas": (0.9,), "runs": ((10.0, "maxwell"), (10.0, "shell"), (0.1, "maxwell")), "n": 2000,
              "replicas": 4, "seed": 11},
    "viscosity": {"points": {1.0: ((0.5, 0.5, 0.2), (0.7, 0.5, 0.2))}, "replicas": 4, "seed": 21},
    "md_steady": {"alphas": (0.9,), "phi": 0.01, "n": 100, "seeds": (1,)},
    "md_viscosity": None,
    "heat": {"points": {(0.8, 2): ((0.3, 0.5, 0.2), (0.4, 0.5, 0.2)), (1.0, 2): ((0.4, 0.5, 0.2),)}, "replicas": 4,
             "kicks": 1, "gap": {"n": 1000, "replicas": 4, "kicks": 1}, "seed": 31},
}


def test_validate_tiny_campaign_report_and_resume(tmp_path, monkeypatch):
    monkeypatch.setitem(V.CAMPAIGNS, "tiny", TINY)
    out = tmp_path / "v"
    rep = V.run_validation(out, campaign="tiny", max_workers=2, progress=False, formats=("png",))
    n_jobs = 8 + 3 + 2 + 1 + 3 + 1
    assert rep.jobs == n_jobs and rep.jobs_run == n_jobs and not rep.failed
    text = (out / "report.md").read_text()
    for heading in ("homogeneous steady state", "homogeneous hydrodynamics", "shear viscosity", "dilute steady",
                    "heat conductivity"):
        assert heading in text
    assert "the particles support the" in text  # the verdict on the formula sets of kappa_bar_st
    for fig in ("dsmc_vs_theory.png", "dsmc_vs_theory_d3.png", "relax_collapse_alpha0.9.png",
                "viscosity_extrapolation.png", "conductivity_extrapolation.png"):
        assert (out / "figures" / fig).exists() and f"figures/{fig}" in text
    data = json.loads((out / "validation.json").read_text())
    comps = {(c["section"], c["quantity"], c["alpha"]): c for c in data["comparisons"] if c["dim"] == 2}
    assert ("Delta*_st", 0.8) in {(c["quantity"], c["alpha"]) for c in data["comparisons"] if c["dim"] == 3}
    ds = comps[("DSMC steady", "Delta*_st", 0.9)]
    assert ds["criterion"] and ds["theory"] == pytest.approx(0.0781695, rel=1e-5)
    assert ds["rel_dev"] == pytest.approx(ds["measured"] / ds["theory"] - 1)
    assert abs(ds["rel_dev"]) < 0.01  # the 1 % criterion holds even at N = 2000
    assert ("DSMC relax", "collapse chi2/dof", 0.9) in comps
    assert ("DSMC shear", "eta_bar (elastic)", 1.0) in comps
    assert ("MD steady", "Delta*_st", 0.9) in comps
    heat = [c for c in data["comparisons"] if c["section"] == "DSMC heat" and c["alpha"] == 0.8]
    refs = {c["reference"] for c in heat if c["quantity"] == "kappa_bar_st combined"}
    assert refs == {"(4.3) verified", "(4.3) as printed"}
    assert ("DSMC heat", "kappa_bar (elastic)", 1.0) in comps and ("DSMC heat", "mu_bar (elastic)", 1.0) in comps
    split = comps[("DSMC heat", "kappa_bar_st density - temperature waves", 0.8)]  # one kappa_bar in (2.27)
    assert split["criterion"] == "within 3 sigma" and split["err"] > 0 and "crossover" in split["note"]
    assert data["heat"] and data["heat_verdict"]
    # the seeds were combined by inverse variance, the error scaled up if they disagree
    seeds = [dsmc.SteadyResult.from_dict(r["results"]).delta_star for r in Store(out / "store").all_records()
             if r["job"]["kind"] == "dsmc.steady" and r["job"]["params"]["alpha"] == 0.9
             and r["job"]["params"]["dim"] == 2]
    both = combine(seeds, inflate=True)
    assert len(seeds) == 2 and (ds["measured"], ds["err"]) == pytest.approx((both.mean, both.err), rel=1e-12)
    assert min(s.mean for s in seeds) < ds["measured"] < max(s.mean for s in seeds)
    assert ds["err"] >= combine(seeds).err

    again = V.run_validation(out, campaign="tiny", max_workers=2, progress=False, formats=("png",))
    assert again.jobs_run == 0 and again.jobs_reused == n_jobs
    assert again.comparisons == rep.comparisons


def test_validate_cli_help_and_campaigns():
    with pytest.raises(SystemExit) as exc:
        main(["validate", "--help"])
    assert exc.value.code == 0
    quick = V.campaign_jobs("quick")
    assert {j.parameters["alpha"] for j in quick["steady"]} == {0.5, 0.6, 0.7, 0.8, 0.9, 0.95}
    assert {j.parameters["alpha"] for j in quick["relax"]} == {0.8, 0.9}
    assert len(set(quick["relax"])) == len(quick["relax"])  # distinct seeds per run
    for name in V.CAMPAIGNS:  # every campaign builds, its jobs are hashable and distinct
        jobs = [j for section in V.campaign_jobs(name).values() for j in section]
        assert len(set(jobs)) == len(jobs) > 0
    with pytest.raises(ValueError, match="campaign"):
        V.campaign_jobs("nope")


def test_the_dense_section_compares_with_enskog_first(tmp_path):
    from deltagas.campaigns.validate import _analyse_md_dense, campaign_jobs
    from deltagas.md import run_dense

    jobs = campaign_jobs("full")["md_dense"]
    assert len(jobs) == 20 and {j.parameters["dim"] for j in jobs} == {2, 3}
    assert campaign_jobs("quick")["md_dense"] == []
    recs = [{"results": run_dense(a, 0.2, 150, 2, seed=1, equilibration=10, duration=400, blocks=4,
                                  eh_window=(2.0, 10.0)).as_dict()} for a in (0.9, 1.0)]
    comps, rows, files = _analyse_md_dense(recs, tmp_path, ("png",))
    z = [c for c in comps if c.quantity == "Z (phi = 0.2)"]
    assert len(z) == 2 and all(c.primary == "enskog" and c.alternatives == {"first-sonine": 1.0} for c in z)
    assert all(c.ok is not None for c in z)  # phi <= 0.3: the stated criterion
    assert any(c.quantity.startswith("kappa_bar") for c in comps)  # the elastic run
    # every quantity of the dense table, against Enskog (primary) and the dilute theory, with sigma
    by = {(c.alpha, c.quantity.split(" (phi")[0]) for c in comps}
    assert {(0.9, q) for q in ("Z", "T_st", "a2", "eta_bar", "eta_bar (current)")} <= by
    assert (1.0, "T_st") not in by  # conserved at alpha = 1: not a measurement
    assert all(math.isfinite(c.sigmas) and "first-sonine" in c.alternatives for c in comps
               if c.quantity.split(" (phi")[0] in ("Z", "T_st", "a2", "eta_bar", "kappa_bar"))
    assert {f.name for f in files} >= {"dense_Z.png", "dense_eta_bar.png"}
