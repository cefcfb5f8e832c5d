"""Read the joint tree of a plain URDF (no ROS) to compose frame poses, for checks and tools."""
import math
import xml.etree.ElementTree as ET

import numpy as np

from agv_common.transforms import make_T, rot_z


def _rpy_matrix(roll, pitch, yaw):
    """URDF fixed-axis rpy: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    return rot_z(yaw) @ Ry @ Rx


def revolute_limits(urdf_text, joint_name):
    """(lower, upper) of revolute joint ``joint_name`` in the URDF XML text, rad.

    Raises ValueError when the joint is missing, not revolute or has no limits."""
    for joint in ET.fromstring(urdf_text).findall("joint"):
        if joint.get("name") != joint_name:
            continue
        limit = joint.find("limit")
        if joint.get("type") != "revolute" or limit is None:
            raise ValueError("URDF joint '%s' is not a revolute joint with <limit>" % joint_name)
        return float(limit.get("lower")), float(limit.get("upper"))
    raise ValueError("URDF has no joint '%s'" % joint_name)


class UrdfModel:
    """Joints and links of a URDF file, enough to chain fixed and revolute-about-z joints."""

    def __init__(self, path):
        self.root = ET.parse(path).getroot()
        self.joints = {}
        for joint in self.root.findall("joint"):
            origin = joint.find("origin")
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0").split() if origin is not None else [0, 0, 0])]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0").split() if origin is not None else [0, 0, 0])]
            self.joints[joint.get("name")] = {
                "type": joint.get("type"), "parent": joint.find("parent").get("link"),
                "child": joint.find("child").get("link"), "T": make_T(_rpy_matrix(*rpy), xyz),
                "limit": joint.find("limit")}

    def link_names(self):
        return [link.get("name") for link in self.root.findall("link")]

    def geometry(self, link_name):
        """The first visual geometry element of a link."""
        for link in self.root.findall("link"):
            if link.get("name") == link_name:
                return link.find("visual/geometry")[0]
        raise KeyError(link_name)

    def T(self, parent, child, positions=None):
        """Pose of ``child`` in ``parent`` with revolute joint angles ``positions`` (rad)."""
        positions = positions or {}
        chain = np.eye(4)
        link = child
        while link != parent:
            name, joint = next((n, j) for n, j in self.joints.items() if j["child"] == link)
            T_joint = joint["T"]
            if joint["type"] in ("revolute", "continuous"):
                T_joint = T_joint @ make_T(rot_z(positions.get(name, 0.0)), (0, 0, 0))
            chain = T_joint @ chain
            link = joint["parent"]
        return chain
