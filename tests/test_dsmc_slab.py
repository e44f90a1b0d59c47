"""The slab DSMC (deltagas.dsmc.slab): the compiled step against a slow obvious reference, the exact Fourier
book-keeping of the collisions, the probes, the waves, bit-identical runs and resumes; d = 2 and 3."""

import math

import numpy as np
import pytest

from deltagas.dsmc import _kernels as K
from deltagas.dsmc.observables import energy_change_sum
from deltagas.dsmc.slab import SlabDSMC, Wave


def _box(dim, **kw):
    base = dict(k_l=0.4, replicas=2, per_cell=12, seed=5, modes=3, cell=0.5)
    base.update(kw)
    return SlabDSMC(0.8, 0.7, dim, **base)


def _reference_step(box, x, v, step):
    """One step in plain NumPy around the compiled collisions of a cell: streaming, a stable sort by cell
    (np.argsort, kind="stable"), the cells one by one with their mean velocity and exact speed bound."""
    d = box.dim
    x = x.copy()
    v = v.copy()
    for r in range(x.shape[0]):
        xr = x[r] + v[r, :, 0] * box.dt_phys
        xr = np.mod(xr, box.length)
        xr[xr >= box.length] -= box.length
        cell = np.minimum((xr * (box.n_cells / box.length)).astype(np.int64), box.n_cells - 1)
        order = np.argsort(cell, kind="stable")
        xr, vr, cell = xr[order], np.ascontiguousarray(v[r][order]), cell[order]
        acc = np.zeros(K.N_ACC)
        bi, bj, bu = np.empty(box.batch, np.int64), np.empty(box.batch, np.int64), np.empty(3 * box.batch)
        for c in range(box.n_cells):
            idx = np.nonzero(cell == c)[0]
            if idx.size < 2:
                continue
            start = int(idx[0])
            w = np.zeros(3)
            w[:d] = vr[idx].sum(axis=0) / idx.size
            q = np.max(np.sum((vr[idx] - w[:d]) ** 2, axis=1))
            K.collide_group(vr, vr.reshape(-1), start, idx.size, d, w[0], w[1], w[2], math.sqrt(q) * (1 + 1e-12),
                            box.pair_rate, box.dt_phys, box.alpha, box.delta, box.seed, K.TAG_STRIDE * r, step, c,
                            bi, bj, bu, acc, xr, 0.0, 0.0, np.zeros((0, 2)), np.zeros((0, d + 2, 2)), 2**21)
        x[r], v[r] = xr, vr
    return x, v


def test_compiled_step_equals_the_slow_reference(dim):
    box = _box(dim, sample_every=0.1, dt=0.1)
    x, v = box.x.copy(), box.v.copy()
    for step in range(3):
        x, v = _reference_step(box, x, v, step)
    box.advance(3)
    np.testing.assert_array_equal(box.x, x)
    np.testing.assert_array_equal(box.v, v)


def _fourier(x, psi, k, m):
    return np.sum(psi * np.exp(-1j * m * k * x))


