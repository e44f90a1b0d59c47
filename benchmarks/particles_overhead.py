"""What the particle outputs cost: GSD trajectory writing, g(r)/S(k) sampling and the DSMC velocity histogram,
each as the ratio of a run with it to the same run without it (measured in this script, one after the other),
and the time of ``deltagas show`` on the trajectory (the whole command, start-up included).

    python benchmarks/particles_overhead.py [--n 100000] [--frames 100] [--dsmc-n 100000] [--slab-replicas 32]
                                               [--out DIR]

Run it under the CPU lock of a shared machine (``flock /tmp/deltagas-cpu.lock python ...``): the ratios are
only meaningful when both runs of a pair see the same machine.  Prints one table and writes
``particles_overhead.json`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _md(n, frames, dim, phi, observers=()):
    from deltagas.md import run_steady

    t0 = time.perf_counter()
    r = run_steady(0.9, phi, n, dim, seed=1, equilibration=0, samples=frames, sample_every=1.0, blocks=4,
                   observers=list(observers))
    return time.perf_counter() - t0, r


def _slab(out, replicas):
    """A shear-wave run of the slab DSMC without and with its trajectory (one replica, 100 frames)."""
    from deltagas.dsmc import shear_wave
    from deltagas.particles.trajectory import SlabTrajectory, frame_count

    sw = dict(k_l=0.2, replicas=replicas, kicks=1, seed=1, threads=1)
    shear_wave(1.0, k_l=0.5, delta=0.0, replicas=3, kicks=1, per_cell=10)  # compile outside the timings
    t0 = time.perf_counter()
    shear_wave(0.8, **sw)
    base = time.perf_counter() - t0
    path = out / "slab.gsd"
    t0 = time.perf_counter()
    shear_wave(0.8, **sw, observers=[SlabTrajectory(path)])
    t = time.perf_counter() - t0
    size, frames = os.path.getsize(path), frame_count(path)
    return {"base_s": base, "with_s": t, "ratio": t / base, "frames": frames, "bytes": size,
            "bytes_per_frame": size / frames, "write_s_per_frame": (t - base) / frames}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--frames", type=int, default=100)
    ap.add_argument("--phi", type=float, default=0.25)
    ap.add_argument("--dsmc-n", type=int, default=100_000, help="particles per replica of the DSMC histogram runs")
    ap.add_argument("--slab-replicas", type=int, default=32, help="replicas of the slab DSMC trajectory run")
    ap.add_argument("--out", default="results/benchmarks")
    args = ap.parse_args(argv)
    from deltagas.dsmc import steady
    from deltagas.md import random_configuration
    from deltagas.particles.structure import StructureBins, StructureObserver
    from deltagas.particles.trajectory import MDTrajectory, frame_count

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = {}
    random_configuration(200, 0.2, 2, seed=1)  # compile outside the timings
    _md(500, 8, 2, args.phi)
    for dim in (2, 3):
        base, _ = _md(args.n, args.frames, dim, args.phi)
        for prec in ("double", "single"):
            path = out / f"traj_d{dim}_{prec}.gsd"
            t, _ = _md(args.n, args.frames, dim, args.phi, [MDTrajectory(path, every=1.0, precision=prec)])
            size = os.path.getsize(path)
            rows[f"trajectory d={dim} {prec}"] = {"base_s": base, "with_s": t, "ratio": t / base,
                                                  "frames": frame_count(path), "bytes": size,
                                                  "bytes_per_frame": size / frame_count(path),
                                                  "write_s_per_frame": (t - base) / args.frames}
        t0 = time.perf_counter()
        cp = subprocess.run([sys.executable, "-m", "deltagas", "show", str(out / f"traj_d{dim}_double.gsd"),
                             "--out", str(out / f"show_d{dim}.png")], cwd=ROOT, capture_output=True, text=True)
        rows[f"show d={dim}"] = {"wall_s": time.perf_counter() - t0, "rc": cp.returncode}
    # g(r), contact value and S(k) at every sample of a 2000-particle run
    base, _ = _md(2000, 400, 2, 0.3)
    t, _ = _md(2000, 400, 2, 0.3, [StructureObserver(StructureBins())])
    rows["structure N=2000 every sample"] = {"base_s": base, "with_s": t, "ratio": t / base,
                                             "s_per_sample": (t - base) / 400}
    rows[f"slab trajectory ({args.slab_replicas} replicas)"] = _slab(out, args.slab_replicas)
    # DSMC velocity histogram every 0.5 mean free times
    for dim in (2, 3):
        kw = dict(n=args.dsmc_n, replicas=2, seed=1, threads=1)
        t0 = time.perf_counter()
        steady(0.8, dim, **kw)
        base = time.perf_counter() - t0
        t0 = time.perf_counter()
        steady(0.8, dim, distribution=True, **kw)
        t = time.perf_counter() - t0
        rows[f"dsmc distribution d={dim}"] = {"base_s": base, "with_s": t, "ratio": t / base}
    print(f"{'what':<34} {'without (s)':>11} {'with (s)':>9} {'ratio':>6}  notes")
    for k, r in rows.items():
        if "ratio" in r:
            note = (f"{r['frames']} frames, {r['bytes'] / 1e6:.1f} MB ({r['bytes_per_frame'] / 1e6:.2f} MB/frame, "
                    f"{1e3 * r['write_s_per_frame']:.0f} ms/frame)" if "frames" in r else
                    (f"{1e3 * r['s_per_sample']:.1f} ms/sample" if "s_per_sample" in r else ""))
            print(f"{k:<34} {r['base_s']:>11.2f} {r['with_s']:>9.2f} {r['ratio']:>6.3f}  {note}")
        else:
            print(f"{k:<34} {'':>11} {r['wall_s']:>9.2f} {'':>6}  deltagas show, whole command (rc {r['rc']})")
    (out / "particles_overhead.json").write_text(json.dumps({"n": args.n, "frames": args.frames, "phi": args.phi,
                                                             "dsmc_n": args.dsmc_n, "slab_replicas": args.slab_replicas,
                                                             "rows": rows}, indent=2) + "\n")


if __name__ == "__main__":
    main()
