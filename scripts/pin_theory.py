"""Write tests/data/theory_pins.json: today's theory numbers, to be reproduced bit for bit.

The file pins the steady-state table of `deltagas reproduce` (every alpha of the summary, d = 2 and 3,
both steady methods, both formula sets) and `coefficients` on a grid of (alpha, Delta*, d) for both
formula sets and both identification methods, with their uncertainties.  Run it only to re-pin after a
deliberate change of the numbers (and say why in the commit).
"""

from __future__ import annotations

import json
import platform
import sys
from pathlib import Path

import numba
import numpy as np

import deltagas

ALPHAS_STEADY = (0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0)
ALPHAS_COEF = (0.5, 0.8, 0.9, 1.0)
DELTA_STARS = (0.0, 0.01, 0.05, 0.1, 0.2, 0.4)


def numeric(d: dict) -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, float):
            out[k] = repr(v)
        elif isinstance(v, dict):
            out[k] = {kk: repr(vv) for kk, vv in v.items() if isinstance(vv, float)}
    return out


def main(path: str = "tests/data/theory_pins.json") -> None:
    steady, coef = [], []
    for dim in (2, 3):
        for formulas in ("verified", "seed"):
            for method in ("closed", "normal"):
                for alpha in ALPHAS_STEADY:
                    st = deltagas.steady_state(alpha, dim, method, formulas)
                    steady.append({"alpha": alpha, "dim": dim, "method": method, "formulas": formulas,
                                   "values": numeric(st.as_dict())})
            for method in ("robust", "paper"):
                for alpha in ALPHAS_COEF:
                    for x in DELTA_STARS:
                        c = deltagas.coefficients(alpha, x, dim, formulas, method)
                        coef.append({"alpha": alpha, "delta_star": x, "dim": dim, "method": method,
                                     "formulas": formulas, "values": numeric(c.as_dict())})
    fingerprint = {"numpy": np.__version__, "numba": numba.__version__, "python": sys.version.split()[0],
                   "machine": platform.machine()}
    Path(path).write_text(json.dumps({"fingerprint": fingerprint, "steady": steady, "coefficients": coef},
                                     indent=1) + "\n")
    print(f"wrote {path}: {len(steady)} steady states, {len(coef)} coefficient sets")


if __name__ == "__main__":
    main(*sys.argv[1:])
