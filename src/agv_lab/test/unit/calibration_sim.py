"""Simulated calibration data with known injected errors (agv_sim with an imperfections block)."""
import math
import os
import runpy

import numpy as np

from agv_common import config, device
from agv_common.angles import wrap_angle
from agv_common.transforms import T_from_pose2d, inv_T

from agv_sim import imperfections
from agv_sim.hardware import SimRobot
from agv_sim.params import SimParams

HW = config.load_robot(config.default_paths()["robot"])
SCENARIO = config.load_scenario(config.default_paths()["scenario"])
SCRIPTS = os.path.join(os.path.dirname(__file__), "..", "..", "scripts")


def lab(seed=11, **spreads):
    """An enabled imperfect lab with the default spreads (or those given)."""
    return imperfections.imperfections_from_scenario({"imperfections": {"enabled": True, "seed": seed,
                                                                        "spreads": spreads}})


def script_main(name):
    """The ``main`` of scripts/<name> (run in-process, argv as a list)."""
    return runpy.run_path(os.path.join(SCRIPTS, name), run_name="calibration_test")["main"]


# a driven path with turns of both signs, straight runs and turns on the spot: (v m/s, omega rad/s, s)
CALIBRATION_PATH = ((0.15, 0.0, 3.0), (0.1, 0.5, 3.0), (0.12, -0.4, 3.0), (0.0, 0.8, 2.0), (0.2, 0.15, 3.0),
                    (0.05, -0.7, 3.0), (-0.1, 0.0, 2.0), (0.0, -0.9, 2.0))


def drive_path(robot_id, block, repeats=3, truth_noise_m=0.0005, seed=0, scenario=None, params=None):
    """Drive CALIBRATION_PATH; returns (ticks rows (t, l, r) at 50 Hz, reference rows (t, x, y, theta)
    at 100 Hz with OptiTrack-like noise, the SimRobot). ``scenario``, ``params``: the lab's scenario
    (default SCENARIO) and agv_sim SimParams (default SimParams())."""
    robot = SimRobot(robot_id, HW, scenario or SCENARIO, params or SimParams(), render=False, imperfections=block)
    rng = np.random.default_rng(seed)
    ticks, truth = [], []
    t = 0.0
    for _ in range(repeats):
        for v, w, duration in CALIBRATION_PATH:
            robot.set_cmd(v, w)
            end = t + duration
            while t < end - 1e-9:
                t = round(t + 0.01, 6)
                robot.advance_to(t)
                robot.set_cmd(v, w)
                x, y, th = robot.drive.pose
                truth.append((t, x + rng.normal(0, truth_noise_m), y + rng.normal(0, truth_noise_m),
                              th + rng.normal(0, 0.001)))
                if int(round(t * 100)) % 2 == 0:
                    ticks.append((t,) + robot.drive.ticks())
    return np.array(ticks, dtype=float), np.array(truth, dtype=float), robot


def write_bag(path, robot_id, ticks, truth):
    """A bag of /robotN/wheel_ticks and /vrpn_client_node/robotN/pose (as recorded in the lab)."""
    import rosbag
    import rospy
    from agv_msgs.msg import WheelTicks
    from geometry_msgs.msg import PoseStamped
    from agv_common.transforms import quaternion_from_yaw
    from agv_lab.calibration import io
    with rosbag.Bag(path, "w") as bag:
        for t, left, right in ticks:
            msg = WheelTicks()
            msg.header.stamp = rospy.Time.from_sec(t)
            msg.left, msg.right = int(left), int(right)
            bag.write(io.ticks_topic(robot_id), msg, msg.header.stamp)
        for t, x, y, th in truth:
            msg = PoseStamped()
            msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(t), "map"
            msg.pose.position.x, msg.pose.position.y = x, y
            q = quaternion_from_yaw(th)
            msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, msg.pose.orientation.w = q
            bag.write(io.truth_topic(robot_id), msg, msg.header.stamp)


