import pytest

from sim.params import ServerParams


@pytest.fixture
def params() -> ServerParams:
    return ServerParams()
