"""Shared simulation infrastructure: keyed random numbers, checkpoints, error bars."""

import json
import math

import numpy as np
import pytest

from deltagas import _rng
from deltagas.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from deltagas.stats import MeanErr, block_average, block_scan, combine


def test_keyed_uniforms_are_uniform_reproducible_and_independent():
    u = _rng.uniform_array(7, 3, 11, 200_000)
    assert u.min() >= 0 and u.max() < 1
    assert abs(u.mean() - 0.5) < 5 * math.sqrt(1 / 12 / u.size)
    assert abs(u.var() - 1 / 12) < 5e-3
    hist = np.histogram(u, bins=20, range=(0, 1))[0]
    chi2 = np.sum((hist - u.size / 20) ** 2 / (u.size / 20))
    assert chi2 < 50  # 19 degrees of freedom
    np.testing.assert_array_equal(u, _rng.uniform_array(7, 3, 11, 200_000))
    # neighbouring keys are uncorrelated
    for other in (_rng.uniform_array(8, 3, 11, 200_000), _rng.uniform_array(7, 4, 11, 200_000),
                  _rng.uniform_array(7, 3, 12, 200_000)):
        assert abs(np.corrcoef(u, other)[0, 1]) < 0.01
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 0.01
    # a value depends on its key only
    assert _rng.uniform(7, 3, 11, 5) == u[5]


def test_keyed_normals():
    z = np.array([_rng.normal_pair(1, 2, 3, i) for i in range(50_000)]).ravel()
    assert abs(z.mean()) < 0.02 and abs(z.std() - 1) < 0.02
    assert abs(np.mean(z**4) - 3) < 0.1


def test_checkpoint_round_trip_and_verification(tmp_path):
    p = tmp_path / "run.npz"
    state = {"v": np.arange(12.0).reshape(4, 3), "step": 17, "rng_counter": np.uint64(2**63 + 5)}
    save_checkpoint(p, "test.run", {"alpha": 0.9, "n": 100}, state, extra={"done": 3})
    got, header = load_checkpoint(p, "test.run", {"alpha": 0.9, "n": 100})
    np.testing.assert_array_equal(got["v"], state["v"])
    assert int(got["step"]) == 17 and int(got["rng_counter"]) == 2**63 + 5
    assert header["extra"] == {"done": 3} and header["version"]
    with pytest.raises(CheckpointError, match="alpha"):
        load_checkpoint(p, "test.run", {"alpha": 0.8, "n": 100})
    with pytest.raises(CheckpointError, match="kind|holds"):
        load_checkpoint(p, "other.run")
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "missing.npz")
    raw = p.read_bytes()
    (tmp_path / "trunc.npz").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(CheckpointError, match="corrupt|truncated"):
        load_checkpoint(tmp_path / "trunc.npz")
    np.save(tmp_path / "plain.npy", np.zeros(3))
    with pytest.raises(CheckpointError):
        load_checkpoint(tmp_path / "plain.npy")
    # flip one byte of the stored array data: the checksum catches it
    bad = bytearray(raw)
    i = raw.find(np.arange(12.0).tobytes()[8:16])
    bad[i] ^= 0xFF
    (tmp_path / "flip.npz").write_bytes(bytes(bad))
    with pytest.raises(CheckpointError):
        load_checkpoint(tmp_path / "flip.npz")
    assert isinstance(CheckpointError("x"), ValueError)


def test_block_average_error_bar_is_honest_for_a_correlated_series():
    rng = np.random.default_rng(3)
    phi, n = 0.9, 2**17
    x = np.empty(n)
    x[0] = 0
    e = rng.normal(size=n)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    r = block_average(x, 32)
    # exact standard error of the mean of an AR(1) series: sigma/sqrt(n) * sqrt((1+phi)/(1-phi))
    exact = math.sqrt(1 / (1 - phi**2)) / math.sqrt(n) * math.sqrt((1 + phi) / (1 - phi))
    assert 0.6 * exact < r.err < 1.5 * exact
    lengths, errs = block_scan(x)
    assert errs[-3] > 3 * errs[0]  # naive (length-1) errors underestimate
    assert f"{r:.3f}".count("+-") == 1
    with pytest.raises(ValueError, match="n_blocks"):
        block_average(x, 1)


def test_combine_replicas():
    c = combine([MeanErr(1.0, 0.1, 8), MeanErr(1.2, 0.1, 8)])
    assert c.mean == pytest.approx(1.1) and c.err == pytest.approx(0.1 / math.sqrt(2)) and c.n == 16
    assert json.loads(c.to_json())["mean"] == pytest.approx(1.1)
    # 2 sigma_combined apart each side: chi^2/dof = (1^2 + 1^2) / 1 = 2 -> error scaled by sqrt(2)
    c2 = combine([MeanErr(1.0, 0.1, 8), MeanErr(1.2, 0.1, 8)], inflate=True)
    assert c2.mean == pytest.approx(1.1) and c2.err == pytest.approx(0.1)
    # consistent estimates are not inflated
    c3 = combine([MeanErr(1.0, 0.1, 8), MeanErr(1.01, 0.1, 8)], inflate=True)
    assert c3.err == pytest.approx(0.1 / math.sqrt(2))


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_written_files_honour_the_umask(tmp_path, umask, mode):
    # every file the package writes goes through io.atomic_path: it must end with the mode a plain
    # open(path, "w") gives (0666 & ~umask), not mkstemp's private 0600
    import os
    import stat

    from deltagas.campaigns.store import Job, Store
    from deltagas.io import atomic_write_text, pyplot, save_figure, write_csv, write_json

    old = os.umask(umask)
    try:
        plain = tmp_path / "plain.txt"
        plain.write_text("x")
        files = [atomic_write_text(tmp_path / "a.txt", "x"), write_json(tmp_path / "b.json", {"a": 1}),
                 write_csv(tmp_path / "c.csv", ["a"], [[1.0]]),
                 tmp_path / "d.npz"]
        save_checkpoint(files[-1], "test", {"p": 1}, {"x": np.arange(3)})
        plt = pyplot()
        files += save_figure(plt.figure(), tmp_path / "e", formats=("png",))
        store = Store(tmp_path / "store")
        job = Job.make("test.echo", {"x": 1.0}, 0)
        files.append(store.write(job, {"value": 1}, {"wall_s": 0.0}))
        files.append(store.write_table())
    finally:
        os.umask(old)
    assert stat.S_IMODE(plain.stat().st_mode) == mode
    for f in files:
        assert stat.S_IMODE(os.stat(f).st_mode) == mode, f
