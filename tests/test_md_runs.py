"""MD measurement runs and the command line: results, checkpoints, bit-identical resumption, errors."""

import json

import numpy as np
import pytest

import deltagas.cli as cli
from deltagas.checkpoint import CheckpointError, load_checkpoint
from deltagas.md import EventDrivenMD, run_steady, run_viscosity

SMALL = dict(equilibration=5, samples=64, sample_every=0.5, blocks=8)


@pytest.fixture
def md_cli(monkeypatch):
    """deltagas.cli.main with only the MD plugin (the other subpackages are not under test here)."""
    monkeypatch.setattr(cli, "PLUGIN_MODULES", ("deltagas.md.cli",))

    def run(capsys, *argv):
        rc = cli.main(list(argv))
        out, err = capsys.readouterr()
        return rc, out, err

    return run


def _same(a, b):
    da, db = a.as_dict(), b.as_dict()
    for k in ("wall_s", "events_per_s", "version"):
        da.pop(k, None)
        db.pop(k, None)
    return da == db


def test_steady_result_fields_and_theory(dim):
    r = run_steady(0.9, 0.1, 200, dim, seed=3, **SMALL)
    for k in ("T", "delta_star", "a2", "pressure", "chi", "chi_virial", "Z", "collision_frequency"):
        v = getattr(r, k)
        assert np.isfinite(v.mean) and v.err > 0 and v.n == 8, k
    assert r.delta_star.mean == pytest.approx(r.delta * (1 / (2 * r.T.mean)) ** 0.5)
    assert r.theory["delta_star"] > 0 and r.theory["T"] == pytest.approx(1.0)
    assert r.series()["T"].shape == (64,)
    assert r.collisions > 0 and r.events >= r.collisions


@pytest.mark.parametrize("kind", ["steady", "viscosity"])
def test_checkpoint_resume_is_bit_identical(tmp_path, kind, monkeypatch):
    ck = tmp_path / "ck.npz"
    if kind == "steady":
        fn = run_steady
        kw = dict(alpha=0.8, phi=0.15, n=150, dim=2, seed=4, msd=True, **SMALL)
    else:
        fn = run_viscosity
        kw = dict(alpha=0.9, phi=0.1, n=150, dim=2, seed=4, modes=(1, 2), decays=16, samples_per_decay=4,
                  equilibration=5, blocks=2)
    calls = []
    orig = EventDrivenMD.run
    # count the run's steps (engine.run(dt)); the melting of the initial lattice runs by events
    monkeypatch.setattr(EventDrivenMD, "run", lambda self, *a, **k: (a and calls.append(1)) or orig(self, *a, **k))
    full = fn(**kw)
    n_steps = len(calls)
    assert fn(**kw, checkpoint=ck, checkpoint_every=7, _stop_after=30) is None  # "interrupted" after 30 steps
    step = load_checkpoint(ck)[1]["extra"]["step"]
    assert step == 28  # the last checkpoint before the interruption
    calls.clear()
    resumed = fn(**kw, checkpoint=ck, checkpoint_every=7, resume=True)
    assert len(calls) == n_steps - step  # it really continued from the checkpoint
    assert _same(full, resumed)
    # a different run refuses the checkpoint, naming the parameter
    kw2 = dict(kw, seed=5)
    with pytest.raises(CheckpointError, match="seed"):
        fn(**kw2, checkpoint=ck, resume=True)


@pytest.mark.parametrize("kw,name", [
    (dict(alpha=0.9, delta=0.0), "delta"), (dict(alpha=1.0, delta=0.1), "delta"), (dict(alpha=1.5), "alpha"),
    (dict(alpha=0.9, phi=1.2), "phi"), (dict(alpha=0.9, n=1), "n"), (dict(alpha=0.9, samples=10), "samples"),
])
def test_run_steady_rejects_bad_input(kw, name):
    base = dict(alpha=0.9, phi=0.1, n=100, dim=2)
    base.update(kw)
    with pytest.raises(ValueError, match=name):
        run_steady(**base)


def test_viscosity_of_elastic_disks_near_enskog():
    """A short run: eta(k) / eta_0 of elastic disks at phi = 0.1 within 25 % of Enskog (the precise
    comparison, for the Delta-model, is scripts/md_validate.py viscosity)."""
    r = run_viscosity(1.0, 0.1, 800, 2, seed=1, modes=(1, 2), decays=48, samples_per_decay=8, equilibration=10,
                      blocks=6)
    assert len(r.eta_k) == 2 and all(e > 0 for e in r.eta_k)
    assert r.eta_bar_k[1] == pytest.approx(r.theory["eta_enskog"], rel=0.25)
    assert r.correlation()["C"].shape[0] == 2 and r.correlation()["C"][0, 0] == pytest.approx(1.0)


def test_viscosity_runs_in_three_dimensions():
    """Delta-model spheres, alpha = 0.9, phi = 0.1, N = 600 (k_1 l ~ 0.45): eta / eta_0(T) within three error
    bars plus 15 % (the finite-k and first-Sonine margin at this k) of eta_bar_st (4.2) times the elastic
    Enskog factor; across seeds the run gives 1.07-1.30 against 1.228."""
    r = run_viscosity(0.9, 0.1, 600, 3, seed=3, modes=(1,), decays=64, samples_per_decay=6, equilibration=5,
                      blocks=4)
    assert r.dim == 3 and len(r.eta_k) == 1 and r.eta.err > 0
    assert abs(r.eta_bar.mean - r.theory["eta_enskog"]) < 3 * r.eta_bar.err + 0.15 * r.theory["eta_enskog"]


