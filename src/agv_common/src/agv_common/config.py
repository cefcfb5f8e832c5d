"""The scenario and robot YAML files as validated plain dataclasses (no ROS).

The scenario file (``agv_description/config/<scenario>.yaml``, the suite's in
``agv_description/config/scenarios/``) is the one source of truth for the world;
``agv_description/config/robot.yaml`` for the robot's hardware. Nodes get the same dicts from the
parameter server (``rospy.get_param``) and pass them to ``scenario_from_dict`` / ``robot_from_dict``;
tests and tools read files with ``load_scenario`` / ``load_robot``.
A missing or wrong key raises ``ConfigError`` naming the key.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, Optional, Tuple

import yaml


class ConfigError(ValueError):
    """A configuration value is missing or invalid; the message names the key."""


def _get(d, key, where, kind=None):
    if not isinstance(d, dict) or key not in d:
        raise ConfigError("missing parameter '%s.%s'" % (where, key))
    value = d[key]
    if kind is float:
        try:
            value = float(value)
        except (TypeError, ValueError) as err:
            raise ConfigError("parameter '%s.%s' must be a number, got %r" % (where, key, value)) from err
        if not math.isfinite(value):
            raise ConfigError("parameter '%s.%s' must be finite, got %r" % (where, key, value))
    return value


def _positive(d, key, where):
    value = _get(d, key, where, float)
    if value <= 0.0:
        raise ConfigError("parameter '%s.%s' must be > 0, got %r" % (where, key, value))
    return value


def _pose2d(d, where):
    return (_get(d, "x", where, float), _get(d, "y", where, float), _get(d, "theta", where, float))


# ----------------------------------------------------------------------------- scenario

@dataclass(frozen=True)
class Arena:
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    wall_y: float


@dataclass(frozen=True)
class Landmark:
    """A ChArUco diamond on a wall: centre (m) and face-normal heading (rad) in map."""
    id: int
    marker_ids: Tuple[int, int, int, int]
    x: float
    y: float
    z: float
    normal_yaw: float


@dataclass(frozen=True)
class LandmarkSet:
    dictionary: str
    square_length_m: float
    marker_length_m: float
    items: Tuple[Landmark, ...]

    def by_id(self, landmark_id):
        for landmark in self.items:
            if landmark.id == landmark_id:
                return landmark
        return None


@dataclass(frozen=True)
class Segment:
    """One piece of a virtual robot's path: ``line`` from start to end, or ``arc``."""
    type: str
    start: Tuple[float, float, float]
    end: Optional[Tuple[float, float, float]]
    v_m_s: float
    omega_rad_s: float = 0.0      # arcs only: turn rate
    duration_s: float = 0.0       # arcs only


@dataclass(frozen=True)
class RobotSpec:
    id: int
    moving: bool
    initial_pose: Tuple[float, float, float]
    trajectory: Tuple[Segment, ...] = ()

    @property
    def name(self):
        return robot_name(self.id)


@dataclass(frozen=True)
class StaticObstacle:
    x: float
    y: float
    r: float
    R: float


@dataclass(frozen=True)
class Scenario:
    name: str
    duration_s: float
    start_time_s: float
    arena: Arena
    landmarks: LandmarkSet
    robots: Tuple[RobotSpec, ...]
    static_obstacles: Tuple[StaticObstacle, ...] = field(default_factory=tuple)

    def robot(self, robot_id):
        for spec in self.robots:
            if spec.id == robot_id:
                return spec
        raise ConfigError("robot %r is not in scenario '%s'" % (robot_id, self.name))


def robot_name(robot_id):
    """Namespace and TF prefix of robot ``robot_id``: 'robot1', 'robot2', ..."""
    return "robot%d" % int(robot_id)


#: The private parameters naming a node's frames (REP 105); every robot node takes them.
FRAME_KEYS = ("map_frame", "odom_frame", "base_frame")


@dataclass(frozen=True)
class Frames:
    """A robot's frame ids: ``map`` (global, shared by the team), ``odom`` and ``base`` (its own)."""
    map: str
    odom: str
    base: str


def default_frames(robot_id):
    """map, robotN/odom, robotN/base_link: the TF prefix of ``robot_name`` (the URDF's frames under it)."""
    name = robot_name(robot_id)
    return Frames("map", name + "/odom", name + "/base_link")


