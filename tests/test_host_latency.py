"""The host-latency benchmark's chase really is one random cycle through every line of its working set
(else it would time fewer, cached lines)."""

import importlib.util
from pathlib import Path

import numpy as np


def _module():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "host_latency.py"
    spec = importlib.util.spec_from_file_location("host_latency", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_chase_visits_every_line_once_per_cycle():
    hl = _module()
    nxt = hl.ring(1000 * hl.LINE, seed=3)
    seen, p = [], 0
    for _ in range(1000):
        assert p % hl.STRIDE == 0  # one entry per 64-byte line
        seen.append(p // hl.STRIDE)
        p = int(nxt[p])
    assert p == 0 and sorted(seen) == list(range(1000))
    assert not np.array_equal(seen, np.arange(1000))  # random order, not the storage order
    assert hl.chase(nxt, 1000) == 0 and hl.chase(nxt, 1) == nxt[0]
