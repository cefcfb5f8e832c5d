"""Covariance of each vision output from distance, pixel area and reprojection error (SPEC Secs. 4-6).

A pose from corners of side L px seen at distance z m is uncertain by about z * sigma_px / L along
the image plane and more along the ray; L ~ sqrt(area). With s = sigma_px / sqrt(area_px):
  sigma_depth = depth_gain * z * s + floor, sigma_lateral = lateral_gain * z * s + floor,
  sigma_heading = heading_gain * s + heading_floor,
sigma_px = max(reprojection error, pixel noise floor). The gains live in config/aruco.yaml; every
sigma of a model is then multiplied by its ``inflation`` (1 = as fitted on agv_sim's default frames;
above 1 where the bench's unseen rendering conditions measured the fitted model over-confident).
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
    k = model.inflation
    sigma_depth = min(k * (model.depth_gain * distance_m * s + model.position_floor_m), cov_params.max_sigma_m)
    sigma_lateral = min(k * (model.lateral_gain * distance_m * s + model.position_floor_m), cov_params.max_sigma_m)
    sigma_heading = min(k * (model.heading_gain * s + model.heading_floor_rad), cov_params.max_sigma_rad)
    # rot diag(depth^2, lateral^2) rot' with rot the rotation by the ray heading, written out
    c, s_ = math.cos(ray_heading_rad), math.sin(ray_heading_rad)
    a, b = sigma_depth ** 2, sigma_lateral ** 2
    xy = c * s_ * (a - b)
    return np.array([[c * c * a + s_ * s_ * b, xy, 0.0], [xy, s_ * s_ * a + c * c * b, 0.0],
                     [0.0, 0.0, sigma_heading ** 2]])


def landmark_covariance(model, cov_params, distance_m, ray_heading_rad, area_px, reprojection_error_px,
                        view_angle_rad, half_side_m, lever_xy_m, heading_gap_rad=0.0):
    """3x3 covariance of a landmark fix (x, y, theta) of base_link in map (SPEC Sec. 6).

    Two error sources, measured on rendered frames (README "Covariance check"):
    - the diamond's position in the image: depth/lateral sigmas along/across the ray, as
      ``planar_covariance``;
    - its rotation about the vertical axis, which moves the robot on a circle around the diamond:
      a heading error phi comes with a position error phi * z x (base - landmark), so the heading
      and the lateral position are fully correlated (cov += sigma_phi^2 g g', g = [-ly, lx, 1] with
      ``lever_xy_m`` = base - landmark in map). The rotation is seen through the foreshortening
      of the diamond, first order in sin(view angle) plus a perspective term half_side / distance:
      sigma_phi = heading_gain * s / (|sin(view_angle)| + half_side / distance) + heading_floor.
      A near head-on diamond hence gets a wider heading sigma than an oblique one.
    ``heading_gap_rad``: when the other pose branch fits about as well, sigma_phi >= that gap.
    """
    cov = planar_covariance(model, cov_params, distance_m, ray_heading_rad, area_px, reprojection_error_px)
    s = corner_noise_ratio(area_px, reprojection_error_px, cov_params.pixel_noise_floor_px)
    leverage = abs(math.sin(view_angle_rad)) + half_side_m / max(distance_m, 1e-6)
    sigma_phi = min(max(model.inflation * (model.heading_gain * s / leverage + model.heading_floor_rad),
                        abs(heading_gap_rad)), cov_params.max_sigma_rad)
    g = np.array([-float(lever_xy_m[1]), float(lever_xy_m[0]), 1.0])
    cov[2, 2] = 0.0
    return cov + (sigma_phi ** 2 * g[:, None]) * g


def add_platform_angle_term(cov, jacobian, theta_p_sigma_rad, cov_params):
    """``cov`` + sigma^2 J J': an output computed with a platform angle theta_p uncertain by
    ``theta_p_sigma_rad`` (the platform turning while the image was taken, the angle's timing only known
    to ``timing.angle_latency_s``), ``jacobian`` J = d output / d theta_p. sigma capped at max_sigma_rad."""
    sigma = min(float(theta_p_sigma_rad), cov_params.max_sigma_rad)
    J = np.asarray(jacobian, dtype=float)
    return cov + (sigma * sigma) * np.outer(J, J)
