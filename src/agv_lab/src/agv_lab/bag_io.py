"""Read a recorded rosbag into ``evaluation.RunData`` (rosbag Python API; no rospy, no master).

Works on any bag with the topics of INTERFACES.md: from the simulator or from real robots with
OptiTrack. Per robot N it reads ``/robotN/ekf/odom``, ``/robotN/virtual_robot/pose``,
``/robotN/control/state``, ``/robotN/aruco/landmarks``, ``/robotN/aruco/devices``, ``/robotN/bt/active``,
``/robotN/bt/tracked_robot``
and the ground truth ``/vrpn_client_node/robotN/pose``; ``/experiment/start`` gives the start (else the first message).
Message stamps are used where the message has a header, the bag's receive time otherwise.
"""
import re
from collections import defaultdict

from agv_common.transforms import yaw_from_quaternion

from agv_lab.evaluation import Frames, PoseSeries, RobotRun, RunData, Series

ROBOT_TOPIC = re.compile(r"^/robot(\d+)/(ekf/odom|virtual_robot/pose|control/state|aruco/landmarks|aruco/devices"
                         r"|bt/active|bt/tracked_robot)$")
TRUTH_TOPIC = re.compile(r"^/vrpn_client_node/robot(\d+)/pose$")
START_TOPIC = "/experiment/start"
SIM_CONTACTS_TOPIC = "/sim/contact_count"     # the simulator's own contact counter (absent on real robots)
CONTROL_FIELDS = ("e_x", "e_y", "e_theta", "apf_x", "apf_y", "v", "omega", "n_active")


def _stamp(msg, bag_time):
    header = getattr(msg, "header", None)
    if header is not None and header.stamp.to_sec() > 0.0:
        return header.stamp.to_sec()
    return bag_time.to_sec()


def _pose_row(t, pose):
    q = pose.orientation
    return (t, pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))


def _empty_rows():
    return {"truth": [], "ekf": [], "virtual": [], "control": [], "landmarks": [], "devices": [],
            "landmark_frames": [], "device_frames": [], "bt": [], "bt_targets": []}


def _add_robot_message(rows, kind, t, msg):
    if kind == "ekf/odom":
        rows["ekf"].append(_pose_row(t, msg.pose.pose))
    elif kind == "virtual_robot/pose":
        rows["virtual"].append(_pose_row(t, msg.pose))
    elif kind == "control/state":
        rows["control"].append((t, msg.e_x, msg.e_y, msg.e_theta, msg.apf_x, msg.apf_y, msg.v, msg.omega,
                                len(msg.active_obstacles)))
    elif kind == "aruco/landmarks":
        rows["landmarks"].extend((t, o.landmark_id) for o in msg.observations)
        rows["landmark_frames"].append((t, [o.landmark_id for o in msg.observations]))
    elif kind == "aruco/devices":
        rows["devices"].extend((t, d.robot_id) for d in msg.detections)
        rows["device_frames"].append((t, [d.robot_id for d in msg.detections]))
    elif kind == "bt/active":
        rows["bt"].append((t, str(msg.data)))
    elif kind == "bt/tracked_robot":
        rows["bt_targets"].append((t, int(msg.data)))


def read_rows(bag):
    """Scan an open ``rosbag.Bag``; returns (rows per robot id, start time or None, first, last time)."""
    rows = defaultdict(_empty_rows)
    start, first, last = None, None, None
    for topic, msg, bag_time in bag.read_messages():
        t = _stamp(msg, bag_time)
        first = t if first is None else min(first, t)
        last = t if last is None else max(last, t)
        if topic == START_TOPIC:
            start = msg.data.to_sec()
            continue
        if topic == SIM_CONTACTS_TOPIC:
            rows[SIM_CONTACTS_TOPIC] = int(msg.data)
            continue
        match = TRUTH_TOPIC.match(topic)
        if match:
            rows[int(match.group(1))]["truth"].append(_pose_row(t, msg.pose))
            continue
        match = ROBOT_TOPIC.match(topic)
        if match:
            _add_robot_message(rows[int(match.group(1))], match.group(2), t, msg)
    return rows, start, first, last


def run_from_rows(rows, start, first, last, scenario):
    """Assemble RunData; ``scenario`` (agv_common.config.Scenario) says which robots move and how long
    the experiment lasts after its start signal (duration_s - start_time_s): the evaluated window."""
    robots = {}
    rows = dict(rows)
    sim_contacts = rows.pop(SIM_CONTACTS_TOPIC, None)
    moving = {spec.id: spec.moving for spec in scenario.robots}
    for rid, r in sorted(rows.items()):
        if rid in moving and len(r["truth"]) == 0 and len(r["ekf"]) == 0:
            continue
        robots[rid] = RobotRun(
            rid, moving.get(rid, len(r["virtual"]) > 0), PoseSeries.from_rows(r["truth"]),
            PoseSeries.from_rows(r["ekf"]), PoseSeries.from_rows(r["virtual"]),
            Series.from_rows(CONTROL_FIELDS, r["control"]), Series.from_rows(("id",), r["landmarks"]),
            Series.from_rows(("id",), r["devices"]), Frames.from_rows(r.get("landmark_frames", [])),
            Frames.from_rows(r.get("device_frames", [])), sorted(r.get("bt", []), key=lambda c: c[0]),
            sorted(r.get("bt_targets", []), key=lambda c: c[0]))
    if first is None:
        raise ValueError("the bag holds no message")
    start = start if start is not None else first
    end = min(last, start + scenario.duration_s - scenario.start_time_s)
    return RunData(scenario.name, start, end, robots, sim_contacts)


def read_bag(path, scenario):
    """RunData of the bag at ``path``."""
    import rosbag
    with rosbag.Bag(path) as bag:
        rows, start, first, last = read_rows(bag)
    return run_from_rows(rows, start, first, last, scenario)


def write_mono8_bag(path, robot_id, images, t0_s=1.0, period_s=1.0):
    """Write grey uint8 images (H, W) as robot ``robot_id``'s camera/color/image_raw (mono8) into a new
    bag at ``path``, stamped t0_s, t0_s + period_s, ... (the calibration tools' input, from the simulator)."""
    import rosbag
    import rospy
    from sensor_msgs.msg import Image
    with rosbag.Bag(path, "w") as bag:
        for k, image in enumerate(images):
            msg = Image()
            msg.header.stamp = rospy.Time.from_sec(t0_s + k * period_s)
            msg.height, msg.width = image.shape
            msg.encoding, msg.step, msg.data = "mono8", image.shape[1], image.tobytes()
            bag.write("/robot%d/camera/color/image_raw" % robot_id, msg, msg.header.stamp)
