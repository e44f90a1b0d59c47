"""GSD trajectories: round trips bit for bit, the MD observer, interrupted and resumed runs without duplicate
frames (also after a SIGKILL), refusing another run's file, and a clear error without gsd."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

gsd_hoomd = pytest.importorskip("gsd.hoomd")
freud = pytest.importorskip("freud")

from deltagas.md import run_steady  # noqa: E402
from deltagas.particles import Observer  # noqa: E402
from deltagas.particles.trajectory import (MDTrajectory, TrajectoryWriter, frame_count, metadata,  # noqa: E402
                                           read_frame)

ROOT = Path(__file__).resolve().parents[1]
SMALL = dict(equilibration=4, samples=48, sample_every=0.5, blocks=8)


def _state(rng, n, dim, L):
    return rng.uniform(0, L, (n, dim)), rng.normal(size=(n, dim)), rng.integers(-3, 4, (n, dim))


def test_writer_round_trip_bit_for_bit(tmp_path, dim):
    rng = np.random.default_rng(dim)
    n, L = 500, 17.3
    box = np.full(dim, L)
    frames = [_state(rng, n, dim, L) for _ in range(3)]
    path = tmp_path / "t.gsd"
    with TrajectoryWriter.create(path, dim, {"kind": "test", "parameters": {"seed": 5}}) as w:
        for k, (p, v, im) in enumerate(frames):
            w.write(10 * (k + 1), p, v, box, sigma=1.0, mass=2.0, images=im, time=0.5 * k)
    with gsd_hoomd.open(str(path)) as traj:  # gsd's own reader
        assert len(traj) == 3
        for k, f in enumerate(traj):
            p, v, im = frames[k]
            assert f.configuration.step == 10 * (k + 1) and f.configuration.dimensions == dim
            assert np.array_equal(f.configuration.box[:dim], box.astype(np.float32)) and (dim == 3 or f.configuration.box[2] == 0)
            assert np.array_equal(f.log["deltagas/box"], box)  # the exact sides
            assert f.particles.position.dtype == np.float64
            assert np.array_equal(f.particles.position[:, :dim], p - 0.5 * box)  # bit for bit, HOOMD's centred box
            assert np.array_equal(f.particles.velocity[:, :dim], v)
            assert np.array_equal(f.particles.image[:, :dim], im)
            assert np.all(f.particles.position[:, :dim] >= -L / 2) and np.all(f.particles.position[:, :dim] < L / 2)
            assert f.particles.mass[0] == 2.0 and f.particles.types == ["disk" if dim == 2 else "sphere"]
    fr = read_frame(path, 1)
    assert np.array_equal(fr.box, box) and np.array_equal(fr.velocities, frames[1][1])
    assert np.allclose(fr.positions, frames[1][0], rtol=0, atol=4e-15 * L)  # x - L/2 + L/2: one rounding
    assert fr.step == 20 and fr.time == 0.5 and fr.run["parameters"] == {"seed": 5} and fr.run["dim"] == dim
    assert metadata(path)["version"] and frame_count(path) == 3
    # single precision: the same numbers rounded once
    w = TrajectoryWriter.create(tmp_path / "s.gsd", dim, {"kind": "test"}, precision="single")
    w.write(1, frames[0][0], frames[0][1], box)
    w.close()
    with gsd_hoomd.open(str(tmp_path / "s.gsd")) as traj:
        f = traj[0]
        assert f.particles.velocity.dtype == np.float32
        assert np.array_equal(f.particles.velocity[:, :dim], frames[0][1].astype(np.float32))
    with pytest.raises(ValueError, match="step must increase"):
        with TrajectoryWriter.create(tmp_path / "u.gsd", dim, {}) as w:
            w.write(2, *frames[0][:2], box)
            w.write(2, *frames[0][:2], box)


class _Spy(Observer):
    """Keeps copies of the engine state at given steps (what the trajectory should hold)."""

    name = "spy"

    def __init__(self, stride, steps=None):
        self.stride, self.steps, self.seen = stride, steps, {}

    def observe(self, engine, step, sampling):
        if step % self.stride == 0 and (self.steps is None or step in self.steps):
            self.seen[step] = (engine.positions.copy(), engine.velocities.copy(), engine.images.copy())


def test_md_trajectory_holds_the_engine_state_and_opens_in_freud(tmp_path, dim):
    path = tmp_path / "md.gsd"
    traj = MDTrajectory(path, every=1.0)  # every 1 collision per particle = 2 steps of 0.5
    spy = _Spy(2)
    res = run_steady(0.9, 0.2, 256, dim, seed=2, observers=[traj, spy], **SMALL)
    plain = run_steady(0.9, 0.2, 256, dim, seed=2, **SMALL)
    assert res.as_dict() | {"wall_s": 0, "events_per_s": 0} == plain.as_dict() | {"wall_s": 0, "events_per_s": 0}
    steps = sorted(spy.seen)
    assert frame_count(path) == len(steps) == (8 + 48) // 2
    with gsd_hoomd.open(str(path)) as t:
        for f, s in zip(t, steps):
            p, v, im = spy.seen[s]
            assert f.configuration.step == s
            assert np.array_equal(f.particles.position[:, :dim], p - 0.5 * f.log["deltagas/box"])
            assert np.array_equal(f.particles.velocity[:, :dim], v)
            assert np.array_equal(f.particles.image[:, :dim], im)
        last = t[-1]
        rdf = freud.density.RDF(bins=40, r_max=4.0)
        rdf.compute(system=last)  # freud reads the frame as it is
        assert rdf.rdf[: int(0.99 / 0.1)].max() == 0  # no pair closer than sigma
        assert 0.7 < rdf.rdf[-10:].mean() < 1.3
    meta = metadata(path)
    assert meta["kind"] == "md.steady" and meta["parameters"]["seed"] == 2 and meta["frame_every_steps"] == 2


def _steps(path):
    with gsd_hoomd.open(str(path)) as t:
        return [int(f.configuration.step) for f in t]


def test_interrupted_and_resumed_trajectory_has_no_duplicate_frames(tmp_path):
    kw = dict(alpha=0.8, phi=0.15, n=150, dim=2, seed=4, **SMALL)
    full = tmp_path / "full.gsd"
    run_steady(**kw, observers=[MDTrajectory(full, every=0.5)])
    ck, part = tmp_path / "ck.npz", tmp_path / "part.gsd"
    # killed after 30 steps; the last checkpoint was at step 28, frames 29 and 30 are already in the file
    assert run_steady(**kw, checkpoint=ck, checkpoint_every=7, _stop_after=30,
                      observers=[MDTrajectory(part, every=0.5)]) is None
    assert _steps(part) == list(range(1, 31))  # readable, every frame so far
    run_steady(**kw, checkpoint=ck, checkpoint_every=7, resume=True, observers=[MDTrajectory(part, every=0.5)])
    assert _steps(part) == _steps(full) == list(range(1, 8 + 48 + 1))  # no step twice, none missing
    with gsd_hoomd.open(str(full)) as a, gsd_hoomd.open(str(part)) as b:
        for fa, fb in zip(a, b):  # the resumed run is bit-identical, so are its frames
            assert np.array_equal(fa.particles.position, fb.particles.position)
            assert np.array_equal(fa.particles.velocity, fb.particles.velocity)
    # another run (other seed) refuses to continue this file, naming the parameter
    with pytest.raises(ValueError, match="seed"):
        TrajectoryWriter.resume(part, 2, {"kind": "md.steady", "parameters": dict(metadata(part)["parameters"], seed=9),
                                          "frame_every_steps": 1}, 10)


def test_killed_run_leaves_a_readable_file_and_resumes_without_duplicates(tmp_path):
    """A real SIGKILL in the middle of a CLI run."""
    gsd, ck = tmp_path / "k.gsd", tmp_path / "k.npz"
    args = [sys.executable, "-m", "deltagas", "md", "steady", "--alpha", "0.9", "--phi", "0.2", "--n", "400",
            "--samples", "800", "--every", "0.25", "--equil", "2", "--blocks", "8", "--quiet", "--json",
            "--checkpoint", str(ck), "--checkpoint-every", "50", "--trajectory", str(gsd), "--trajectory-every", "0.25"]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(args, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while time.time() - t0 < 240 and proc.poll() is None:
            time.sleep(0.1)
            try:
                if ck.exists() and gsd.exists() and frame_count(gsd) >= 60:
                    break
            except (OSError, RuntimeError, ValueError):  # caught mid-write: look again
                pass
        assert proc.poll() is None, "the run ended before it could be killed"
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
    killed = _steps(gsd)
    assert killed == list(range(1, len(killed) + 1)) and len(killed) >= 60  # readable, in order
    out = subprocess.run(args + ["--resume"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert _steps(gsd) == list(range(1, 8 + 800 + 1))
    assert json.loads(out.stdout)["trajectory"]["frames"] == 808


def test_trajectory_options_are_checked_and_gsd_is_optional(monkeypatch, tmp_path):
    with pytest.raises(ValueError, match="every"):
        MDTrajectory(tmp_path / "x.gsd", every=-1)
    with pytest.raises(ValueError, match="precision"):
        MDTrajectory(tmp_path / "x.gsd", precision="half")
    monkeypatch.setitem(sys.modules, "gsd", None)  # as if gsd were not installed
    monkeypatch.setitem(sys.modules, "gsd.hoomd", None)
    with pytest.raises(ValueError, match="'gsd' is needed"):
        MDTrajectory(tmp_path / "x.gsd")
    from deltagas.cli import main

    assert main(["md", "steady", "--alpha", "0.9", "--phi", "0.1", "--n", "100", "--trajectory",
                 str(tmp_path / "x.gsd"), "--quiet"]) == 2


@pytest.mark.slow
def test_a_100000_particle_run_with_100_frames(tmp_path):
    """The target: 10^5 disks, 100 frames, read back bit for bit by gsd, opened by freud, drawn in < 5 s."""
    path = tmp_path / "big.gsd"
    spy = _Spy(1, steps={1, 50, 100})
    run_steady(0.9, 0.25, 100_000, 2, seed=1, equilibration=0, samples=100, sample_every=1.0, blocks=4,
               observers=[MDTrajectory(path, every=1.0), spy])
    with gsd_hoomd.open(str(path)) as t:
        assert len(t) == 100
        for s, (p, v, im) in spy.seen.items():
            f = t[s - 1]
            assert f.configuration.step == s and f.particles.N == 100_000
            assert np.array_equal(f.particles.position[:, :2], p - 0.5 * f.log["deltagas/box"])
            assert np.array_equal(f.particles.velocity[:, :2], v) and np.array_equal(f.particles.image[:, :2], im)
        rdf = freud.density.RDF(bins=50, r_max=5.0)
        # 50 bins of 0.1 sigma: the first ten lie inside the contact distance
        rdf.compute(system=t[-1])
        assert rdf.rdf[:10].max() == 0 and 0.9 < rdf.rdf[-10:].mean() < 1.1
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "deltagas", "show", str(path), "--out", str(tmp_path / "big.png")],
                         cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert time.perf_counter() - t0 < 5.0
