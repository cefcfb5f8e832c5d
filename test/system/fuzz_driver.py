#!/usr/bin/env python3
"""One fuzz run against one node (started by test_fuzz.py, which owns the master and the node).

``fuzz_driver.py KEY SEED TOTAL``: publishes about TOTAL seeded hostile messages, spread over every
topic the node KEY subscribes (at least MIN_PER_TOPIC each; fuzz_garbage), then good input, and waits
for the node's expected answer to that good input.
Prints one JSON line: {"sent": N, "good": bool, "detail": str, "ekf_rejected": n}.
"""
import json
import math
import sys
import time

import rospy
from agv_msgs.msg import DeviceDetectionArray, LandmarkObservationArray, WheelTicks
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import Float32, Float64MultiArray
from std_msgs.msg import Time as TimeMsg
from visualization_msgs.msg import MarkerArray

import fuzz_garbage

RATE_HZ = 250.0          # hostile messages per second, all topics together
CONNECT_TIMEOUT_S = 60.0     # a node still importing numpy after 20 s at load average 60
ANSWER_TIMEOUT_S = 8.0
MIN_PER_TOPIC = 30
SERVO_TOLERANCE_RAD = 0.02   # AX-12A: 1024 steps over 300 deg, about 0.005 rad a step
GOOD_X_M = 1.234         # a recognisable good x position


def robot_inputs(ns):
    return {
        "hardware": [(ns + "cmd_vel", Twist), (ns + "cmd_vel_override", Twist), (ns + "platform/goal_angle", Float32),
                     ("/sim/world_state", Float64MultiArray)],
        "aruco": [(ns + "camera/color/camera_info", CameraInfo), (ns + "platform/joint_states", JointState),
                  (ns + "ekf/odom", Odometry), (ns + "camera/color/image_raw", Image)],
        "ekf": [(ns + "wheel_ticks", WheelTicks), (ns + "aruco/landmarks", LandmarkObservationArray),
                (ns + "set_pose", PoseWithCovarianceStamped)],
        "bt": [(ns + "ekf/odom", Odometry), (ns + "aruco/devices", DeviceDetectionArray),
               (ns + "platform/joint_states", JointState)],
        # control.yaml's default perception (paper) subscribes no other robot's ekf/odom
        "control": [(ns + "ekf/odom", Odometry), (ns + "aruco/devices", DeviceDetectionArray),
                    ("/experiment/start", TimeMsg)],
        "serial": [(ns + "platform/goal_angle", Float32)],
        "world": [("/sim/robot_state", Float64MultiArray)],
        "markers": [t for i in (1, 2, 3, 4) for t in (
            ("/robot%d/ekf/odom" % i, Odometry), ("/vrpn_client_node/robot%d/pose" % i, PoseStamped),
            ("/robot%d/virtual_robot/pose" % i, PoseStamped), ("/robot%d/aruco/devices" % i, DeviceDetectionArray))],
    }


class Answer:
    """The first message on ``topic`` for which ``test(msg)`` holds, after ``arm()``."""

    def __init__(self, topic, cls, test):
        self.test, self.armed, self.msg = test, False, None
        self.sub = rospy.Subscriber(topic, cls, self._cb, queue_size=50)

    def _cb(self, msg):
        if self.armed and self.msg is None and self.test(msg):
            self.msg = msg

    def wait(self, feed, timeout_s=ANSWER_TIMEOUT_S):
        """Call ``feed()`` every 50 ms (good input) until the answer came."""
        self.armed = True
        end = time.monotonic() + timeout_s
        while self.msg is None and time.monotonic() < end and not rospy.is_shutdown():
            feed()
            time.sleep(0.05)
        return self.msg


def odom(x, frame="map", stamp=None):
    m = Odometry()
    m.header.stamp, m.header.frame_id = stamp or rospy.Time.now(), frame
    m.child_frame_id = "robot1/base_link"
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.orientation.w = x, 0.5, 1.0
    return m


def _near(a, b, tol=1e-3):
    return math.isfinite(a) and abs(a - b) <= tol


# ---------------------------------------------------------------- good input and the expected answer per node

