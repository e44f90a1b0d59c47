import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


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