def pop_frames(private, robot_id):
    """The ``Frames`` of a node from its private parameters ``~map_frame``, ``~odom_frame`` and
    ``~base_frame`` (each optional, default ``default_frames``). The keys are removed from the dict
    ``private``, so the package's own parameter check sees only its keys. Raises ConfigError naming
    a key that is not a non-empty frame id without a leading '/' (tf2 frame ids never have one)."""
    defaults = default_frames(robot_id)
    values = {}
    for key, default in zip(FRAME_KEYS, (defaults.map, defaults.odom, defaults.base)):
        value = private.pop(key, default) if isinstance(private, dict) else default
        if not isinstance(value, str) or not value.strip() or value.startswith("/") or " " in value:
            raise ConfigError("parameter '~%s' must be a frame id (non-empty, no '/' in front, no spaces), got %r"
                              % (key, value))
        values[key] = value
    return Frames(values["map_frame"], values["odom_frame"], values["base_frame"])


def robot_id_from_name(name):
    """Inverse of ``robot_name``: 'robot3' or '/robot3/' -> 3."""
    stripped = name.strip("/")
    if not stripped.startswith("robot") or not stripped[5:].isdigit():
        raise ConfigError("'%s' is not a robot name of the form robotN" % name)
    return int(stripped[5:])


def _segment(d, where):
    kind = _get(d, "type", where)
    start = _pose2d(_get(d, "start", where), where + ".start")
    v = _get(d, "v_m_s", where, float)
    if kind == "line":
        end = _pose2d(_get(d, "end", where), where + ".end")
        if v <= 0.0:
            raise ConfigError("parameter '%s.v_m_s' must be > 0 for a line" % where)
        if math.hypot(end[0] - start[0], end[1] - start[1]) <= 0.0:
            raise ConfigError("parameter '%s.end' must differ from its start (a line needs a length)" % where)
        return Segment("line", start, end, v)
    if kind == "arc":
        return Segment("arc", start, None, v, _get(d, "omega_rad_s", where, float),
                       _positive(d, "duration_s", where))
    raise ConfigError("parameter '%s.type' must be 'line' or 'arc', got %r" % (where, kind))


def _landmarks(d):
    where = "landmarks"
    items = []
    for i, item in enumerate(_get(d, "items", where)):
        w = "%s.items[%d]" % (where, i)
        ids = tuple(int(m) for m in _get(item, "marker_ids", w))
        if len(ids) != 4:
            raise ConfigError("parameter '%s.marker_ids' must list 4 ids" % w)
        items.append(Landmark(int(_get(item, "id", w)), ids, _get(item, "x", w, float),
                              _get(item, "y", w, float), _get(item, "z", w, float),
                              _get(item, "normal_yaw", w, float)))
    first_index = {}
    for i, lm in enumerate(items):
        if lm.id in first_index:
            raise ConfigError("parameter 'landmarks.items[%d].id': landmark id %d is already items[%d]'s (ids must "
                              "be distinct)" % (i, lm.id, first_index[lm.id]))
        first_index[lm.id] = i
    return LandmarkSet(str(_get(d, "dictionary", where)), _positive(d, "square_length_m", where),
                       _positive(d, "marker_length_m", where), tuple(items))


def scenario_from_dict(d):
    """Validate a scenario dict (as parsed from YAML or the parameter server)."""
    a = _get(d, "arena", "scenario")
    arena = Arena(*(_get(a, k, "arena", float) for k in ("x_min", "x_max", "y_min", "y_max", "wall_y")))
    robots = []
    for i, r in enumerate(_get(d, "robots", "scenario")):
        w = "robots[%d]" % i
        trajectory = tuple(_segment(s, "%s.trajectory[%d]" % (w, j))
                           for j, s in enumerate(r.get("trajectory", []) or []))
        moving = bool(_get(r, "moving", w))
        if moving and not trajectory:
            raise ConfigError("parameter '%s.trajectory': a moving robot needs a trajectory" % w)
        robots.append(RobotSpec(int(_get(r, "id", w)), moving,
                                _pose2d(_get(r, "initial_pose", w), w + ".initial_pose"), trajectory))
    first_index = {}
    for i, spec in enumerate(robots):
        if spec.id in first_index:
            raise ConfigError("parameter 'robots[%d].id': robot id %d is already robots[%d]'s (ids must be distinct)"
                              % (i, spec.id, first_index[spec.id]))
        first_index[spec.id] = i
    obstacles = tuple(
        StaticObstacle(*(_get(o, k, "static_obstacles[%d]" % i, float) for k in ("x", "y", "r", "R")))
        for i, o in enumerate(d.get("static_obstacles", []) or []))
    return Scenario(str(_get(d, "scenario", "scenario")), _positive(d, "duration_s", "scenario"),
                    _get(d, "start_time_s", "scenario", float), arena, _landmarks(_get(d, "landmarks", "scenario")),
                    tuple(robots), obstacles)


