"""Shared pieces of control_node's rostests (imported from the scripts' own directory): the Odometry a
fake EKF publishes, and polling for a condition."""
import time

import rospy
from nav_msgs.msg import Odometry

from agv_common.transforms import quaternion_from_yaw


def odometry(x, y, yaw, variance=None):
    """nav_msgs/Odometry in map stamped now at (x, y, yaw); ``variance`` (m^2, rad^2) on the x, y and yaw
    diagonal of the pose covariance, or all zero."""
    msg = Odometry()
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = "map"
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_from_yaw(yaw)
    if variance is not None:
        for k in (0, 7, 35):
            msg.pose.covariance[k] = variance
    return msg


def wait_for(condition, timeout_s, poll_s=0.05):
    """Poll ``condition()`` until it holds (True) or ``timeout_s`` wall seconds pass (False)."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if condition():
            return True
        time.sleep(poll_s)
    return False
