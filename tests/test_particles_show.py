"""``deltagas show``: GSD frames, MD checkpoints and configurations, DSMC checkpoints, hydro fields; one-line
errors; a 10^5-particle frame in under 5 s (--slow)."""

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gsd.hoomd")

from deltagas.cli import main  # noqa: E402
from deltagas.md import random_configuration, run_steady  # noqa: E402
from deltagas.particles.show import load, show  # noqa: E402
from deltagas.particles.trajectory import MDTrajectory, TrajectoryWriter  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _png(path):
    return Path(path).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_show_a_trajectory_frame_both_views(tmp_path, dim):
    path = tmp_path / "t.gsd"
    run_steady(0.9, 0.25, 300, dim, seed=1, equilibration=2, samples=32, sample_every=0.5, blocks=8,
               observers=[MDTrajectory(path, every=2.0)])
    out = show(path, frame=2, out=tmp_path / "a.png")
    assert out["kind"] == "particles" and _png(out["files"][0]) and "300" in out["what"]
    out = show(path, out=tmp_path / "b", view="projection", color="speed")  # no suffix: PNG and PDF
    assert [Path(f).suffix for f in out["files"]] == [".png", ".pdf"]
    assert Path(out["files"][1]).read_bytes()[:4] == b"%PDF"
    if dim == 3:
        s = show(path, out=tmp_path / "c.png", view="slice", z=1.0)
        assert "slice z = 1" in s["what"]


def test_show_md_checkpoint_configuration_and_dsmc_checkpoint(tmp_path):
    from deltagas.dsmc import steady

    ck = tmp_path / "md.npz"
    run_steady(0.9, 0.2, 200, 2, seed=1, equilibration=2, samples=32, sample_every=0.5, blocks=8, checkpoint=ck)
    kind, frame = load(ck)
    assert kind == "particles" and frame.n == 200 and frame.run["kind"] == "md.steady"
    assert _png(show(ck, out=tmp_path / "m.png")["files"][0])
    conf = tmp_path / "conf.npz"
    random_configuration(150, 0.3, 3, seed=2).save(conf)
    assert load(conf)[1].dim == 3 and _png(show(conf, out=tmp_path / "c.png")["files"][0])
    dk = tmp_path / "dsmc.npz"
    steady(0.9, 2, n=1000, replicas=2, t_equil=2.0, t_run=10.0, n_blocks=2, checkpoint=dk, threads=1)
    out = show(dk, out=tmp_path / "v.png")
    assert out["kind"] == "velocities" and _png(out["files"][0])


def test_show_hydro_fields_file_and_folder(tmp_path):
    from deltagas.hydro import HydroSolver

    cfg = {"model": {"alpha": 0.9, "dim": 2}, "domain": {"cells": [16], "length": [16.0]},
           "initial": {"waves": [{"kind": "shear", "mode": [1], "amplitude": 1e-3}]},
           "time": {"t_end": 2.0, "output_every": 1.0}}
    HydroSolver(cfg).run(tmp_path / "h")
    files = sorted((tmp_path / "h").glob("fields_*.npz"))
    assert len(files) == 3
    out = show(files[0], out=tmp_path / "f.png")
    assert out["kind"] == "fields" and _png(out["files"][0])
    out = show(tmp_path / "h", frame=-1, out=tmp_path / "g.png")
    assert "t = 2" in out["what"]


def test_resolved_frames_round_trip_and_show_as_phase_space(tmp_path):
    """Frames of a run resolved along x only (the inhomogeneous DSMC) through the public writer."""
    from deltagas.particles.trajectory import read_frame

    rng = np.random.default_rng(3)
    x, v = rng.uniform(0, 50.0, 4000), rng.normal(size=(4000, 3))
    v[:, 1] += 0.3 * np.sin(2 * np.pi * x / 50.0)
    p = tmp_path / "slab.gsd"
    with TrajectoryWriter.create(p, 3, {"kind": "dsmc.slab", "parameters": {"seed": 1}}) as w:
        w.write_resolved(7, x, v, 50.0, time=1.5)
    f = read_frame(p)
    assert f.resolved_axes == 1 and np.array_equal(f.velocities, v) and np.allclose(f.positions[:, 0], x, atol=1e-12)
    assert np.allclose(f.positions[:, 1:], 25.0)
    out = show(p, out=tmp_path / "s.png")
    assert "phase space" in out["what"] and _png(out["files"][0])


def test_show_cli_and_one_line_errors(tmp_path, capsys):
    p = tmp_path / "t.gsd"
    rng = np.random.default_rng(0)
    with TrajectoryWriter.create(p, 2, {"kind": "test"}) as w:
        w.write(1, rng.uniform(0, 20, (100, 2)), rng.normal(size=(100, 2)), np.full(2, 20.0))
    assert main(["show", str(p), "--out", str(tmp_path / "x.png"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["files"] == [str(tmp_path / "x.png")]
    for argv, word in ((["show", str(tmp_path / "none.gsd")], "does not exist"),
                       (["show", str(p), "--frame", "5"], "frame"),
                       (["show", str(tmp_path)], "fields")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert word in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_show_renders_a_100000_particle_frame_in_under_5_s(tmp_path):
    n, L = 100_000, 512.0
    rng = np.random.default_rng(1)
    p = tmp_path / "big.gsd"
    with TrajectoryWriter.create(p, 2, {"kind": "test"}) as w:
        w.write(1, rng.uniform(0, L, (n, 2)), rng.normal(size=(n, 2)), np.full(2, L))
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "deltagas", "show", str(p), "--out", str(tmp_path / "big.png")],
                         cwd=tmp_path, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
                         capture_output=True, text=True)
    wall = time.perf_counter() - t0
    assert out.returncode == 0, out.stderr
    assert wall < 5.0, wall  # the whole command: start-up, reading, drawing, writing
