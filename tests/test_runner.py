"""The one runner of long runs (deltagas.runner): chunks, checkpoints, interrupts, resume, accounting."""

import numpy as np
import pytest

from deltagas import _rng
from deltagas.checkpoint import CheckpointError, load_checkpoint
from deltagas.runner import BufferedArrays, run, run_arrays

N_STEPS = 40


def _walk(boom_at=None):
    """A keyed random walk of 5 walkers advanced in place (a stand-in for a kernel); records per step.
    ``boom_at``: raise KeyboardInterrupt in the middle of the step with that number, after the walkers were
    half moved (an interrupt inside a chunk)."""

    def init():
        return {"x": np.zeros(5), "rec": np.zeros((N_STEPS, 5))}

    def advance(a, step0, n):
        for s in range(step0, step0 + n):
            for i in range(5):
                if s == boom_at and i == 3:
                    raise KeyboardInterrupt
                a["x"][i] += _rng.uniform(7, 1, s, i) - 0.5
            a["rec"][s] = a["x"]

    return init, advance


def _run(tmp_path=None, chunk=3, boom_at=None, **kw):
    init, advance = _walk(boom_at)
    return run_arrays("test.walk", {"seed": 7}, N_STEPS, chunk, init, advance, ("x",), **kw)


def test_chunking_does_not_change_the_result():
    ref, st = _run(chunk=1)
    assert st.complete and st.step == N_STEPS and st.chunks == N_STEPS
    for c in (3, 7, 100):
        got, _ = _run(chunk=c)
        np.testing.assert_array_equal(got["rec"], ref["rec"])


def test_stop_and_resume_is_bit_identical_and_accumulates_wall_time(tmp_path):
    ref, _ = _run()
    ck = tmp_path / "ck.npz"
    part, st = _run(checkpoint=ck, max_chunks=4)
    assert not st.complete and st.step == 12 and st.chunks == 4
    header = load_checkpoint(ck)[1]
    assert header["extra"]["step"] == 12 and header["extra"]["chunks"] == 4 and not header["extra"]["complete"]
    done, st2 = _run(checkpoint=ck, resume=True, chunk=5)  # another chunk length
    assert st2.complete and st2.resumed_from == 12 and st2.wall_s >= header["extra"]["wall_s"]
    np.testing.assert_array_equal(done["rec"], ref["rec"])
    np.testing.assert_array_equal(done["x"], ref["x"])
    assert load_checkpoint(ck)[1]["extra"]["complete"]


def test_an_interrupt_inside_a_chunk_loses_only_that_chunk(tmp_path, capsys):
    ref, _ = _run()
    ck = tmp_path / "ck.npz"
    with pytest.raises(KeyboardInterrupt):
        _run(checkpoint=ck, boom_at=20)  # chunks of 3: 18..20 is in progress, x half moved
    assert "interrupted at step 18 of 40" in capsys.readouterr().err
    state, header = load_checkpoint(ck, "test.walk", {"seed": 7})
    assert int(state["_step"]) == 18 and header["extra"]["step"] == 18
    np.testing.assert_array_equal(state["x"], ref["rec"][17])  # the consistent state after step 17
    done, _ = _run(checkpoint=ck, resume=True)
    np.testing.assert_array_equal(done["rec"], ref["rec"])


def test_an_interrupt_from_the_callback_and_periodic_saves(tmp_path):
    ref, _ = _run()
    ck = tmp_path / "ck.npz"
    seen = []

    def cb(pos, total):
        seen.append(pos)
        if pos >= 30:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _run(checkpoint=ck, callback=cb, on_interrupt_message=False)
    assert seen == list(range(3, 31, 3)) and load_checkpoint(ck)[1]["extra"]["step"] == 30
    done, _ = _run(checkpoint=ck, resume=True)
    np.testing.assert_array_equal(done["rec"], ref["rec"])


def test_every_chunks_counts_the_whole_run_and_kill_skips_the_final_save(tmp_path):
    ck = tmp_path / "ck.npz"
    _, st = _run(checkpoint=ck, every_chunks=4, kill_after=6)  # saves after chunk 4 (step 12), killed at 18
    assert not st.complete and load_checkpoint(ck)[1]["extra"]["step"] == 12
    _, st = _run(checkpoint=ck, resume=True, every_chunks=4, kill_after=5)  # chunks 5..9: save after 8 (step 24)
    assert load_checkpoint(ck)[1]["extra"]["chunks"] == 8 and load_checkpoint(ck)[1]["extra"]["step"] == 24


def test_resume_refusals(tmp_path):
    ck = tmp_path / "ck.npz"
    _run(checkpoint=ck, max_chunks=1)
    init, advance = _walk()
    with pytest.raises(CheckpointError, match="seed"):
        run_arrays("test.walk", {"seed": 8}, N_STEPS, 3, init, advance, ("x",), checkpoint=ck, resume=True)
    with pytest.raises(CheckpointError, match="holds"):
        run_arrays("test.other", {"seed": 7}, N_STEPS, 3, init, advance, ("x",), checkpoint=ck, resume=True)
    with pytest.raises(CheckpointError, match="does not exist"):
        _run(checkpoint=tmp_path / "missing.npz", resume=True)
    with pytest.raises(ValueError, match="checkpoint"):
        _run(resume=True)
    with pytest.raises(ValueError, match="chunk_steps"):
        BufferedArrays("test.walk", {}, N_STEPS, 0, init, advance, ("x",))
    # a checkpoint whose arrays do not fit the run
    bad = BufferedArrays("test.walk", {"seed": 7}, N_STEPS, 3, lambda: {"x": np.zeros(6), "rec": np.zeros((N_STEPS, 5))},
                         advance, ("x",))
    with pytest.raises(CheckpointError, match="'x'"):
        run(bad, checkpoint=ck, resume=True)


def test_a_stepper_with_another_unit_and_lazy_snapshots(tmp_path):
    """Any object with the Stepper methods: progress in simulated time, a snapshot made lazily."""

    class Clock:
        kind, parameters, total = "test.clock", {"dt": 0.25}, 2.0

        def __init__(self):
            self.position, self.log = 0.0, []

        def done(self):
            return self.position >= self.total - 1e-12

        def advance_chunk(self):
            self.position += 0.25
            self.log.append(self.position)

        def snapshot(self):
            n, pos = len(self.log), self.position
            return lambda: {"t": np.array(pos), "log": np.array(self.log[:n])}

        def restore(self, state):
            self.position, self.log = float(state["t"]), list(state["log"])

    ck = tmp_path / "ck.npz"
    c = Clock()
    st = run(c, checkpoint=ck, max_chunks=3, unit="tau")
    assert st.position == 0.75 and not st.complete
    c2 = Clock()
    st = run(c2, checkpoint=ck, resume=True)
    assert st.complete and c2.log == [0.25 * i for i in range(1, 9)]
