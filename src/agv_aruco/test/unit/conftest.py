"""Shared fixtures of agv_aruco's unit tests: the project's scenario/robot files, the default
parameters and agv_sim's renderer (test dependency only)."""
import dataclasses

import pytest

from agv_common import config
from agv_common.device import camera_matrix

from agv_aruco.params import load_params
from agv_aruco.pipeline import VisionPipeline


@pytest.fixture(scope="session")
def hardware():
    return config.load_robot(config.default_paths()["robot"])


@pytest.fixture(scope="session")
def scenario():
    return config.load_scenario(config.default_paths()["scenario"])


@pytest.fixture(scope="session")
def params():
    return load_params()


@pytest.fixture(scope="session")
def camera(hardware):
    return camera_matrix(hardware.camera)


@pytest.fixture(scope="session")
def renderer(hardware, scenario):
    from agv_sim.render import CameraRenderer
    return CameraRenderer(hardware, scenario)


@pytest.fixture()
def fresh_renderer(hardware, scenario):
    """A renderer of its own for the statistical tests: agv_sim's noise bank is drawn from the first
    frame's rng and kept, so with the shared one their numbers depended on which test rendered first
    (the covariance tests passed alone and failed in the whole run)."""
    from agv_sim.render import CameraRenderer
    return CameraRenderer(hardware, scenario)


@pytest.fixture()
def pipeline(params, hardware, scenario):
    """The pipeline of the default parameters, but every frame scanned whole: the tests feed it unrelated
    frames, whose markers a crop predicted from the previous frame would lose for one frame
    (test_aruco_roi.py tests the region-of-interest detection on related ones)."""
    p = dataclasses.replace(params, roi=dataclasses.replace(params.roi, enabled=False))
    return VisionPipeline(p, 1, hardware, scenario)