@pytest.mark.slow
def test_delta_model_viscosity_at_phi_005_beside_the_theory():
    """d = 2, alpha = 0.9, phi = 0.05, N = 2000, 200 decay times of the slowest of modes 1-3: eta / eta_0(T)
    within 3 error bars + 5 % of eta_bar_st (4.2) times the elastic Enskog factor (the precise run is
    scripts/md_validate.py viscosity)."""
    r = run_viscosity(0.9, 0.05, 2000, 2, seed=1, modes=(1, 2, 3), decays=200, equilibration=100)
    ref = r.theory["eta_enskog"]
    assert abs(r.eta_bar.mean - ref) < 3 * r.eta_bar.err + 0.05 * ref, (r.eta_bar, ref)
    assert r.eta_bar.err < 0.1 * ref


# ------------------------------------------------------------------------------------ command line
def test_cli_md_steady_json(md_cli, capsys):
    rc, out, err = md_cli(capsys, "md", "steady", "--alpha", "0.9", "--phi", "0.1", "--n", "150", "--samples", "32",
                          "--equil", "5", "--every", "0.5", "--blocks", "8", "--json", "--quiet")
    assert rc == 0, err
    d = json.loads(out)
    for k in ("T", "delta_star", "a2", "pressure", "chi"):
        assert set(d[k]) >= {"mean", "err"} and d[k]["err"] > 0, k
    assert d["record"]["command"] == "md steady" and d["theory"]["delta_star"] > 0


def test_cli_md_steady_resume_gives_the_uninterrupted_result(md_cli, capsys, tmp_path):
    args = ["md", "steady", "--alpha", "0.85", "--phi", "0.1", "--n", "120", "--samples", "40", "--equil", "5",
            "--every", "0.5", "--blocks", "8", "--json", "--quiet", "--seed", "9"]
    rc, out_full, _ = md_cli(capsys, *args)
    ck = tmp_path / "run.npz"
    assert run_steady(0.85, 0.1, 120, 2, seed=9, equilibration=5, samples=40, sample_every=0.5, blocks=8,
                      checkpoint=ck, checkpoint_every=5, _stop_after=20) is None
    rc2, out_res, _ = md_cli(capsys, *args, "--checkpoint", str(ck), "--resume")
    assert rc == rc2 == 0
    a, b = json.loads(out_full), json.loads(out_res)
    for d in (a, b):
        for k in ("wall_s", "events_per_s", "record"):
            d.pop(k)
    assert a == b


def test_cli_md_viscosity_and_init(md_cli, capsys, tmp_path):
    conf = tmp_path / "conf.npz"
    rc, out, err = md_cli(capsys, "md", "init", "--phi", "0.1", "--n", "200", "--out", str(conf), "--json")
    assert rc == 0, err and json.loads(out)["n"] == 200
    rc, out, err = md_cli(capsys, "md", "viscosity", "--alpha", "0.9", "--phi", "0.1", "--n", "200", "--modes", "1,2",
                          "--decays", "16", "--samples-per-decay", "4", "--blocks", "2", "--equil", "5",
                          "--config", str(conf), "--json", "--quiet", "--correlation", str(tmp_path / "c.csv"))
    assert rc == 0, err
    d = json.loads(out)
    assert len(d["eta_k"]) == 2 and set(d["eta"]) >= {"mean", "err"} and d["theory"]["eta"] > 0
    assert (tmp_path / "c.csv").read_text().startswith("t,C_k0,C_k1")


@pytest.mark.parametrize("argv,name", [
    (["md", "steady", "--alpha", "0.9", "--phi", "0.1", "--n", "100", "--delta", "0"], "delta"),
    (["md", "steady", "--alpha", "2", "--phi", "0.1", "--n", "100"], "alpha"),
    (["md", "steady", "--alpha", "0.9", "--phi", "0.1", "--n", "100", "--dim", "4"], "dim"),
    (["md", "steady", "--alpha", "0.9", "--phi", "0.1", "--n", "100", "--resume"], "checkpoint"),
    (["md", "viscosity", "--alpha", "0.9", "--phi", "0.1", "--n", "100", "--modes", "1,x"], "modes"),
    (["md", "init", "--phi", "0.9", "--n", "100", "--out", "x.npz"], "phi"),
])
def test_cli_md_bad_input_one_line_exit_2(md_cli, capsys, argv, name):
    rc, out, err = md_cli(capsys, *argv)
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("deltagas: error:") and name in lines[0]


def test_cli_md_collapse_is_a_clear_error(md_cli, capsys, monkeypatch):
    from deltagas.md import runs

    def collapse(**kw):
        from deltagas.md import EventDrivenMD

        e = EventDrivenMD([[5.0, 5.0], [6.5, 5.0], [8.0, 5.0]], [[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]], 20.0,
                          alpha=0.05)
        e.run(10.0)

    monkeypatch.setattr(runs, "run_steady", collapse)
    rc, out, err = md_cli(capsys, "md", "steady", "--alpha", "0.9", "--phi", "0.1", "--n", "100")
    assert rc == 2 and "inelastic collapse" in err and len(err.strip().splitlines()) == 1


def test_viscosity_defaults_are_consistent():
    """The default run length must give every block >= 8 decay times (run_viscosity refuses otherwise)."""
    from deltagas import config

    assert config.MD_VISC_DECAYS / config.MD_VISC_BLOCKS >= 8
    assert config.MD_VISC_DECAYS * config.MD_VISC_SAMPLES_PER_DECAY >= 2 * config.MD_VISC_BLOCKS
