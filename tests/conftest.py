import os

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


def pytest_collection_modifyitems(config, items):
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
