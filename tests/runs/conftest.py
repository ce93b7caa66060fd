"""The run tests' shared run: the small run of :data:`helpers.SMALL`, complete."""

import pytest

from granular_rt.cli import main

from .helpers import EXAMPLE, SMALL, sets


@pytest.fixture(scope="session")
def reference(tmp_path_factory):
    run = tmp_path_factory.mktemp("ref") / "run"
    assert main(["simulate", str(EXAMPLE), *sets(SMALL), "-o", str(run), "-q"]) == 0
    return run