def effective_radii(robot):
    """The true rolling radii (left, right) with the mean slip in them, m."""
    return tuple(float(r) * (1.0 - robot.params.drive.slip_mean) for r in robot.drive.true_radius)


def checkerboard_views(hardware, pattern, square_m, n_views=20, seed=0):
    """Gray images of a checkerboard held in front of ``hardware``'s camera (its true K and D) at
    varied distances, tilts and image positions (corners included), with sensor noise."""
    from agv_common.transforms import make_T, rot_rpy
    from agv_sim.params import RenderParams
    from agv_sim.render import CameraRenderer
    from agv_lab.calibration import intrinsics
    image, n_squares = intrinsics.checkerboard_image(pattern, px_per_square=24)
    side_m = n_squares * square_m
    cam = hardware.camera
    rng = np.random.default_rng(seed)
    K_inv = np.linalg.inv(np.array([[cam.fx_px, 0, cam.cx_px], [0, cam.fy_px, cam.cy_px], [0, 0, 1.0]]))
    views = []
    for k in range(n_views):
        # the board's centre on a ray through a spread of image points, 0.45-0.75 m away
        u = cam.width_px * (0.12 + 0.76 * ((k * 0.618) % 1.0))
        v = cam.height_px * (0.12 + 0.76 * ((k * 0.382 + 0.5) % 1.0))
        ray = K_inv @ np.array([u, v, 1.0])
        centre = ray / ray[2] * rng.uniform(0.45, 0.75)
        # board frame: z out of the board towards the camera (optical -z), y up (optical -y)
        R_face = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])
        R = rot_rpy(*rng.uniform(-0.5, 0.5, 3) * np.array([1.0, 1.0, 0.3])) @ R_face
        T_cam_board = make_T(R, centre)
        renderer = CameraRenderer(hardware, None, RenderParams(), wall_images=[(image, T_cam_board, side_m)])
        views.append(renderer.render(np.eye(4), [], rng))
    return views


def wall_views(robot_id, block, poses, angles_rad, scenario=None, params=None):
    """[(t, image, theta_p reported, pose2d)] of a robot standing at each of ``poses`` with its
    platform at each of ``angles_rad`` (the servo's own reading), and the robot (its truth)."""
    from agv_sim.servo import angle_to_raw, raw_to_angle
    robot = SimRobot(robot_id, HW, scenario or SCENARIO, params or SimParams(), imperfections=block)
    views = []
    t = 1.0
    for pose in poses:
        for angle in angles_rad:
            robot.drive.pose = tuple(pose)
            robot.servo.theta_rad = raw_to_angle(angle_to_raw(angle, HW.servo), HW.servo)
            views.append((t, robot.render(t), robot.servo.feedback_rad(), tuple(pose)))
            t += 1.0
    return views, robot


def _write_state(bag, robot_id, t, theta_p, pose):
    """platform/joint_states and the OptiTrack pose of a robot standing still around t."""
    import rospy
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState
    from agv_common.transforms import quaternion_from_yaw
    x, y, th = pose
    for dt in (-0.05, 0.0, 0.05):
        stamp = rospy.Time.from_sec(t + dt)
        joint = JointState(name=["platform_joint"], position=[theta_p])
        joint.header.stamp = stamp
        bag.write("/robot%d/platform/joint_states" % robot_id, joint, stamp)
        msg = PoseStamped()
        msg.header.stamp, msg.header.frame_id = stamp, "map"
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.x, msg.pose.orientation.y, msg.pose.orientation.z, msg.pose.orientation.w = \
            quaternion_from_yaw(th)
        bag.write("/vrpn_client_node/robot%d/pose" % robot_id, msg, stamp)


