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
    monkeypatch.setattr(ros_node.rospy.Time, "now", staticmethod(lambda: rospy.Time.from_sec(5.0)))
    monkeypatch.setattr(ros_node.rospy, "logwarn", lambda *a: None)
    node.on_odom(odometry(stamp=5.06))
    assert node.odom is not None and node.odom[1] == rospy.Time.from_sec(5.0)
    node.on_odom(odometry(stamp=5.0 + 0.3))   # beyond the 0.25 s hold
    assert node.odom is None and node.rejected["ekf/odom/stamp_future"] == 1