# ----------------------------------------------------------------------------- robot hardware

@dataclass(frozen=True)
class Drive:
    wheel_radius_m: float
    wheel_separation_m: float
    ticks_per_revolution: int
    max_wheel_speed_m_s: float
    max_v_m_s: float
    max_omega_rad_s: float
    max_wheel_accel_m_s2: float   # the motors' rim acceleration limit (plausibility of commands and ticks)


@dataclass(frozen=True)
class DevicePart:
    apothem_m: float
    marker_size_m: float
    face_height_m: float
    center_z_m: float


@dataclass(frozen=True)
class Camera:
    mount_xyz_m: Tuple[float, float, float]
    width_px: int
    height_px: int
    fx_px: float
    fy_px: float
    cx_px: float
    cy_px: float
    distortion: Tuple[float, ...]
    rate_hz: float
    # measured rotation of the camera on the platform (mount calibration): roll, pitch, yaw about
    # platform_link x, y, z, applied after the nominal optical rotation; zeros = as designed
    mount_rpy_rad: Tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Servo:
    steps: int
    range_deg: float
    center_raw: int
    min_angle_deg: float
    max_angle_deg: float
    max_speed_rad_s: float
    # measured servo zero offset (calibrate_device): the platform's angle = the angle the servo
    # reports + this (rad); 0 = the zero at center_raw exactly
    zero_offset_rad: float = 0.0

    @property
    def rad_per_step(self):
        return math.radians(self.range_deg) / self.steps


@dataclass(frozen=True)
class RobotHardware:
    body_radius_m: float
    body_height_m: float
    drive: Drive
    axis_xy_m: Tuple[float, float]
    hexagon: DevicePart
    cube: DevicePart
    platform_z_m: float
    ids_per_robot: int
    camera: Camera
    servo: Servo
    # per-face marker placement as measured by device calibration: ((marker_id, (dx, dy, dz [m],
    # roll, pitch, yaw [rad])), ...) of the printed marker in its nominal face frame; () = as designed
    marker_offsets: Tuple[Tuple[int, Tuple[float, ...]], ...] = ()

    def marker_offset(self, marker_id):
        """The (dx, dy, dz, roll, pitch, yaw) offset of a marker, or None when it sits as designed."""
        for mid, offset in self.marker_offsets:
            if mid == marker_id:
                return offset
        return None


def _part(d, where):
    return DevicePart(*(_positive(d, k, where) for k in ("apothem_m", "marker_size_m", "face_height_m", "center_z_m")))


def _mount_rpy(cam):
    """``camera.mount_rpy_rad``: optional [roll, pitch, yaw] rad, zeros when absent."""
    values = cam.get("mount_rpy_rad") or (0.0, 0.0, 0.0)
    try:
        rpy = tuple(float(v) for v in values)
    except (TypeError, ValueError) as err:
        raise ConfigError("parameter 'camera.mount_rpy_rad' must be 3 numbers") from err
    if len(rpy) != 3 or not all(math.isfinite(v) for v in rpy):
        raise ConfigError("parameter 'camera.mount_rpy_rad' must be 3 finite numbers")
    return rpy


def _servo_zero(srv):
    """``servo.zero_offset_rad``: optional finite number (rad), 0 when absent."""
    try:
        zero = float(srv.get("zero_offset_rad") or 0.0)
    except (TypeError, ValueError) as err:
        raise ConfigError("parameter 'servo.zero_offset_rad' must be a number") from err
    if not math.isfinite(zero) or abs(zero) > 0.5:
        raise ConfigError("parameter 'servo.zero_offset_rad' must be finite and within +-0.5 rad (got %r)" % zero)
    return zero


