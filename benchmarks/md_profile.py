"""Where the neighbour-list MD engine (``engine="lists"``) spends its time per collision.

    python benchmarks/md_profile.py                        # the target rows of md_throughput.py --quick
    python benchmarks/md_profile.py --dims 3 --sizes 32000 --phis 0.25 --models elastic --shell 2.0

For one configuration the engine is warmed up and timed over ``--events`` events as in
``benchmarks/md_throughput.py`` (the total: CPU seconds per collision), and its counters give how many times
each kind of work is done per collision.  Then each kernel of the event loop is timed in isolation on
copies of the warmed-up state, for every particle once, in a random order (as the event loop visits them:
its cache misses are included; ``order=slot`` rows visit them in storage order, for the miss-free cost):

* ``predict``: a particle's next event from scratch (its list gathered, every contact time, the two
  slots, its shell exit); done for both partners of each collision and for stale events not promoted;
* ``exit``: a shell exit, the list rebuilt around the particle's position (cells scanned, partners'
  lists edited) and the new partners merged into its prediction;
* ``calendar``: one event taken out of the calendar and put back later (a "hold" at the engine's own
  bucket width and event times); once per event, plus the partner's reschedule at a collision;
* ``collision``: streaming both partners and the collision rule with its observables.

The sum of (count per collision) x (cost) is printed against the measured total; the rest ("other") is
the loop itself, the prefetch hints, promotions and the misses that the isolated timings do not repeat.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from anywhere without installing

from md_throughput import MODELS, QUICK, _busy_seconds, _delta  # noqa: E402

from deltagas.md import EventDrivenMD, random_configuration  # noqa: E402
from deltagas.md import _kernels as K  # noqa: E402
from deltagas.md import _nlist_kernels as L  # noqa: E402


@njit(cache=True)
def _predict_all(order, t, R, E, I, NB, SH, sig2, dsh2, W, F):
    for i in order:
        L.predict(i, t, R, E, I, NB, SH, sig2, dsh2, W, F, False)


@njit(cache=True)
def _exit_all(order, t, R, E, I, NB, CP, CN, SH, box, clen, nc, offs, rl2, dsh2, sig2, TMP, ADD, W, F, ahead):
    cap = NB.shape[1] - 1
    bad = 0
    for i in order:
        if L.rebuild(i, R, E, I, NB, CP, CN, box, clen, nc, offs, rl2, TMP, ADD, ahead) != L.REBUILT:
            bad += 1
            continue
        L.predict_after_exit(i, t, R, E, I, ADD, ADD[cap], SH, sig2, dsh2, W, F, False)
    return bad


@njit(cache=True)
def _hold(nhold, dt, E, HK, HI, CQ, BH, F, S):
    """nhold times: the earliest event out, back in at its time plus the particle's own time to its next
    event (dt, fixed per particle)."""
    for _ in range(nhold):
        i = L.cal_top(E, HK, HI, CQ, BH, F, S)
        te = HK[1]
        L._pop(False, HK, HI, CQ, S)
        E[i, L.EV_T] = te + dt[i]
        L.cal_insert(i, E[i, L.EV_T], HK, HI, CQ, BH, F, S)


@njit(cache=True)
def _collide_all(order, t, R, I, E, box, alpha, delta, sigma, mass, F, S, log):
    for i in order:
        j = I[i, L.I_PART] >> L.CODE_SHIFT
        if I[i, L.I_PART] < 0 or j == i:
            continue
        K._sync(R, i, t)
        K._sync(R, j, t)
        K.collide_pair(i, j, t, R, I, E, L.TLAST, box[0], box[1], box[2], alpha, delta, sigma, mass, F, S, log)


def _timed(f, make):
    """Best of 3 CPU times of f(*make()), each on fresh arguments (made outside the timing)."""
    f(*make())  # compile
    best = np.inf
    for _ in range(3):
        args = make()
        t0 = time.process_time()
        f(*args)
        best = min(best, time.process_time() - t0)
    return best


def profile(conf, alpha, delta, events, warm, **tuning):
    """Counters per collision and isolated kernel costs (ns) of the lists engine on this configuration."""
    e = EventDrivenMD.from_configuration(conf, alpha=alpha, delta=delta, engine="lists", **tuning)
    e.run(events=int(warm * e.n))
    e.sort()
    c0 = e.counters
    b0, t0, w0 = _busy_seconds(), time.process_time(), time.perf_counter()
    e.run(events=events)
    cpu, wall = time.process_time() - t0, time.perf_counter() - w0
    other = max(0.0, (_busy_seconds() - b0 - cpu) / wall)
    c1 = e.counters
    d = {k: c1[k] - c0[k] for k in c1}
    co = d["collisions"]
    per = {"events": d["events"] / co, "stale": d["stale"] / co, "exits": d["exits"] / co}
    per["predict"] = 2.0 + (d["stale"] - d["promoted"]) / co  # both partners, and stale events not promoted
    per["exit"] = per["exits"]
    per["calendar"] = per["events"] + 1.0  # every event rescheduled, and the partner at a collision
    per["collision"] = 1.0
    # isolated kernels on copies of the state (the engine is synced at t = 0 after run())
    n = e.n
    rng = np.random.default_rng(1)
    orders = {"random": rng.permutation(n).astype(np.int64), "slot": np.arange(n, dtype=np.int64)}
    par = e._par
    sig2, dsh2, rl2 = par[K.P_SIGMA] ** 2, par[L.P_SHELL] ** 2, par[L.P_RLIST2]
    cap = e.NB.shape[1]
    W = np.empty((K.NW, cap))
    TMP, ADD = np.empty(cap + 1, dtype=np.int32), np.empty(cap + 1, dtype=np.int32)
    cost = {}
    for oname, o in orders.items():
        cost["predict", oname] = _timed(_predict_all, lambda: (o, 0.0, e.R.copy(), e.E.copy(), e.I.copy(), e.NB,
                                                               e._SH, sig2, dsh2, W, e.F.copy())) / n
        cost["exit", oname] = _timed(_exit_all, lambda: (o, 0.0, e.R.copy(), e.E.copy(), e.I.copy(), e.NB.copy(),
                                                         e.CP.copy(), e.CN.copy(), e._SH, e._box3, e._clen, e.nc,
                                                         e._offs, rl2, dsh2, sig2, TMP, ADD, W,
                                                         e.F.copy(), par[L.P_AHEAD])) / n
        cost["collision", oname] = _timed(_collide_all, lambda: (o, 0.0, e.R.copy(), e.I, e.E.copy(), e._box3,
                                                                 e.alpha, e.delta, e.sigma, e.mass, e.F.copy(),
                                                                 e.S.copy(), e._log)) / n
    dt = np.where(np.isfinite(e.E[:, L.EV_T]), e.E[:, L.EV_T], 1.0)
    nhold = 4 * n
    cost["calendar", "random"] = _timed(_hold, lambda: (nhold, dt, *(x.copy() for x in (e.E, e.HK, e.HI, e.CQ, e.BH,
                                                                                        e.F, e.S)))) / nhold
    return {"cpu_per_collision": cpu / co, "collisions_per_s": co / cpu, "other_cores": other, "per": per,
            "cost": cost, "list_length": float(e.NB[:, 0].mean()), "describe": repr(e)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--dims", default=None)
    p.add_argument("--sizes", default=None)
    p.add_argument("--phis", default=None)
    p.add_argument("--models", default=None)
    p.add_argument("--events", type=int, default=1_000_000)
    p.add_argument("--warm", type=float, default=20.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--shell", type=float, default=None, help="r_list / sigma (default: the engine's)")
    a = p.parse_args(argv)
    if a.dims:
        grid = [(int(d), int(float(n)), float(phi), m) for d in a.dims.split(",") for n in a.sizes.split(",")
                for phi in a.phis.split(",") for m in a.models.split(",")]
    else:
        grid = QUICK
    tuning = {} if a.shell is None else {"shell": a.shell}
    for d, n, phi, model in grid:
        alpha = MODELS[model]
        conf = random_configuration(n, phi, d, seed=a.seed, melt=2)
        r = profile(conf, alpha, _delta(alpha, d), a.events, min(a.warm, 4e6 / conf.n), **tuning)
        tot = r["cpu_per_collision"] * 1e9
        print(f"\nd={d} phi={phi} N={conf.n} {model}: {r['collisions_per_s']:.3g} coll/s, {tot:.0f} ns per "
              f"collision (other {r['other_cores']:.2f} cores); mean list length {r['list_length']:.1f}; "
              f"{r['describe']}")
        print(f"  per collision: events {r['per']['events']:.2f}, stale {r['per']['stale']:.2f}, "
              f"exits {r['per']['exits']:.2f}")
        print(f"  {'kernel':>10} {'count/coll':>10} {'ns (random)':>11} {'ns (slot)':>9} {'ns/coll':>8} {'share':>6}")
        acc = 0.0
        for k in ("predict", "exit", "calendar", "collision"):
            ns = r["cost"][k, "random"] * 1e9
            slot = r["cost"].get((k, "slot"), np.nan) * 1e9
            share = r["per"][k] * ns
            acc += share
            print(f"  {k:>10} {r['per'][k]:>10.2f} {ns:>11.0f} {slot:>9.0f} {share:>8.0f} {share / tot:>6.0%}")
        print(f"  {'other':>10} {'':>10} {'':>11} {'':>9} {tot - acc:>8.0f} {(tot - acc) / tot:>6.0%}", flush=True)


if __name__ == "__main__":
    main()