def good_hardware(pubs, ns):
    first = rospy.wait_for_message(ns + "wheel_ticks", WheelTicks, timeout=5.0)
    ans = Answer(ns + "wheel_ticks", WheelTicks, lambda m: m.left - first.left > 20 and m.right - first.right > 20)
    # the driver is not the robot's control node: only the operator's override input moves the robot
    got = ans.wait(lambda: pubs[ns + "cmd_vel_override"].publish(Twist(linear=_vec(0.2))))
    pubs[ns + "cmd_vel_override"].publish(Twist())
    return got is not None, "cmd_vel_override 0.2 m/s turned the wheels: ticks %s -> %s" % (
        (first.left, first.right), (got.left, got.right) if got else None)


def _vec(x):
    from geometry_msgs.msg import Vector3
    return Vector3(x, 0.0, 0.0)


def joint_state(angle_rad):
    """The platform's joint state as the firmware sends it: stamped when read."""
    msg = JointState(name=["platform_joint"], position=[angle_rad])
    msg.header.stamp = rospy.Time.now()
    return msg


def good_aruco(pubs, ns):
    from agv_common.config import robot_from_dict
    cam = robot_from_dict(rospy.get_param(ns + "robot")).camera
    info = CameraInfo(width=cam.width_px, height=cam.height_px, distortion_model="plumb_bob",
                      D=list(cam.distortion), K=[cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1])
    info.header.frame_id = "robot1/camera_color_optical_frame"
    stamp = {}

    def feed():
        pubs[ns + "camera/color/camera_info"].publish(info)
        pubs[ns + "platform/joint_states"].publish(joint_state(0.1))
        img = Image(height=cam.height_px, width=cam.width_px, encoding="mono8", step=cam.width_px,
                    data=bytes([200]) * (cam.width_px * cam.height_px))
        img.header.stamp = rospy.Time.now()
        img.header.frame_id = info.header.frame_id
        stamp[img.header.stamp.to_nsec()] = True
        pubs[ns + "camera/color/image_raw"].publish(img)

    ans = Answer(ns + "aruco/devices", DeviceDetectionArray, lambda m: m.header.stamp.to_nsec() in stamp)
    got = ans.wait(feed)
    return got is not None, "a blank good frame gave aruco/devices (%s detections)" % (
        len(got.detections) if got else None)


def good_ekf(pubs, ns):
    sent = {}
    ticks = [0]

    def feed():
        ticks[0] += 10
        m = WheelTicks(left=ticks[0], right=ticks[0])
        m.header.stamp, m.header.frame_id = rospy.Time.now(), "robot1/base_link"
        sent[m.header.stamp.to_nsec()] = True
        pubs[ns + "wheel_ticks"].publish(m)

    ans = Answer(ns + "ekf/odom", Odometry, lambda m: m.header.stamp.to_nsec() in sent and math.isfinite(
        m.pose.pose.position.x) and math.isfinite(m.pose.pose.position.y))
    got = ans.wait(feed)
    return got is not None, "good wheel_ticks gave ekf/odom at (%s)" % (
        "%.3f, %.3f" % (got.pose.pose.position.x, got.pose.pose.position.y) if got else None)


def good_bt(pubs, ns):
    ans = Answer(ns + "platform/goal_angle", Float32, lambda m: math.isfinite(m.data))

    def feed():
        pubs[ns + "ekf/odom"].publish(odom(GOOD_X_M))
        pubs[ns + "platform/joint_states"].publish(joint_state(0.0))

    got = ans.wait(feed)
    return got is not None, "good odom and angle gave platform/goal_angle %s" % (got.data if got else None)


def good_control(pubs, ns):
    pubs["/experiment/start"].publish(TimeMsg(data=rospy.Time.now()))
    from agv_msgs.msg import ControlState
    ans = Answer(ns + "control/state", ControlState, lambda m: _near(m.estimate.x, GOOD_X_M) and all(
        math.isfinite(v) for v in (m.v, m.omega)))
    got = ans.wait(lambda: pubs[ns + "ekf/odom"].publish(odom(GOOD_X_M)))
    if got is None:
        return False, "good odom gave no control/state"
    # a plausible pose stamped in the future must not outlive odom_timeout_s: the robot stops
    future = rospy.Time.now() + rospy.Duration(100.0)
    pubs[ns + "ekf/odom"].publish(odom(GOOD_X_M, stamp=future))
    time.sleep(0.2)
    stop = Answer(ns + "cmd_vel", Twist, lambda m: m.linear.x == 0.0 and m.angular.z == 0.0)
    stopped = stop.wait(lambda: None)
    return stopped is not None, "good odom gave control/state (v %.3f, omega %.3f); after a future-stamped odom: %s" % (
        got.v, got.omega, "stopped" if stopped else "still driving")


