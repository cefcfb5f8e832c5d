"""Bags in, calibrated files out, for the calibration scripts (rosbag Python API; no master).

Topics (INTERFACES.md): ``/robotN/wheel_ticks`` (agv_msgs/WheelTicks), the reference pose
``/vrpn_client_node/robotN/pose`` (geometry_msgs/PoseStamped, OptiTrack or the simulator's truth),
``/robotN/camera/color/image_raw`` + ``camera_info`` and ``/robotN/platform/joint_states``.
"""
import copy
import datetime

import numpy as np
import yaml

from agv_aruco.imaging import decode_gray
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


def marker_offsets_table(existing, offsets):
    """robot.yaml's ``device.marker_offsets`` with ``offsets`` {marker id: 6 numbers} merged into
    ``existing`` (the file's table): keyed by the id as a STRING ("11"), the form ROS's parameter
    loader takes (an integer key makes roslaunch fail: rosgraph names are strings) and
    agv_common.config reads."""
    table = {str(int(k)): list(v) for k, v in (existing or {}).items()}
    table.update({str(int(k)): [round(float(x), 6) for x in v] for k, v in offsets.items()})
    return dict(sorted(table.items(), key=lambda kv: int(kv[0])))


def write_yaml(path, d, tool, note):
    """Write ``d`` with a header naming the tool, the date and what it measured."""
    header = "# Written by %s on %s UTC.\n# %s\n" % (tool, datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"),
                                                  note.replace("\n", "\n# "))
    with open(path, "w") as stream:
        stream.write(header)
        yaml.safe_dump(d, stream, default_flow_style=None, sort_keys=False)


def gray_image(msg):
    """A sensor_msgs/Image (mono8, bgr8 or rgb8) as a gray uint8 array: aruco_node's own decoding
    (agv_aruco.imaging.decode_gray: row step, colour weights, size checks), so the tools see the
    images the detector sees."""
    return decode_gray(msg.encoding, msg.height, msg.width, msg.step, msg.data)


def read_angle_and_pose(path, robot_id):
    """(angles (N, 2) rows t, theta_p rad; poses (M, 4) rows t, x, y, theta) of robot ``robot_id``:
    its ``platform/joint_states`` (at their stamps) and its reference pose (header stamps), sorted."""
    import rosbag
    angle_topic = "/robot%d/platform/joint_states" % robot_id
    angles, poses = [], []
    with rosbag.Bag(path) as bag:
        for topic, msg, bag_time in bag.read_messages(topics=[angle_topic, truth_topic(robot_id)]):
            if topic == angle_topic:
                # at its stamp (the servo reading); a zero stamp: when recorded
                stamp = msg.header.stamp.to_sec() if not msg.header.stamp.is_zero() else bag_time.to_sec()
                angles.append((stamp, float(msg.position[list(msg.name).index("platform_joint")])))
            else:
                q = msg.pose.orientation
                poses.append((msg.header.stamp.to_sec(), msg.pose.position.x, msg.pose.position.y,
                              yaw_from_quaternion(q.x, q.y, q.z, q.w)))
    return np.array(sorted(angles)).reshape(-1, 2), np.array(sorted(poses)).reshape(-1, 4)


def angle_and_pose_at(angles, poses, t):
    """(theta_p, (x, y, theta)) interpolated at t, or None outside either record."""
    if not len(angles) or not len(poses):
        return None
    if not (angles[0, 0] <= t <= angles[-1, 0] and poses[0, 0] <= t <= poses[-1, 0]):
        return None
    theta = float(np.interp(t, poses[:, 0], np.unwrap(poses[:, 3])))
    pose = (float(np.interp(t, poses[:, 0], poses[:, 1])), float(np.interp(t, poses[:, 0], poses[:, 2])), theta)
    return float(np.interp(t, angles[:, 0], angles[:, 1])), pose


def read_camera_views(path, robot_id, every=1):
    """[(t, gray image, theta_p rad, (x, y, theta) of base_link in map)] of robot ``robot_id``'s
    camera frames, the platform angle and the reference pose interpolated to each image's stamp
    (frames outside the angle and pose records are dropped)."""
    import rosbag
    image_topic = "/robot%d/camera/color/image_raw" % robot_id
    angles, poses = read_angle_and_pose(path, robot_id)
    views = []
    with rosbag.Bag(path) as bag:
        for k, (_, msg, _) in enumerate(bag.read_messages(topics=[image_topic])):
            t = msg.header.stamp.to_sec()
            state = angle_and_pose_at(angles, poses, t)
            if k % every == 0 and state is not None:
                views.append((t, gray_image(msg)) + state)
    return sorted(views, key=lambda v: v[0])