def write_view_bag(path, robot_id, views, camera, others=None, mode="w"):
    """A bag of camera frames + camera_info, platform/joint_states and the OptiTrack pose around each
    frame; ``others``: {t: [(robot id, theta_p, pose2d)]} of other robots standing in view; mode "a"
    appends to an existing bag (several robots' views in one)."""
    import rosbag
    import rospy
    from sensor_msgs.msg import Image
    from agv_sim.ros_node import camera_info_msg
    ns = "/robot%d/" % robot_id
    with rosbag.Bag(path, mode) as bag:
        for t, image, theta_p, pose in views:
            _write_state(bag, robot_id, t, theta_p, pose)
            for other_id, other_theta_p, other_pose in (others or {}).get(t, ()):
                _write_state(bag, other_id, t, other_theta_p, other_pose)
            stamp = rospy.Time.from_sec(t)
            img = Image()
            img.header.stamp = stamp
            img.height, img.width = image.shape
            img.encoding, img.step, img.data = "mono8", image.shape[1], image.tobytes()
            bag.write(ns + "camera/color/image_raw", img, stamp)
            info = camera_info_msg(camera, "robot%d/camera_color_optical_frame" % robot_id)
            info.header.stamp = stamp
            bag.write(ns + "camera/color/camera_info", info, stamp)


def run_on_wall_bag(tmp_path, script, block, poses, angles, robot_id=1):
    """Record ``wall_views`` of robot ``robot_id`` into a bag, run ``script`` on it with --out;
    returns (the written file, the SimRobot with the truth)."""
    views, robot = wall_views(robot_id, block, poses, angles)
    bag = str(tmp_path / (script + ".bag"))
    write_view_bag(bag, robot_id, views, HW.camera)
    out = str(tmp_path / (script + "_out.yaml"))
    assert script_main(script)([bag, "--robot", str(robot_id), "--out", out]) == 0
    return out, robot


def device_views(block, target_id, target_pose, distances_m, bearings_rad, target_angles_rad, observer_id=1,
                 scenario=None, params=None, servo_zero=False):
    """Views of robot ``target_id``'s device by robot ``observer_id`` standing at each distance and
    bearing from it, looking at it, the target's platform at each angle: ([(t, image, 0.0,
    observer pose)], {t: [(target id, theta_p, target pose)]}, the observer SimRobot).
    ``servo_zero``: the target's cube is drawn at the reading + its true servo zero (as the
    simulator does), else at the reading."""
    observer = SimRobot(observer_id, HW, scenario or SCENARIO, params or SimParams(), imperfections=block)
    zero = imperfections.draw_robot(block, target_id, HW).servo_zero_rad if servo_zero else 0.0
    views, others = [], {}
    t = 1.0
    tx, ty, _ = target_pose
    for d in distances_m:
        for b in bearings_rad:
            pose = (tx + d * math.cos(b), ty + d * math.sin(b), b + math.pi)
            observer.drive.pose = pose
            for angle in target_angles_rad:
                image = observer.renderer.render(observer.T_map_camera(), [(target_id, target_pose, angle + zero)],
                                                 observer.rng_camera)
                views.append((t, image, 0.0, pose))
                others[t] = [(target_id, angle, target_pose)]
                t += 1.0
    return views, others, observer


def exact_chain(truth, nominal=HW):
    """``nominal`` with the camera (K, D, mount) and the servo zero of ``truth`` (RobotTruth): a
    robot whose own chain is calibrated exactly."""
    import dataclasses
    return dataclasses.replace(nominal, camera=truth.hardware.camera,
                               servo=dataclasses.replace(nominal.servo, zero_offset_rad=truth.servo_zero_rad))


