"""The platform's joint state: the one description of ``platform/joint_states`` (no ROS).

The firmware (and the simulator) publish sensor_msgs/JointState on ``platform/joint_states`` with
the joint ``platform_joint`` (the URDF's revolute joint), position theta_p in rad, stamped with
the time the servo position was read (firmware: ``nh.now()``, the host clock through rosserial's
time sync). robot_state_publisher, agv_aruco and agv_bt read it (INTERFACES.md)."""
import math

TOPIC = "platform/joint_states"
JOINT_NAME = "platform_joint"


def angle_from(names, positions):
    """theta_p (rad) of ``platform_joint`` from a JointState's name/position lists, or a reason string."""
    names = list(names)
    if JOINT_NAME not in names:
        return "no joint '%s' in %r" % (JOINT_NAME, names[:4])
    index = names.index(JOINT_NAME)
    if index >= len(positions):
        return "no position for '%s'" % JOINT_NAME
    angle = float(positions[index])
    if not math.isfinite(angle):
        return "non-finite position %r" % angle
    return angle
