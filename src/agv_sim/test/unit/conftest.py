"""Fixtures shared by the simulator's unit tests: the real robot and scenario YAML files."""
import pytest

from agv_common import config


@pytest.fixture(scope="module")
def hw():
    return config.load_robot(config.default_paths()["robot"])


@pytest.fixture(scope="module")
def scenario():
    return config.load_scenario(config.default_paths()["scenario"])
