#!/usr/bin/env python3
"""agv_lab bench: the calibration tools' recovered-parameter errors on simulated data with
known injected errors (the same generators as the tests, test/unit/calibration_sim.py), over a
few lab seeds: medians and p90 of each tool's worst error per seed. Writes one flat JSON (--out).

Keys (calib.*): odometry radius / separation error (fraction), intrinsics focal error
(fraction) and model error (px, the largest ray displacement over the image), landmark position
(m) and yaw (rad) error, camera mount position (m) and rotation (rad) error, marker position
error (m), the hexagon markers' heading-relevant rotation error (rad, about the face's vertical:
what Eq. 18 reads), the servo zero measured from the cube against the truth (rad) and, for
comparison, the zero itself (the error of assuming none). Not in make test (about a minute per seed).
"""
import argparse
import dataclasses
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "unit"))

import calibration_sim as sim  # noqa: E402

from agv_common import device  # noqa: E402
from agv_common.transforms import T_from_pose2d, make_T, rot_z  # noqa: E402

from agv_lab.calibration import device_markers, intrinsics, mount, odometry, survey  # noqa: E402

CAMERA_ONLY = dict(distortion_mean=(0.0,) * 5, distortion_std=(0.0,) * 5, focal_std_frac=0.0,
                   principal_point_std_px=0.0, landmark_xyz_std_m=0.0, landmark_yaw_std_rad=0.0)


def _rotation(R):
    return math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))


def odometry_errors(seed):
    block = sim.lab(seed=seed, wheel_radius_std_frac=0.01, wheel_separation_std_frac=0.02)
    ticks, truth, robot = sim.drive_path(2, block, seed=seed)
    cal = odometry.fit_odometry(ticks, truth, sim.HW.drive.ticks_per_revolution)
    r_l, r_r = sim.effective_radii(robot)
    return (max(abs(cal.wheel_radius_left_m / r_l - 1), abs(cal.wheel_radius_right_m / r_r - 1)),
            abs(cal.wheel_separation_m / robot.drive.true_separation - 1))


def intrinsics_errors(seed):
    block = sim.lab(seed=seed, distortion_mean=(-0.1, 0.05, 0.0, 0.0, 0.0), focal_std_frac=0.02,
                    principal_point_std_px=5.0)
    hw = sim.imperfections.draw_robot(block, 1, sim.HW).hardware
    cal = intrinsics.calibrate(sim.checkerboard_views(hw, (8, 6), 0.03, 20, seed=seed), (8, 6), 0.03)
    K, D = device.camera_matrix(hw.camera)
    return (max(abs(cal.fx_px / hw.camera.fx_px - 1), abs(cal.fy_px / hw.camera.fy_px - 1)),
            intrinsics.max_distortion_difference_px(K, D, cal.matrix(), cal.distortion, (640, 480)))


def _wall(block):
    poses = [(x, y, math.pi / 2) for x in (0.8, 1.5, 2.2, 2.9) for y in (1.7, 2.2)]
    views, robot = sim.wall_views(1, block, poses, tuple(np.linspace(-0.6, 0.6, 5)))
    return views, robot


def survey_errors(seed):
    block = sim.lab(seed=seed, mount_xyz_std_m=0.0, mount_rpy_std_rad=0.0, servo_zero_std_rad=0.0,
                    **dict(CAMERA_ONLY, landmark_xyz_std_m=0.02, landmark_yaw_std_rad=0.04))
    views, robot = _wall(block)
    K, D = device.camera_matrix(sim.HW.camera)
    got = survey.survey([(survey.camera_pose(p, a, sim.HW), img) for _, img, a, p in views], sim.SCENARIO.landmarks,
                        K, D)
    truth = sim.imperfections.true_scenario(block, sim.SCENARIO).landmarks
    pos = max(math.dist((s.x, s.y, s.z), (t.x, t.y, t.z)) for s, t in zip(got, truth.items))
    yaw = max(abs(s.normal_yaw - t.normal_yaw) for s, t in zip(got, truth.items))
    return pos, yaw


def mount_errors(seed):
    block = sim.lab(seed=seed, mount_xyz_std_m=0.006, mount_rpy_std_rad=0.02, servo_zero_std_rad=0.03,
                    marker_xyz_std_m=0.0, marker_rpy_std_rad=0.0, **CAMERA_ONLY)
    views, robot = _wall(block)
    K, D = device.camera_matrix(sim.HW.camera)
    cal = mount.calibrate_mount([(T_from_pose2d(p) @ device.T_base_platform(a, sim.HW), img)
                                 for _, img, a, p in views], sim.SCENARIO.landmarks, sim.HW, K, D)
    truth = make_T(rot_z(robot.truth.servo_zero_rad), np.zeros(3)) @ device.T_platform_camera(robot.truth.hardware)
    got = mount.T_platform_camera(np.r_[cal.mount_xyz_m, cal.mount_rpy_rad])
    return float(np.linalg.norm(got[:3, 3] - truth[:3, 3])), _rotation(got[:3, :3].T @ truth[:3, :3])


