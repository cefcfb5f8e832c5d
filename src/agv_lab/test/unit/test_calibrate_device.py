"""calibrate_device on a simulated bag with known marker placement errors recovers them, and the
detector's geometry (device_faces) then matches the truth; with a servo zero error injected it
measures the zero from the cube's common rotation and writes it into the device robot's file."""
import math

import numpy as np

from calibration_sim import HW, device_views, lab, script_main, write_view_bag

from agv_common import config, device
from agv_common.transforms import make_T, rot_z

from agv_lab.calibration import io
from agv_sim import imperfections

OFFSET_BOUND_M = 0.002        # each marker's centre on its face within 2 mm of the truth
ROTATION_MEDIAN_BOUND_RAD = 0.012   # the markers' rotations within 0.7 deg (median over the ten) ...
ROTATION_MAX_BOUND_RAD = 0.045      # ... and 2.6 deg (the worst: see the README, two faces fit at 0.9-1.6 px)
CAMERA_PERFECT = dict(distortion_mean=(0.0,) * 5, distortion_std=(0.0,) * 5, focal_std_frac=0.0,
                      principal_point_std_px=0.0, mount_xyz_std_m=0.0, mount_rpy_std_rad=0.0, servo_zero_std_rad=0.0,
                      landmark_xyz_std_m=0.0, landmark_yaw_std_rad=0.0)
TARGET_POSE = (2.0, 1.5, 0.3)
# the zero is the mean of the four cube markers' rotations about the platform axis: their placement
# yaws (1 deg spread) average to 0.5 deg, their fits add 0.3 deg (simulated labs: 0.2 deg median,
# 0.8 deg worst of 8; the zero's own spread here 1.7 deg)
SERVO_ZERO_BOUND_RAD = 0.016        # 0.9 deg


def _face_error(a, b):
    d = np.linalg.inv(a.T_part_face) @ b.T_part_face
    return float(np.linalg.norm(d[:3, 3])), math.acos(max(-1.0, min(1.0, (np.trace(d[:3, :3]) - 1.0) / 2.0)))


def test_recovers_injected_marker_offsets_from_a_bag(tmp_path):
    block = lab(seed=9, **CAMERA_PERFECT)          # the default marker spreads: 2 mm, 1 deg
    bearings = np.radians(np.arange(0.0, 360.0, 30.0))
    views, others, observer = device_views(block, 2, TARGET_POSE, (0.45, 0.6), bearings, (-0.9, 0.0, 0.9))
    bag = str(tmp_path / "device.bag")
    write_view_bag(bag, 1, views, HW.camera, others)
    out = str(tmp_path / "robot.yaml")
    assert script_main("calibrate_device")([bag, "--robot", "2", "--observer", "1", "--out", out]) == 0
    calibrated = config.load_robot(out)
    truth = {f.marker_id: f for f in device.device_faces(2, observer.renderer._hardware_by_robot[2])}
    nominal = {f.marker_id: f for f in device.device_faces(2, HW)}
    got = {f.marker_id: f for f in device.device_faces(2, calibrated)}
    assert max(_face_error(nominal[m], truth[m])[0] for m in truth) > 2.5 * OFFSET_BOUND_M   # the errors are real
    rotations = []
    for mid in truth:
        assert calibrated.marker_offset(mid) is not None, "marker %d not calibrated" % mid
        position, rotation = _face_error(got[mid], truth[mid])
        print(mid, position, rotation, _face_error(nominal[mid], truth[mid]))
        assert position < OFFSET_BOUND_M, "marker %d: %.2f mm off" % (mid, 1000 * position)
        rotations.append(rotation)
    assert np.median(rotations) < ROTATION_MEDIAN_BOUND_RAD and max(rotations) < ROTATION_MAX_BOUND_RAD, rotations
    _loads_as_ros_parameters(tmp_path, out)


