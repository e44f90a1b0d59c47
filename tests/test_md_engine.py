"""Event-driven MD engines (neighbour lists, the default, and cell lists): the collision rule, exact
invariants, round-off robustness, the all-pairs reference (free-running, and event by event from a common
state), the collapse guard, state round trips."""

import functools
import math

import numpy as np
import pytest

from deltagas import config
from deltagas.model import collide, energy_change
from deltagas.md import (CellListMD, EventDrivenMD, InelasticCollapseError, NeighbourListMD, OverlapError,
                         random_configuration)
from deltagas.md import _kernels as K
from deltagas.md.engine import default_engine
from naive_md import NaiveMD, shadow_check

CASES = [(1.0, 0.0), (0.8, 0.3), (0.5, 1.0)]
ENGINES = ["lists", "cells"]


@pytest.fixture(params=ENGINES)
def eng(request):
    """One test body for both engines."""
    return request.param


def engine(n=200, phi=0.3, dim=2, alpha=1.0, delta=0.0, seed=1, melt=5, **kw):
    conf = random_configuration(n, phi, dim, seed=seed, melt=melt)
    return EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, **kw)


def run_collisions(e, n):
    """Advance until at least n more collisions happened."""
    target = e.n_collisions + n
    while e.n_collisions < target:
        e.run(events=max(100, 4 * (target - e.n_collisions)))


# ------------------------------------------------------------------------------------ contact time
def test_contact_time_is_the_smaller_root_of_the_contact_quadratic(dim):
    """The branch-free kernel against the obvious solution of |r + g tau| = sigma: inf for receding pairs
    and for approaching ones that miss, 0 for overlapping approaching pairs, else the smaller root, equal
    bit for bit to the same expression written with branches (the engines' trajectories depend on it)."""
    rng = np.random.default_rng(11)
    sig2, t = 1.0, 3.0
    kinds = {"receding": 0, "miss": 0, "overlap": 0, "hit": 0}
    for _ in range(4000):
        p, q = rng.normal(size=(2, 3)) * rng.choice([0.3, 1.0, 3.0])
        u, v = rng.normal(size=(2, 3)) * rng.uniform(0.01, 5.0)
        s = rng.normal(size=3) * rng.choice([0.0, 2.0])
        tl = t - rng.uniform(0.0, 0.5)
        if dim == 2:
            p[2] = q[2] = u[2] = v[2] = s[2] = 0.0
        tau, c = K.contact_time(t, *p, *u, *q, *v, tl, *s, sig2)
        r = (p - (q + v * (t - tl))) - s  # the pair vector at t, as the kernel forms it
        g = u - v
        b, g2 = float(r @ g), float(g @ g)
        assert c == pytest.approx(float(r @ r) - sig2, rel=1e-12, abs=1e-12)
        disc = b * b - g2 * c
        if b >= 0.0 or disc <= 0.0:
            kinds["receding" if b >= 0.0 else "miss"] += 1
            assert tau == math.inf
        elif c <= 0.0:
            kinds["overlap"] += 1
            assert tau == 0.0
        else:
            kinds["hit"] += 1
            assert tau == c / (-b + math.sqrt(disc))  # the branchy form, to the bit
            assert tau == pytest.approx((-b - math.sqrt(disc)) / g2, rel=1e-9)  # the textbook root
            assert float((r + g * tau) @ (r + g * tau)) == pytest.approx(sig2, rel=1e-9)
    assert min(kinds.values()) >= 50, kinds  # every case was met


# ------------------------------------------------------------------------------------ collision rule
@pytest.mark.parametrize("alpha,delta", CASES)
def test_scalar_collision_rule_is_the_model_rule(dim, alpha, delta):
    rng = np.random.default_rng(7)
    for _ in range(200):
        v1, v2 = rng.normal(size=(2, dim)) * rng.uniform(0.01, 5)
        s = rng.normal(size=dim)
        s /= np.linalg.norm(s)
        if np.dot(v1 - v2, s) > 0:
            s = -s  # approaching: g . sigma_hat < 0
        v1p, v2p, de = K.collide_scalar(v1, v2, s, alpha, delta, 2.5)
        w1, w2 = collide(v1, v2, s, alpha, delta)
        np.testing.assert_allclose(v1p, w1, rtol=0, atol=1e-13 * (1 + np.abs(v1).max()))
        np.testing.assert_allclose(v2p, w2, rtol=0, atol=1e-13 * (1 + np.abs(v2).max()))
        scale = 2.5 * (np.sum(v1**2) + np.sum(v2**2) + delta**2)
        assert abs(de - energy_change(v1, v2, s, alpha, delta, 2.5)) < 1e-12 * scale  # (2.9)
        gn = np.dot(v1 - v2, s)
        assert np.dot(v1p - v2p, s) == pytest.approx(alpha * abs(gn) + 2 * delta, rel=1e-12, abs=1e-13)


