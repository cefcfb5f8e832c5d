"""calibrate_device on a simulated bag with known marker placement errors recovers them, and the
detector's geometry (device_faces) then matches the truth; with a servo zero error injected it
measures the zero from the cube's common rotation and writes it into the device robot's file."""
import dataclasses
import math
import os

import numpy as np

import calibration_sim as sim
from calibration_sim import HW, device_views, lab, script_main, write_view_bag

from agv_common import config, device
from agv_common.transforms import make_T, rot_z

from agv_lab.calibration import io
from agv_sim import imperfections

OFFSET_BOUND_M = 0.0025       # each marker's centre on its face within 2.5 mm of the truth (marker 14: next to
                              # marker 15, drawn 4 mm inside its face, whose white face the renderer paints over
                              # marker 14's border; docs/BENCHMARKS.md "Device heading in process") ...
OFFSET_MEDIAN_BOUND_M = 0.0003  # ... and 0.3 mm in the median over the ten (measured 0.07 mm)
ROTATION_MEDIAN_BOUND_RAD = 0.012   # the markers' rotations within 0.7 deg (median over the ten) ...
ROTATION_MAX_BOUND_RAD = 0.05       # ... and 2.9 deg (the worst, marker 11, fits at 1.0 px: 2 mm inside its face
                                    # by a neighbour the renderer paints over its border; BENCHMARKS "Device heading")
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
    assert max(_face_error(nominal[m], truth[m])[0] for m in truth) > 0.005   # the errors are real (5 mm)
    rotations, positions = [], []
    for mid in truth:
        assert calibrated.marker_offset(mid) is not None, "marker %d not calibrated" % mid
        position, rotation = _face_error(got[mid], truth[mid])
        print(mid, position, rotation, _face_error(nominal[mid], truth[mid]))
        assert position < OFFSET_BOUND_M, "marker %d: %.2f mm off" % (mid, 1000 * position)
        rotations.append(rotation)
        positions.append(position)
    assert np.median(positions) < OFFSET_MEDIAN_BOUND_M, positions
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


# the calibrated device heading against the perfect lab's on the same views (bench/run_device_heading.py,
# docs/BENCHMARKS.md "Device heading in process": lab seeds 17-20, paper median 1.0-2.7x, rigid 1.5-3.7x;
# the closed form's heading without the camera chain: 4.4x on this lab)
HEADING_MEDIAN_FACTOR = 2.0
HEXAGON_ROTATION_MEDIAN_BOUND_RAD = 0.0052  # 0.3 deg (measured 0.13-0.19 deg over lab seeds 17-20)
HEXAGON_ROTATION_MAX_BOUND_RAD = 0.035      # 2 deg (measured 0.8-1.7 deg: a marker 0.5 mm from its face's edge)
MARKER_POSITION_MAX_BOUND_M = 0.0015        # (measured 0.56-1.29 mm)


def test_calibrated_markers_bring_the_device_heading_back_to_the_perfect_lab():
    """The imperfect lab of imperfect_lab_calibration (its seed 17; camera intrinsics exact): robot
    5, whose camera sits 1.3 deg turned on its platform (mount yaw + servo zero), looks at robot 2's
    device. The calibration core recovers robot 2's hexagon markers' rotations about their faces'
    vertical (what Eq. 18 reads) within the bounds above, and the detector's heading (paper and
    rigid) with the recovered offsets and robot 5's calibrated chain comes within a stated factor of
    the perfect lab's, on the same rendered views."""
    raw = config.load_yaml(os.path.join(os.path.dirname(__file__), "..", "..", "config",
                                        "imperfect_lab_calibration.yaml"))
    scenario = config.scenario_from_dict(raw)
    block = dict(raw["imperfections"], spreads=dict(raw["imperfections"]["spreads"], **{
        k: v for k, v in CAMERA_PERFECT.items() if k.startswith(("distortion", "focal", "principal"))}))
    block = imperfections.imperfections_from_scenario({"imperfections": block})
    observer, target, pose = 5, 2, (2.0, 1.5, 0.3)
    truth = imperfections.draw_robot(block, target, HW)
    offsets, _ = sim.calibrated_offsets(block, target, pose, observer, scenario)
    rows = sim.marker_pose_errors(offsets, truth.hardware, target)
    rotations = [abs(r[3]) for r in rows if r[1] == device.HEXAGON]
    print("hexagon markers' rotation errors (deg):", np.round(np.degrees(rotations), 2))
    assert len(rows) == 10 and max(r[2] for r in rows) < MARKER_POSITION_MAX_BOUND_M
    assert np.median(rotations) < HEXAGON_ROTATION_MEDIAN_BOUND_RAD and max(rotations) < HEXAGON_ROTATION_MAX_BOUND_RAD

    bearings = np.radians(np.arange(0.0, 360.0, 20.0))
    distances = (0.6, 0.9, 1.2, 1.5)
    calibrated = dataclasses.replace(sim.exact_chain(imperfections.draw_robot(block, observer, HW)),
                                     marker_offsets=tuple((m.marker_id, m.offset) for m in offsets))
    views = {name: sim.device_detection_views(b, target, pose, distances, bearings, observer, scenario)
             for name, b in (("perfect", imperfections.Imperfections()), ("imperfect", block))}
    for method in ("paper", "rigid"):
        errors = {}
        for name, frames, hw in (("perfect", views["perfect"], HW), ("nominal", views["imperfect"], HW),
                                 ("calibrated", views["imperfect"], calibrated)):
            errors[name] = sim.device_estimate_errors(frames, hw, target, method, observer, scenario)[0]
            print("%s %s: heading error median %.2f p90 %.2f deg (%d)" % (
                method, name, np.degrees(np.median(errors[name])), np.degrees(np.percentile(errors[name], 90)),
                len(errors[name])))
        assert all(len(e) >= 60 for e in errors.values())
        assert np.median(errors["nominal"]) > 3.0 * np.median(errors["perfect"])           # the errors are real
        assert np.median(errors["calibrated"]) < HEADING_MEDIAN_FACTOR * np.median(errors["perfect"])
