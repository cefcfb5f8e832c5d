"""aruco_node: the ROS adapter of agv_aruco (the only module importing rospy and messages).

Subscribes camera/color/image_raw, camera/color/camera_info, platform/joint_states (the stamped
platform angle, agv_common.platform_joint), ekf/odom; publishes
aruco/devices and aruco/landmarks for every processed frame (empty arrays when nothing is seen)
and aruco/debug_image only while someone subscribes, and /diagnostics (diagnostic_updater,
``robotN/aruco: vision``: rates in and out, stale inputs, refused inputs by reason, detection
counts). Only the newest frame is processed (queue_size=1); skipped and refused frames are
counted and logged at WARN, throttled (docs/DEVELOPING.md, log levels).
Plausibility (agv_common.plausibility, ``~plausibility`` tolerances): images larger than the camera
of robot.yaml, images stamped outside the stamp window, platform angles outside the servo's joint
limits are refused and counted; camera_info's distortion_model is honoured (imaging.camera_from_info).
"""
import collections
import math

import cv2
import diagnostic_updater
import numpy as np
import rospy
from agv_msgs.msg import DeviceDetection, DeviceDetectionArray, LandmarkObservation, LandmarkObservationArray
from agv_msgs.msg import MarkerObservation
from geometry_msgs.msg import Point, Pose2D, PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, JointState

from agv_common import diagnostics, platform_joint, plausibility
from agv_common.config import ConfigError, pop_frames, robot_from_dict, robot_name, scenario_from_dict
from agv_common.transforms import POSE_INDEX, covariance6, quaternion_from_yaw, yaw_from_quaternion

from agv_aruco.history import AngleHistory, FrameGate
from agv_aruco.imaging import ImageError, camera_from_info, check_image_size, decode_gray, draw_debug, encode_bgr
from agv_aruco.params import ParamError, params_from_dict
from agv_aruco.pipeline import VisionPipeline

NAN_POSE = (float("nan"), float("nan"), float("nan"))


def _point(v):
    return Point(float(v[0]), float(v[1]), float(v[2]))


def _pose2d(p):
    return Pose2D(float(p[0]), float(p[1]), float(p[2]))


def device_msg(est):
    """DeviceDetection from a devices.DeviceEstimate; ``global`` is NaN without a fresh EKF pose."""
    msg = DeviceDetection(robot_id=est.robot_id, method=est.method, center_camera=_point(est.centre_camera),
                          bearing=est.bearing, relative=_pose2d(est.relative), heading_valid=est.heading_valid,
                          covariance=[float(v) for v in np.asarray(est.covariance).ravel()])
    msg.global_ = _pose2d(est.global_pose if est.global_pose is not None else NAN_POSE)
    msg.markers = [MarkerObservation(id=f.pose.marker_id, area_px=f.pose.area_px, center=_point(f.centre_camera),
                                     pitch=f.pitch, reprojection_error_px=f.pose.reprojection_error_px,
                                     ambiguous=f.pose.ambiguous) for f in est.faces]
    return msg


#: Variance of the dimensions a planar fix does not observe (z, roll, pitch) in its 6 x 6
#: PoseWithCovariance: "unknown" for rviz and robot_localization (as the EKF's unobserved_variance).
UNOBSERVED_VARIANCE_M2 = 1.0e6


def landmark_pose_msg(est, stamp, frame_id):
    """A landmark fix as geometry_msgs/PoseWithCovarianceStamped (the observer's base_link in map),
    for rviz and robot_localization: (x, y, theta) and its 3 x 3 covariance at rows/columns x, y,
    yaw; z, roll and pitch unobserved (agv_common.transforms.covariance6)."""
    msg = PoseWithCovarianceStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    x_m, y_m, theta_rad = (float(v) for v in est.robot_pose)
    msg.pose.pose.position.x, msg.pose.pose.position.y = x_m, y_m
    qx, qy, qz, qw = quaternion_from_yaw(theta_rad)
    msg.pose.pose.orientation.x, msg.pose.pose.orientation.y = qx, qy
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = qz, qw
    msg.pose.covariance = covariance6(np.asarray(est.covariance, float).reshape(3, 3), POSE_INDEX,
                                      UNOBSERVED_VARIANCE_M2)
    return msg


def landmark_msg(est):
    return LandmarkObservation(landmark_id=est.landmark_id, robot_pose=_pose2d(est.robot_pose),
                               covariance=[float(v) for v in np.asarray(est.covariance).ravel()],
                               distance=est.distance_m, reprojection_error_px=est.reprojection_error_px)


