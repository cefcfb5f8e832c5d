"""Covariance consistency of the landmark fixes: how often a fix's error against the reference
(OptiTrack or the simulator's truth) lies within its own stated 2 sigma (no ROS).

A fix is the observer's pose from one diamond (``aruco/landmarks``: robot_pose and its 3x3
covariance over x, y, theta). For a consistent covariance 95.4 % of the errors lie within
2 sigma on each axis, and 95.4 % have a squared Mahalanobis distance below 8.03 (chi-square, 3
degrees of freedom). Much less: the covariance (or the gates fitted to it) is too tight for the
lab; much more: too loose.
"""
from dataclasses import dataclass

import numpy as np

from agv_common.angles import wrap_angle

CHI2_3DOF_2SIGMA = 8.03     # P(chi2_3 < 8.03) = 0.954, the 2-sigma probability of one axis


@dataclass(frozen=True)
class Consistency:
    fixes: int
    within_2sigma_x: float       # fractions 0..1
    within_2sigma_y: float
    within_2sigma_theta: float
    within_2sigma_mahalanobis: float
    error_xy_median_m: float
    error_xy_p90_m: float


def fix_errors(fixes, truth):
    """(errors (N, 3) fix - reference at the fix's stamp, covariances (N, 3, 3)); ``fixes``:
    [(t, x, y, theta, covariance 9)], ``truth``: (M, 4) rows t, x, y, theta; fixes outside the
    reference's time span are left out."""
    truth = np.asarray(truth, dtype=float)
    theta = np.unwrap(truth[:, 3])
    errors, covs = [], []
    for t, x, y, th, cov in fixes:
        if not truth[0, 0] <= t <= truth[-1, 0]:
            continue
        ref = (np.interp(t, truth[:, 0], truth[:, 1]), np.interp(t, truth[:, 0], truth[:, 2]),
               np.interp(t, truth[:, 0], theta))
        errors.append((x - ref[0], y - ref[1], wrap_angle(th - ref[2])))
        covs.append(np.asarray(cov, dtype=float).reshape(3, 3))
    return np.array(errors).reshape(-1, 3), np.array(covs).reshape(-1, 3, 3)


def consistency(errors, covs):
    """Consistency of fix errors (N, 3) with their covariances (N, 3, 3)."""
    if len(errors) == 0:
        raise ValueError("no landmark fix within the reference's time span")
    sigma = np.sqrt(np.maximum(np.einsum("nii->ni", covs), 1e-18))
    within = np.abs(errors) <= 2.0 * sigma
    d2 = np.array([e @ np.linalg.solve(c, e) if np.linalg.det(c) > 0 else np.inf for e, c in zip(errors, covs)])
    xy = np.hypot(errors[:, 0], errors[:, 1])
    return Consistency(len(errors), *(float(v) for v in within.mean(axis=0)), float(np.mean(d2 < CHI2_3DOF_2SIGMA)),
                       float(np.median(xy)), float(np.percentile(xy, 90)))


def read_fixes(path, robot_id):
    """[(t, x, y, theta, covariance)] of robot ``robot_id``'s aruco/landmarks fixes in a bag."""
    import rosbag
    out = []
    with rosbag.Bag(path) as bag:
        for _, msg, _ in bag.read_messages(topics=["/robot%d/aruco/landmarks" % robot_id]):
            t = msg.header.stamp.to_sec()
            for o in msg.observations:
                out.append((t, o.robot_pose.x, o.robot_pose.y, o.robot_pose.theta, tuple(o.covariance)))
    return out
