"""Result objects: attribute access, a readable table, and JSON with provenance."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields, is_dataclass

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
        """Every public field as plain JSON types (arrays as lists, NaN as None), nested results included."""
        return jsonable(self)

    @classmethod
    def from_dict(cls, d: dict):
        """Rebuild a result from its ``as_dict()`` (e.g. a JSON record): fields annotated ``np.ndarray``
        become float arrays (``None`` -> NaN), ``MeanErr`` fields MeanErr objects, nested result lists stay
        as read.  Keys that are not fields are ignored; a missing field without default raises
        ``ValueError`` naming it."""
        from dataclasses import MISSING

        if not is_dataclass(cls):
            raise TypeError(f"{cls.__name__} is not a dataclass")
        kw = {}
        for f in fields(cls):
            if f.name.startswith("_"):
                continue
            if f.name not in d:
                if f.default is MISSING and f.default_factory is MISSING:
                    raise ValueError(f"{cls.__name__}.from_dict: missing field {f.name!r}")
                continue
            v, ann = d[f.name], str(f.type)
            if "ndarray" in ann and v is not None:
                v = np.asarray(v, dtype=float)
            elif ann.startswith("MeanErr") and isinstance(v, dict):
                v = MeanErr(float("nan") if v["mean"] is None else v["mean"],
                            float("nan") if v["err"] is None else v["err"], v.get("n", 0))
            elif ann == "float" and v is None:
                v = float("nan")
            elif ann == "tuple" and isinstance(v, list):
                v = tuple(v)
            kw[f.name] = v
        return cls(**kw)

    def to_json(self, **kw) -> str:
        """:meth:`as_dict` as a JSON string (indent 2 unless ``kw`` says otherwise; ``kw`` go to ``json.dumps``)."""
        return json.dumps(self.as_dict(), **({"indent": 2} | kw))

    def table(self, keys=None) -> str:
        """A readable two-column table of the fields ``keys`` (default: all; what ``str()`` and the command
        line print)."""
        d = self.as_dict()
        unc = d.get("uncertainty") or {}
        keys = keys or self._table_keys or [k for k in d if k != "uncertainty"]
        width = max(len(k) for k in keys)
        lines = []
        for k in keys:
            v = d.get(k)
            if isinstance(v, float):
                s = f"{v: .8g}"
                if k in unc and unc[k] is not None:
                    s += f"  +- {unc[k]:.2g}"
            elif isinstance(v, dict):
                opts = ", ".join(f"{kk}={vv}" for kk, vv in v.items() if kk != "name")
                s = f" {v['name']} ({opts})" if "name" in v else f" {opts}"
            else:
                s = f" {v}"
            lines.append(f"{k:<{width}} {s}")
        return "\n".join(lines)

    def __str__(self):
        return self.table()


@dataclass
class MeanErr(ResultMixin):
    """A mean with its standard error (one standard deviation of the mean)."""

    mean: float
    err: float
    n: int = 0  # number of independent blocks or replicas behind the error bar

    def __format__(self, spec):
        return f"{self.mean:{spec or '.6g'}} +- {self.err:.2g}"
