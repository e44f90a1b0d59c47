"""The neighbour-list engine's kernels against slow, obvious references: the bucketed calendar against a
dictionary, the lists against all pairs and images of shell centres, the shell-exit time against the
geometry, the Morton order against bit interleaving in Python, the calendars and the prefetch hint
against each other (same trajectory bit for bit), widening of full lists and cells."""

import itertools
import math

import numpy as np
import pytest

from deltagas.md import EventDrivenMD, NeighbourListMD, random_configuration
from deltagas.md import _nlist_kernels as L


def lists_engine(n=300, phi=0.3, dim=2, alpha=0.9, delta=0.2, seed=3, **kw):
    conf = random_configuration(n, phi, dim, seed=seed, melt=3)
    return EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine="lists", **kw)


# ------------------------------------------------------------------------------------ calendar
def _calendar(n, nb, bucket_events=4.0):
    HK = np.zeros(n + 1)
    HI = np.zeros(n + 1, dtype=np.int32)
    CQ = np.full((n, L.NQ), -1, dtype=np.int32)
    BH = np.full(nb + 1, -1, dtype=np.int32)
    F = np.zeros(L.NF_L)
    S = np.zeros(L.NS_L, dtype=np.int64)
    S[L.S_NB] = nb
    par = np.zeros(L.NPAR_L)
    par[L.P_BUCKET_EVENTS] = bucket_events
    return HK, HI, CQ, BH, F, S, par


def _check_walker(E, HK, HI, CQ, BH, F, S):
    """The calendar's hint walker, started afresh on a calendar that does not change, visits the next
    bucket's list, then the one after, node by node in list order, then waits at the last node; it
    changes nothing."""
    nb = S[L.S_NB]
    seq = []
    for b in (S[L.S_CB] + 1, S[L.S_CB] + 2):
        p = BH[b % nb]
        while p >= 0:
            seq.append(p)
            p = CQ[p, L.Q_NEXT]
    before = [a.copy() for a in (E, HK, HI, CQ, BH, F, S)]
    w, got = -1, []
    for _ in range(len(seq) + 3):
        w = L.cal_walk(w, E, CQ, BH, S)
        got.append(w)
    assert got == seq + [seq[-1]] * 3 if seq else got == [-1] * 3
    assert all(np.array_equal(a, b) for a, b in zip(before, (E, HK, HI, CQ, BH, F, S)))


@pytest.mark.parametrize("nb", [16, 1024])
def test_bucket_calendar_pops_in_time_order_like_a_dictionary(nb):
    """Random schedule / reschedule / unschedule (some events far beyond the bucket ring, some never):
    the calendar's earliest event is always the reference's minimum and it holds the same events.  With
    16 buckets most events live in the overflow list and are redistributed at every wrap.  The hint
    walker, stepped once per event, stays in the next two buckets' lists."""
    rng = np.random.default_rng(5)
    n = 400
    HK, HI, CQ, BH, F, S, par = _calendar(n, nb)
    E = np.zeros((n, L.NEV))
    E[:, L.EV_T] = rng.exponential(1.0, n)
    E[rng.random(n) < 0.05, L.EV_T] = np.inf
    L.cal_build(0.0, E, HK, HI, CQ, BH, F, S, par)
    ref = {i: E[i, L.EV_T] for i in range(n) if np.isfinite(E[i, L.EV_T])}
    t = 0.0
    w = -1
    for step in range(6000):
        assert S[L.S_NCAL] == len(ref)
        if step % 500 == 0:
            _check_walker(E, HK, HI, CQ, BH, F, S)
        w = L.cal_walk(w, E, CQ, BH, S)  # the running walker: always a node of the next two buckets
        assert w == -1 or CQ[w, L.Q_WHERE] in ((S[L.S_CB] + 1) % nb, (S[L.S_CB] + 2) % nb)
        i = L.cal_top(E, HK, HI, CQ, BH, F, S)
        if not ref:
            assert i == -1
            break
        k = min(ref, key=ref.get)
        assert i == k and HK[1] == ref[k]
        t = ref.pop(k)
        L._pop(False, HK, HI, CQ, S)
        # its next event: soon, late (overflow) or never
        u = rng.random()
        E[i, L.EV_T] = t + (rng.exponential(1.0) if u < 0.9 else 50.0 * rng.random() if u < 0.97 else np.inf)
        L._reschedule(i, False, np.zeros((2, 2)), E, HK, HI, CQ, BH, F, S)
        if np.isfinite(E[i, L.EV_T]):
            ref[i] = E[i, L.EV_T]
        # someone else's event moves (a collision partner's) or disappears
        j = int(rng.integers(n))
        E[j, L.EV_T] = t + rng.exponential(2.0) if rng.random() < 0.9 else np.inf
        L._reschedule(j, False, np.zeros((2, 2)), E, HK, HI, CQ, BH, F, S)
        ref.pop(j, None)
        if np.isfinite(E[j, L.EV_T]):
            ref[j] = E[j, L.EV_T]
    assert S[L.S_OVERFLOW] > 0 and S[L.S_ADVANCE] > 100
    # only a few events, all far beyond the ring: the calendar jumps to them instead of stepping there
    far = {int(i): t + 1e7 * (k + 1) for k, i in enumerate(rng.choice(n, 5, replace=False))}
    for i in range(n):
        E[i, L.EV_T] = far.get(i, np.inf)
        L._reschedule(i, False, np.zeros((2, 2)), E, HK, HI, CQ, BH, F, S)
    adv = S[L.S_ADVANCE]
    for i in sorted(far, key=far.get):
        assert L.cal_top(E, HK, HI, CQ, BH, F, S) == i and HK[1] == far[i]
        L._pop(False, HK, HI, CQ, S)
    assert L.cal_top(E, HK, HI, CQ, BH, F, S) == -1
    assert S[L.S_JUMPS] >= 5 and S[L.S_ADVANCE] - adv < 5 * nb


