"""GSD trajectories of the slab DSMC: frames hold the run's state bit for bit and leave its numbers alone, an
interrupted and resumed run writes the frames of an uninterrupted one (none twice), the CLI options of
``dsmc viscosity``, and ``deltagas show`` draws such a file."""

import json
import shutil

import numpy as np
import pytest

gsd_fl = pytest.importorskip("gsd.fl")
gsd_hoomd = pytest.importorskip("gsd.hoomd")

from deltagas.cli import main  # noqa: E402
from deltagas.dsmc import shear_wave  # noqa: E402
from deltagas.dsmc.slab import SlabDSMC, Wave  # noqa: E402
from deltagas.particles import Observer  # noqa: E402
from deltagas.particles.show import show  # noqa: E402
from deltagas.particles.trajectory import SlabTrajectory, frame_count, metadata, read_frame  # noqa: E402


def _box(dim):
    return SlabDSMC(0.8, 0.7, dim, k_l=0.4, replicas=2, per_cell=12, seed=5, modes=3, cell=0.5)


class _Spy(Observer):
    """Copies of replica ``r`` at every multiple of ``stride`` (what the trajectory should hold)."""

    name = "spy"

    def __init__(self, stride, r):
        self.stride, self.r, self.seen = stride, r, {}

    def observe(self, state, step, sampling):
        self.seen[step] = (state.x[self.r].copy(), state.v[self.r].copy(), state.time)


def _steps(path):
    with gsd_hoomd.open(str(path)) as t:
        return [int(f.configuration.step) for f in t]


def _chunks(path):
    """Every chunk of every frame, as the file holds it."""
    with gsd_fl.open(str(path), "r") as f:
        names = f.find_matching_chunk_names("")
        return [{n: f.read_chunk(frame=i, name=n) for n in names if f.chunk_exists(frame=i, name=n)}
                for i in range(f.nframes)]


def _same_frames(a, b):
    ca, cb = _chunks(a), _chunks(b)
    assert len(ca) == len(cb)
    for fa, fb in zip(ca, cb):
        assert fa.keys() == fb.keys()
        for name in fa:
            assert np.array_equal(fa[name], fb[name]), name


def test_slab_frames_hold_the_run_state_bit_for_bit(tmp_path, dim):
    sched = [(10, Wave("transverse", 0.2, 1))]
    path = tmp_path / "slab.gsd"
    box = _box(dim)
    spy = _Spy(box.per, 1)
    got, st = box.run(50, sched, chunk_steps=20, observers=[SlabTrajectory(path, every=1.0, replica=1), spy])
    plain, _ = _box(dim).run(50, sched, chunk_steps=30)
    np.testing.assert_array_equal(got.rec, plain.rec)  # stopping for frames changes no number
    assert st.complete and _steps(path) == sorted(spy.seen) == [10, 20, 30, 40, 50]
    with gsd_hoomd.open(str(path)) as t:
        for f in t:
            x, v, time = spy.seen[f.configuration.step]
            L = box.length
            assert f.configuration.dimensions == dim and f.particles.N == box.n
            assert np.array_equal(f.particles.position[:, 0], x - 0.5 * L)  # bit for bit, HOOMD's centred box
            assert np.all(f.particles.position[:, 1:] == 0)
            assert np.array_equal(f.particles.velocity[:, :dim], v)
            assert f.log["deltagas/resolved_axes"][0] == 1 and f.log["deltagas/time"][0] == time
            w = v - v.mean(axis=0)
            assert f.log["deltagas/temperature"][0] == pytest.approx(box.mass * np.mean(np.sum(w * w, axis=1)) / dim)
    fr = read_frame(path, 2)
    assert fr.resolved_axes == 1 and fr.step == 30 and np.array_equal(fr.velocities, spy.seen[30][1])
    assert np.allclose(fr.positions[:, 0], spy.seen[30][0], rtol=0, atol=4e-15 * box.length)
    meta = metadata(path)
    assert meta["kind"] == "dsmc.slab" and meta["parameters"]["seed"] == 5 and meta["replica"] == 1
    assert meta["frame_every_steps"] == box.per and meta["frame_every_mean_free_times"] == pytest.approx(1.0)
    # the default: 100 frames over the run, rounded to whole sampling intervals (here one per interval)
    box = _box(dim)
    box.run(50, observers=[SlabTrajectory(tmp_path / "d.gsd")])
    assert _steps(tmp_path / "d.gsd") == [10, 20, 30, 40, 50]
    with pytest.raises(ValueError, match="replica"):
        _box(dim).run(10, observers=[SlabTrajectory(tmp_path / "r.gsd", replica=2)])