def _marker_offsets(d):
    """``device.marker_offsets``: {marker_id: [dx, dy, dz, roll, pitch, yaw]} (m, rad), optional."""
    raw = d.get("marker_offsets") or {}
    if not isinstance(raw, dict):
        raise ConfigError("parameter 'device.marker_offsets' must map marker ids to 6 numbers")
    out = []
    for key, values in sorted(raw.items(), key=lambda kv: int(kv[0])):
        try:
            offset = tuple(float(v) for v in values)
        except (TypeError, ValueError) as err:
            raise ConfigError("parameter 'device.marker_offsets.%s' must be 6 numbers" % key) from err
        if len(offset) != 6 or not all(math.isfinite(v) for v in offset):
            raise ConfigError("parameter 'device.marker_offsets.%s' must be 6 finite numbers" % key)
        out.append((int(key), offset))
    return tuple(out)


def robot_from_dict(d):
    """Validate a robot hardware dict (``robot.yaml``)."""
    body, drive_d, dev, cam, srv = (_get(d, k, "robot") for k in ("body", "drive", "device", "camera", "servo"))
    drive = Drive(_positive(drive_d, "wheel_radius_m", "drive"), _positive(drive_d, "wheel_separation_m", "drive"),
                  int(_positive(drive_d, "ticks_per_revolution", "drive")),
                  *(_positive(drive_d, k, "drive") for k in ("max_wheel_speed_m_s", "max_v_m_s", "max_omega_rad_s",
                                                             "max_wheel_accel_m_s2")))
    distortion = tuple(float(v) for v in _get(cam, "distortion", "camera"))
    if len(distortion) not in (4, 5, 8):
        raise ConfigError("parameter 'camera.distortion' must have 4, 5 or 8 coefficients")
    camera = Camera(tuple(float(v) for v in _get(cam, "mount_xyz_m", "camera")),
                    int(_positive(cam, "width_px", "camera")), int(_positive(cam, "height_px", "camera")),
                    *(_positive(cam, k, "camera") for k in ("fx_px", "fy_px", "cx_px", "cy_px")),
                    distortion, _positive(cam, "rate_hz", "camera"), _mount_rpy(cam))
    servo = Servo(int(_positive(srv, "steps", "servo")), _positive(srv, "range_deg", "servo"),
                  int(_get(srv, "center_raw", "servo", float)), _get(srv, "min_angle_deg", "servo", float),
                  _get(srv, "max_angle_deg", "servo", float), _positive(srv, "max_speed_rad_s", "servo"),
                  _servo_zero(srv))
    if not servo.min_angle_deg < 0.0 < servo.max_angle_deg:
        raise ConfigError("servo limits must bracket 0 (look forward)")
    axis = tuple(float(v) for v in _get(dev, "axis_xy_m", "device"))
    return RobotHardware(_positive(body, "radius_m", "body"), _positive(body, "height_m", "body"), drive, axis,
                         _part(_get(dev, "hexagon", "device"), "device.hexagon"),
                         _part(_get(dev, "cube", "device"), "device.cube"),
                         _positive(dev, "platform_z_m", "device"), int(_positive(dev, "ids_per_robot", "device")),
                         camera, servo, _marker_offsets(dev))


def load_yaml(path):
    with open(path) as stream:
        return yaml.safe_load(stream)


def load_scenario(path):
    return scenario_from_dict(load_yaml(path))


def load_robot(path):
    return robot_from_dict(load_yaml(path))


def package_dir(package, source_dir):
    """A package's folder: ``source_dir`` (its source tree, beside this file's) when it holds the package, else the
    package as ROS finds it (rospkg: an install space's share/<package>, after its setup.bash)."""
    import os
    if os.path.isfile(os.path.join(source_dir, "package.xml")):
        return source_dir
    import rospkg
    try:
        return rospkg.RosPack().get_path(package)
    except rospkg.ResourceNotFound as err:
        raise ConfigError("package %s not found (source the workspace's setup.bash)" % package) from err


def config_dir_of(package):
    """``<package>/config``: the source tree's (a sibling of agv_common), or the installed package's."""
    import os
    here = os.path.dirname(os.path.abspath(__file__))
    source = os.path.normpath(os.path.join(here, "..", "..", "..", package))
    return os.path.join(package_dir(package, source), "config")


def scenario_dir():
    """``agv_description/config``: the scenarios' folder (source tree or install space): the paper's
    ``paper_experiment.yaml`` and the suite's ``scenarios/NAME.yaml``, beside the robot's ``robot.yaml``."""
    return config_dir_of("agv_description")


def default_paths() -> Dict[str, str]:
    """The paper's scenario and the robot's hardware file (both agv_description's)."""
    import os
    return {"scenario": os.path.join(scenario_dir(), "paper_experiment.yaml"),
            "robot": os.path.join(config_dir_of("agv_description"), "robot.yaml")}



