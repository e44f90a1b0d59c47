"""The dense campaign of docs/enskog.md: event-driven MD of the Delta-model at finite density beside the Enskog
and the dilute theories.  Resumable: every point writes ``<out>/<tag>.json`` when done and checkpoints on the way,
so the script can be stopped (or killed by ``timeout``) and restarted; finished points are skipped.

    python scripts/md_dense_campaign.py run [--out results/dense] [--workers 2] [--only eh2|eh3|tc] [--tags T ...]
    python scripts/md_dense_campaign.py report [--out results/dense] [--store DIR]  # tables (markdown), figures
    python scripts/md_dense_campaign.py theory                              # the Enskog predictions of the points

Points (see :data:`POINTS`): Einstein-Helfand runs (``run_dense``), the md.dense jobs of the full ``deltagas
validate`` campaign (d = 2 at alpha = 0.8, 0.9, 1 and phi = 0.05, 0.1, 0.2, 0.3, 0.4, d = 3 at alpha = 0.9; with
``--store`` the records of a validate store stand for them); transverse-current runs (``run_viscosity``) for the
cross-check of the two viscosity estimates; a larger N for the finite-size check; shear-response runs
(``run_shear_response``: decay of imposed transverse waves, tags ``sr_...``) that decide which of the two
fluctuation estimates is the viscosity of the macroscopic response.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

PHIS = (0.05, 0.1, 0.2, 0.3, 0.4)


def _eh_points():
    """The Einstein-Helfand points: the md.dense jobs of ``validate``'s full campaign
    (``deltagas.campaigns.validate.CAMPAIGNS["full"]["md_dense"]``), so that the script and ``validate`` run,
    and share the records of, one design."""
    from deltagas.campaigns.validate import CAMPAIGNS, dense_jobs

    spec = CAMPAIGNS["full"]["md_dense"]
    seeded = len(spec["seeds"]) > 1  # one seed: the tag need not name it
    return [(f"eh{j.parameters['dim']}",
             f"eh_d{j.parameters['dim']}_a{j.parameters['alpha']:g}_phi{j.parameters['phi']:g}"
             + (f"_s{j.seed}" if seeded else ""), "dense", {**j.parameters, "seed": j.seed})
            for j in dense_jobs(spec)]


#: (group, tag, kind, keywords), in the order they run (most informative first on a shared machine)
_ORDER = (("eh2", 0.9), ("eh2", 1.0), ("eh3", 0.9), ("eh2", 0.8))
POINTS = (
    _eh_points()
    + [("tc", "tc_d2_a0.9_phi0.05", "viscosity",  # k l = 0.13, 0.26, 0.39: the case the dilute campaign left open
        dict(alpha=0.9, phi=0.05, n=4000, dim=2, modes=(1, 2, 3), decays=300.0, blocks=10, seed=13)),
       ("fs", "eh_d2_a0.9_phi0.2_n4000", "dense",
        dict(alpha=0.9, phi=0.2, n=4000, dim=2, duration=20000.0, seed=15))]
    # the shear viscosity as a response (imposed waves, run_shear_response) beside the EH and current points
    + [("sr", f"sr_d2_a{a:g}_phi{p:g}", "response", dict(alpha=a, phi=p, n=1000, dim=2, replicas=360, seed=21 + i))
       for i, (a, p) in enumerate(((1.0, 0.2), (0.8, 0.2), (0.9, 0.3), (0.8, 0.1), (0.9, 0.2), (0.8, 0.3)))]
)
POINTS = sorted(POINTS, key=lambda p: (_ORDER.index((p[0], p[3]["alpha"])) if (p[0], p[3]["alpha"]) in _ORDER
                                       else len(_ORDER), abs(p[3]["phi"] - 0.2)))


def _job(kw):
    """The ``validate`` job (kind md.dense) of a dense point: its record in a validate store is the point's."""
    from deltagas.campaigns.store import Job

    return Job.make("md.dense", {k: v for k, v in kw.items() if k != "seed"}, kw["seed"])


