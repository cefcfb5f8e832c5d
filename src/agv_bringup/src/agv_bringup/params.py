"""The private parameters of agv_bringup's nodes as their schema (config/start.yaml, watchdog.yaml,
base_adapter.yaml; no ROS).

Each key is declared with its unit, range and default (the YAML's value) through agv_common.schema;
``read_params(cls, d)`` refuses an unknown key with the nearest declared name, a missing key or a bad
value naming it (``agv_common.schema.ParamError``). Every key of the node's YAML is required.
"""
import math
from dataclasses import dataclass
from typing import Tuple

from agv_common import schema
from agv_common.schema import ParamError, choice, names, ranged, text

INF = math.inf
BASE_INPUTS = ("joint_state", "odometry")


def _positive(unit, doc, default):
    return ranged(unit, 0.0, INF, doc, min_open=True, default=default)


@dataclass(frozen=True)
class StartParams:
    """``rosrun agv_bringup start`` (node start_tool), config/start.yaml."""
    max_age_s: float = _positive("s", "ekf/odom older than this (ROS clock) is not alive", 1.0)
    max_position_std_m: float = _positive("m", "localized: 1-sigma of x and y at most this", 0.05)
    max_yaw_std_rad: float = _positive("rad", "localized: 1-sigma of yaw at most this", 0.05)
    lead_s: float = ranged("s", -INF, INF, "the start time published is this long after the team is ready", default=2.0)
    timeout_s: float = ranged("s", 0.0, INF, "give up (exit 1) when not ready within this; 0 = wait forever",
                              default=0.0)
    status_period_s: float = _positive("s", "who is not ready is printed every this many wall-clock s", 2.0)


@dataclass(frozen=True)
class WatchdogParams:
    """driver_watchdog (robot.launch sim:=false), config/watchdog.yaml."""
    topics: Tuple[str, ...] = names("driver topics, relative to /robotN (non-empty)", default=(
        "camera/color/image_raw", "camera/color/camera_info", "wheel_ticks", "platform/joint_states"))
    timeout_s: float = _positive("s", "a topic silent this long is reported", 5.0)
    repeat_s: float = _positive("s", "the error is repeated this often while the topic stays silent", 30.0)


@dataclass(frozen=True)
class BaseAdapterParams:
    """base_adapter (robot.launch base:=joint_state|odometry), config/base_adapter.yaml."""
    input: str = choice(BASE_INPUTS, "the lab base driver's output", default="joint_state")
    left_joint: str = text("joint_state input: the left wheel's joint", default="left_wheel_joint")
    right_joint: str = text("joint_state input: the right wheel's joint", default="right_wheel_joint")
    max_gap_s: float = _positive("s", "a longer silence is not integrated and is stale", 0.5)
    log_throttle_s: float = _positive("s", "period of repeated warnings about rejected input", 5.0)


def read_params(cls, d):
    """``cls`` (StartParams, WatchdogParams, BaseAdapterParams) from a node's private parameters."""
    p = schema.read(cls, d, require_all=True)
    if cls is WatchdogParams and not p.topics:
        raise ParamError("parameter '~topics' must name at least one driver topic")
    return p
