"""Shared fixtures of agv_aruco's unit tests: the project's scenario/robot files, the default
parameters, agv_sim's renderer (test dependency only) and a helper to project known 3D corners."""
import cv2
import numpy as np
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
def pipeline(params, hardware, scenario):
    return VisionPipeline(params, 1, hardware, scenario)


def project(T_cam_obj, pts_obj, K, D, noise_px=0.0, seed=0):
    """Pixels (N, 2) of points (N, 3) of a frame posed at T_cam_obj, plus Gaussian noise."""
    rvec, _ = cv2.Rodrigues(np.ascontiguousarray(T_cam_obj[:3, :3]))
    px, _ = cv2.projectPoints(np.asarray(pts_obj, dtype=float), rvec, T_cam_obj[:3, 3], K, D)
    px = px.reshape(-1, 2)
    if noise_px > 0.0:
        px = px + np.random.default_rng(seed).normal(0.0, noise_px, px.shape)
    return px
