"""Bags in, calibrated files out, for the calibration scripts (rosbag Python API; no master).

Topics (INTERFACES.md): ``/robotN/wheel_ticks`` (agv_msgs/WheelTicks), the reference pose
``/vrpn_client_node/robotN/pose`` (geometry_msgs/PoseStamped, OptiTrack or the simulator's truth),
``/robotN/camera/color/image_raw`` + ``camera_info`` and ``/robotN/platform/angle``.
"""
import copy
import datetime

import numpy as np
import yaml

from agv_common.transforms import yaw_from_quaternion


def ticks_topic(robot_id):
    return "/robot%d/wheel_ticks" % robot_id


def truth_topic(robot_id):
    return "/vrpn_client_node/robot%d/pose" % robot_id


def read_ticks_and_truth(path, robot_id):
    """(ticks (N, 3) rows t, left, right; truth (M, 4) rows t, x, y, theta) of robot ``robot_id``."""
    import rosbag
    ticks, truth = [], []
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages(topics=[ticks_topic(robot_id), truth_topic(robot_id)]):
            t = msg.header.stamp.to_sec()
            if topic == ticks_topic(robot_id):
                ticks.append((t, msg.left, msg.right))
            else:
                q = msg.pose.orientation
                truth.append((t, msg.pose.position.x, msg.pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)))
    ticks.sort(key=lambda r: r[0])
    truth.sort(key=lambda r: r[0])
    return np.array(ticks, dtype=float).reshape(-1, 3), np.array(truth, dtype=float).reshape(-1, 4)


def updated_yaml(d, updates):
    """A deep copy of the dict ``d`` with ``updates`` {"a.b.c": value} set (missing sections made)."""
    out = copy.deepcopy(d)
    for dotted, value in updates.items():
        node = out
        keys = dotted.split(".")
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = value
    return out


def write_yaml(path, d, tool, note):
    """Write ``d`` with a header naming the tool, the date and what it measured."""
    header = "# Written by %s on %s UTC.\n# %s\n" % (tool, datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"),
                                                  note.replace("\n", "\n# "))
    with open(path, "w") as stream:
        stream.write(header)
        yaml.safe_dump(d, stream, default_flow_style=None, sort_keys=False)
