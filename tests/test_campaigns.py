"""Sweeps, the results store and their fault tolerance."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from deltagas.campaigns import Job, Store, SweepSpec, load_sweep, run_sweep
from deltagas.cli import main


def echo_spec(tmp_path, n=6, sleep=0.0, **extra):
    return SweepSpec("echo", "test.echo", {"sleep": sleep, **extra}, {"x": [0.1 * i for i in range(n)]},
                     [1, 2], str(tmp_path / "store"))


def values(store):
    return {r["job"]["id"]: r["results"] for r in store.all_records()}


def test_simulation_jobs_hold_blas_to_their_one_thread(monkeypatch):
    """A simulation kind (threads=1) runs its target with BLAS on one thread, and gives it back afterwards."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from deltagas.campaigns import kinds

    seen = []

    class Result:
        def as_dict(self):
            return {}

    def target(seed, threads, progress):
        seen.append({i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"})
        return Result()

    monkeypatch.setattr(kinds, "_target_of", lambda path: target)
    before = {i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"}
    kinds.dsmc_heat({}, 1)
    assert seen[0] <= {1}
    assert {i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"} == before


def test_heat_runs_given_threads_hold_blas_to_them():
    """heat_point, gap_run and conductivity called directly with ``threads`` limit BLAS inside (a user running two
    side by side), and leave it as it was; without ``threads`` they do not touch it."""
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from deltagas._threads import holds_blas_to_threads
    from deltagas.dsmc import heat

    def blas():
        return {i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"}

    before = blas()

    @holds_blas_to_threads
    def probe(*, threads=None):
        return blas()

    assert probe(threads=1) <= {1} and probe() == before and blas() == before
    for f in (heat.heat_point, heat.gap_run, heat.conductivity):
        assert getattr(f, "__wrapped__", None) is not None, f.__name__


def test_job_ids_are_content_addresses():
    a = Job.make("test.echo", {"x": 1.0, "sleep": 0}, 3)
    assert a.id == Job.make("test.echo", {"sleep": 0, "x": 1.0}, 3).id
    assert a.id != Job.make("test.echo", {"x": 1.0, "sleep": 0}, 4).id
    with pytest.raises(ValueError, match="seed"):
        Job.make("test.echo", {}, -1)


def test_list_parameters_are_hashable_and_addressed_as_lists():
    a = Job.make("md.viscosity", {"alpha": 0.9, "modes": [1, 2, 3]}, 1)
    b = Job.make("md.viscosity", {"alpha": 0.9, "modes": (1, 2, 3)}, 1)
    assert a == b and hash(a) == hash(b) and a.id == b.id and len({a, b}) == 1
    assert a.parameters["modes"] == (1, 2, 3) and a.as_dict()["params"]["modes"] == (1, 2, 3)
    assert Job.make("md.viscosity", {"alpha": 0.9, "modes": [1, 2]}, 1).id != a.id
    with pytest.raises(ValueError, match="'opts'"):
        Job.make("test.echo", {"opts": {"a": 1}}, 0)


def test_local_pool_sweep_then_restart_skips_finished_jobs(tmp_path):
    spec = echo_spec(tmp_path)
    r1 = run_sweep(spec, max_workers=2, progress=False)
    assert (r1.total, r1.ran, r1.skipped, r1.failed) == (12, 12, 0, 0)
    store = Store(spec.store_path)
    first = values(store)
    mtimes = {p: p.stat().st_mtime_ns for p in store.records.glob("*.json")}
    r2 = run_sweep(spec, max_workers=2, progress=False)
    assert (r2.ran, r2.skipped) == (0, 12)
    assert {p: p.stat().st_mtime_ns for p in store.records.glob("*.json")} == mtimes  # nothing rewritten
    assert values(store) == first
    rows = store.table_rows()
    assert len(rows) == 12 and {"x", "seed", "value", "value_err", "t_wall_s", "version"} <= set(rows[0])


def test_the_temporary_file_of_a_write_in_progress_is_not_a_record(tmp_path):
    """A hidden temporary file of an atomic write (in progress, or left by a killed writer) is neither read as a
    record nor quarantined as a corrupt one: another process may still be writing it."""
    spec = echo_spec(tmp_path, n=3)
    run_sweep(spec, max_workers=1, progress=False)
    store = Store(spec.store_path)
    n = len(store.all_records())
    first = sorted(store.records.glob("*.json"))[0]
    tmp = store.records / f".{first.name}.abc123.json"
    tmp.write_text(first.read_text()[:40])  # half written
    assert len(store.all_records()) == n == 6
    assert tmp.exists() and not (store.records / "corrupt").exists()


def test_truncated_or_edited_record_is_rerun(tmp_path):
    spec = echo_spec(tmp_path, n=3)
    run_sweep(spec, max_workers=1, progress=False)
    store = Store(spec.store_path)
    recs = sorted(store.records.glob("*.json"))
    recs[0].write_text(recs[0].read_text()[:40])  # truncated
    d = json.loads(recs[1].read_text())
    d["results"]["value"]["mean"] += 1.0  # edited: fails the checksum
    recs[1].write_text(json.dumps(d))
    r = run_sweep(spec, max_workers=1, progress=False)
    assert r.ran == 2 and r.skipped == 4
    assert len(list((store.records / "corrupt").glob("*.json"))) == 2
    assert len(store.all_records()) == 6


def test_lost_worker_loses_no_job(tmp_path):
    spec = SweepSpec("crash", "test.crash_once", {"marker": str(tmp_path / "marker")},
                     {"x": [0.1, 0.2, 0.3, 0.4]}, [5], str(tmp_path / "store"))
    r = run_sweep(spec, max_workers=2, progress=False)
    assert r.failed == 0 and r.ran == 4 and r.retried >= 1
    # identical to the same jobs computed without the crash
    from campaign_kinds import echo as test_echo

    for rec in Store(spec.store_path).all_records():
        expect = test_echo({"x": rec["job"]["params"]["x"]}, rec["job"]["seed"])["value"]
        assert rec["results"]["value"] == expect


def test_interrupted_sweep_completes_without_rerunning(tmp_path):
    spec_file = tmp_path / "sweep.toml"
    spec_file.write_text(
        '[sweep]\nname = "slow"\nkind = "campaign_kinds:echo"\nseeds = [0]\nstore = "%s"\n'
        "[parameters]\nsleep = 0.4\n[grid]\nx = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]\n" % (tmp_path / "store")
    )
    tests_dir = str(Path(__file__).parent)  # where the test kinds live, for the sweep's own workers
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [tests_dir, os.environ.get("PYTHONPATH")]))}
    p = subprocess.Popen([sys.executable, "-m", "deltagas", "sweep", str(spec_file), "--workers", "1", "--quiet"],
                         start_new_session=True, env=env)
    store = Store(tmp_path / "store")
    deadline = time.time() + 60
    def finished():  # a kill can leave the hidden temporary file of an atomic write behind: not a record
        return [q for q in store.records.glob("*.json") if not q.name.startswith(".")]

    while len(finished()) < 2 and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done_before = {q.name: q.stat().st_mtime_ns for q in finished()}
    assert 2 <= len(done_before) < 8
    r = run_sweep(load_sweep(spec_file), max_workers=2, progress=False)
    assert r.skipped == len(done_before) and r.ran == 8 - len(done_before) and r.failed == 0
    for name, m in done_before.items():
        assert (store.records / name).stat().st_mtime_ns == m
    assert len(store.all_records()) == 8 and not (store.records / "corrupt").exists()


def test_dask_local_cluster_gives_the_local_pool_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = echo_spec(tmp_path / "pool", n=4)
    run_sweep(spec, max_workers=2, progress=False)
    local = {(r["job"]["params"]["x"], r["job"]["seed"]): r["results"]["value"] for r in Store(spec.store_path).all_records()}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        spec2 = echo_spec(tmp_path / "dask", n=4)
        r = run_sweep(spec2, executor=client, progress=False)
        assert r.ran == 8 and r.failed == 0
        remote = {(rec["job"]["params"]["x"], rec["job"]["seed"]): rec["results"]["value"]
                  for rec in Store(spec2.store_path).all_records()}
        pids = {rec["results"]["pid"] for rec in Store(spec2.store_path).all_records()}
    assert remote == local
    assert os.getpid() not in pids  # ran in the cluster's worker processes


@pytest.mark.slow  # a second Dask cluster; the default suite starts one (test_campaigns.py)
def test_dask_worker_killed_mid_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    spec = SweepSpec("crash", "test.crash_once", {"marker": str(tmp_path / "marker"), "sleep": 0.1},
                     {"x": [0.1, 0.2, 0.3, 0.4]}, [5], str(tmp_path / "store"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        r = run_sweep(spec, executor=client, progress=False)
    assert r.failed == 0 and r.ran == 4
    assert (tmp_path / "marker").exists()


def test_sweep_file_errors_name_the_key(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text('[sweep]\nkind = "test.echo"\nseedz = [1]\n')
    assert main(["sweep", str(f)]) == 2
    assert "seedz" in capsys.readouterr().err
    f.write_text('[sweep]\nkind = "no.such.kind"\n')
    assert main(["sweep", str(f)]) == 2
    assert "no.such.kind" in capsys.readouterr().err
    f.write_text('[sweep]\nkind = "test.echo"\n[grid]\nx = 3\n')
    assert main(["sweep", str(f)]) == 2
    assert "grid.x" in capsys.readouterr().err
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2


def test_sweep_cli_theory_kind(tmp_path, capsys):
    f = tmp_path / "theory.toml"
    f.write_text('[sweep]\nname = "t"\nkind = "theory.steady"\nstore = "%s"\n[parameters]\ndim = 2\n'
                 '[grid]\nalpha = [0.8, 0.9]\n' % (tmp_path / "s"))
    assert main(["sweep", str(f), "--workers", "1", "--quiet", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ran"] == 2
    import csv

    rows = list(csv.DictReader(open(tmp_path / "s" / "table.csv")))
    assert sorted(float(r["alpha"]) for r in rows) == [0.8, 0.9] and all(float(r["delta_star"]) > 0 for r in rows)


@pytest.mark.parametrize("path", sorted((Path(__file__).parent.parent / "examples").glob("sweep_*.toml")),
                         ids=lambda p: p.name)
def test_example_sweeps_build(path):
    spec = load_sweep(path)
    jobs = spec.jobs()
    assert jobs and len(set(jobs)) == len(jobs)


def test_sweep_cli_on_a_running_scheduler(tmp_path, capsys):
    """``--scheduler ADDRESS`` submits to the user's cluster (here a LocalCluster) and leaves it running."""
    distributed = pytest.importorskip("distributed")
    f = tmp_path / "echo.toml"
    f.write_text('[sweep]\nname = "e"\nkind = "test.echo"\nseeds = [3]\nstore = "%s"\n[grid]\nx = [0.1, 0.2]\n'
                 % (tmp_path / "s"))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert main(["sweep", str(f), "--scheduler", cluster.scheduler_address, "--quiet", "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["ran"] == 2 and out["failed"] == 0
        with distributed.Client(cluster) as client:  # the cluster is still up
            assert client.submit(sum, [1, 2]).result() == 3
            worker_pids = set(client.run(os.getpid).values())
    pids = {r["results"]["pid"] for r in Store(tmp_path / "s").all_records()}
    assert pids <= worker_pids  # ran in the cluster's worker, not in a local pool


def test_the_library_ships_no_test_kinds():
    out = subprocess.run([sys.executable, "-c", "from deltagas.campaigns.kinds import KINDS; print(sorted(KINDS))"],
                         capture_output=True, text=True, check=True).stdout
    assert "theory.steady" in out and "test." not in out


def test_a_kind_can_be_named_by_its_import_path():
    from deltagas.campaigns.kinds import resolve

    from campaign_kinds import echo

    assert resolve("campaign_kinds:echo") is echo
    with pytest.raises(ValueError, match="cannot import"):
        resolve("campaign_kinds:nothing")
    with pytest.raises(ValueError, match="unknown job kind"):
        resolve("no.such.kind")
