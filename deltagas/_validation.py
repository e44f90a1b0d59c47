"""Input validation shared by the whole package.

Every public entry point checks its physical parameters here, so that bad input fails early with a
message that names the parameter, never with a NaN or a traceback from deep inside a solver.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np

from . import config


def _as_float(name: str, value) -> float:
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


def check_alpha(alpha) -> float:
    """Coefficient of normal restitution, 0 < alpha <= 1 (seed, below (2.2))."""
    alpha = _as_float("alpha", alpha)
    if not 0.0 < alpha <= 1.0:
        raise ValueError(f"alpha (restitution coefficient) must lie in (0, 1], got {alpha:g}")
    return alpha


def check_delta(delta, name: str = "delta") -> float:
    """The speed Delta added to the normal relative velocity, Delta >= 0."""
    delta = _as_float(name, delta)
    if delta < 0.0:
        raise ValueError(f"{name} must be >= 0, got {delta:g}")
    return delta


def check_delta_star(delta_star, name: str = "delta_star"):
    """Reduced speed Delta* = Delta / v0 >= 0; scalars or arrays."""
    if np.ndim(delta_star) == 0:
        return check_delta(delta_star, name)
    arr = np.asarray(delta_star, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    if np.any(arr < 0):
        raise ValueError(f"{name} must be >= 0, got min {arr.min():g}")
    return arr


def check_dim(dim) -> int:
    """Spatial dimension d: the formulas are written for general d, supported are 2 and 3."""
    if isinstance(dim, bool) or not isinstance(dim, (Integral, np.integer)):
        if isinstance(dim, (Real, np.floating)) and float(dim).is_integer():
            dim = int(dim)
        else:
            raise ValueError(f"dim must be an integer in {config.SUPPORTED_DIMS}, got {dim!r}")
    dim = int(dim)
    if dim not in config.SUPPORTED_DIMS:
        raise ValueError(f"dim must be one of {config.SUPPORTED_DIMS}, got {dim}")
    return dim


def check_positive(value, name: str) -> float:
    value = _as_float(name, value)
    if value <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value:g}")
    return value


def check_formulas(formulas) -> str:
    if formulas is None:
        formulas = config.DEFAULT_FORMULAS
    if formulas not in config.FORMULA_SETS:
        raise ValueError(f"formulas must be one of {config.FORMULA_SETS}, got {formulas!r}")
    return formulas
