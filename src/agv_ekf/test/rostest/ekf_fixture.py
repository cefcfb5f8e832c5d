"""Shared pieces of ekf_node's rostests (imported from the scripts' own directory): straight-line encoder
ticks from robot.yaml's drive, a landmark fix message, and the test's publishers connected before the
first reading."""
import math

import rospy
from geometry_msgs.msg import Pose2D

from agv_common.config import robot_from_dict, scenario_from_dict
from agv_msgs.msg import LandmarkObservation, LandmarkObservationArray

FIX_COVARIANCE = [1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4]     # x, y, theta variances: 1 cm, 1 cm, 0.01 rad


def straight_ticks(speed_m_s, rate_hz):
    """(ticks per reading, metres per reading) of both wheels at ``speed_m_s`` read at ``rate_hz``
    (robot.yaml's wheel radius and ticks per revolution, namespace param ``robot``)."""
    drive = robot_from_dict(rospy.get_param("robot")).drive
    step = int(round(speed_m_s / rate_hz / (2 * math.pi * drive.wheel_radius_m) * drive.ticks_per_revolution))
    return step, step * 2 * math.pi * drive.wheel_radius_m / drive.ticks_per_revolution


def start_pose():
    """Robot 1's start pose in the scenario (/scenario)."""
    return scenario_from_dict(rospy.get_param("/scenario")).robot(1).initial_pose


def fix_msg(stamp, landmark_id, pose):
    """aruco/landmarks with one fix of ``landmark_id`` putting the robot at ``pose`` (x, y, theta)."""
    msg = LandmarkObservationArray()
    msg.header.stamp, msg.header.frame_id = stamp, "map"
    msg.observations = [LandmarkObservation(landmark_id=landmark_id, robot_pose=Pose2D(*pose),
                                            covariance=FIX_COVARIANCE)]
    return msg


def wait_connected(test, endpoints, timeout_s=30.0):
    """Every publisher and subscriber of ``endpoints`` connected to ekf_node, or ``test`` fails after
    ``timeout_s`` (10 s was not enough at load average 60). Both directions before the first reading:
    on a loaded machine the odom link can come up after the first readings, losing their odom."""
    deadline = rospy.Time.now() + rospy.Duration(timeout_s)
    while any(e.get_num_connections() == 0 for e in endpoints):
        test.assertLess(rospy.Time.now(), deadline, "ekf_node and the test did not connect")
        rospy.sleep(0.05)
