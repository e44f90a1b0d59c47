"""The host-latency benchmark's chase really is one random cycle through every line of its working set
(else it would time fewer, cached lines)."""

import numpy as np
from repo_files import load_module


def test_the_chase_visits_every_line_once_per_cycle():
    hl = load_module("benchmarks/host_latency.py")
    nxt = hl.ring(1000 * hl.LINE, seed=3)
    seen, p = [], 0
    for _ in range(1000):
        assert p % hl.STRIDE == 0  # one entry per 64-byte line
        seen.append(p // hl.STRIDE)
        p = int(nxt[p])
    assert p == 0 and sorted(seen) == list(range(1000))
    assert not np.array_equal(seen, np.arange(1000))  # random order, not the storage order
    assert hl.chase(nxt, 1000) == 0 and hl.chase(nxt, 1) == nxt[0]
