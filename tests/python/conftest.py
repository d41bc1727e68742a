# The pytest suite of the Python module (targets/python). ctest runs one
# file per test (tests/python/CMakeLists.txt) with PYTHONPATH at the built
# module and the programs it compares against in the environment:
#   IWPGPE_HOST_SIM   iwpgpe-host-sim of the same build
#   IWPGPE_PY_PEER    iwpgpe-py-checkpoint-peer (the C++ side of the checkpoint interchange)
# By hand: PYTHONPATH=build/release/targets/python IWPGPE_HOST_SIM=... /usr/bin/python3 -m pytest tests/python
# Nothing here skips: a missing program or package is a failure.
import os

import pytest


def _program(var):
    path = os.environ.get(var)
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"{var} is not set to an executable (ctest sets it; by hand: export {var}=build/release/...)")
    return path


@pytest.fixture(scope="session")
def host_sim():
    return _program("IWPGPE_HOST_SIM")


@pytest.fixture(scope="session")
def peer():
    return _program("IWPGPE_PY_PEER")