def marker_errors(seed):
    block = sim.lab(seed=seed, mount_xyz_std_m=0.0, mount_rpy_std_rad=0.0, servo_zero_std_rad=0.0, **CAMERA_ONLY)
    views, others, observer = sim.device_views(block, 2, (2.0, 1.5, 0.3), (0.45, 0.6),
                                          np.radians(np.arange(0.0, 360.0, 30.0)), (-0.9, 0.0, 0.9))
    K, D = device.camera_matrix(sim.HW.camera)
    seen = [(survey.camera_pose(p, 0.0, sim.HW), img, others[t][0][2], others[t][0][1]) for t, img, _, p in views]
    cal = device_markers.calibrate_markers(seen, 2, sim.HW, K, D)
    truth = dict(observer.renderer._hardware_by_robot[2].marker_offsets)
    return [float(np.linalg.norm(np.subtract(m.offset[:3], truth[m.marker_id][:3]))) for m in cal]


def servo_zero_errors(seed):
    """(|servo zero measured - true|, |true zero|, [hexagon markers' error about their vertical]) of
    robot 2 with the default zero (0.02 rad) and placement spreads, the observer's chain exact."""
    block = sim.lab(seed=seed, mount_xyz_std_m=0.0, mount_rpy_std_rad=0.0, **CAMERA_ONLY)
    views, others, observer = sim.device_views(block, 2, (2.0, 1.5, 0.3), (0.45, 0.6),
                                               np.radians(np.arange(0.0, 360.0, 30.0)), (-0.9, 0.0, 0.9),
                                               servo_zero=True)
    K, D = device.camera_matrix(sim.HW.camera)
    zero_observer = observer.truth.servo_zero_rad
    seen = [(survey.camera_pose(p, zero_observer, sim.HW), img, others[t][0][2], others[t][0][1])
            for t, img, _, p in views]
    cal = device_markers.calibrate_markers(seen, 2, sim.HW, K, D)
    zero = device_markers.servo_zero(cal, 2, sim.HW)
    truth = sim.imperfections.draw_robot(block, 2, sim.HW)
    true_faces = {f.marker_id: f for f in device.device_faces(2, truth.hardware)}
    hw = dataclasses.replace(sim.HW, marker_offsets=tuple((m.marker_id, m.offset) for m in cal))
    heading = []
    for face in device.device_faces(2, hw):
        if face.part == device.HEXAGON and face.T_face_marker is not None:
            d = np.linalg.inv(true_faces[face.marker_id].T_part_face) @ face.T_part_face
            heading.append(abs(math.atan2(d[0, 2], d[2, 2])))
    return abs(zero.zero_offset_rad - truth.servo_zero_rad), abs(truth.servo_zero_rad), heading


def _stats(prefix, values, out):
    out[prefix + "_median"] = float(np.median(values))
    out[prefix + "_p90"] = float(np.percentile(values, 90))
    out[prefix + "_max"] = float(np.max(values))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", type=int, default=3, help="lab seeds per tool (default 3)")
    args = ap.parse_args(argv)
    seeds = range(21, 21 + args.seeds)
    out = {}
    odo = np.array([odometry_errors(s) for s in seeds])
    _stats("calib.odometry_radius_err_frac", odo[:, 0], out)
    _stats("calib.odometry_separation_err_frac", odo[:, 1], out)
    intr = np.array([intrinsics_errors(s) for s in seeds])
    _stats("calib.intrinsics_focal_err_frac", intr[:, 0], out)
    _stats("calib.intrinsics_model_err_px", intr[:, 1], out)
    sur = np.array([survey_errors(s) for s in seeds])
    _stats("calib.landmark_pos_err_m", sur[:, 0], out)
    _stats("calib.landmark_yaw_err_rad", sur[:, 1], out)
    mnt = np.array([mount_errors(s) for s in seeds])
    _stats("calib.mount_pos_err_m", mnt[:, 0], out)
    _stats("calib.mount_rot_err_rad", mnt[:, 1], out)
    _stats("calib.marker_pos_err_m", np.concatenate([marker_errors(s) for s in seeds]), out)
    zero = [servo_zero_errors(s) for s in seeds]
    _stats("calib.servo_zero_err_rad", [z[0] for z in zero], out)
    _stats("calib.servo_zero_uncalibrated_err_rad", [z[1] for z in zero], out)
    _stats("calib.marker_heading_err_rad", np.concatenate([z[2] for z in zero]), out)
    out["calib.seeds"] = args.seeds
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=1, sort_keys=True)
    print(json.dumps(out, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
