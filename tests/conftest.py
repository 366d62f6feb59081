import numpy as np
import pytest

from microbot_rl import FreeSpace, Scene, StraightVessel, place_rbcs


@pytest.fixture(scope="session")
def free_scene() -> Scene:
    return Scene(FreeSpace())


@pytest.fixture(scope="session")
def r25_scene() -> Scene:
    """R25 H100 at the paper's 11.6 %."""
    return place_rbcs(StraightVessel(25.0, 100.0), 0.116, seed=11)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)
