"""Modules of the repository's scripts/ and benchmarks/ folders (not part of the package), imported from
their files for the tests that check them."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def load_module(relpath):
    """The module at ``ROOT / relpath`` (e.g. "scripts/md_dense_campaign.py"), imported under its stem."""
    path = ROOT / relpath
    spec = importlib.util.spec_from_file_location(path.stem, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod
