"""Campaigns: parameter sweeps on an Executor or a Dask cluster, a results store, the validation report.

* :mod:`.store`  -- :class:`Job` (content-addressed), :class:`Store` (atomic self-checking records, tidy CSV);
* :mod:`.kinds`  -- the job kinds a sweep can run (:func:`register_kind`);
* :mod:`.sweep`  -- :class:`SweepSpec`, :func:`load_sweep` (TOML), :func:`run_sweep`.
"""

from .kinds import KINDS, register_kind, run_job
from .store import Job, Store
from .sweep import SweepResult, SweepSpec, load_sweep, run_sweep

__all__ = ["KINDS", "Job", "Store", "SweepResult", "SweepSpec", "load_sweep", "register_kind", "run_job",
           "run_sweep"]
