"""Shared fixtures: the project's scenario/robot files and the default controller parameters."""
import os

import pytest
import yaml

from agv_apf_control.params import params_from_dict
from agv_common import config

CONTROL_YAML = os.path.join(os.path.dirname(__file__), "..", "..", "config", "control.yaml")


@pytest.fixture(scope="session")
def hardware():
    return config.load_robot(config.default_paths()["robot"])


@pytest.fixture(scope="session")
def control_dict():
    with open(CONTROL_YAML) as stream:
        return yaml.safe_load(stream)


@pytest.fixture(scope="session")
def params(control_dict, hardware):
    return params_from_dict(control_dict, hardware)


@pytest.fixture(scope="session")
def paper_scenario():
    return config.load_scenario(config.default_paths()["scenario"])
