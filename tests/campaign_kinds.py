"""Job kinds for the fault tests of the campaigns (registered by conftest.py, never shipped).

``echo``: deterministic pseudo-results from (params, seed), after sleeping ``params['sleep']`` seconds;
``crash_once``: kills its own worker process the first time it runs for a given marker file, then behaves
like ``echo`` (a worker lost mid-sweep).
"""

import os
import time
from pathlib import Path

from deltagas._rng import uniform


def echo(params: dict, seed: int) -> dict:
    """Deterministic pseudo-results from (params, seed); sleeps ``params['sleep']`` seconds."""
    time.sleep(float(params.get("sleep", 0.0)))
    x = float(params.get("x", 0.0))
    return {"value": {"mean": x + uniform(seed, int(1000 * x) % 2**31, 0, 0), "err": 0.1},
            "pid": os.getpid()}


def crash_once(params: dict, seed: int) -> dict:
    """Kills its own worker process the first time it runs for a given marker file, then echoes."""
    marker = Path(params["marker"])
    if not marker.exists():
        marker.write_text("crashed once\n")
        os._exit(13)
    return echo({k: v for k, v in params.items() if k != "marker"}, seed)