def good_world(pubs, ns):
    from agv_sim.world import RobotState, encode_states
    ans = Answer("/vrpn_client_node/robot1/pose", PoseStamped, lambda m: _near(m.pose.position.x, GOOD_X_M))

    def feed():
        t = rospy.get_time()
        states = [RobotState(rid, t, GOOD_X_M if rid == 1 else float(rid), 0.5 * rid, 0.0) for rid in (1, 2, 3, 4)]
        pubs["/sim/robot_state"].publish(Float64MultiArray(data=encode_states(states)))

    got = ans.wait(feed)
    return got is not None, "good robot states gave the OptiTrack pose x %s" % (
        got.pose.position.x if got else None)


def good_markers(pubs, ns):
    def has_good(m):
        return any(_near(p.x, GOOD_X_M) for mk in m.markers for p in list(mk.points) + [mk.pose.position])

    ans = Answer("/viz/markers", MarkerArray, has_good)
    got = ans.wait(lambda: pubs["/robot1/ekf/odom"].publish(odom(GOOD_X_M)))
    return got is not None, "good odom of robot1 gave a marker at x %s" % (GOOD_X_M if got else None)


def good_serial(pubs, ns):
    ans = Answer(ns + "platform/joint_states", JointState,
                 lambda m: len(m.position) == 1 and _near(m.position[0], 0.3, SERVO_TOLERANCE_RAD))
    got = ans.wait(lambda: pubs[ns + "platform/goal_angle"].publish(Float32(0.3)), timeout_s=15.0)
    return got is not None, "goal 0.3 rad brought the platform to %s rad" % (list(got.position) if got else None)


GOOD = {"hardware": good_hardware, "aruco": good_aruco, "ekf": good_ekf, "bt": good_bt, "control": good_control,
        "world": good_world, "markers": good_markers,
        "serial": good_serial}


class EkfDiagnostics:
    def __init__(self, name):
        self.name, self.rejected = name, None
        self.sub = rospy.Subscriber("/diagnostics", DiagnosticArray, self._cb, queue_size=10)

    def _cb(self, msg):
        for st in msg.status:
            if st.name == self.name:
                values = {kv.key: kv.value for kv in st.values}
                self.rejected = int(values["rejected_total"])


def connect(pubs):
    end = time.monotonic() + CONNECT_TIMEOUT_S
    while time.monotonic() < end:
        missing = [t for t, p in pubs.items() if p.get_num_connections() == 0]
        if not missing:
            return
        time.sleep(0.1)
    raise SystemExit("fuzz_driver: the node never subscribed %s" % missing)


def fuzz(pubs, inputs, seed, per_topic):
    rngs = {t: fuzz_garbage.make_rng(seed, t) for t, _ in inputs}
    sent, period = 0, 1.0 / RATE_HZ
    for _ in range(per_topic):
        for topic, cls in inputs:
            pubs[topic].publish(fuzz_garbage.hostile(cls, rngs[topic], rospy.get_time()))
            sent += 1
            time.sleep(period)
    return sent


def main():
    key, seed, total = sys.argv[1], sys.argv[2], int(sys.argv[3])
    rospy.init_node("fuzzer", disable_signals=True)
    ns = "/robot1/"
    inputs = robot_inputs(ns)[key]
    per_topic = max(MIN_PER_TOPIC, total // len(inputs))
    pubs = {t: rospy.Publisher(t, cls, queue_size=200, latch=False) for t, cls in inputs}
    diag = EkfDiagnostics("robot1/ekf: estimate") if key == "ekf" else None
    t0 = time.monotonic()
    connect(pubs)
    t1 = time.monotonic()
    sent = fuzz(pubs, inputs, seed, per_topic)
    time.sleep(0.5)
    t2 = time.monotonic()
    ok, detail = GOOD[key](pubs, ns)
    if diag is not None:
        time.sleep(1.5)      # one more diagnostics period after the good input
    print(json.dumps({"sent": sent, "topics": len(inputs), "good": bool(ok), "detail": detail,
                      "ekf_rejected": diag.rejected if diag else None,
                      "phases_s": [round(t1 - t0, 1), round(t2 - t1, 1), round(time.monotonic() - t2, 1)]}))
    sys.stdout.flush()
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
