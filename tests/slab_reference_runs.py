"""Small slab-DSMC runs whose arrays are pinned bit for bit (tests/data/slab_reference_digests.json): the
kernel's speed work must leave every run bit-identical (or change KERNEL_VERSION).

    python tests/slab_reference_runs.py   # prints the digests of the runs below with the current kernel
"""

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

#: name -> (SlabDSMC arguments, waves imposed, steps); cell 2.0 at k_l = 0.4 gives the fewest cells (8), so the
#: largest phase offset pi / 8 of the collisional book-keeping; modes 3, records every 1 and every 3 steps.
RUNS = {
    "d2-inelastic": (dict(alpha=0.8, delta=0.7, dim=2, k_l=0.4, cell=0.5, per_cell=12, replicas=2, seed=5,
                          modes=3, dt=0.1, sample_every=0.3), 12),
    "d3-inelastic": (dict(alpha=0.8, delta=0.7, dim=3, k_l=0.4, cell=0.5, per_cell=12, replicas=2, seed=5,
                          modes=3, dt=0.1, sample_every=0.3), 12),
    "d2-elastic-coarse": (dict(alpha=1.0, delta=0.0, dim=2, k_l=0.4, cell=2.0, per_cell=40, replicas=1, seed=9,
                               modes=2, dt=0.2, sample_every=0.2), 6),
    "d3-elastic-coarse": (dict(alpha=1.0, delta=0.0, dim=3, k_l=0.4, cell=2.0, per_cell=40, replicas=1, seed=9,
                               modes=2, dt=0.2, sample_every=0.2), 6),
}


def digests():
    """sha256 of x, v and the records after each run (waves: a longitudinal and a temperature wave)."""
    from deltagas.dsmc.slab import SlabDSMC, Wave

    out = {}
    for name, (kw, steps) in RUNS.items():
        box = SlabDSMC(**kw)
        box.perturb(Wave("longitudinal", 0.2, 1))
        box.perturb(Wave("temperature", 0.2, 2))
        rec = box.advance(steps).rec
        out[name] = {key: hashlib.sha256(np.ascontiguousarray(a).tobytes()).hexdigest()
                     for key, a in (("x", box.x), ("v", box.v), ("rec", rec))}
    return out


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    print(json.dumps(digests(), indent=1))