def test_probes_and_the_exact_book_keeping_of_the_collisions(dim):
    """Per step: the post-collision sums are the direct sums of the state; the collisions change the Fourier
    sums of the momentum by exactly the recorded transfer and those of the energy by transfer + source; the
    box's energy source is the sum of (2.9); momentum is conserved."""
    box = _box(dim, dt=0.2, sample_every=0.2)
    box.perturb(Wave("longitudinal", 0.2, 1))
    box.perturb(Wave("transverse", 0.2, 2))
    p0 = box.v.sum(axis=1)
    for _ in range(3):
        x0, v0 = box.x.copy(), box.v.copy()
        smp = box.advance(1)
        xs = np.mod(x0 + v0[:, :, 0] * box.dt_phys, box.length)  # streamed positions, pre-collision velocities
        for r in range(box.replicas):
            e0 = 0.5 * np.sum(v0[r] ** 2, axis=1)
            e1 = 0.5 * np.sum(box.v[r] ** 2, axis=1)
            for m in range(box.modes + 1):
                for a in range(dim):
                    direct = _fourier(box.x[r], box.v[r, :, a], box.k, m)
                    assert smp.sums("p", m, a)[r, 0] == pytest.approx(direct, rel=1e-11, abs=1e-9)
                    before = _fourier(xs[r], v0[r, :, a], box.k, m)
                    assert direct - before == pytest.approx(smp.sums("tp", m, a)[r, 0], rel=1e-9, abs=1e-9)
                before = _fourier(xs[r], e0, box.k, m)
                after = _fourier(box.x[r], e1, box.k, m)
                change = smp.sums("te", m)[r, 0] + smp.sums("src", m)[r, 0]
                assert after - before == pytest.approx(change, rel=1e-9, abs=1e-8)
                pre = _fourier(xs[r], e0 * v0[r, :, 0], box.k, m)
                assert smp.sums("pre_fe", m)[r, 0] == pytest.approx(pre, rel=1e-11, abs=1e-9)
            n_coll, sgn, sgn2 = (smp.scalar(c)[r, 0] for c in (K.SLAB_NCOLL, K.SLAB_SUM_GN, K.SLAB_SUM_GN2))
            assert smp.sums("src", 0)[r, 0].real == pytest.approx(
                energy_change_sum(n_coll, sgn, sgn2, box.alpha, box.delta), rel=1e-10)
            assert n_coll > 0 and abs(smp.sums("tp", 1, 0)[r, 0]) > 0
    np.testing.assert_allclose(box.v.sum(axis=1), p0, rtol=0, atol=1e-9)
    assert np.all((box.x >= 0) & (box.x < box.length))
    cells = np.floor(box.x * box.n_cells / box.length)
    assert np.all(np.diff(cells, axis=1) >= 0)  # sorted by cell after a step


def test_cache_resident_and_prefetching_paths_and_threads_give_the_same_run(dim):
    import numba

    from deltagas import config

    runs = []
    for cache_bytes, threads in ((2**21, 2), (0, 1)):
        box = _box(dim)
        old = config.DSMC_IN_CACHE_BYTES
        config.DSMC_IN_CACHE_BYTES = cache_bytes
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        try:
            smp = box.advance(box.steps(3))
        finally:
            config.DSMC_IN_CACHE_BYTES = old
            numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        runs.append((box.x, box.v, smp.rec))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)


def test_row_mean_is_numpys_mean_over_rows_bit_for_bit(dim):
    """The perturbations take the mean velocity by K.row_mean: it must be numpy's v.mean(axis=0) exactly."""
    rng = np.random.default_rng(7)
    for n in (1, 2, 7, 1000, 4099):
        for scale in (1e-3, 1.0, 1e4):
            v = rng.normal(size=(n, dim)) * scale + rng.normal(size=dim)
            assert K.row_mean(v).tobytes() == v.mean(axis=0).tobytes()


@pytest.mark.parametrize("kind", ["density", "temperature", "longitudinal"])
def test_quiet_waves_start_at_their_amplitude(dim, kind):
    box = _box(dim, per_cell=40, replicas=2)
    box.advance(box.steps(2))
    box.perturb(Wave(kind, 0.1, 1, True, alternate=True))
    f = box.probe().fields(1)
    want = {"density": "n", "temperature": "T", "longitudinal": "u"}[kind]
    for q in ("n", "T", "u"):
        got = f[q] if q != "u" else f["u"][0]
        target = np.array([0.05, -0.05]) if q == want else 0.0  # alternating signs
        if q == "u" and want == "u":  # u_x = A v0(T_ref) cos: in units of v0 of the box temperature
            target = target * np.sqrt(box.T_ref / f["T0"][:, 0])
        np.testing.assert_allclose(got[:, 0].real, target, atol=2e-3 if q == "T" else 1e-9)
        np.testing.assert_allclose(got[:, 0].imag, 0.0, atol=2e-3 if q == "T" else 1e-9)


def test_transverse_wave_and_fields_of_a_known_flow(dim):
    """u_y = A v0 sin(kx): the fields' transverse velocity is -i A/2 (in v0 of T_ref), the other modes stay."""
    box = _box(dim, per_cell=40)
    box.perturb(Wave("transverse", 0.2, 1))
    f = box.probe().fields(1)
    uy = f["u"][1][:, 0] * np.sqrt(f["T0"][:, 0] / box.T_ref)
    np.testing.assert_allclose(uy, -0.1j, atol=1e-12)
    assert f["k"] == pytest.approx(box.k / 1.0)


