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
