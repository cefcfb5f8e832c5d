"""The node's message adapter with real message objects (no master needed)."""
import math

import pytest

rospy = pytest.importorskip("rospy")
from nav_msgs.msg import Odometry  # noqa: E402

from agv_apf_control.ros_node import pose_from_odometry  # noqa: E402
from agv_common.transforms import quaternion_from_yaw  # noqa: E402


def odometry(x=1.0, y=2.0, yaw=0.7, frame="map", stamp=5.0):
    msg = Odometry()
    msg.header.frame_id = frame
    msg.header.stamp = rospy.Time.from_sec(stamp)
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_from_yaw(yaw)
    return msg


def test_valid_odometry_gives_pose():
    assert pose_from_odometry(odometry()) == pytest.approx((1.0, 2.0, 0.7))
    assert pose_from_odometry(odometry(yaw=-3.0))[2] == pytest.approx(-3.0)


def test_bad_odometry_is_explained():
    assert "non-finite" in pose_from_odometry(odometry(x=math.nan))
    assert "frame" in pose_from_odometry(odometry(frame="robot1/odom"))
    assert "zero stamp" in pose_from_odometry(odometry(stamp=0.0))
    msg = odometry()
    msg.pose.pose.orientation.w = msg.pose.pose.orientation.z = 0.0
    assert "quaternion" in pose_from_odometry(msg)


def test_odometry_slightly_ahead_of_a_lagging_clock_is_used_and_aged_by_this_clock(monkeypatch):
    """Under load this node's /clock lags the EKF's stamps (0.06 s seen): such an estimate is used, kept at
    min(stamp, now) so it times out by this node's clock; one beyond future_hold_s is refused and drops
    the last one (it would never time out)."""
    from collections import Counter
    from agv_apf_control import ros_node
    from agv_common import plausibility
    node = object.__new__(ros_node.ControlNode)
    node.tolerances, node.rejected, node._last_warning = plausibility.Tolerances(), Counter(), {}
    node.params = type("P", (), {"log_throttle_s": 5.0})()
    node.health = ros_node.diagnostics.NodeHealth(lambda: 5.0)
    node.frames = ros_node.config.default_frames(1)
    monkeypatch.setattr(ros_node.rospy.Time, "now", staticmethod(lambda: rospy.Time.from_sec(5.0)))
    monkeypatch.setattr(ros_node.rospy, "logwarn", lambda *a: None)
    node.on_odom(odometry(stamp=5.06))
    assert node.odom is not None and node.odom[1] == rospy.Time.from_sec(5.0)
    node.on_odom(odometry(stamp=5.0 + 0.3))   # beyond the 0.25 s hold
    assert node.odom is None and node.rejected["ekf/odom/stamp_future"] == 1


def test_tracked_markers_draw_each_robots_uncertainty_ellipse():
    """control/tracked_robots: a DELETEALL, then per tracked robot an ellipse whose axes are the n-sigma
    extent of its position covariance along its eigenvectors, and a label; a robot no longer tracked is
    cleared by the DELETEALL."""
    import numpy as np
    from visualization_msgs.msg import Marker

    from agv_apf_control.robot_tracker import TargetEstimate
    from agv_apf_control.ros_node import tracked_markers
    cov = np.array([[0.04, 0.0], [0.0, 0.01]])          # std 0.2 m along x, 0.1 m along y
    estimates = {4: TargetEstimate(4, 1.0, 2.0, 0.1, 0.0, cov, 0.5, False, 0.3)}
    msg = tracked_markers(estimates, rospy.Time.from_sec(3.0), "map", 2.0)
    assert [m.action for m in msg.markers] == [Marker.DELETEALL, Marker.ADD, Marker.ADD]
    ellipse, label = msg.markers[1], msg.markers[2]
    assert (ellipse.scale.x, ellipse.scale.y) == pytest.approx((0.8, 0.4))    # 2 x 2 sigma
    assert abs(2.0 * math.atan2(ellipse.pose.orientation.z, ellipse.pose.orientation.w)) % math.pi == \
        pytest.approx(0.0, abs=1e-9)
    assert (ellipse.pose.position.x, ellipse.pose.position.y) == (1.0, 2.0)
    assert "robot 4" in label.text and all(m.header.frame_id == "map" for m in msg.markers)
    rotated = np.array([[0.01, 0.0], [0.0, 0.04]])      # the long axis along y now
    msg = tracked_markers({4: TargetEstimate(4, 1.0, 2.0, 0.0, 0.0, rotated, 0.5, True, 0.3)},
                          rospy.Time.from_sec(3.0), "map", 2.0)
    yaw = 2.0 * math.atan2(msg.markers[1].pose.orientation.z, msg.markers[1].pose.orientation.w)
    assert abs(math.cos(yaw)) == pytest.approx(0.0, abs=1e-9)
    assert len(tracked_markers({}, rospy.Time.from_sec(3.0), "map", 2.0).markers) == 1
