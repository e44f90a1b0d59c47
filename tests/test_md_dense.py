"""Dense MD runs (deltagas.md.dense): the Helfand analysis, the run, resumption, the comparison."""

import json
import math

import numpy as np
import pytest
from repo_files import load_module

from deltagas.md.dense import (MDDenseResult, _traceless_components, helfand_slope, mean_square_increment,
                               run_dense)


def _script(name):
    """A module of scripts/ (imported from its file)."""
    return load_module(f"scripts/{name}.py")


def _without_timing(res):
    d = res.as_dict()
    for k in ("wall_s", "events_per_s"):
        d.pop(k)
    return d


def test_mean_square_increment_against_the_obvious_loop():
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    m = mean_square_increment(x, 20)
    for lag in (0, 1, 7, 20):
        ref = np.mean((x[lag:] - x[:x.shape[0] - lag]) ** 2, axis=0)
        assert np.allclose(m[lag], ref, rtol=1e-12, atol=1e-12)


def test_helfand_slope_of_a_random_walk_and_its_error_bar():
    # <dx^2> = 2 D t for a random walk of diffusion coefficient D: slope 2 D; 40 walks, the error bars honest
    rng = np.random.default_rng(2)
    D, dt = 0.7, 0.5
    est, errs = [], []
    for _ in range(40):
        x = np.cumsum(rng.normal(scale=math.sqrt(2 * D * dt), size=(20000, 2)), axis=0)
        whole, per = helfand_slope(x, dt, (2.0, 10.0), 10)
        est.append(whole)
        errs.append(per.std(ddof=1) / math.sqrt(10))
    est = np.array(est)
    assert est.mean() == pytest.approx(2 * D, rel=0.01)
    assert np.std(est) == pytest.approx(np.mean(errs), rel=0.35)  # the block error bar is the scatter
    with pytest.raises(ValueError, match="quarter of a block"):
        helfand_slope(x, dt, (2.0, 400.0), 10)


def test_traceless_components_give_the_same_viscosity_in_every_direction():
    # an isotropic traceless tensor noise: all components have the same variance
    rng = np.random.default_rng(3)
    for d in (2, 3):
        A = rng.normal(size=(20000, d, d))
        S = 0.5 * (A + np.swapaxes(A, 1, 2))
        S -= np.eye(d)[None] * np.trace(S, axis1=1, axis2=2)[:, None, None] / d
        c = _traceless_components(S, d)
        assert c.shape[1] == (1 + 1 if d == 2 else 3 + 3)
        v = c.var(axis=0)
        assert np.allclose(v, v[0], rtol=0.05)


def test_dense_run_resumes_bit_for_bit_and_records_the_theories(tmp_path):
    kw = dict(alpha=0.9, phi=0.2, n=200, dim=2, seed=3, equilibration=20, duration=400, blocks=4,
              eh_window=(2.0, 10.0))
    full = run_dense(**kw)
    ck = tmp_path / "ck.npz"
    assert run_dense(**kw, checkpoint=ck, _stop_after=200) is None
    resumed = run_dense(**kw, checkpoint=ck, resume=True)
    assert _without_timing(full) == _without_timing(resumed)
    back = MDDenseResult.from_dict(json.loads(full.to_json()))
    assert back.eta_bar.mean == full.eta_bar.mean
    th = full.theory
    assert th["enskog"]["z"] > 1.5 > th["dilute"]["z"] == 1.0
    assert th["enskog"]["eta"] > th["dilute"]["eta"] and full.kappa is None  # kappa only for alpha = 1
    rows = {r["quantity"]: r for r in full.comparison()}
    assert rows["Z"]["measured"] == pytest.approx(th["enskog"]["z"], rel=0.01)
    with pytest.raises(ValueError, match="duration"):
        run_dense(**{**kw, "duration": 50})
    with pytest.raises(ValueError, match="eh_window"):
        run_dense(**{**kw, "eh_window": (5.0, 1.0)})