def _off_design(rec, kind, kw):
    """How the parameters of a record differ from those of its point ('' if they do not)."""
    from deltagas.io import jsonable

    want, got = jsonable({"kind": kind, **kw}), rec.get("parameters", {})
    return ", ".join(f"{k} {got.get(k)!r} (design {want.get(k)!r})" for k in sorted(set(want) | set(got))
                     if got.get(k) != want.get(k))


def _store(path):
    """A validate store, read only (None if no path)."""
    if path is None:
        return None
    from deltagas.campaigns.store import Store

    if not (Path(path) / "records").is_dir():
        raise SystemExit(f"--store: {path} is not a store (no records/ folder)")
    return Store(path)


def _from_store(store, tag, kind, kw):
    """The point's record taken from a validate store, in the script's format (None if the store lacks it)."""
    rec = store.read(_job(kw), quarantine=False) if store is not None and kind == "dense" else None
    if rec is None:
        return None
    from deltagas.io import jsonable

    return {"command": f"deltagas validate (store record {rec['job']['id']})", "parameters": jsonable({"kind": kind, **kw}),
            "version": rec.get("version"), "time": rec.get("written"), "result": rec["results"], "store": True}


_running = False  # in a worker: a point is being run


def _interrupt(signum, frame):
    """SIGTERM in a worker: stop like Ctrl-C (the runner writes the checkpoint, then the worker ends); a
    second signal during that write is ignored, so the checkpoint is complete."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if not _running:  # an idle worker (the pool ends): nothing to save
        os._exit(0)
    raise KeyboardInterrupt


def _worker_init():
    # the pool's owner gets Ctrl-C (or ``timeout -s INT``) and terminates the pool: one SIGTERM per worker
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _interrupt)


def _run_point(args):
    out, tag, kind, kw = args
    from deltagas.io import run_record, write_json
    from deltagas.md import run_dense, run_shear_response, run_viscosity

    done = Path(out) / f"{tag}.json"
    if done.exists():
        off = _off_design(json.loads(done.read_text()), kind, kw)
        return tag, f"record differs from the design ({off}): kept, not rerun (move it away to rerun)" if off \
            else "reused", 0.0
    ck = Path(out) / f"{tag}.ckpt.npz"
    fn = {"dense": run_dense, "viscosity": run_viscosity, "response": run_shear_response}[kind]
    global _running
    t0 = time.perf_counter()
    _running = True
    try:
        res = fn(**kw, checkpoint=ck, checkpoint_every=None, resume=ck.exists())
    finally:
        _running = False
    write_json(done, run_record(f"scripts/md_dense_campaign.py run ({tag})", {"kind": kind, **kw},
                                result=res.as_dict()))
    ck.unlink(missing_ok=True)
    return tag, "done", time.perf_counter() - t0


def run(args):
    import multiprocessing as mp

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    known = {tag for _, tag, _, _ in POINTS}
    unknown = [t for t in args.tags or () if t not in known]
    if unknown:
        raise SystemExit(f"--tags: unknown point(s) {', '.join(unknown)}; the points are {', '.join(sorted(known))}")
    todo = [(str(out), tag, kind, kw) for g, tag, kind, kw in POINTS if args.only in (None, g)]
    if args.tags:  # in the order given
        todo = sorted((t for t in todo if t[1] in args.tags), key=lambda t: args.tags.index(t[1]))
    store = _store(args.store)
    for t in [t for t in todo if _from_store(store, *t[1:]) is not None]:
        print(f"{t[1]}: in the store {args.store}", flush=True)
        todo.remove(t)
    if not todo:
        return
    ctx = mp.get_context("spawn")
    with ctx.Pool(args.workers, initializer=_worker_init) as pool:
        for tag, status, wall in pool.imap_unordered(_run_point, todo):
            print(f"{tag}: {status} ({wall:.0f} s)", flush=True)


def _load(out, store=None):
    """The records by tag: ``<out>/<tag>.json`` and, with a validate ``store``, the store's records of the EH
    points (they replace an off-design record of the same tag); and a note for every record that is not its
    point's design."""
    recs = {p.stem: json.loads(p.read_text()) for p in sorted(Path(out).glob("*.json"))}
    notes = []
    for _, tag, kind, kw in POINTS:
        rec = _from_store(store, tag, kind, kw)
        if tag in recs:
            off = _off_design(recs[tag], kind, kw)
            if off and rec is not None:
                notes.append(f"{tag}: the store's record replaces the one in {out} ({off})")
                recs[tag] = rec
            elif off:
                notes.append(f"{tag}: not the design point ({off})")
        elif rec is not None:
            recs[tag] = rec
    return recs, notes


