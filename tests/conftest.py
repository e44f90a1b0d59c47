import os
import subprocess
import sys
from pathlib import Path

import pytest

from deltagas.campaigns.kinds import register_kind

os.environ.setdefault("MPLBACKEND", "Agg")

# the fault-test job kinds live with the tests (tests/campaign_kinds.py), not in the library
register_kind("test.echo", "campaign_kinds:echo")
register_kind("test.crash_once", "campaign_kinds:crash_once")


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", default=False, help="run long physics validations")


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: long validations, run with --slow")
    if hasattr(config.option, "loadscopereorder"):
        # pytest-xdist >= 3.6 hands out the files of --dist loadfile by their number of tests (most first),
        # which would undo the order set in pytest_collection_modifyitems: keep ours
        config.option.loadscopereorder = False


def pytest_sessionstart(session):
    """Fill the numba cache once, before any test (and before pytest-xdist starts its workers): the kernel
    groups of tests/warm_cache.py compile side by side, in subprocesses that import this same package."""
    if hasattr(session.config, "workerinput") or os.environ.get("NUMBA_DISABLE_JIT") == "1":
        return
    import deltagas

    root = str(Path(deltagas.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")])}
    script = str(Path(__file__).with_name("warm_cache.py"))
    procs = [subprocess.Popen([sys.executable, script, *group], env=env)
             for group in (("lists", "cells"), ("dsmc", "theory"))]  # about 100 and 90 s of one core from cold
    for p in procs:
        p.wait()  # a failure here is not the tests' business: they compile what is missing themselves


# the files that take longest on one worker (warm numba cache, pytest --durations=0 on 2 workers, summed by
# file), longest first: they start first, so that the two workers finish together on the short files instead of
# one waiting while the other runs a long file picked up last
LONG_FILES = ("test_second_sonine.py", "test_validate.py", "test_manual.py", "test_campaigns.py",
              "test_particles_structure.py", "test_md_engine.py", "test_cli.py", "test_dsmc_heat.py", "test_enskog.py",
              "test_dsmc_kernel.py", "test_md_response.py", "test_hydro_solver.py", "test_dsmc_cli.py",
              "test_enskog_hydro.py", "test_md_dense.py", "test_particles_trajectory.py", "test_theory_pins.py",
              "test_verify.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONG_FILES)}
    items.sort(key=lambda item: rank.get(item.path.name, len(LONG_FILES)))  # stable: file order kept otherwise
    if config.getoption("--slow"):
        return
    skip = pytest.mark.skip(reason="long validation: run with --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(params=[2, 3], ids=["d2", "d3"])
def dim(request):
    """One test body, run in d = 2 and d = 3."""
    return request.param
