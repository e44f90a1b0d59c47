"""Result objects: attribute access, a readable table, and JSON with provenance."""

from __future__ import annotations

import json
import math
from dataclasses import fields, is_dataclass

import numpy as np


def jsonable(obj):
    """Convert NumPy scalars/arrays and nested containers to plain JSON types (NaN -> None)."""
    if is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in fields(obj) if not f.name.startswith("_")}
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj


class ResultMixin:
    """Mixin for dataclass results: ``as_dict()``, ``to_json()``, and a table as ``str()``."""

    _table_keys: tuple = ()

    def as_dict(self) -> dict:
        return jsonable(self)

    def to_json(self, **kw) -> str:
        return json.dumps(self.as_dict(), **({"indent": 2} | kw))

    def table(self) -> str:
        d = self.as_dict()
        unc = d.get("uncertainty") or {}
        keys = self._table_keys or [k for k in d if k != "uncertainty"]
        width = max(len(k) for k in keys)
        lines = []
        for k in keys:
            v = d.get(k)
            if isinstance(v, float):
                s = f"{v: .8g}"
                if k in unc and unc[k] is not None:
                    s += f"  +- {unc[k]:.2g}"
            else:
                s = f" {v}"
            lines.append(f"{k:<{width}} {s}")
        return "\n".join(lines)

    def __str__(self):
        return self.table()
