"""The compiled DSMC kernel: the collision rule, the collision kernel, exact invariants, reproducibility,
and agreement in distribution with a brute-force Kac process (tests/naive_dsmc.py)."""

import math

import numpy as np
import pytest
from scipy import stats

from deltagas import steady_state
from deltagas.dsmc import _kernels as K
from deltagas.dsmc.observables import beta, energy_change_sum, frequency_constant
from deltagas.model import collide, energy_change

import naive_dsmc as nv


def gn_all(out):
    return out["gn"]


def _unit(rng, n, d):
    s = rng.normal(size=(n, d))
    return s / np.linalg.norm(s, axis=1, keepdims=True)


def test_scalar_collision_matches_model_collide(dim):
    rng = np.random.default_rng(11)
    v1, v2, s = rng.normal(size=(500, dim)), rng.normal(size=(500, dim)), _unit(rng, 500, dim)
    for alpha, delta in ((0.3, 0.0), (0.8, 0.7), (1.0, 0.0), (1.0, 2.0)):
        a, b, gn = K.collide_pairs_array(v1, v2, s, alpha, delta)
        ra, rb = collide(v1, v2, s, alpha, delta)
        np.testing.assert_allclose(a, ra, rtol=0, atol=1e-14)
        np.testing.assert_allclose(b, rb, rtol=0, atol=1e-14)
        np.testing.assert_allclose(gn, np.sum((v1 - v2) * s, axis=1), rtol=0, atol=1e-14)
        # momentum to round-off; energy change = (2.9)
        np.testing.assert_allclose(a + b, v1 + v2, rtol=0, atol=1e-14)
        de = 0.5 * np.sum(a * a + b * b - v1 * v1 - v2 * v2, axis=1)
        np.testing.assert_allclose(de, energy_change(v1, v2, s, alpha, delta), rtol=0, atol=1e-13)
        # outgoing normal relative speed for approaching pairs: alpha |g.s| + 2 Delta
        app = gn < 0
        np.testing.assert_allclose(np.sum((a - b) * s, axis=1)[app], alpha * np.abs(gn[app]) + 2 * delta,
                                   rtol=0, atol=1e-13)