def _fmt(m, e):
    """``m ± e`` with m to the decimal of the second significant digit of e."""
    if m is None:
        return "n/a"
    decimals = max(0, 1 - int(math.floor(math.log10(e)))) if e > 0 else 6
    return f"{m:.{decimals}f} ± {e:.2g}"


def _sigma(m, e, ref):
    if ref is None or not e > 0:
        return ""
    s = (m - ref) / e
    return f"{s:+.1f}" if abs(s) < 100 else f"{s:+.0f}"


def _ratio(a, b):
    """a/b - 1 in per cent and its naive sigma (errors in quadrature; a and b from one trajectory are
    correlated, so the sigma overstates the independence)."""
    d = a.mean - b.mean
    return f"{100 * (a.mean / b.mean - 1):+.1f} % ({d / math.hypot(a.err, b.err):+.1f} sigma)"


def report(args):
    from deltagas.md import MDDenseResult

    store = _store(args.store)
    recs, notes = _load(args.out, store)
    for note in notes:
        print(f"note: {note}\n")
    rows = []
    print("| alpha | phi | d | quantity | MD ± err | Enskog | dilute | MD/Enskog - 1 | sigma vs Enskog | sigma vs dilute "
          "| N, run |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for tag, rec in recs.items():
        if not tag.startswith("eh_"):
            continue
        r = MDDenseResult.from_dict(rec["result"])
        for c in r.comparison():
            if c["quantity"] == "Delta*_st" or (c["quantity"] == "T_st" and r.alpha == 1.0):
                continue  # Delta*_st follows T_st; at alpha = 1 the energy (T) is conserved, not measured
            rows.append({"alpha": r.alpha, "phi": r.phi, "dim": r.dim, "n": r.n, **c})
            dil = "" if c["dilute"] is None else f"{c['dilute']:.6g}"
            sig = _sigma(c["measured"], c["err"], c["enskog"])
            sig_dil = _sigma(c["measured"], c["err"], c["dilute"])
            dev = f"{100 * c['dev_enskog']:+.2f} %" if math.isfinite(c["dev_enskog"]) else ""
            print(f"| {r.alpha:g} | {r.phi:g} | {r.dim} | {c['quantity']} | {_fmt(c['measured'], c['err'])} | "
                  f"{c['enskog']:.6g} | {dil} | {dev} | {sig} | {sig_dil} | N = {r.n}, {r.collisions:.3g} coll., "
                  f"{r.wall_s:.0f} s |")
    print("\nViscosity cross-check (same trajectory): smallest k of the current fit, T_perp(k_1)/T, the current and "
          "EH T/T_perp against EH, kinetic share of the EH viscosity")
    print("\n| alpha | phi | d | k_1 l | T_perp(k_1)/T | current/EH - 1 | (EH T/T_perp)/current - 1 | eta_kin/eta |")
    print("|---|---|---|---|---|---|---|---|")
    for tag, rec in recs.items():
        if not tag.startswith("eh_"):
            continue
        r = MDDenseResult.from_dict(rec["result"])
        if not r.eta_tc_k or r.eta_tc_bar is None:
            continue
        k1 = r.eta_tc_k[0]
        eh, tc, hy = r.eta_bar, r.eta_tc_bar, r.eta_hydro_bar
        print(f"| {r.alpha:g} | {r.phi:g} | {r.dim} | {k1['k_l']:.3f} | {_fmt(k1['t_perp'], k1['t_perp_err'])} | "
              f"{_ratio(tc, eh)} | {_ratio(hy, tc)} | {r.eta_kinetic_bar.mean / eh.mean:.2f} |")
    _finite_size_report(recs)
    _replicate_report(recs, store)
    rows += _response_report(recs)
    if args.figures:
        from deltagas.md.dense import dense_figures

        files = dense_figures(rows, Path(args.out) / "figures")
        print("\nfigures: " + ", ".join(str(f) for f in files))


def _current_series(recs):
    """Per state (d, alpha, phi): the transverse-current series at every N, sorted by N: (tag, N, [(m, k l,
    eta_bar(k), err)], eta_bar(k -> 0), collisions, wall); from the eh_ records (the current sampled beside EH)
    and the tc_ records (run_viscosity).  The dilute units of each series are those of its measured T."""
    from deltagas.md import MDDenseResult, MDViscosityResult
    from deltagas.stats import MeanErr

    out = {}
    for tag, rec in recs.items():
        if tag.startswith("eh_"):
            r = MDDenseResult.from_dict(rec["result"])
            ks = [(c["m"], c["k_l"], c["eta_bar"], c["err"]) for c in r.eta_tc_k]
            bar = r.eta_tc_bar
        elif tag.startswith("tc_"):
            r = MDViscosityResult.from_dict(rec["result"])
            f = r.eta_bar.mean / r.eta.mean  # eta -> eta_bar at the run's T
            ks = [(m, k * r.mean_free_path, e * f, de * f)
                  for m, k, e, de in zip(rec["parameters"]["modes"], r.k, r.eta_k, r.eta_k_err)]
            bar = MeanErr(r.eta_bar.mean, r.eta_bar.err, r.blocks)
        else:
            continue
        if ks:
            out.setdefault((r.dim, r.alpha, r.phi), []).append((tag, r.n, ks, bar, r.collisions, r.wall_s))
    return {st: sorted(v, key=lambda s: s[1]) for st, v in out.items()}


def _finite_size_report(recs):
    """The states measured at more than one N: every quantity of the eh_ records side by side, and the
    current's eta_bar(k) against k l at every N (what the k -> 0 extrapolation rests on)."""
    from deltagas.md import MDDenseResult
    from deltagas.stats import MeanErr

    eh = {}
    for tag, rec in recs.items():
        if tag.startswith("eh_"):
            r = MDDenseResult.from_dict(rec["result"])
            eh.setdefault((r.dim, r.alpha, r.phi), []).append(r)
    multi = {st: sorted(rs, key=lambda r: r.n) for st, rs in eh.items() if len({r.n for r in rs}) > 1}
    if multi:
        print("\nFinite size (the same state at two N; errors in quadrature)")
        print("\n| alpha | phi | d | quantity | small N | large N | large/small - 1 | large/Enskog - 1 |")
        print("|---|---|---|---|---|---|---|---|")
        for (d, a, phi), rs in multi.items():
            small, large = rs[0], rs[-1]
            rows = {c["quantity"]: c for c in small.comparison()}
            for c in large.comparison():
                s = rows.get(c["quantity"])
                if s is None or c["quantity"] == "Delta*_st":
                    continue
                print(f"| {a:g} | {phi:g} | {d} | {c['quantity']} | {_fmt(s['measured'], s['err'])} (N = {small.n}) "
                      f"| {_fmt(c['measured'], c['err'])} (N = {large.n}) | "
                      f"{_ratio(MeanErr(c['measured'], c['err'], 10), MeanErr(s['measured'], s['err'], 10))} | "
                      f"{100 * c['dev_enskog']:+.2f} % |")
    series = {st: v for st, v in _current_series(recs).items() if len({s[1] for s in v}) > 1}
    if series:
        print("\nThe transverse current at every N: eta_bar(k) against k l and the k -> 0 extrapolation (linear in "
              "k^2); Enskog's eta_bar beside")
        print("\n| alpha | phi | d | record | N | eta_bar(k) at k l | eta_bar (k -> 0) | /Enskog - 1 | coll., wall |")
        print("|---|---|---|---|---|---|---|---|---|")
        for (d, a, phi), v in series.items():
            r = next((r for r in eh.get((d, a, phi), ())), None)
            en = r.theory["enskog"]["eta"] if r else None
            for tag, n, ks, bar, coll, wall in v:
                kk = "; ".join(f"{kl:.3f}: {_fmt(e, de)}" for _, kl, e, de in ks)
                dev = f"{100 * (bar.mean / en - 1):+.1f} % ({(bar.mean - en) / bar.err:+.1f} sigma)" if en else ""
                print(f"| {a:g} | {phi:g} | {d} | {tag} | {n} | {kk} | {_fmt(bar.mean, bar.err)} | {dev} | "
                      f"{coll:.3g}, {wall:.0f} s |")


def _replicate_report(recs, store):
    """The EH points whose record here and whose validate-store record are both the design's: the same job
    run twice.  Bit-identical where the same engine ran it; otherwise two independent trajectories, whose
    differences test the error bars (chi^2 of (b - a)/sqrt(err_a^2 + err_b^2) over the quantities)."""
    from deltagas.md import MDDenseResult

    same, pairs = [], []
    for _, tag, kind, kw in POINTS:
        other = _from_store(store, tag, kind, kw)
        mine = recs.get(tag)
        if other is None or mine is None or mine.get("store") or _off_design(mine, kind, kw):
            continue
        if mine["result"] == other["result"] or all(mine["result"][q] == other["result"][q]
                                                     for q in ("Z", "T", "a2", "eta_bar", "collisions")):
            same.append(tag)
        else:
            pairs.append((tag, MDDenseResult.from_dict(mine["result"]), MDDenseResult.from_dict(other["result"])))
    if not same and not pairs:
        return
    print(f"\nReplicates (the same job here and in the validate store): bit-identical at {len(same)} points "
          f"({', '.join(same) or 'none'}); independent trajectories (another engine) at {len(pairs)}:")
    print("\n| alpha | phi | d | quantity | here | store | (store - here)/err |")
    print("|---|---|---|---|---|---|---|")
    chi2 = []
    for tag, a, b in pairs:
        rb = {c["quantity"]: c for c in b.comparison()}
        for c in a.comparison():
            o = rb.get(c["quantity"])
            if o is None or c["quantity"] == "Delta*_st" or (c["quantity"] == "T_st" and a.alpha == 1.0):
                continue
            z = (o["measured"] - c["measured"]) / math.hypot(c["err"], o["err"])
            chi2.append(z * z)
            print(f"| {a.alpha:g} | {a.phi:g} | {a.dim} | {c['quantity']} | {_fmt(c['measured'], c['err'])} | "
                  f"{_fmt(o['measured'], o['err'])} | {z:+.1f} |")
    if chi2:
        print(f"\nchi^2 / dof = {sum(chi2):.1f} / {len(chi2)} (quantities of one trajectory are correlated)")


def _response_report(recs):
    """The shear-response points beside the current and EH estimates of the same state (eh_ record):
    eta_bar(k) mode by mode (same box, same k) and the k -> 0 values; returns the response rows of the
    figures."""
    from deltagas.md import MDDenseResult, MDShearResponseResult
    from deltagas.stats import MeanErr

    sr = {t: MDShearResponseResult.from_dict(r["result"]) for t, r in recs.items() if t.startswith("sr_")}
    if not sr:
        return []
    print("\nShear response (decay of imposed waves, antithetic replica pairs) against the fluctuation estimates "
          "of the same state: eta_bar(k) at the same k")
    print("\n| alpha | phi | d | m | k l | response | current | response/current - 1 |")
    print("|---|---|---|---|---|---|---|---|")
    rows = []
    for tag, r in sr.items():
        eh = recs.get(f"eh_d{r.dim}_a{r.alpha:g}_phi{r.phi:g}")
        d = MDDenseResult.from_dict(eh["result"]) if eh else None
        cur = {c["m"]: c for c in d.eta_tc_k} if d and d.n == r.n else {}  # same box: same k
        for m, kl, e, de in zip(r.modes, r.k_l, r.eta_bar_k, r.eta_bar_k_err):
            c = cur.get(m)
            cmp = (_ratio(MeanErr(e, de, r.blocks), MeanErr(c["eta_bar"], c["err"], r.blocks)) if c else "")
            print(f"| {r.alpha:g} | {r.phi:g} | {r.dim} | {m} | {kl:.3f} | {_fmt(e, de)} | "
                  f"{_fmt(c['eta_bar'], c['err']) if c else 'n/a'} | {cmp} |")
        rows.append((r, d))
    print("\n| alpha | phi | d | response (k -> 0) | current | EH | EH T/T_perp | Enskog | response/Enskog - 1 | "
          "response/current - 1 | response/EH - 1 | A, heating | replicas, coll., wall |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r, d in rows:
        en = r.theory["enskog"]["eta"]
        f = (lambda x: _fmt(x.mean, x.err) if x is not None else "n/a")
        rc = _ratio(r.eta_bar, d.eta_tc_bar) if d and d.eta_tc_bar else ""
        re = _ratio(r.eta_bar, d.eta_bar) if d else ""
        print(f"| {r.alpha:g} | {r.phi:g} | {r.dim} | {f(r.eta_bar)} | {f(d.eta_tc_bar) if d else 'n/a'} | "
              f"{f(d.eta_bar) if d else 'n/a'} | {f(d.eta_hydro_bar) if d else 'n/a'} | {en:.6g} | "
              f"{100 * (r.eta_bar.mean / en - 1):+.1f} % ({(r.eta_bar.mean - en) / r.eta_bar.err:+.1f} sigma) | "
              f"{rc} | {re} | {r.amplitude:g}, {100 * r.heating:.1f} % | {r.replicas}, {r.collisions:.3g}, "
              f"{r.wall_s:.0f} s |")
    return [{"alpha": r.alpha, "phi": r.phi, "dim": r.dim, "n": r.n, "quantity": "eta_bar (response)",
             "measured": r.eta_bar.mean, "err": r.eta_bar.err, "enskog": r.theory["enskog"]["eta"],
             "dilute": r.theory["dilute"]["eta"]} for r, _ in rows]


def theory(args):
    from deltagas.theory import Enskog, steady_state

    print("| d | alpha | phi | Delta*_st | Z | eta_bar | eta_b/eta0 | kappa_bar | mu_bar | zeta_U | dilute eta_bar, kappa_bar |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for d, alphas in ((2, (0.8, 0.9, 1.0)), (3, (0.9,))):
        for a in alphas:
            dil = steady_state(a, d, "normal")
            for phi in PHIS:
                st = steady_state(a, d, "normal", theory=Enskog(phi))
                print(f"| {d} | {a:g} | {phi:g} | {st.delta_star:.6f} | {st.z:.5f} | {st.eta:.4f} | {st.eta_bulk:.4f} | "
                      f"{st.kappa:.4f} | {st.mu:.4f} | {st.zeta1:.5f} | {dil.eta:.4f}, {dil.kappa:.4f} |")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=("run", "report", "theory"))
    p.add_argument("--out", default="results/dense")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--only", default=None, choices=("eh2", "eh3", "tc", "fs", "sr"))
    p.add_argument("--tags", nargs="+", default=None, help="run: only these points (tags of POINTS), in this order")
    p.add_argument("--figures", action="store_true", help="report: also write the figures")
    p.add_argument("--store", default=None, help="a validate store (read only) whose md.dense records are the "
                   "EH points' (run: not rerun; report: shown)")
    args = p.parse_args(argv)
    {"run": run, "report": report, "theory": theory}[args.what](args)


if __name__ == "__main__":
    main()
