"""Upgrade MD checkpoints written before the shared runner (deltagas/runner.py) to its format.

The older MD runs kept the step and the event/collision offsets in the header's ``extra``
(``{"step", "wall_s", "events0", "coll0"}``); the runner's MD steppers keep them as state arrays
(``step``, ``events0``, ``coll0``) and the header's ``extra`` holds ``step, total, complete, chunks,
wall_s``.  The engine state and the sample arrays are the same, so the upgraded file resumes the run
where it stopped.  The input is left untouched unless it is also the output.

    python scripts/md_checkpoint_upgrade.py OLD.ckpt.npz [NEW.ckpt.npz]   # default: in place
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def upgrade(src, dst=None):
    """Write the runner-format checkpoint of ``src`` to ``dst`` (default ``src``); returns the header's
    ``extra`` of the result.  A checkpoint already in the runner's format is rejected."""
    import numpy as np

    from deltagas.checkpoint import load_checkpoint, save_checkpoint

    state, header = load_checkpoint(src)
    if "step" in state:
        raise ValueError(f"{src} is already in the runner's format")
    extra = header.get("extra", {})
    missing = {"step", "events0", "coll0"} - set(extra)
    if missing:
        raise ValueError(f"{src}: header extra lacks {sorted(missing)}; not an older MD checkpoint")
    p = header["parameters"]
    step = int(extra["step"])
    total = int(np.ceil(p["equilibration"] / p["sample_every"])) + int(np.ceil(p["duration"] / p["sample_every"]))
    state = dict(state, step=np.int64(step), events0=np.int64(extra["events0"]), coll0=np.int64(extra["coll0"]))
    new_extra = {"step": step, "total": total, "complete": step >= total, "chunks": step,
                 "wall_s": float(extra.get("wall_s", 0.0))}
    save_checkpoint(dst or src, header["kind"], p, state, extra=new_extra)
    return new_extra


if __name__ == "__main__":
    if not 2 <= len(sys.argv) <= 3:
        sys.exit(__doc__)
    print(upgrade(*sys.argv[1:]))
