"""The results store: one self-checking JSON record per finished job, and a tidy table of them.

Layout of a store folder::

    records/<job id>.json      one record per finished job (written atomically)
    records/corrupt/           records that failed their checksum or could not be parsed (kept for
                               inspection; their jobs are run again)
    table.csv                  every record flattened into one row (written by :func:`write_table`)

A record holds the job (kind, parameters, seed), its results, timings, host, package version and a
SHA-256 checksum of all of that; a truncated, edited or partial record fails the check and is never used.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import platform
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from .._results import jsonable
from .._version import __version__
from ..io import atomic_write_text


def canonical(obj) -> str:
    """Canonical JSON (sorted keys, no spaces): the basis of job ids and checksums."""
    return json.dumps(jsonable(obj), sort_keys=True, separators=(",", ":"))


def _freeze(value, name):
    """A hashable parameter value: lists become tuples (the id and the records see them as lists)."""
    if isinstance(value, list):
        return tuple(_freeze(v, name) for v in value)
    if isinstance(value, dict):
        raise ValueError(f"parameter {name!r}: values must be numbers, strings, booleans or lists, not a table")
    return value


@dataclass(frozen=True)
class Job:
    """One unit of work: a job ``kind`` (see :mod:`deltagas.campaigns.kinds`), its parameters and seed."""

    kind: str
    params: tuple  # sorted (name, value) pairs, hashable
    seed: int

    @classmethod
    def make(cls, kind: str, params: dict, seed: int) -> "Job":
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        return cls(kind, tuple(sorted((k, _freeze(v, k)) for k, v in jsonable(params).items())), int(seed))

    @property
    def parameters(self) -> dict:
        return dict(self.params)

    @property
    def id(self) -> str:
        """Content address: the same (kind, parameters, seed) always has the same id."""
        payload = canonical({"kind": self.kind, "params": self.parameters, "seed": self.seed})
        return hashlib.sha256(payload.encode()).hexdigest()[:24]

    def as_dict(self) -> dict:
        return {"kind": self.kind, "params": self.parameters, "seed": self.seed, "id": self.id}


class Store:
    """A folder of job records."""

    def __init__(self, root):
        self.root = Path(root)
        self.records = self.root / "records"
        self.records.mkdir(parents=True, exist_ok=True)

    def path(self, job: Job) -> Path:
        return self.records / f"{job.id}.json"

    # --- writing ------------------------------------------------------------------------------------
    def write(self, job: Job, results: dict, timings: dict) -> Path:
        body = {
            "job": job.as_dict(),
            "results": jsonable(results),
            "timings": jsonable(timings),
            "version": __version__,
            "host": platform.node(),
            "pid": os.getpid(),
            "written": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        }
        body["checksum"] = hashlib.sha256(canonical(body).encode()).hexdigest()
        return atomic_write_text(self.path(job), json.dumps(body, indent=1) + "\n")

    # --- reading ------------------------------------------------------------------------------------
    def read(self, job: Job, quarantine: bool = True) -> dict | None:
        """The valid record of ``job``, or None (absent, or corrupt: then moved to records/corrupt/ unless
        ``quarantine`` is false, the way to read a store one may not write to)."""
        p = self.path(job)
        if not p.exists():
            return None
        rec = self._parse(p)
        if rec is None or rec["job"].get("id") != job.id:
            if quarantine:
                self._quarantine(p)
            return None
        return rec

    def _parse(self, p: Path) -> dict | None:
        try:
            rec = json.loads(p.read_text())
            checksum = rec.pop("checksum")
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            return None
        if not isinstance(rec, dict) or hashlib.sha256(canonical(rec).encode()).hexdigest() != checksum:
            return None
        rec["checksum"] = checksum
        return rec

    def _quarantine(self, p: Path) -> None:
        bad = self.records / "corrupt"
        bad.mkdir(exist_ok=True)
        shutil.move(str(p), str(bad / f"{p.stem}.{int(time.time() * 1e6)}.json"))

    def done(self, job: Job) -> bool:
        return self.read(job) is not None

    def all_records(self) -> list[dict]:
        """Every valid record (corrupt ones are quarantined on the way; the hidden temporary files of atomic
        writes, in progress or left by a killed writer, are not records and are left alone)."""
        out = []
        for p in sorted(self.records.glob("*.json")):
            if p.name.startswith("."):
                continue
            rec = self._parse(p)
            if rec is None:
                self._quarantine(p)
            else:
                out.append(rec)
        return out

    # --- the tidy table -----------------------------------------------------------------------------
    def table_rows(self) -> list[dict]:
        """One flat dict per record: ``kind``, ``seed``, ``id``, parameters as columns, results flattened
        (``{"mean", "err"}`` objects become ``name`` and ``name_err``, nested dicts ``outer.inner``, short
        lists JSON text; time series and other long lists are only in the record), timings, version."""
        rows = []
        for rec in self.all_records():
            row = {"id": rec["job"]["id"], "kind": rec["job"]["kind"], "seed": rec["job"]["seed"]}
            row.update(rec["job"]["params"])
            row.update(_flatten(rec["results"]))
            row.update({f"t_{k}": v for k, v in rec["timings"].items()})
            row["version"] = rec["version"]
            rows.append(row)
        return rows

    def write_table(self, path=None) -> Path:
        """Write :meth:`table_rows` as CSV (pandas: ``pd.read_csv(path)``)."""
        rows = self.table_rows()
        cols = []
        for r in rows:
            cols += [c for c in r if c not in cols]
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        return atomic_write_text(Path(path) if path else self.root / "table.csv", buf.getvalue())


#: Lists up to this length are written into the table as JSON text; longer ones (series) are not.
TABLE_MAX_LIST = 8


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict) and set(v) >= {"mean", "err"}:
            out[name] = v["mean"]
            out[f"{name}_err"] = v["err"]
        elif isinstance(v, dict):
            out.update(_flatten(v, f"{name}."))
        elif isinstance(v, list):
            if len(v) <= TABLE_MAX_LIST and not any(isinstance(x, (list, dict)) for x in v):
                out[name] = json.dumps(v)  # short lists (fit windows, modes) as JSON text
            # longer lists (time series, per-replica arrays) stay in the record only
        else:
            out[name] = v
    return out