def test_collision_vector_has_the_hard_sphere_kernel_density(dim):
    """s has density proportional to Theta(-g.s)|g.s|: in d = 2 sin(theta) is uniform on (-1, 1), in d = 3
    cos(theta)^2 is uniform on (0, 1) and the azimuth is uniform."""
    g = np.array([0.3, -1.1, 0.7][:dim])
    s = K.sample_sigma_array(g, 5, 40_000)
    ghat = g / np.linalg.norm(g)
    np.testing.assert_allclose(np.linalg.norm(s, axis=1), 1.0, atol=1e-13)
    c = -(s @ ghat)
    assert np.all(c > 0)  # approaching pairs only
    if dim == 2:
        perp = np.array([-ghat[1], ghat[0]])
        p = stats.kstest(s @ perp, stats.uniform(-1, 2).cdf).pvalue
    else:
        p = stats.kstest(c**2, stats.uniform(0, 1).cdf).pvalue
        e1 = np.cross(ghat, [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(ghat, e1)
        phi = np.arctan2(s @ e2, s @ e1)
        assert stats.kstest(phi, stats.uniform(-np.pi, 2 * np.pi).cdf).pvalue > 1e-3
    assert p > 1e-3
    # the same test rejects a wrong density (s uniform on the approaching hemisphere)
    u = np.random.default_rng(1).uniform(0, 1, 40_000)
    wrong = np.sin(np.pi * (u - 0.5)) if dim == 2 else u**2  # sin(theta) resp. cos(theta)^2 of a uniform s
    assert stats.kstest(wrong, stats.uniform(-1, 2).cdf if dim == 2 else stats.uniform(0, 1).cdf).pvalue < 1e-6


def _run_kernel(v, alpha, delta, n_steps, seed=1, dtau=0.5, dt_fixed=0.0, step0=0, batch=64, density=1.0,
                cache_bytes=2**21):
    R, N, d = v.shape
    pair_rate = density * beta(d) / (N - 1)
    nu_unit = frequency_constant(d) * density * math.sqrt(2.0)
    rec = np.zeros((R, n_steps, K.N_REC))
    K.homogeneous_chunk(v, seed, step0, n_steps, 0, alpha, delta, 1.0, pair_rate, nu_unit, dtau, dt_fixed, batch,
                        rec, cache_bytes)
    return rec


def test_cache_resident_and_prefetching_paths_draw_the_same_numbers(dim):
    """The two ways of drawing a batch of candidates (vectorised for cache-resident groups, prefetching for
    large ones) give bit-identical runs, for any batch length."""
    ref = _maxwell(2, 500, dim)
    runs = []
    for cache_bytes, batch in ((2**21, 64), (0, 64), (0, 7), (2**21, 1)):
        v = ref.copy()
        rec = _run_kernel(v, 0.8, 0.5, 6, cache_bytes=cache_bytes, batch=batch)
        runs.append((v, rec))
    for v, rec in runs[1:]:
        np.testing.assert_array_equal(v, runs[0][0])
        np.testing.assert_array_equal(rec, runs[0][1])
    assert runs[0][1][:, :, K.REC_NCOLL].sum() > 1000


def _maxwell(R, N, d, seed=3, temperature=1.0, kind=0):
    v = np.empty((R, N, d))
    K.init_velocities(v, seed, kind, 0)
    return v * math.sqrt(temperature)


def test_momentum_and_energy_balance_of_every_step(dim):
    """Momentum is conserved to round-off; the energy change of every step equals the sum of (2.9) over its
    collisions to round-off (the kernel applies exactly the rule whose energy change (2.9) is)."""
    v = _maxwell(2, 3000, dim)
    p0 = v.sum(axis=1)
    rec = _run_kernel(v, 0.6, 0.9, 40)
    final = np.zeros((2, K.N_REC))
    K.measure(v, final)
    np.testing.assert_allclose(v.sum(axis=1), p0, rtol=0, atol=1e-10)
    e = 0.5 * np.concatenate([rec[:, :, K.REC_SUM_V2], final[:, None, K.REC_SUM_V2]], axis=1)
    de = energy_change_sum(rec[:, :, K.REC_NCOLL], rec[:, :, K.REC_SUM_GN], rec[:, :, K.REC_SUM_GN2], 0.6, 0.9)
    np.testing.assert_allclose(np.diff(e, axis=1), de, rtol=0, atol=1e-9 * e.max())
    assert rec[:, :, K.REC_NCOLL].sum() > 10 * 3000
    # a strongly heating start (T far below T_st) forces majorant raises, which must keep the balance exact
    v = _maxwell(1, 500, dim, temperature=1e-4)
    rec = _run_kernel(v, 0.9, 1.0, 20, dtau=1.0)
    assert rec[:, :, K.REC_NRAISE].sum() > 0
    K.measure(v, final[:1])
    e = 0.5 * np.concatenate([rec[:, :, K.REC_SUM_V2], final[:1, None, K.REC_SUM_V2]], axis=1)
    de = energy_change_sum(rec[:, :, K.REC_NCOLL], rec[:, :, K.REC_SUM_GN], rec[:, :, K.REC_SUM_GN2], 0.9, 1.0)
    np.testing.assert_allclose(np.diff(e, axis=1), de, rtol=0, atol=1e-9 * e.max())


def test_bit_identical_whatever_the_chunking_batch_and_threads():
    import numba

    v_ref = _maxwell(2, 2000, 2)
    a = v_ref.copy()
    rec_a = _run_kernel(a, 0.7, 0.5, 12, seed=9)
    b = v_ref.copy()
    rec_b1 = _run_kernel(b, 0.7, 0.5, 5, seed=9, batch=1)
    rec_b2 = _run_kernel(b, 0.7, 0.5, 7, seed=9, step0=5, batch=17)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(rec_a, np.concatenate([rec_b1, rec_b2], axis=1))
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        c = v_ref.copy()
        _run_kernel(c, 0.7, 0.5, 12, seed=9)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(a, c)
    # another seed gives another run
    d = v_ref.copy()
    _run_kernel(d, 0.7, 0.5, 12, seed=10)
    assert not np.array_equal(a, d)


def test_elastic_gas_conserves_T_relaxes_to_maxwell_and_collides_at_the_boltzmann_rate(dim):
    """alpha = 1, Delta = 0 from a shell distribution (a2 = -2/(d+2)): T conserved to round-off, a2 -> 0, and
    collisions per particle and time = nu_E = c_d n sigma^(d-1) v0: 2 pi^(1/2) n sigma (T/m)^(1/2) for disks,
    4 pi^(1/2) n sigma^2 (T/m)^(1/2) for spheres."""
    from deltagas.dsmc.observables import sonine_coefficients

    n = 20_000
    v = _maxwell(2, n, dim, kind=1)
    rec = _run_kernel(v, 1.0, 0.0, 400)
    t = rec[:, :, K.REC_SUM_V2] / (n * dim)
    assert np.max(np.abs(t / t[:, :1] - 1.0)) < 1e-12
    a2, _ = sonine_coefficients(rec[:, :, K.REC_SUM_V2] / n, rec[:, :, K.REC_SUM_V4] / n, rec[:, :, K.REC_SUM_V6] / n, dim)
    assert abs(a2[0, 0] + 2 / (dim + 2)) < 1e-3  # (zero mean imposed after normalising: O(1/N))
    late = a2[:, 100:]
    assert abs(late.mean()) < 4 * late.std() / math.sqrt(late.size / 20) + 1e-3
    nu = 2 * rec[:, 100:, K.REC_NCOLL].sum() / (n * rec[:, 100:, K.REC_DT].sum())
    expected = (2 if dim == 2 else 4) * math.sqrt(math.pi) * math.sqrt(t.mean())  # n = sigma = m = 1
    n_coll = rec[:, 100:, K.REC_NCOLL].sum()
    assert abs(nu / expected - 1) < 5 / math.sqrt(n_coll) + 2e-4


@pytest.mark.parametrize("alpha,delta", [(0.5, 1.0), (1.0, 0.0)])
def test_kernel_agrees_in_distribution_with_a_brute_force_kac_process(dim, alpha, delta):
    """Both simulate the same N-particle Kac process (N = 20: finite-N effects are large, about 3 % in T_st,
    and identical in both).  Compared with error bars: the time-averaged temperature and kurtosis, the
    collision rate per particle, and the mean |g.s| and (g.s)^2 per collision."""
    n = 20
    rng = np.random.default_rng(7 + dim)
    t0 = steady_state(alpha, dim).temperature(delta) if delta > 0 else 1.0
    v = rng.normal(size=(n, dim))
    v -= v.mean(axis=0)
    v *= math.sqrt(t0 * n * dim / np.sum(v * v))  # exactly T0, as the kernel's initial state
    out = nv.kac_gillespie(v, alpha, delta, 20_000, rng)
    burn = 1000
    h = out["hold"][burn:]
    T_n, T_e = nv.time_weighted_blocks(out["T"][burn:], h, 20)
    k_n, k_e = nv.time_weighted_blocks(out["kurt"][burn:], h, 20)
    m = len(h) // 20
    rates = np.array([2 * m / (n * h[b * m:(b + 1) * m].sum()) for b in range(20)])
    rate_n, rate_e = rates.mean(), rates.std(ddof=1) / math.sqrt(20)
    gn = out["gn"][burn:]
    g1_n, g1_e = gn.mean(), gn.reshape(20, -1).mean(1).std(ddof=1) / math.sqrt(20)
    g2_n, g2_e = (gn**2).mean(), (gn**2).reshape(20, -1).mean(1).std(ddof=1) / math.sqrt(20)
    # the brute force's measured energy changes are (2.9)
    assert np.allclose(out["de"], delta**2 + alpha * delta * gn_all(out) - 0.25 * (1 - alpha**2) * gn_all(out) ** 2)
    # the compiled kernel: 8 replicas, fixed time step (samples at equal times are time averages)
    R = 8
    vk = _maxwell(R, n, dim, seed=4, temperature=t0)
    dt = 0.05 / (frequency_constant(dim) * math.sqrt(2 * t0))
    rec = _run_kernel(vk, alpha, delta, 100_000, seed=4, dt_fixed=dt)[:, 1000:]
    T_k = rec[:, :, K.REC_SUM_V2] / (n * dim)
    kurt_k = (rec[:, :, K.REC_SUM_V4] / n) / (rec[:, :, K.REC_SUM_V2] / n) ** 2
    ncoll = rec[:, :, K.REC_NCOLL].sum()
    rate_k = 2 * ncoll / (n * dt * rec.shape[1] * R)
    g1_k = rec[:, :, K.REC_SUM_GN].sum() / ncoll
    g2_k = rec[:, :, K.REC_SUM_GN2].sum() / ncoll
    # the kernel's own statistical errors (replica scatter)
    T_ke = T_k.mean(axis=1).std(ddof=1) / math.sqrt(R)
    for name, a, ea, b, eb in (("T", T_n, T_e, T_k.mean(), T_ke), ("kurtosis", k_n, k_e, kurt_k.mean(), 0.0),
                               ("rate", rate_n, rate_e, rate_k, 0.0), ("<|g.s|>", g1_n, g1_e, g1_k, 0.0),
                               ("<(g.s)^2>", g2_n, g2_e, g2_k, 0.0)):
        if name == "T" and delta == 0.0:
            continue  # the elastic gas keeps its initial energy: nothing to compare
        assert abs(a - b) < 4.5 * math.hypot(ea, eb) + 1e-12, (name, a, ea, b, eb)
    # the comparison is sharp enough to see a wrong pair rate (N instead of N - 1: 5 %)
    assert rate_e / rate_n < 0.012


def test_borrowed_views_share_the_data_shape_and_strides():
    """deltagas._borrow.borrow (the views the slab kernel passes to its per-cell calls): the same data, shape and
    strides, so a write through the view lands in the array, also for a view with strides."""
    from numba import njit

    from deltagas._borrow import borrow

    @njit
    def _fill(a, b):
        ba, bb = borrow(a), borrow(b)
        for i in range(ba.shape[0]):
            for j in range(ba.shape[1]):
                ba[i, j] = i + 10.0 * j
        bb[1:] = 7
        return ba.sum(), ba.strides[0], ba.shape

    a = np.zeros((5, 3))
    b = np.zeros(4, np.int64)
    s, stride, shape = _fill(a, b)
    assert s == a.sum() and stride == a.strides[0] and shape == a.shape
    assert np.array_equal(a, np.arange(5)[:, None] + 10.0 * np.arange(3)[None, :])
    assert b.tolist() == [0, 7, 7, 7]
    a[:] = -1.0
    _fill(a[::2], b)  # every other row: the strides are kept
    assert np.array_equal(a[2], [1.0, 11.0, 21.0]) and np.array_equal(a[4], [2.0, 12.0, 22.0])
    assert np.all(a[1::2] == -1.0)