def test_a_checkpoint_of_the_pre_runner_layout_upgrades_and_resumes_bit_for_bit(tmp_path):
    """scripts/md_checkpoint_upgrade.py: the older MD checkpoints kept step and the event/collision offsets in
    the header's extra, not as state arrays (the layout of the dense campaign's interrupted points)."""
    from deltagas.checkpoint import CheckpointError, load_checkpoint, save_checkpoint

    upgrade = _script("md_checkpoint_upgrade")
    kw = dict(alpha=0.9, phi=0.2, n=200, dim=2, seed=5, equilibration=20, duration=400, blocks=4,
              eh_window=(2.0, 10.0))
    full = run_dense(**kw)
    ck = tmp_path / "ck.npz"
    assert run_dense(**kw, checkpoint=ck, _stop_after=300) is None
    state, header = load_checkpoint(ck)
    old = {k: v for k, v in state.items() if k not in ("step", "events0", "coll0")}
    save_checkpoint(ck, header["kind"], header["parameters"], old,
                    extra={"step": int(state["step"]), "wall_s": 1.5, "events0": int(state["events0"]),
                           "coll0": int(state["coll0"])})
    with pytest.raises(KeyError):
        run_dense(**kw, checkpoint=ck, resume=True)
    extra = upgrade.upgrade(ck)
    assert 0 < extra["step"] == int(state["step"]) < 840 and extra["total"] == 840 and not extra["complete"] and extra["wall_s"] == 1.5
    with pytest.raises(ValueError, match="already"):
        upgrade.upgrade(ck)
    resumed = run_dense(**kw, checkpoint=ck, resume=True)
    assert _without_timing(full) == _without_timing(resumed)
    with pytest.raises(CheckpointError):
        upgrade.upgrade(tmp_path / "missing.npz")

def test_elastic_dense_run_measures_kappa_and_the_bulk_viscosity():
    r = run_dense(1.0, 0.25, 300, 2, seed=1, equilibration=20, duration=800, blocks=4, eh_window=(2.0, 10.0))
    assert r.kappa_bar is not None and r.eta_bulk_bar is not None
    assert r.T.err < 1e-10  # energy conservation
    # Enskog within a generous margin (short run): the right order and density scale
    th = r.theory["enskog"]
    assert abs(r.eta_bar.mean / th["eta"] - 1) < 4 * r.eta_bar.err / th["eta"] + 0.2
    assert abs(r.kappa_bar.mean / th["kappa"] - 1) < 4 * r.kappa_bar.err / th["kappa"] + 0.2


@pytest.mark.slow
def test_elastic_einstein_helfand_viscosity_is_the_enskog_one_at_moderate_density():
    # hard disks at phi = 0.1: MD viscosity within a few per cent of Enskog (Alder, Gass & Wainwright)
    r = run_dense(1.0, 0.1, 1000, 2, seed=5, duration=40000)
    th = r.theory["enskog"]
    assert r.eta_bar.err / r.eta_bar.mean < 0.04
    assert abs(r.eta_bar.mean / th["eta"] - 1) < 3 * r.eta_bar.err / th["eta"] + 0.05


# ------------------------------------------------------------------ scripts/md_dense_campaign.py
def test_the_campaign_script_runs_the_dense_design_of_validate():
    """One design: the script's Einstein-Helfand points are the md.dense jobs of the full validate campaign
    (same job ids), and the d = 2 points keep the parameters of the records already made."""
    from deltagas.campaigns.validate import campaign_jobs

    camp = _script("md_dense_campaign")
    eh = [p for p in camp.POINTS if p[2] == "dense" and p[0] in ("eh2", "eh3")]
    assert sorted(camp._job(kw).id for *_, kw in eh) == sorted(j.id for j in campaign_jobs("full")["md_dense"])
    tags = [p[1] for p in camp.POINTS]
    assert len(set(tags)) == len(tags)
    d2 = [kw for *_, kw in eh if kw["dim"] == 2]
    assert len(d2) == 15 and all((kw["n"], kw["duration"], kw["seed"]) == (1000, 60000.0, 11) for kw in d2)
    assert {kw["phi"] for *_, kw in eh if kw["dim"] == 3} == set(camp.PHIS)