def _loads_as_ros_parameters(tmp_path, robot_yaml):
    """roslaunch's parameter loader takes the written file (robot.launch loads it into robotN/robot):
    marker ids are string keys, which agv_common.config reads back as ids."""
    import subprocess
    import yaml
    launch = tmp_path / "load.launch"
    launch.write_text('<launch><rosparam command="load" file="%s" ns="robot2/robot"/></launch>' % robot_yaml)
    dump = yaml.safe_load(subprocess.run(["roslaunch", "--dump-params", str(launch)], stdout=subprocess.PIPE,
                                         universal_newlines=True, timeout=60, check=True).stdout)
    keys = [k for k in dump if k.startswith("/robot2/robot/device/marker_offsets/")]
    assert sorted(int(k.rsplit("/", 1)[1]) for k in keys) == sorted(m for m, _ in config.load_robot(robot_yaml)
                                                                    .marker_offsets)


def test_measures_the_servo_zero_from_the_cube(tmp_path):
    """Robot 2's cube turns at its reported angle + its servo zero (1.7 deg spread): the zero comes
    out of the cube markers' common rotation, is written to robot 2's file with its mount turned back
    by it (the robot's own camera chain unchanged), and the cube offsets are relative to it."""
    block = lab(seed=9, **dict(CAMERA_PERFECT, servo_zero_std_rad=0.03))
    bearings = np.radians(np.arange(0.0, 360.0, 30.0))
    views, others, observer = device_views(block, 2, TARGET_POSE, (0.45, 0.6), bearings, (-0.9, 0.0, 0.9),
                                           servo_zero=True)
    bag = str(tmp_path / "device.bag")
    write_view_bag(bag, 1, views, HW.camera, others)
    nominal_path = config.default_paths()["robot"]
    # the observer's chain as calibrated: its own zero known (its camera sees through it)
    observer_yaml = str(tmp_path / "robot1.yaml")
    io.write_yaml(observer_yaml, io.updated_yaml(config.load_yaml(nominal_path), {
        "servo.zero_offset_rad": observer.truth.servo_zero_rad}), "test", "observer")
    out, own_out = str(tmp_path / "robot_markers.yaml"), str(tmp_path / "robot2.yaml")
    assert script_main("calibrate_device")([bag, "--robot", "2", "--observer", "1", "--robot-yaml", observer_yaml,
                                            "--out", out, "--device-yaml", nominal_path,
                                            "--device-out", own_out]) == 0
    zero = imperfections.draw_robot(block, 2, HW).servo_zero_rad
    got = config.load_robot(own_out)
    print("servo zero: true %.4f, measured %.4f rad" % (zero, got.servo.zero_offset_rad))
    assert abs(zero) > 2.0 * SERVO_ZERO_BOUND_RAD                                  # the error is real
    assert abs(got.servo.zero_offset_rad - zero) < SERVO_ZERO_BOUND_RAD
    # the own camera chain is the nominal one (the file's mount had no zero in it): T_base_camera kept
    for theta in (-0.5, 0.0, 0.7):
        assert np.allclose(device.T_base_camera(theta, got), device.T_base_camera(theta, HW), atol=1e-6)
    # the cube markers relative to the corrected zero: the truth's placement, not placement + zero
    truth = {f.marker_id: f for f in device.device_faces(2, observer.renderer._hardware_by_robot[2])}
    faces = {f.marker_id: f for f in device.device_faces(2, got)}
    turned = make_T(rot_z(zero - got.servo.zero_offset_rad), np.zeros(3))
    for mid, face in faces.items():
        if face.part == device.CUBE:
            position, rotation = _face_error(face, truth[mid])
            position_z, _ = _face_error(type(face)(**dict(face.__dict__, T_part_face=turned @ face.T_part_face)),
                                        truth[mid])
            assert position_z < OFFSET_BOUND_M and rotation < ROTATION_MAX_BOUND_RAD, (mid, position, rotation)
    assert config.load_robot(out).servo.zero_offset_rad == observer.truth.servo_zero_rad   # the observer's kept