@pytest.mark.parametrize("alpha,delta", CASES)
def test_every_engine_collision_follows_the_rule_and_2_9(dim, alpha, delta, eng):
    """The logged collisions of a run: post velocities = model.collide, dE = (2.9), sigma_hat from particle
    2 to particle 1 with g . sigma_hat < 0 before and alpha |g_n| + 2 Delta (separating) after."""
    e = engine(150, 0.25, dim, alpha, delta, log_collisions=2000, engine=eng)
    run_collisions(e, 2000)
    L = e.collision_log()
    assert L["t"].size == 2000
    v1, v2, s = L["v1"], L["v2"], L["sigma_hat"]
    w1, w2 = collide(v1, v2, s, alpha, delta)
    np.testing.assert_allclose(L["v1p"], w1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(L["v2p"], w2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(L["dE"], energy_change(v1, v2, s, alpha, delta, e.mass), rtol=0, atol=1e-12)
    gn = np.sum((v1 - v2) * s, axis=1)
    assert np.all(gn < 0)
    np.testing.assert_allclose(np.sum((L["v1p"] - L["v2p"]) * s, axis=1), alpha * np.abs(gn) + 2 * delta,
                               rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(L["r"], e.sigma, rtol=1e-9)  # collisions happen at contact
    assert np.all(L["i"] < L["j"]) and np.all(np.diff(L["t"]) >= 0)


# ------------------------------------------------------------------------------------ invariants
@pytest.mark.parametrize("alpha,delta", CASES)
def test_momentum_conserved_energy_balance_exact(dim, alpha, delta, eng):
    e = engine(300, 0.3, dim, alpha, delta, engine=eng)
    p0 = e.momentum()
    k0 = e.kinetic_energy()
    de0 = e.energy_change
    e.run(events=40_000)
    vscale = math.sqrt(2 * k0 / e.n)
    assert np.abs(e.momentum() - p0).max() < 1e-12 * e.n * vscale
    # the kinetic energy changes exactly by the sum of the collisional changes (2.9)
    assert abs(e.kinetic_energy() - k0 - (e.energy_change - de0)) < 1e-11 * k0
    if alpha == 1.0 and delta == 0.0:
        assert abs(e.kinetic_energy() - k0) < 1e-12 * k0
        assert abs(e.energy_change) < 1e-12 * k0


def test_no_overlaps_and_the_switchable_check(dim, eng):
    e = engine(400, 0.45 if dim == 2 else 0.4, dim, 0.9, 0.2, check_overlaps=True, engine=eng)
    run_collisions(e, 40_000)
    r, _, _ = e.min_distance()
    assert r >= 1 - 1e-10 and e.min_contact >= 1 - 1e-10


@pytest.mark.slow
def test_no_overlaps_after_a_million_events(dim, eng):
    e = engine(2000, 0.45, dim, 0.8, 0.1, check_overlaps=True, engine=eng)
    e.run(events=1_000_000)
    assert e.min_distance()[0] >= 1 - 1e-10 and e.min_contact >= 1 - 1e-10


def test_overlap_check_catches_an_overlap(eng):
    e = engine(100, 0.2, 2, check_overlaps=True, engine=eng)
    e.R[1, :2] = e.R[0, :2] + [0.5, 0.0]  # corrupt the state behind the engine's back
    e.rebuild()
    with pytest.raises(OverlapError, match="particles 0 and 1"):
        e.assert_no_overlap()
    with pytest.raises(OverlapError, match="overlap"):
        e.run(events=10)


def test_overlapping_approaching_pair_collides_at_once(eng):
    """The defined behaviour at a round-off overlap: approaching -> collide now; receding -> left alone."""
    box = 10.0
    pos = np.array([[2.0, 2.0], [2.0 + 1 - 1e-12, 2.0]])
    e = EventDrivenMD(pos, [[1.0, 0.0], [-1.0, 0.0]], box, log_collisions=4, engine=eng)
    assert np.all(e._predicted_collisions() == 0.0)
    e.run(events=1)
    assert e.n_collisions == 1 and e.collision_log()["t"][0] == 0.0
    # receding: no collision now; they meet through the periodic image at t = 4 (the lists engine asked for a
    # shell of 9.5 sigma gets max_shell(10) = 3, and finds that image after its shell exits)
    e2 = EventDrivenMD(pos, [[-1.0, 0.0], [1.0, 0.0]], box, engine=eng, log_collisions=4,
                       **({"shell": 9.5} if eng == "lists" else {}))
    if eng != "lists":
        assert e2._predicted_collisions().min() == pytest.approx(4.0)  # only through the periodic image
    e2.run(3.9)
    assert e2.n_collisions == 0
    e2.run(0.2)
    assert e2.n_collisions == 1 and e2.collision_log()["t"][0] == pytest.approx(4.0)


# ------------------------------------------------------------------------------------ brute force
def _brute_force_configuration(dim):
    return random_configuration(50, 0.2, dim, seed=11, melt=3)


@functools.cache
def _brute_force_collisions(dim, alpha, delta):
    """The first 300 collisions (t, i, j) of the all-pairs all-images engine from the configuration of
    :func:`_brute_force_configuration`: they depend on neither the engine nor its cells, so the six cases
    of a (dim, alpha, delta) (two engines, three cell counts) share one run of the (slow, pure Python)
    reference."""
    conf = _brute_force_configuration(dim)
    ref = NaiveMD(conf.positions, conf.velocities, conf.box, alpha, delta).run(300)
    ref.setflags(write=False)
    return ref


@pytest.mark.parametrize("alpha,delta", [(1.0, 0.0), (0.7, 0.4)])
@pytest.mark.parametrize("ncells", [None, 2, 1])
def test_same_event_sequence_as_the_brute_force_engine(dim, alpha, delta, ncells, eng):
    """~50 particles, free-running: the engine and the all-pairs all-images engine collide the same pairs at
    the same times (to round-off, which chaos amplifies slowly); with 2 or 1 cells per axis the stencil
    visits a cell several times with different image shifts (and a neighbour list holds several images of
    one partner)."""
    conf = _brute_force_configuration(dim)
    cell_min = 1.0 if ncells is None else conf.box[0] / (ncells + 0.5)
    # a shell that leaves >= 3 lists engine cells per axis in the ncells=None case (the default shell may not)
    kw = {"shell": min(2.0, conf.box[0] / 3.01)} if eng == "lists" else {}
    e = EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, log_collisions=300, cell_min=cell_min,
                                         engine=eng, **kw)
    assert ncells is None and e.nc[:dim].min() >= 3 or np.all(e.nc[:dim] == ncells)
    ref = _brute_force_collisions(dim, alpha, delta)
    while e.n_collisions < 300:
        e.run(events=200)
    L = e.collision_log()
    assert np.array_equal(L["i"], ref[:, 1].astype(int)) and np.array_equal(L["j"], ref[:, 2].astype(int))
    rel = np.abs(L["t"] - ref[:, 0]) / (1.0 + ref[:, 0])
    # the two codes round differently and chaos amplifies it (~1e-13 after 100 collisions, 1e-7 - 1e-6 after
    # 300); the event-by-event check below has no such growth
    assert rel[:100].max() < 1e-10 and rel.max() < 1e-4


# ------------------------------------------------------------------------------------ collapse guard
def _three_in_a_row(alpha, delta, eng=None):
    pos = [[5.0, 5.0], [6.5, 5.0], [8.0, 5.0]]
    vel = [[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]]
    return EventDrivenMD(pos, vel, 20.0, alpha=alpha, delta=delta, engine=eng)


def test_inelastic_collapse_is_caught_with_a_clear_error(eng):
    """Three disks in a row with alpha below 7 - 4 sqrt(3) collapse (infinitely many collisions in finite
    time) when Delta = 0."""
    e = _three_in_a_row(0.05, 0.0, eng)
    with pytest.raises(InelasticCollapseError, match="inelastic collapse"):
        e.run(10.0)
    assert e.n_collisions >= config.MD_COLLAPSE_COUNT


def test_delta_prevents_collapse(eng):
    e = _three_in_a_row(0.05, 0.05, eng)
    e.run(10.0)
    assert 0 < e.n_collisions < 50 and e.time == pytest.approx(10.0)


# ------------------------------------------------------------------------------------ state, time, input
def test_state_round_trip_continues_bit_for_bit(dim, eng):
    a = engine(200, 0.3, dim, 0.8, 0.2, engine=eng)
    a.run(3.0)
    b = EventDrivenMD.from_state(a.state())
    assert type(b) is type(a)
    a.run(5.0)
    b.run(5.0)
    sa, sb = a.state(), b.state()
    assert sa.keys() == sb.keys()
    for k in sa:
        assert np.array_equal(sa[k], sb[k]), k


def test_engine_choice_and_old_states():
    """engine= picks the class (default: by density, :func:`default_engine`); a state without an engine code
    (written before there were two engines) is a cell engine's; a state of one engine cannot build the
    other."""
    classes = {"lists": NeighbourListMD, "cells": CellListMD}
    conf = random_configuration(60, 0.2, 2, seed=2, melt=1)
    assert type(EventDrivenMD.from_configuration(conf)) is classes[default_engine(0.2, 2)]
    for phi in (0.02, 0.3):  # either side of the crossover: the constructor goes by the density it is given
        dilute = random_configuration(60, phi, 2, seed=2, melt=1)
        assert type(EventDrivenMD.from_configuration(dilute)) is classes[default_engine(phi, 2)]
        assert type(EventDrivenMD.from_configuration(dilute, engine="auto")) is classes[default_engine(phi, 2)]
    assert type(EventDrivenMD(conf.positions, conf.velocities, conf.box, shell=2.5)) is NeighbourListMD
    c = EventDrivenMD.from_configuration(conf, engine="cells")
    assert type(c) is CellListMD and isinstance(c, EventDrivenMD)
    st = c.state()
    del st["engine"]
    assert type(EventDrivenMD.from_state(st)) is CellListMD
    with pytest.raises(ValueError, match="engine"):
        NeighbourListMD.from_state(c.state())
    with pytest.raises(ValueError, match="engine"):
        EventDrivenMD.from_configuration(conf, engine="verlet")


@pytest.mark.parametrize("dim", [2, 3])
def test_default_engine_by_density(dim, monkeypatch):
    """The default engine is the faster one at the densities measured with both engines in one run
    (docs/md.md, "Choice of engine"): lists wherever it was the faster one (with its dilute shells it won
    1.15-1.89x from phi = 0.005 in d = 2 and 1.33-1.72x from 0.02 in d = 3), cells below that (not
    measured there); the switch is at config.MD_LISTS_MIN_PHI; a tunable of one engine picks that engine;
    a fixed config.MD_ENGINE wins over the density."""
    monkeypatch.setattr(config, "MD_ENGINE", "auto")
    for phi in {2: (0.005, 0.01, 0.05, 0.1, 0.2), 3: (0.02, 0.05, 0.1, 0.25)}[dim]:
        assert default_engine(phi, dim) == "lists"
    assert default_engine(0.001, dim) == "cells"
    assert default_engine(0.45, dim) == "lists"
    thr = config.MD_LISTS_MIN_PHI[dim]
    assert default_engine(thr, dim) == "lists" and default_engine(thr * (1 - 1e-9), dim) == "cells"
    assert default_engine(0.001, dim, ["shell"]) == "lists"
    assert default_engine(0.45, dim, ["occupancy"]) == "cells"
    assert default_engine(0.001, dim, ["cell_min"]) == "cells"  # a tunable of both engines: by density
    monkeypatch.setattr(config, "MD_ENGINE", "lists")
    assert default_engine(0.001, dim) == "lists"


def test_clock_renormalisation_keeps_absolute_time(eng):
    e = engine(100, 0.2, 2, engine=eng)
    for _ in range(500):
        e.run(0.01)
    assert e.time == pytest.approx(5.0, rel=0, abs=1e-12)
    assert e.F[K.F_T] == 0.0 and np.all(e.R[:, K.TL] == 0.0)
    assert e.counters["renormalisations"] >= 500


def test_unwrapped_positions_follow_free_flight(eng):
    pos = np.array([[1.0, 1.0], [5.0, 2.5]])
    vel = np.array([[3.0, -0.5], [0.0, 0.0]])
    e = EventDrivenMD(pos, vel, [7.0, 8.0], engine=eng)
    e.run(10.0)  # particle 0 wraps four times in x and once in y, never closer than 1.5 to particle 1 in y
    np.testing.assert_allclose(e.unwrapped_positions()[0], pos[0] + 10.0 * vel[0], atol=1e-12)
    assert np.all((e.positions >= 0) & (e.positions < e.box))
    np.testing.assert_allclose(e.positions + e.images * e.box, e.unwrapped_positions(), rtol=0, atol=1e-12)
    assert e.n_collisions == 0


@pytest.mark.parametrize("kw,name", [
    (dict(box=1.5), "box"), (dict(alpha=0.0), "alpha"), (dict(delta=-1.0), "delta"), (dict(sigma=0.0), "sigma"),
    (dict(engine="lists", shell=1.0), "shell"), (dict(engine="lists", calendar="heap"), "calendar"),
    (dict(engine="lists", bucket_events=0.0), "bucket_events"), (dict(engine="cells", cell_min=0.5), "cell_min"),
    (dict(engine="cells", shell=2.0), "shell"), (dict(engine="lists", occupancy=1.0), "occupancy"),
])
def test_bad_input_names_the_parameter(kw, name):
    base = dict(positions=[[1.0, 1.0], [3.0, 3.0]], velocities=[[0.0, 0.0], [1.0, 0.0]], box=10.0)
    base.update(kw)
    with pytest.raises(ValueError, match=name):
        EventDrivenMD(**base)


def test_overlapping_input_is_rejected():
    with pytest.raises(ValueError, match="overlap"):
        EventDrivenMD([[1.0, 1.0], [1.5, 1.0]], [[0.0, 0.0], [0.0, 0.0]], 10.0)


# ------------------------------------------------------------------------------------ event by event
@pytest.mark.parametrize("alpha,delta", [(1.0, 0.0), (0.7, 0.4)])
def test_every_event_is_the_next_collision_of_the_all_pairs_reference(dim, alpha, delta):
    """From the engine's own state before each collision, the all-pairs all-images reference predicts the
    next colliding pair and time: the engine must collide that pair at that time (to round-off) and with
    the positions the reference streams to (two free-running codes separate exponentially; this checks
    every event of an arbitrarily long run).  Short version; 1e5 events with --slow."""
    r = shadow_check(dim, alpha, delta, collisions=400 if dim == 3 else 800)
    assert r["collisions"] >= 400 and r["exits"] > r["collisions"] // 2
    assert r["max_dt"] < 1e-10 and r["max_dx"] < 1e-10


def test_small_boxes_cap_the_shell_so_that_listed_pairs_keep_their_nearest_image(dim):
    """A listed pair stays within 2 r_list - sigma between rebuilds; the lists engine caps r_list so that this is
    below L/2 (:func:`deltagas.md.engine.max_shell`), whatever shell is asked for; large boxes keep theirs."""
    from deltagas.md import EventDrivenMD, random_configuration
    from deltagas.md.engine import max_shell

    small = random_configuration(30, 0.2, dim, seed=11, melt=3)
    e = EventDrivenMD.from_configuration(small, engine="lists", shell=4.0)
    L = float(small.box.min())
    assert e.shell == pytest.approx(max_shell(L)) and 2 * e.shell - 1 < L / 2 < 2 * 4.0 - 1
    big = random_configuration(2000, 0.2, dim, seed=11, melt=3)
    assert EventDrivenMD.from_configuration(big, engine="lists", shell=2.0).shell == 2.0


@pytest.mark.slow
@pytest.mark.parametrize("alpha,delta", [(1.0, 0.0), (0.9, 0.1), (0.7, 0.4)])
def test_every_event_of_1e5_is_the_next_collision_of_the_all_pairs_reference(dim, alpha, delta):
    r = shadow_check(dim, alpha, delta, events=100_000, n=30)
    assert r["events"] >= 100_000 and r["max_dt"] < 1e-10 and r["max_dx"] < 1e-10