def test_a_validate_store_record_stands_for_its_point_and_the_store_is_only_read(tmp_path, capsys):
    from deltagas.campaigns.store import Store

    camp = _script("md_dense_campaign")
    (g3, t3, k3, kw3), (g2, t2, k2, kw2) = (next(p for p in camp.POINTS if p[1] == t)
                                            for t in ("eh_d3_a0.9_phi0.2", "eh_d2_a0.9_phi0.1"))
    out, store = tmp_path / "out", Store(tmp_path / "store")
    out.mkdir()
    # an off-design record of the d = 3 point (another run length and seed), a design record of a d = 2 one
    (out / f"{t3}.json").write_text(json.dumps({"parameters": {"kind": k3, **kw3, "duration": 20000.0, "seed": 12},
                                                "result": {"run": "old"}}))
    (out / f"{t2}.json").write_text(json.dumps({"parameters": {"kind": k2, **kw2}, "result": {"run": "mine"}}))
    store.write(camp._job(kw3), {"run": "validate"}, {"wall_s": 1.0})
    bad = store.write(camp._job(kw2), {"run": "validate"}, {"wall_s": 1.0})
    bad.write_text(bad.read_text().replace("validate", "edited"))  # fails its checksum
    recs, notes = camp._load(out, camp._store(store.root))
    assert recs[t3]["result"] == {"run": "validate"} and recs[t2]["result"] == {"run": "mine"}
    assert notes == [f"{t3}: the store's record replaces the one in {out} (duration 20000.0 (design 30000.0), "
                     f"seed 12 (design 11))"]
    assert bad.exists() and not (store.records / "corrupt").exists()  # read only: nothing quarantined
    recs, notes = camp._load(out)
    assert recs[t3]["result"] == {"run": "old"} and "not the design point" in notes[0]
    # run: a point the store holds is not run; an off-design record is kept, not overwritten
    assert camp._run_point((str(out), t3, k3, kw3))[1].startswith("record differs from the design (duration")
    camp.main(["run", "--out", str(out), "--store", str(store.root), "--workers", "1", "--tags", t3])
    assert f"{t3}: in the store" in capsys.readouterr().out
    with pytest.raises(SystemExit, match="--store"):
        camp._store(tmp_path / "nowhere")


def test_a_terminated_campaign_point_checkpoints_and_resumes_to_the_uninterrupted_result(tmp_path, monkeypatch):
    """SIGTERM in a worker of the campaign (``timeout``, the pool ending) writes the point's checkpoint; the
    next run resumes it to the record of an uninterrupted run."""
    import os
    import signal

    from deltagas.md import runs

    camp = _script("md_dense_campaign")
    kw = dict(alpha=0.9, phi=0.2, n=200, dim=2, seed=3, equilibration=20, duration=400, blocks=4,
              eh_window=(2.0, 10.0))
    step = runs._Runner.advance_chunk
    calls = []

    def terminated_at_300(self):
        calls.append(self.position)
        if len(calls) == 300:
            os.kill(os.getpid(), signal.SIGTERM)  # delivered in the runner's loop, like the pool's terminate
        step(self)

    saved = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(runs._Runner, "advance_chunk", terminated_at_300)
    try:
        camp._worker_init()
        with pytest.raises(KeyboardInterrupt):
            camp._run_point((str(tmp_path), "p", "dense", kw))
        assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN  # a second signal cannot cut the checkpoint
    finally:
        signal.signal(signal.SIGINT, saved[0])
        signal.signal(signal.SIGTERM, saved[1])
    assert (tmp_path / "p.ckpt.npz").exists() and not (tmp_path / "p.json").exists() and not camp._running
    monkeypatch.setattr(runs._Runner, "advance_chunk", step)
    assert camp._run_point((str(tmp_path), "p", "dense", kw))[1] == "done"
    assert not (tmp_path / "p.ckpt.npz").exists()
    rec = json.loads((tmp_path / "p.json").read_text())
    resumed = MDDenseResult.from_dict(rec["result"])
    assert rec["parameters"] == {"kind": "dense", **kw, "eh_window": [2.0, 10.0]}
    assert _without_timing(resumed) == json.loads(json.dumps(_without_timing(run_dense(**kw))))