def test_calendars_and_the_prefetch_hint_change_nothing(dim):
    """The tournament tree and Paul's buckets, at any bucket width, pop the same events (times are
    distinct), and prefetching is only a hint: the runs are the same trajectory bit for bit."""
    conf = random_configuration(400, 0.3, dim, seed=4, melt=2)
    runs = []
    for kw in ({"prefetch": True}, {"calendar": "tree"}, {"prefetch": False}, {"bucket_events": 2.0},
               {"bucket_events": 8.0}):
        e = EventDrivenMD.from_configuration(conf, alpha=0.8, delta=0.3, engine="lists", **kw)
        e.run(events=40_000)
        runs.append(e)
    assert [e._ipar[L.I_PREFETCH] for e in runs[:3]] == [1, 0, 0]  # this small system: no hints by default
    for e in runs[1:]:
        assert np.array_equal(e.positions, runs[0].positions) and np.array_equal(e.velocities, runs[0].velocities)
        assert e.counters["collisions"] == runs[0].counters["collisions"]
    assert runs[0].counters["bucket_advances"] > 0


def test_hints_follow_the_arrays_against_the_cache(dim, monkeypatch, tmp_path):
    """prefetch "auto" (the default) hints only when the engine's arrays exceed the fraction of the
    last-level cache set for the dimension; True / False force it, on a restored state too; other values
    are refused.  The cache size is read from sysfs, the largest data or unified cache, with a default
    where it cannot be."""
    from deltagas import _prefetch, config
    from deltagas.md import engine as md_engine

    conf = random_configuration(300, 0.3, dim, seed=4, melt=1)
    e = EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists")
    assert 0 < e.nbytes < 1 << 20 and e._ipar[L.I_PREFETCH] == 0
    other = 5 - dim
    monkeypatch.setattr(md_engine, "last_level_cache_bytes", lambda: 2 * e.nbytes)
    monkeypatch.setattr(config, "MD_PREFETCH_CACHE_FRACTION", {dim: 0.55, other: 0.01})
    assert EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists")._ipar[L.I_PREFETCH] == 0
    monkeypatch.setattr(config, "MD_PREFETCH_CACHE_FRACTION", {dim: 0.45, other: 0.99})
    f = EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists")
    assert f._ipar[L.I_PREFETCH] == 1 and EventDrivenMD.from_state(e.state())._ipar[L.I_PREFETCH] == 1
    assert EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists",
                                            prefetch=False)._ipar[L.I_PREFETCH] == 0
    monkeypatch.setattr(config, "MD_PREFETCH", True)
    assert EventDrivenMD.from_state(e.state())._ipar[L.I_PREFETCH] == 1
    with pytest.raises(ValueError, match="prefetch"):
        EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists", prefetch="sometimes")
    # the cache size from a sysfs-like tree: the largest non-instruction cache; the default without one
    for name, kind, size in (("index0", "Data", "48K"), ("index1", "Instruction", "64M"), ("index3", "Unified", "32M")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "type").write_text(kind + "\n")
        (tmp_path / name / "size").write_text(size + "\n")
    assert _prefetch.last_level_cache_bytes(str(tmp_path)) == 32 << 20
    assert _prefetch.last_level_cache_bytes(str(tmp_path / "none")) == _prefetch.DEFAULT_CACHE_BYTES


