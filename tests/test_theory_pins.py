"""Today's theory numbers, bit for bit: the steady-state table and `coefficients` on a grid.

tests/data/theory_pins.json was written by scripts/pin_theory.py before the theory modules were moved
behind the theory seam; every later version must reproduce it.  On the machine class that wrote it
(same NumPy, numba, Python and architecture) the comparison is exact; elsewhere vectorised math
libraries may round differently, and the comparison allows 1e-12 relative.
"""

import json
import platform
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

import deltagas

PINS = json.loads((Path(__file__).parent / "data" / "theory_pins.json").read_text())
SAME_PLATFORM = PINS["fingerprint"] == {"numpy": np.__version__, "numba": numba.__version__,
                                        "python": sys.version.split()[0], "machine": platform.machine()}
RTOL = 0.0 if SAME_PLATFORM else 1e-12


def _compare(pinned: dict, got: dict, where: str):
    for key, ref in pinned.items():
        if isinstance(ref, dict):
            _compare(ref, got[key], f"{where}.{key}")
            continue
        r, g = float(ref), got[key]
        assert g is not None, f"{where}.{key}: got None, pinned {ref}"
        if RTOL == 0.0:
            assert g == r, f"{where}.{key}: {g!r} != pinned {ref}"
        else:
            assert abs(g - r) <= RTOL * max(abs(r), 1e-300) + 1e-300, f"{where}.{key}: {g!r} vs pinned {ref}"


@pytest.mark.parametrize("dim", [2, 3])
def test_steady_table_is_pinned(dim):
    rows = [r for r in PINS["steady"] if r["dim"] == dim]
    assert len(rows) == 28
    for r in rows:
        st = deltagas.steady_state(r["alpha"], dim, r["method"], r["formulas"])
        _compare(r["values"], st.as_dict(), f"steady({r['alpha']}, {dim}, {r['method']}, {r['formulas']})")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("method", ["robust", "paper"])
def test_coefficients_are_pinned(dim, method):
    rows = [r for r in PINS["coefficients"] if r["dim"] == dim and r["method"] == method]
    assert len(rows) == 48
    for r in rows:
        c = deltagas.coefficients(r["alpha"], r["delta_star"], dim, r["formulas"], method)
        _compare(r["values"], c.as_dict(),
                 f"coefficients({r['alpha']}, {r['delta_star']}, {dim}, {r['formulas']}, {method})")
