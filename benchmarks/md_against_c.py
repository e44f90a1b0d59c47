"""The event-driven MD engine against Smallenburg's C code (EPJE 45, 22 (2022)) in ONE process.

    git clone https://github.com/FSmallenburg/EDMD /tmp/EDMD        # the C code, kept outside this project
    python benchmarks/md_against_c.py --edmd /tmp/EDMD               # 3D elastic, N = 32 000, phi = 0.25
    python benchmarks/md_against_c.py --edmd /tmp/EDMD --rounds 8 --control --json out.json

The C code's single-event variant (``Single/mdSingle.c``: neighbour lists with shell 1.5, Paul's calendar)
is hard spheres in d = 3 only, so only that row compares.  Its sources are copied into a temporary build
folder, where the run's settings (N, packing fraction, the fcc start, no thermostat, no output events) are
set in their own lines, and it is compiled with its Makefile's flags (``gcc -Ofast -funroll-loops
-march=native``) into a shared library beside a small shim (initialise, run n events, read the collision
count and the clock).  Only the shim is exported (``-fvisibility=hidden``), so the C code reaches its
globals directly, as in its own executable.  The C engine and this package's engine (``engine="lists"``,
defaults) then run in alternating chunks of events in this process, as ``md_versus.py`` times two versions
of the package: the host's drift (up to 1.8x between runs a minute apart) hits both alike, which separate
runs of the C binary cannot give.  The ratio is collisions per CPU second of deltagas over the C code's,
over all rounds, with each round's ratio.  ``--control`` loads a second copy of the C library (another
file, so its own globals) as a third engine: its ratio to the first is the noise floor.

Both start from their own melted configuration (the C code from its fcc lattice, warmed up by
``--warm`` collisions per particle, as deltagas is) at T = 1; the collision frequency per particle per unit
time of both is printed as a check that they simulate the same gas.  Run it under ``flock
/tmp/deltagas-cpu.lock``.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run from anywhere without installing
sys.path.insert(0, str(Path(__file__).resolve().parent))

from md_versus import compare  # noqa: E402

from deltagas.io import run_record, write_json  # noqa: E402
from deltagas.md import EventDrivenMD, random_configuration  # noqa: E402

#: The C code's settings, each replacing its own definition line in ``mdSingle.c``.
SETTINGS = {"N": "int N = {n};", "packfrac": "double packfrac = {phi};", "initialconfig": "int initialconfig = 1;",
            "usethermostat": "const int usethermostat = 0;", "makesnapshots": "int makesnapshots = 0;",
            "writeinterval": "double writeinterval = 1e300;", "maxtime": "double maxtime = 1e300;"}

SHIM = """#define main edmd_unused_main
#include "mdSingle.c"
#undef main
#define EXPORT __attribute__((visibility("default")))
EXPORT void edmd_init(void) { init(); }
EXPORT void edmd_steps(long long n) { for (long long k = 0; k < n; k++) step(); }
EXPORT double edmd_collisions(void) { return (double)colcounter; }
EXPORT double edmd_time(void) { return simtime; }
"""


def build(edmd: Path, n: int, phi: float, out: Path) -> Path:
    """Compile the C code's single-event variant with the run's settings into ``out/libedmd.so``."""
    src = edmd / "Single"
    files = ("mdSingle.c", "mdSingle.h", "mt19937ar.c")
    if not all((src / f).is_file() for f in files):
        raise SystemExit(f"--edmd: {edmd} has no Single/{{{', '.join(files)}}} (a clone of FSmallenburg/EDMD?)")
    for f in files:
        shutil.copy(src / f, out / f)
    code = (out / "mdSingle.c").read_text()
    for name, line in SETTINGS.items():
        code, k = re.subn(rf"^\s*(?:const\s+)?\w+\s+{name}\s*=[^;]*;", line.format(n=n, phi=phi), code, count=1,
                          flags=re.M)
        if k != 1:
            raise SystemExit(f"--edmd: no definition of {name!r} found in {src / 'mdSingle.c'}")
    (out / "mdSingle.c").write_text(code)
    (out / "shim.c").write_text(SHIM)
    lib = out / "libedmd.so"
    subprocess.run(["gcc", "-Wall", "-Ofast", "-funroll-loops", "-march=native", "-shared", "-fPIC",
                    "-fvisibility=hidden",
                    "shim.c", "-o", lib.name, "-lm"], cwd=out, check=True, capture_output=True, text=True)
    return lib


class CEngine:
    """The C code behind the two members ``compare`` uses: ``counters["collisions"]`` and ``run(events=)``."""

    def __init__(self, lib: Path, n: int):
        """Load ``lib`` and initialise the C code.  It runs in the library's folder, which must exist while
        it runs: its first event (output at t = 0) writes a pressure file there, not into the caller's
        folder."""
        self.n = n
        self.folder = lib.parent
        self.lib = ctypes.CDLL(str(lib))
        self.lib.edmd_steps.argtypes = [ctypes.c_longlong]
        for f in ("edmd_collisions", "edmd_time"):
            getattr(self.lib, f).restype = ctypes.c_double
        with contextlib.chdir(self.folder):
            self.lib.edmd_init()

    @property
    def counters(self):
        return {"collisions": int(self.lib.edmd_collisions())}

    @property
    def time(self):
        return self.lib.edmd_time()

    def run(self, events):
        with contextlib.chdir(self.folder):
            self.lib.edmd_steps(int(events))

    def warm(self, collisions_per_particle):
        while self.counters["collisions"] < collisions_per_particle * self.n:
            self.run(100_000)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--edmd", required=True, type=Path, help="a clone of github.com/FSmallenburg/EDMD")
    p.add_argument("--n", type=int, default=32000, help="particles: 4 k^3 for the C code's fcc start (32 000)")
    p.add_argument("--phi", type=float, default=0.25)
    p.add_argument("--rounds", type=int, default=8)
    p.add_argument("--chunk", type=float, default=5e5, help="events per chunk and engine (default 5e5)")
    p.add_argument("--warm", type=float, default=20.0, help="warm-up collisions per particle (default 20)")
    p.add_argument("--control", action="store_true", help="a second copy of the C code: the noise floor")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--json", default=None, help="write the result to this JSON file")
    a = p.parse_args(argv)
    k = round((a.n / 4) ** (1 / 3))
    if 4 * k**3 != a.n:
        raise SystemExit(f"--n: the C code's fcc start needs N = 4 k^3 (e.g. {4 * k**3}), not {a.n}")
    if not 0.0 < a.phi < 0.49 or a.rounds < 1 or a.chunk < 1:
        raise SystemExit("--phi must lie in (0, 0.49), --rounds and --chunk be >= 1")
    engines = {}
    with tempfile.TemporaryDirectory() as tmp:
        lib = build(a.edmd, a.n, a.phi, Path(tmp))
        engines["C"] = CEngine(lib, a.n)
        if a.control:
            twin = Path(tmp) / "libedmd_control.so"
            shutil.copy(lib, twin)
            engines["control"] = CEngine(twin, a.n)
        conf = random_configuration(a.n, a.phi, 3, seed=a.seed)
        e = EventDrivenMD.from_configuration(conf, alpha=1.0, delta=0.0, engine="lists")
        while e.counters["collisions"] < a.warm * a.n:
            e.run(events=int(a.n))
        e.sort()
        for c in engines.values():
            c.warm(a.warm)
        engines = {"C": engines["C"], "deltagas": e, **({"control": engines["control"]} if a.control else {})}
        t_c, c_c, t_d, c_d = engines["C"].time, engines["C"].counters["collisions"], e.time, e.counters["collisions"]
        started = time.strftime("%H:%M:%S")
        got, other = compare(engines, a.rounds, int(a.chunk))
        # collisions per particle per unit time, from the timed rounds (elastic: the temperature stays 1)
        freq = {"C": 2 * (engines["C"].counters["collisions"] - c_c) / (a.n * (engines["C"].time - t_c)),
                "deltagas": 2 * (e.counters["collisions"] - c_d) / (a.n * (e.time - t_d))}
    ratio = got["deltagas"]["collisions_per_s"] / got["C"]["collisions_per_s"]
    rounds = [x / y for x, y in zip(got["deltagas"]["per_round"], got["C"]["per_round"])]
    control = got["control"]["collisions_per_s"] / got["C"]["collisions_per_s"] if a.control else None
    print(f"3D elastic hard spheres, N = {a.n}, phi = {a.phi}: deltagas (lists engine) against the C code "
          f"(Single), {a.rounds} rounds of {a.chunk:.3g} events per engine from {started}, CPU-time rates")
    print(f"collisions per particle per unit time: C {freq['C']:.4f}, deltagas {freq['deltagas']:.4f}")
    print(f"{'C coll/s':>10} {'deltagas':>10} {'ratio':>6} {'control':>7} {'other':>5}  ratio per round")
    print(f"{got['C']['collisions_per_s']:>10.4g} {got['deltagas']['collisions_per_s']:>10.4g} {ratio:>6.3f} "
          f"{'' if control is None else f'{control:.3f}':>7} {other:>5.2f}  " + " ".join(f"{x:.3f}" for x in rounds))
    result = {"n": a.n, "phi": a.phi, "C": got["C"], "deltagas": got["deltagas"], "ratio": ratio,
              "ratio_per_round": rounds, "control_ratio": control, "other_cores": other,
              "collision_frequency": freq}
    if a.json:
        write_json(a.json, run_record("benchmarks/md_against_c.py", {**vars(a), "edmd": str(a.edmd)}, **result))
    return result


if __name__ == "__main__":
    main()
