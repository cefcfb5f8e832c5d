"""Covariance of each vision output from distance, pixel area and reprojection error (SPEC Secs. 4-6).

A pose from corners of side L px seen at distance z m is uncertain by about z * sigma_px / L along
the image plane and more along the ray; L ~ sqrt(area). With s = sigma_px / sqrt(area_px):
  sigma_depth = depth_gain * z * s + floor, sigma_lateral = lateral_gain * z * s + floor,
  sigma_heading = heading_gain * s + heading_floor,
sigma_px = max(reprojection error, pixel noise floor). The gains live in config/aruco.yaml.
"""
import math

import numpy as np


def corner_noise_ratio(area_px, reprojection_error_px, pixel_noise_floor_px):
    """s = max(reprojection error, floor) / sqrt(area): the corner noise relative to the size, 1."""
    sigma_px = max(float(reprojection_error_px), pixel_noise_floor_px)
    return sigma_px / math.sqrt(max(float(area_px), 1.0))


def planar_covariance(model, cov_params, distance_m, ray_heading_rad, area_px, reprojection_error_px):
    """3x3 covariance of (x, y, theta) [m^2, rad^2], row-major ready (``.ravel()``).

    ``ray_heading_rad`` is the heading of the camera-to-target ray in the output's frame: the depth
    sigma lies along it, the lateral sigma across it. ``model`` is a params.SigmaModel.
    """
    s = corner_noise_ratio(area_px, reprojection_error_px, cov_params.pixel_noise_floor_px)
    sigma_depth = min(model.depth_gain * distance_m * s + model.position_floor_m, cov_params.max_sigma_m)
    sigma_lateral = min(model.lateral_gain * distance_m * s + model.position_floor_m, cov_params.max_sigma_m)
    sigma_heading = min(model.heading_gain * s + model.heading_floor_rad, cov_params.max_sigma_rad)
    c, s_ = math.cos(ray_heading_rad), math.sin(ray_heading_rad)
    rot = np.array([[c, -s_], [s_, c]])
    cov = np.zeros((3, 3))
    cov[:2, :2] = rot @ np.diag([sigma_depth ** 2, sigma_lateral ** 2]) @ rot.T
    cov[2, 2] = sigma_heading ** 2
    return cov