def test_the_finite_size_report_sets_the_same_state_side_by_side(tmp_path, capsys):
    """report: a state at two N gives the finite-size table and the current's series at both N; in d = 2 the
    smallest k l falls as N^(-1/2) at fixed phi, and Z (a local quantity) does not move with N."""
    from deltagas.io import run_record, write_json

    camp = _script("md_dense_campaign")
    kw = dict(alpha=0.9, phi=0.2, dim=2, seed=3, equilibration=20, duration=400, blocks=4, eh_window=(2.0, 10.0))
    for tag, n in (("eh_d2_a0.9_phi0.2", 200), ("eh_d2_a0.9_phi0.2_n800", 800)):
        write_json(tmp_path / f"{tag}.json", run_record("test", {"kind": "dense", **kw, "n": n},
                                                        result=run_dense(**kw, n=n).as_dict()))
    recs, _ = camp._load(tmp_path)
    (small, large), = camp._current_series(recs).values()
    assert (small[1], large[1]) == (200, 800)
    assert large[2][0][1] == pytest.approx(small[2][0][1] / 2, rel=1e-9)  # k_1 l ~ 1/L ~ N^(-1/2)
    camp.main(["report", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    z = next(line for line in out.splitlines() if line.startswith("| 0.9 | 0.2 | 2 | Z |") and "(N = 800)" in line)
    assert "(N = 200)" in z and abs(float(z.split("|")[7].split("%")[0])) < 1.0  # Z: large/small - 1 < 1 %
    assert sum(line.startswith("| 0.9 | 0.2 | 2 | eh_d2_a0.9_phi0.2") for line in out.splitlines()) == 2


def test_the_replicate_report_tells_a_rerun_from_an_independent_trajectory(tmp_path, capsys, monkeypatch):
    """report --store: the same job here and in the store is either bit-identical (the same engine) or two
    independent trajectories, whose differences are given in units of the combined error."""
    from deltagas.campaigns.store import Store
    from deltagas.io import run_record, write_json

    camp = _script("md_dense_campaign")
    kw = dict(alpha=0.9, phi=0.2, n=200, dim=2, seed=3, equilibration=20, duration=400, blocks=4,
              eh_window=(2.0, 10.0))
    monkeypatch.setattr(camp, "POINTS", [("eh2", "eh_a", "dense", kw), ("eh2", "eh_b", "dense", {**kw, "phi": 0.1})])
    store = Store(tmp_path / "store")
    out = tmp_path / "out"
    a, b = run_dense(**kw), run_dense(**{**kw, "phi": 0.1})
    other = run_dense(**{**kw, "phi": 0.1, "seed": 4})  # stands for the same job run by another engine
    for tag, p, res, st in (("eh_a", kw, a, a), ("eh_b", {**kw, "phi": 0.1}, b, other)):
        write_json(out / f"{tag}.json", run_record("test", {"kind": "dense", **p}, result=res.as_dict()))
        store.write(camp._job(p), json.loads(json.dumps(st.as_dict())), {"wall_s": 1.0})
    camp.main(["report", "--out", str(out), "--store", str(store.root)])
    text = capsys.readouterr().out
    assert "bit-identical at 1 points (eh_a); independent trajectories (another engine) at 1:" in text
    replicates = text[text.index("Replicates"):].splitlines()
    z = next(line for line in replicates if line.startswith("| 0.9 | 0.1 | 2 | Z | "))
    assert float(z.split("|")[7]) == pytest.approx((other.Z.mean - b.Z.mean) / math.hypot(b.Z.err, other.Z.err),
                                                   abs=0.06)
    assert "chi^2 / dof" in text
    (out / "eh_a.json").unlink()  # the store's record alone is no replicate
    camp.main(["report", "--out", str(out), "--store", str(store.root)])
    assert "bit-identical at 0 points (none); independent trajectories (another engine) at 1:" in capsys.readouterr().out