# ------------------------------------------------------------------------------------ neighbour lists
def reference_lists(e):
    """Every (partner slot, image offset) whose shell centre is within r_list of each slot's centre: all
    pairs, all 3^d images."""
    d = e.dim
    c = e.E[:, L.CX:L.CX + d]
    rl2 = e._par[L.P_RLIST2]
    out = [set() for _ in range(e.n)]
    for o in itertools.product((-1, 0, 1), repeat=d):
        diff = c[:, None, :] - (c[None, :, :] + np.array(o) * e.box)
        close = np.sum(diff * diff, axis=-1) < rl2
        np.fill_diagonal(close, False)
        for i, k in zip(*np.nonzero(close)):
            out[i].add((int(k), o))
    return out


def engine_lists(e):
    d = e.dim
    out = []
    for i in range(e.n):
        s = set()
        for q in range(1, e.NB[i, 0] + 1):
            k, code = int(e.NB[i, q]) >> L.CODE_SHIFT, int(e.NB[i, q]) & L.CODE_MASK
            o = (code % 3 - 1, code // 3 % 3 - 1, code // 9 - 1)
            assert d == 3 or o[2] == 0
            s.add((k, o[:d]))
        assert len(s) == e.NB[i, 0]  # no entry twice
        out.append(s)
    return out


def assert_lists_exact(e):
    """The lists are exactly the reference's, every particle is inside its shell, the cells hold every
    centre once, in its cell."""
    assert engine_lists(e) == reference_lists(e)
    d = e.dim
    disp = np.linalg.norm(e.R[:, :d] - e.E[:, L.CX:L.CX + d], axis=1)
    assert disp.max() <= e._par[L.P_SHELL] * (1 + 1e-9)
    seen = []
    for c in range(e.CN.size):
        for s in range(e.CN[c]):
            k = int(e.CP[c, s, 3])
            assert e.I[k, L.I_CID] == c and np.array_equal(e.CP[c, s, :3], e.E[k, L.CX:L.CZ + 1])
            seen.append(k)
    assert sorted(seen) == list(range(e.n))


@pytest.mark.parametrize("phi,shell,ncells", [(0.3, None, None), (0.05, 3.0, None), (0.2, None, 2), (0.2, None, 1)])
def test_lists_are_all_pairs_within_r_list_after_many_rebuilds(dim, phi, shell, ncells):
    """After construction and after thousands of shell exits (and re-sorts), each list holds exactly the
    particles (and periodic images: with 1 or 2 cells per axis several images of one partner) whose
    shell centres are closer than r_list."""
    conf = random_configuration(120 if dim == 2 else 200, phi, dim, seed=7, melt=2)
    kw = {} if shell is None else {"shell": shell}
    if ncells is not None:
        kw["cell_min"] = conf.box[0] / (ncells + 0.5)
        kw["shell"] = min(conf.box[0] / (ncells + 0.5), 2.5)
    e = EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists", **kw)
    assert ncells is None or np.all(e.nc[:dim] == ncells)
    assert_lists_exact(e)
    for _ in range(4):
        e.run(events=3000)
        assert_lists_exact(e)
    assert e.counters["exits"] > 3000 and e.counters["sorts"] >= 1


@pytest.mark.parametrize("ncells", [None, 2])
def test_candidate_scan_matches_all_pairs_and_counts_past_a_full_buffer(dim, ncells):
    """The cell scan of a list rebuild (:func:`collect`) at arbitrary points: the entries it keeps are
    exactly the centres (and images) within r_list of the point, the particle itself left out; with a
    buffer too short it still counts them all and stores the first ones of the full scan unchanged (the
    buffer's last slot is scratch)."""
    conf = random_configuration(150 if dim == 2 else 200, 0.3, dim, seed=5, melt=2)
    kw = {} if ncells is None else {"cell_min": conf.box[0] / (ncells + 0.5),
                                    "shell": min(conf.box[0] / (ncells + 0.5), 2.5)}
    e = EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists", **kw)
    d, rl2 = e.dim, e._par[L.P_RLIST2]
    c = e.E[:, L.CX:L.CX + d]
    rng = np.random.default_rng(4)
    for i in rng.choice(e.n, 25, replace=False):
        p = np.zeros(3)
        p[:d] = rng.uniform(0.0, 1.0, d) * e.box
        cell = np.minimum((p / e._clen).astype(np.int64), e.nc - 1)
        want = set()
        for o in itertools.product((-1, 0, 1), repeat=d):
            diff = p[:d] - (c + np.array(o) * e.box)
            for k in np.nonzero(np.sum(diff * diff, axis=1) < rl2)[0]:
                if k != i:
                    want.add((int(k), o))
        TMP = np.full(4 * e.NB.shape[1] + 1, -7, dtype=np.int32)
        m = L.collect(i, p[0], p[1], p[2], cell[0], cell[1], cell[2], e.CP, e.CN, e._box3, e.nc, e._offs, rl2,
                      TMP)
        got = {(int(x) >> L.CODE_SHIFT, tuple((int(x) & L.CODE_MASK) // 3 ** a % 3 - 1 for a in range(d)))
               for x in TMP[:m]}
        assert m == len(want) and got == want
        if m >= 2:
            short = np.full(m - 1, -7, dtype=np.int32)  # room for m - 2 entries and the scratch slot
            assert L.collect(i, p[0], p[1], p[2], cell[0], cell[1], cell[2], e.CP, e.CN, e._box3, e.nc, e._offs,
                             rl2, short) == m
            assert np.array_equal(short[:m - 2], TMP[:m - 2])


def test_shell_exit_time_is_where_the_particle_reaches_the_shell(dim):
    rng = np.random.default_rng(2)
    R = np.zeros((200, L.NEV))
    E = np.zeros((200, L.NEV))
    delta = 0.3
    for i in range(200):
        d = rng.normal(size=dim)
        R[i, :dim] = d / np.linalg.norm(d) * delta * rng.random() + 5.0
        E[i, L.CX:L.CX + dim] = 5.0
        R[i, 3:3 + dim] = rng.normal(size=dim) * rng.uniform(0.01, 10.0)
        tau = L.exit_time(i, R, E, delta**2)
        x = R[i, :dim] + tau * R[i, 3:3 + dim]
        assert np.linalg.norm(x - 5.0) == pytest.approx(delta, rel=1e-12)
        v = R[i, 3:3 + dim]
        assert np.dot(x - 5.0, v) > 0  # leaving, not entering
    R[0, 3:6] = 0.0
    assert L.exit_time(0, R, E, delta**2) == np.inf


def test_morton_order_interleaves_the_cell_bits(dim):
    rng = np.random.default_rng(1)
    I = np.zeros((500, L.NI), dtype=np.int32)
    I[:, L.I_CX:L.I_CX + dim] = rng.integers(0, 1 << 9, size=(500, dim))
    keys = L.morton_keys(I, dim)
    for q in range(500):
        ref = 0
        for b in range(9):
            for a in range(dim):
                ref |= ((int(I[q, L.I_CX + a]) >> b) & 1) << (dim * b + a)
        assert keys[q] == ref


def test_sorting_renumbers_without_changing_the_state(dim):
    """A re-sort permutes the storage: by original number the positions, velocities, centres and lists
    (as sets of original numbers and images) are the same, and the calendar is rebuilt consistently."""
    e = lists_engine(300, 0.3, dim)
    e.run(events=2000)
    before = (e.positions, e.velocities, engine_lists(e), e.ident.copy())

    def by_id(lists, ident):
        return {int(ident[i]): {(int(ident[k]), o) for k, o in s} for i, s in enumerate(lists)}

    L.sort_particles(e.R, e.E, e.I, e.NB, e.CP, e.CN, dim)
    L.renormalise(0.0, e.R, e.E, e.T, e.HK, e.HI, e.CQ, e.BH, e._par, e._ipar, e.F, e.S)
    assert not np.array_equal(e.ident, before[3])  # really permuted
    assert np.array_equal(e.positions, before[0]) and np.array_equal(e.velocities, before[1])
    assert by_id(engine_lists(e), e.ident) == by_id(before[2], before[3])
    assert_lists_exact(e)
    keys = L.morton_keys(e.I, dim)
    assert np.all(np.diff(keys) >= 0)
    e.run(events=2000)
    assert_lists_exact(e)


def test_full_lists_and_cells_are_widened(dim):
    """Start with lists and cells too small for the run: the engine widens them (state unchanged), the
    lists stay exact, the physics is the same as with room to spare (same collisions to round-off)."""
    conf = random_configuration(200, 0.35 if dim == 2 else 0.3, dim, seed=9, melt=2)
    big = EventDrivenMD.from_configuration(conf, engine="lists", log_collisions=300)
    small = EventDrivenMD.from_configuration(conf, engine="lists", log_collisions=300)
    longest = int(small.NB[:, 0].max())
    small.NB = np.ascontiguousarray(small.NB[:, :longest + 1])
    most = int(small.CN.max())
    small.CP = np.ascontiguousarray(small.CP[:, :most])
    for e in (big, small):
        while e.n_collisions < 300 or e is small and e.n_events < 300_000 and (
                small.CP.shape[1] == most or small.NB.shape[1] == longest + 1):
            e.run(events=1000)
    assert small.NB.shape[1] > longest + 1 and small.CP.shape[1] > most
    assert_lists_exact(small)
    a, b = big.collision_log(), small.collision_log()
    assert np.array_equal(a["i"], b["i"]) and np.array_equal(a["j"], b["j"])
    np.testing.assert_allclose(a["t"], b["t"], rtol=1e-9)


def test_shell_is_reduced_to_fit_small_boxes():
    from deltagas.md.engine import max_shell

    e = NeighbourListMD([[0.5, 0.5], [1.75, 1.75]], [[1.0, 0.0], [0.0, 1.0]], 2.5, shell=4.0)
    assert math.isclose(e.shell, max_shell(2.5), rel_tol=1e-6) and 2 * e.shell - 1 < 2.5 / 2
    e.run(10.0)
    assert e.min_distance()[0] >= 1.0 - 1e-10


def test_new_centre_leads_the_point_along_the_velocity_and_wraps_with_the_particle(dim):
    """The centre of a rebuilt shell: the point moved ``ahead`` along the direction of motion, wrapped into
    the box, with the image change that shifts the particle into the centre's frame; the point itself
    when ``ahead`` = 0 or the particle is at rest."""
    rng = np.random.default_rng(8)
    box = np.array([7.0, 5.0, 6.0 if dim == 3 else 1.0])
    for _ in range(300):
        p = np.zeros(3)
        v = np.zeros(3)
        p[:dim] = rng.uniform(-0.6, 0.6, dim) + rng.choice([0.0, 1.0], dim) * box[:dim]  # near the faces
        v[:dim] = rng.normal(size=dim) * rng.uniform(0.01, 10.0)
        ahead = rng.uniform(0.0, 0.5)
        c = np.array(L.new_centre(*p, *v, ahead, box))
        want = p + ahead * v / np.linalg.norm(v)
        image = np.floor(want / box)
        assert np.array_equal(c[3:], image)
        np.testing.assert_allclose(c[:3], want - image * box, rtol=0, atol=1e-14)
        assert np.all(c[:dim] >= 0.0) and np.all(c[:dim] < box[:dim])
        centred = p - np.floor(p / box) * box
        assert np.array_equal(np.array(L.new_centre(*p, *v, 0.0, box))[:3], centred)
        assert np.array_equal(np.array(L.new_centre(*p, 0.0, 0.0, 0.0, ahead, box))[:3], centred)


def test_a_leading_centre_gives_fewer_exits_and_the_same_collisions(dim):
    """With the centre ahead the particle crosses more of its shell before it leaves: fewer shell exits per
    collision for the same lists (a random flight of free path ~sigma and shell half-width delta gives
    about a quarter to a third fewer at a lead of 0.8 delta), and the same collisions (pair by pair, to
    round-off, until chaos separates the two runs) as the centred shell."""
    conf = random_configuration(400, 0.2 if dim == 2 else 0.25, dim, seed=4, melt=2)
    runs = {a: EventDrivenMD.from_configuration(conf, alpha=0.9, delta=0.2, engine="lists", ahead=a,
                                                log_collisions=400) for a in (0.0, 0.8)}
    for e in runs.values():
        e.run(events=20_000)
        assert_lists_exact(e)
    rate = {a: e.counters["exits"] / e.counters["collisions"] for a, e in runs.items()}
    assert rate[0.8] < 0.85 * rate[0.0]
    a, b = runs[0.0].collision_log(), runs[0.8].collision_log()
    assert np.array_equal(a["i"], b["i"]) and np.array_equal(a["j"], b["j"])
    np.testing.assert_allclose(a["t"], b["t"], rtol=1e-9)


def test_a_state_saved_before_the_lead_resumes_centred_and_a_bad_lead_is_refused():
    e = lists_engine(200, 0.3, 2, ahead=0.0)
    e.run(events=2000)
    st = e.state()
    st["par_lists"] = st["par_lists"][:3]  # the layout of a state written before the lead existed
    old = EventDrivenMD.from_state(st)
    e.run(events=3000)
    old.run(events=3000)
    assert np.array_equal(old.positions, e.positions) and np.array_equal(old.velocities, e.velocities)
    assert old._par[L.P_AHEAD] == 0.0
    for bad in (-0.1, 1.0):
        with pytest.raises(ValueError, match="ahead"):
            lists_engine(50, 0.3, 2, ahead=bad)