def test_runs_are_bit_identical_whatever_the_chunking_and_after_a_resume(tmp_path, dim):
    sched = [(10, Wave("temperature", 0.1, 1, True, True)), (30, Wave("density", 0.1, 1))]
    ref_box = _box(dim)
    ref, st = ref_box.run(50, sched, chunk_steps=20)
    assert st.complete and ref.rec.shape[1] == 50 // ref_box.per
    box = _box(dim)
    ck = tmp_path / "slab.npz"
    _, st = box.run(50, sched, chunk_steps=10, checkpoint=ck, max_chunks=2)  # stops at step 20 (after a wave)
    assert not st.complete and st.step == 20
    box2 = _box(dim)
    got, st = box2.run(50, sched, chunk_steps=30, checkpoint=ck, resume=True)
    assert st.complete
    np.testing.assert_array_equal(got.rec, ref.rec)
    np.testing.assert_array_equal(box2.v, ref_box.v)
    # another schedule is another run
    from deltagas.checkpoint import CheckpointError

    with pytest.raises(CheckpointError, match="schedule"):
        _box(dim).run(50, sched[:1], checkpoint=ck, resume=True)


@pytest.mark.parametrize("kw,name", [
    ({"alpha": 0.9, "delta": 0.0}, "delta"), ({"alpha": 1.0, "delta": 1.0}, "delta"), ({"alpha": 0.9, "dim": 4}, "dim"),
    ({"alpha": 0.9, "dt": 3.0}, "dt"), ({"alpha": 0.9, "cell": 5.0}, "cell"), ({"alpha": 0.9, "per_cell": 2}, "per_cell"),
    ({"alpha": 0.9, "k_l": 2.0}, "k_l"), ({"alpha": 0.9, "modes": 0}, "modes"), ({"alpha": 0.9, "k_l": 0.9, "cell": 1.0},
                                                                                   "cell"),
])
def test_bad_input(kw, name):
    with pytest.raises(ValueError, match=name):
        SlabDSMC(**kw)
    with pytest.raises(ValueError, match="kind"):
        Wave("sideways", 0.1)
    with pytest.raises(ValueError, match="amplitude"):
        Wave("density", 0.9)
    with pytest.raises(ValueError, match="mode"):
        Wave("density", 0.1, 0)


@pytest.mark.parametrize("kind, amplitude", [("temperature", 0.2), ("density", 0.1)])
def test_measured_heat_flux_closes_the_energy_balance_of_the_elastic_gas(dim, kind, amplitude):
    """Without an energy source, d(dT/T)/dt = -(2/d) i k (q + u_x) to first order in the wave, in the reduced
    units of the fields (the energy balance with e + p = (d+2)/2 n T): the change of the measured dT/T over
    every sample interval equals the trapezoidal integral of the measured heat flux (kinetic in the local
    rest frame + collisional transfer) and flow. Without q the ratio is 0.4-1.9; a heat flux 10 % off moves
    it by ~4 %. The density wave is the noisier one (the flow term dominates); at its amplitude 0.2 the
    O(A^2) terms push the ratio ~1.5 % above 1, hence 0.1."""
    box = SlabDSMC(1.0, 0.0, dim, k_l=0.3, cell=0.25, dt=0.05, sample_every=0.05, per_cell=40, replicas=16,
                   seed=11, modes=2)
    box.advance(box.steps(2))
    box.perturb(Wave(kind, amplitude, 1, True, alternate=True))
    f = box.advance(box.steps(12)).fields(1)
    sign = np.where(np.arange(box.replicas) % 2 == 0, 1.0, -1.0)[:, None]
    T, u = (f["T"] * sign).mean(axis=0), (f["u"][0] * sign).mean(axis=0)
    q = ((f["q_kin"] + f["q_col"]) * sign).mean(axis=0)
    t = f["t"] * np.sqrt(f["T0"].mean() / box.T_ref)  # 1/(n sigma^(d-1) v0) at the box temperature
    rhs = -(2.0 / dim) * 1j * f["k"] * (q + u)
    dT, integral = np.diff(T)[:-1], (0.5 * (rhs[1:] + rhs[:-1]) * np.diff(t))[:-1]  # the last transfer is not centred
    ratio = np.vdot(integral, dT).real / np.vdot(integral, integral).real
    tol, noise = (0.015, 0.06) if kind == "temperature" else (0.03, 0.2)
    assert ratio == pytest.approx(1.0, abs=tol)
    assert np.linalg.norm(dT - integral) < noise * np.linalg.norm(dT)