def device_detection_views(block, target_id, target_pose, distances_m, bearings_rad, observer_id=1, scenario=None,
                           seed=3):
    """[(image, reported platform angle, T_observer_target 4x4 truth)] of robot ``target_id``'s device
    seen by robot ``observer_id`` from each distance and bearing, the observer's body turned so that
    its platform, at a random reported angle (+-0.5 rad), faces the target; the target's platform at
    a random angle (+-1 rad)."""
    obs = SimRobot(observer_id, HW, scenario or SCENARIO, SimParams(), imperfections=block)
    rng = np.random.default_rng(seed)
    out = []
    tx, ty, _ = target_pose
    for d in distances_m:
        for b in bearings_rad:
            angle = rng.uniform(-0.5, 0.5)
            pose = (tx + d * math.cos(b), ty + d * math.sin(b), wrap_angle(b + math.pi - angle))
            obs.drive.pose, obs.servo.theta_rad = pose, angle
            target_angle = rng.uniform(-1.0, 1.0)
            image = obs.renderer.render(obs.T_map_camera(), [(target_id, target_pose, target_angle)], obs.rng_camera)
            out.append((image, angle, inv_T(T_from_pose2d(pose)) @ T_from_pose2d(target_pose)))
    return out


def device_estimate_errors(views, hardware, target_id, method, observer_id=1, scenario=None):
    """(heading errors rad, xy errors m) of agv_aruco's estimates of robot ``target_id`` over ``views``
    (device_detection_views), the detector knowing ``hardware`` (its robot.yaml); every frame scanned
    whole (the views do not follow each other: no region of interest)."""
    import dataclasses
    from agv_aruco.params import load_params
    from agv_aruco.pipeline import VisionPipeline
    params = load_params()
    params = dataclasses.replace(params, roi=dataclasses.replace(params.roi, enabled=False))
    pipeline = VisionPipeline(params, observer_id, hardware, scenario or SCENARIO)
    K, D = device.camera_matrix(hardware.camera)
    heading, xy = [], []
    for image, angle, rel in views:
        for est in pipeline.process(image, K, D, angle, method=method).devices:
            if est.robot_id != target_id:
                continue
            xy.append(math.hypot(est.relative[0] - rel[0, 3], est.relative[1] - rel[1, 3]))
            if est.heading_valid:
                heading.append(abs(wrap_angle(est.relative[2] - math.atan2(rel[1, 0], rel[0, 0]))))
    return np.array(heading), np.array(xy)


def calibrated_offsets(block, target_id, target_pose, observer_id=1, scenario=None):
    """The device calibration core on views of ``target_id`` from 0.45 and 0.6 m every 30 deg, its
    platform at -0.9, 0, 0.9 rad (and its true servo zero), the observer's chain exact: ([MarkerOffset]
    relative to the measured servo zero, ServoZero or None)."""
    from agv_lab.calibration import device_markers, survey
    views, others, observer = device_views(block, target_id, target_pose, (0.45, 0.6),
                                           np.radians(np.arange(0.0, 360.0, 30.0)), (-0.9, 0.0, 0.9),
                                           observer_id=observer_id, scenario=scenario, servo_zero=True)
    hw = exact_chain(observer.truth)
    K, D = device.camera_matrix(hw.camera)
    seen = [(survey.camera_pose(p, 0.0, hw), img, others[t][0][2], others[t][0][1]) for t, img, _, p in views]
    offsets = device_markers.calibrate_markers(seen, target_id, hw, K, D)
    zero = device_markers.servo_zero(offsets, target_id, HW)
    if zero is not None:
        offsets = device_markers.relative_to_zero(offsets, target_id, HW, zero.zero_offset_rad)
    return offsets, zero


def marker_pose_errors(offsets, truth_hw, target_id):
    """[(marker id, part, position error m, rotation about the face's vertical rad)] of the
    calibrated marker poses (``offsets``, [MarkerOffset]) against ``truth_hw``'s."""
    import dataclasses
    hw = dataclasses.replace(HW, marker_offsets=tuple((m.marker_id, m.offset) for m in offsets))
    truth = {f.marker_id: f for f in device.device_faces(target_id, truth_hw)}
    rows = []
    for face in device.device_faces(target_id, hw):
        if face.T_face_marker is None:
            continue
        d = inv_T(truth[face.marker_id].T_part_face) @ face.T_part_face
        rows.append((face.marker_id, face.part, float(np.linalg.norm(d[:3, 3])), math.atan2(d[0, 2], d[2, 2])))
    return rows