def test_interrupted_and_resumed_slab_run_writes_the_uninterrupted_frames(tmp_path):
    kw = dict(alpha=1.0, k_l=0.5, delta=0.0, replicas=3, kicks=2, seed=8, per_cell=10, chunk_steps=40)
    full = tmp_path / "full.gsd"
    ref = shear_wave(**kw, observers=[SlabTrajectory(full, every=2.0)])
    n_steps = ref.parameters["n_steps"]
    assert n_steps > 120 and _steps(full) == list(range(20, n_steps + 1, 20))
    part, ck = tmp_path / "part.gsd", tmp_path / "ck.npz"
    # stopped at step 80 (checkpoint), then it ran on to 120 (frames 100, 120 in the file) and the process died
    # before its checkpoint was saved: the resume starts from step 80 again
    shear_wave(**kw, checkpoint=ck, max_chunks=2, observers=[SlabTrajectory(part, every=2.0)])
    assert _steps(part) == [20, 40, 60, 80]
    shutil.copy(ck, tmp_path / "ck80.npz")
    shear_wave(**kw, checkpoint=ck, resume=True, max_chunks=1, observers=[SlabTrajectory(part, every=2.0)])
    assert _steps(part) == [20, 40, 60, 80, 100, 120]
    shutil.copy(tmp_path / "ck80.npz", ck)
    done = shear_wave(**{**kw, "chunk_steps": 70}, checkpoint=ck, resume=True,
                      observers=[SlabTrajectory(part, every=2.0)])
    assert _steps(part) == _steps(full)  # no step twice, none missing
    _same_frames(part, full)  # and every chunk bit for bit (the resumed run is bit-identical)
    np.testing.assert_array_equal(done.amplitude, ref.amplitude)
    # another interval is another file: refused, naming it
    shutil.copy(tmp_path / "ck80.npz", ck)
    with pytest.raises(ValueError, match="frame_every_steps"):
        shear_wave(**kw, checkpoint=ck, resume=True, observers=[SlabTrajectory(part, every=1.0)])


def test_dsmc_viscosity_trajectory_options_resume_and_show(tmp_path, capsys):
    base = ["dsmc", "viscosity", "--alpha", "1.0", "--k-l", "0.5", "--replicas", "3", "--kicks", "1",
            "--per-cell", "10", "--quiet", "--chunk-steps", "40", "--trajectory-every", "2"]
    full, part, ck = tmp_path / "full.gsd", tmp_path / "part.gsd", tmp_path / "ck.npz"
    assert main(base + ["--trajectory", str(full), "--json", "--out", str(tmp_path / "r.json")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["trajectory"]["frames"] == frame_count(full) > 2 and out["trajectory"]["bytes"] > 0
    assert json.loads((tmp_path / "r.json").read_text())["result"]["trajectory"]["path"] == str(full)
    assert main(base + ["--trajectory", str(part), "--checkpoint", str(ck), "--max-chunks", "1"]) == 0
    assert _steps(part) == [20, 40]
    assert main(base + ["--trajectory", str(part), "--checkpoint", str(ck), "--resume"]) == 0
    assert "trajectory: " in capsys.readouterr().out
    _same_frames(part, full)
    # the picture: phase space of the resolved frames
    res = show(full, out=tmp_path / "s.png")
    assert "phase space" in res["what"] and (tmp_path / "s.png").stat().st_size > 1000
    assert main(["show", str(full), "--frame", "1", "--out", str(tmp_path / "f1.png")]) == 0
    # one-line errors, exit status 2
    for argv, word in ((base, "trajectory-every needs --trajectory"),
                       (base[:5] + ["0.5", "0.4"] + base[6:] + ["--trajectory", str(tmp_path / "x.gsd")],
                        "single"),
                       (base + ["--trajectory", str(tmp_path / "y.gsd"), "--trajectory-every", "-1"], "every")):
        capsys.readouterr()
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert word in err and len(err.strip().splitlines()) == 1