class ArucoNode:
    """State of one robot's vision node."""

    def __init__(self):
        self.robot_id = int(rospy.get_param("robot_id"))
        self.hardware = robot_from_dict(rospy.get_param("robot"))
        self.scenario = scenario_from_dict(rospy.get_param("/scenario"))
        private = dict(rospy.get_param("~"))
        tolerances = plausibility.tolerances_from_dict(private.pop("plausibility", {}))   # agv_common's keys
        self.frames = pop_frames(private, self.robot_id)                                   # agv_common's keys
        self.params = params_from_dict(private)
        if self.params.opencv_threads > 0:     # one thread: no pool threads spin-waiting on shared cores
            cv2.setNumThreads(self.params.opencv_threads)
        self.bounds = plausibility.bounds_from(self.hardware, self.scenario, tolerances)
        self.pipeline = VisionPipeline(self.params, self.robot_id, self.hardware, self.scenario)
        self.angles = AngleHistory(self.params.timing.angle_history_s)
        self.angles_unstamped = False     # a platform/joint_states without stamp: stamped on arrival (fallback)
        self.angle_hold = plausibility.FutureHold(tolerances)   # angles stamped ahead of this node's clock
        self.angle_sources = frozenset(plausibility.resolve_names(self.params.joint_states_publishers,
                                                                  rospy.get_namespace()))
        self.camera_info = None
        self.camera = None        # (key of camera_info's model fields, (K, D, rectifier) or the ImageError)
        self.odom = None          # (stamp s, (x, y, theta))
        self.gate = FrameGate()
        self.counts = collections.Counter()
        self.refused = collections.Counter()   # the refused inputs among counts, by reason (diagnostics)
        self.warned = {}                       # reason -> ROS time of its last warning
        self.health = diagnostics.NodeHealth(rospy.get_time, {"camera/color/image_raw": 1.0,
                                                              platform_joint.TOPIC: 0.5, "ekf/odom": 0.5})
        self.updater = diagnostic_updater.Updater()
        self.updater.setHardwareID(robot_name(self.robot_id))
        self.updater.add("vision", self.diagnose)
        rospy.Timer(rospy.Duration(1.0), lambda _e: self.updater.force_update())
        self.pub_devices = rospy.Publisher("aruco/devices", DeviceDetectionArray, queue_size=5)
        self.pub_landmarks = rospy.Publisher("aruco/landmarks", LandmarkObservationArray, queue_size=5)
        self.pub_landmark_poses = rospy.Publisher("aruco/landmark_poses", PoseWithCovarianceStamped, queue_size=10)
        self.pub_debug = rospy.Publisher("aruco/debug_image", Image, queue_size=1)
        rospy.Subscriber("camera/color/camera_info", CameraInfo, self.on_camera_info, queue_size=1)
        rospy.Subscriber(platform_joint.TOPIC, JointState, self.on_angle, queue_size=50)
        rospy.Subscriber("ekf/odom", Odometry, self.on_odom, queue_size=5)
        rospy.Subscriber("camera/color/image_raw", Image, self.on_image, queue_size=1, buff_size=2 ** 24,
                         tcp_nodelay=True)
        rospy.loginfo("aruco_node: robot %d, method %s, %d landmarks", self.robot_id, self.params.method,
                      len(self.scenario.landmarks.items))

    # ------------------------------------------------------------------ inputs

    def reject(self, reason, text):
        """A refused frame: counted, WARN at most once per reason every timing.log_throttle_s (docs/DEVELOPING.md)."""
        self.counts[reason] += 1
        self.refused[reason] += 1
        now, last = rospy.get_time(), self.warned.get(reason)
        if last is None or now - last >= self.params.timing.log_throttle_s or now < last:
            self.warned[reason] = now
            rospy.logwarn("aruco_node: frame skipped (%s): %s [counts %s]" % (reason, text, dict(self.counts)))

    def diagnose(self, stat):
        """diagnostic_updater task (agv_common.diagnostics) plus the frame and detection counts."""
        report = self.health.report(dict(self.refused))
        for key in ("processed", "dropped_frames", "platform_angle_held"):
            report.add(key, self.counts.get(key, 0))
        for key, value in sorted(self.counts.items()):
            if key not in self.refused and key not in ("processed", "dropped_frames", "platform_angle_held"):
                report.add("detection/" + key, value)
        for key, value in sorted(self.pipeline.scans.items()):     # how frames were searched (agv_aruco.roi)
            report.add("scan/" + key, value)
        report.add("method", self.params.method)
        if self.camera is not None and isinstance(self.camera[1], ImageError):
            report.worse(diagnostics.ERROR, "camera_info unusable: %s" % self.camera[1])
        stat.summary(report.level, report.message)
        for key, value in report.values:
            stat.add(key, value)
        return stat

    def on_camera_info(self, msg):
        self.health.received("camera/color/camera_info")
        self.camera_info = msg

    def on_angle(self, msg):
        """A platform joint state at its own stamp (the time the servo was read); one without a stamp at
        its arrival, and then the timing fallback ``timing.angle_latency_s`` applies (README)."""
        self.health.received(platform_joint.TOPIC)
        angle = platform_joint.angle_from(msg.name, msg.position)
        unstamped = msg.header.stamp.is_zero()
        stamp = rospy.get_time() if unstamped else msg.header.stamp.to_sec()
        problem = None if isinstance(angle, str) else plausibility.platform_angle_problem(angle, self.bounds)
        if problem is None:
            problem = plausibility.source_problem(getattr(msg, "_connection_header", {}).get("callerid"),
                                                  self.angle_sources)
        if problem is None and not unstamped:   # one far-future stamp would put every real angle out of order:
            now = rospy.get_time()              # a reading ahead of this node's (lagging) clock waits for it
            self.release_angles(now)
            due_now, problem = self.angle_hold.offer(stamp, now, (stamp, angle))
            if problem is None and not due_now:
                self.counts["platform_angle_held"] += 1
                return
        if problem is not None:   # a finite 1e30 would make every fix agree on a wrong heading (issue 20)
            reason = "platform_angle_" + problem[0]
            self.counts[reason] += 1
            self.refused[reason] += 1
            rospy.logwarn_throttle(self.params.timing.log_throttle_s, "aruco_node: %s ignored: %s [%d so far]"
                                   % (platform_joint.TOPIC, problem[1], self.counts[reason]))
            return
        if isinstance(angle, str) or not self.angles.add(stamp, angle):
            self.counts["bad_platform_angle"] += 1
            self.refused["bad_platform_angle"] += 1
            rospy.logwarn_throttle(self.params.timing.log_throttle_s, "aruco_node: %s ignored (%s)" % (
                platform_joint.TOPIC, angle if isinstance(angle, str) else "out of order"))
            return
        if unstamped and not self.angles_unstamped:
            rospy.logwarn("aruco_node: %s without stamps: stamped on arrival, timing.angle_latency_s %.3f s applies"
                          % (platform_joint.TOPIC, self.params.timing.angle_latency_s))
        self.angles_unstamped = unstamped

    def release_angles(self, now_s):
        """Add the held platform angles (stamped ahead of the clock on arrival) that the clock has passed."""
        for stamp, angle in self.angle_hold.due(now_s):
            if not self.angles.add(stamp, angle):
                self.counts["bad_platform_angle"] += 1
                self.refused["bad_platform_angle"] += 1

    def on_odom(self, msg):
        self.health.received("ekf/odom")
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        pose = (p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
        if not all(math.isfinite(v) for v in pose):
            self.counts["bad_odom"] += 1
            self.refused["bad_odom"] += 1
            rospy.logwarn_throttle(self.params.timing.log_throttle_s, "aruco_node: ekf/odom with NaN ignored")
            return
        self.odom = (msg.header.stamp.to_sec(), pose)

    def camera_model(self):
        """(K, D, rectifier) of the newest camera_info, computed once per change (a fisheye map is costly)."""
        info = self.camera_info
        key = (tuple(info.K), tuple(info.D), info.distortion_model, info.width, info.height)
        if self.camera is None or self.camera[0] != key:
            try:
                self.camera = (key, camera_from_info(info.K, info.D, info.distortion_model, info.width, info.height))
            except ImageError as err:
                self.camera = (key, err)
        if isinstance(self.camera[1], ImageError):
            raise self.camera[1]
        return self.camera[1]

    def ekf_pose(self, stamp_s):
        if self.odom is None or abs(stamp_s - self.odom[0]) > self.params.timing.odom_max_age_s:
            return None
        return self.odom[1]

    def check_frame(self, msg):
        """Stamp order and dropped-frame count; returns the stamp (s) or None when rejected."""
        stamp = msg.header.stamp.to_sec()
        now = rospy.get_time()
        problem = plausibility.stamp_problem(stamp, now, self.bounds.tolerances) if stamp != 0.0 else None
        if problem is not None:   # a future stamp would lock the gate; no platform angle matches either
            self.reject("image_" + problem[0], problem[1])
            return None
        accepted, dropped = self.gate.accept(stamp, msg.header.seq)
        if dropped:
            self.counts["dropped_frames"] += dropped
        if not accepted:
            self.reject("old_image", "stamp %.3f older than the last frame's %.3f" % (stamp, self.gate.last_stamp))
            return None
        return stamp

    def on_image(self, msg):
        self.health.received("camera/color/image_raw")
        try:
            self.process(msg)
        except (ImageError, ValueError) as err:
            self.reject("bad_image", str(err))
        except Exception as err:   # a node never crashes on input; the count shows it happened
            self.reject("internal_error", "%s: %s" % (type(err).__name__, err))

    def process(self, msg):
        problem = plausibility.image_problem(msg.width, msg.height, self.bounds)
        if problem is not None:   # before decoding: a 4000 x 3000 frame starved the CPU (issue 20)
            self.reject("image_" + problem[0], problem[1])
            return
        stamp = self.check_frame(msg)
        if stamp is None:
            return
        gray = decode_gray(msg.encoding, msg.height, msg.width, msg.step, msg.data)
        if self.camera_info is None:
            self.reject("no_camera_info", "no camera_info received yet")
            return
        try:
            K, D, rectifier = self.camera_model()
            check_image_size(self.camera_info.width, self.camera_info.height, msg.width, msg.height)
        except ImageError as err:
            self.reject("bad_camera_info", str(err))
            return
        if rectifier is not None:
            gray = rectifier.apply(gray)
        timing = self.params.timing
        t_image = rospy.get_time() if stamp == 0.0 else stamp
        self.release_angles(rospy.get_time())
        theta_p = self.angles.at(t_image, timing.angle_max_gap_s)
        if theta_p is None:
            self.reject("no_platform_angle", "no %s near the image stamp %.3f" % (platform_joint.TOPIC, stamp))
            return
        latency_s = timing.angle_time_sigma_s(self.angles_unstamped)
        theta_p_sigma = self.angles.timing_sigma(t_image, latency_s, timing.angle_rate_window_s, timing.angle_max_gap_s)
        result = self.pipeline.process(gray, K, D, theta_p, self.ekf_pose(stamp), theta_p_sigma_rad=theta_p_sigma,
                                       stamp_s=t_image)
        self.counts.update(result.rejections)
        self.counts["processed"] += 1
        self.publish(msg.header.stamp, result)
        rospy.loginfo_throttle(self.params.timing.stats_period_s, "aruco_node: counts %s" % dict(self.counts))
        if self.pub_debug.get_num_connections() > 0:
            self.publish_debug(msg.header, gray, result)

    # ------------------------------------------------------------------ outputs

    def publish(self, stamp, result):
        devices = DeviceDetectionArray(detections=[device_msg(e) for e in result.devices])
        devices.header.stamp, devices.header.frame_id = stamp, self.frames.base
        landmarks = LandmarkObservationArray(observations=[landmark_msg(e) for e in result.landmarks])
        landmarks.header.stamp, landmarks.header.frame_id = stamp, self.frames.map
        self.pub_devices.publish(devices)
        self.pub_landmarks.publish(landmarks)
        if self.pub_landmark_poses.get_num_connections() > 0:     # one per fix, only while someone listens
            for est in result.landmarks:
                self.pub_landmark_poses.publish(landmark_pose_msg(est, stamp, self.frames.map))
        self.health.sent("aruco/landmarks")
        self.health.sent("aruco/devices")

    def publish_debug(self, header, gray, result):
        encoding, h, w, step, data = encode_bgr(draw_debug(gray, result))
        self.pub_debug.publish(Image(header=header, height=h, width=w, encoding=encoding, is_bigendian=0,
                                     step=step, data=data))


def main():
    rospy.init_node("aruco")
    try:
        node = ArucoNode()
    except (ConfigError, ParamError, KeyError) as err:
        rospy.logfatal("aruco_node: configuration error: %s" % err)
        raise SystemExit(1) from err
    rospy.on_shutdown(lambda: rospy.loginfo("aruco_node: rejected inputs: %s" % dict(node.counts)))   # fault tests
    rospy.spin()
