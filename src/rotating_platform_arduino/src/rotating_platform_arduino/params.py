"""The host bridge's parameters (config/platform.yaml) as their schema, ROS-free.

Each key is declared with its unit, range and default (agv_common.schema); ``BridgeParams.from_dict``
refuses an unknown key with the nearest declared name and a bad value naming the key
(``agv_common.schema.ParamError``, re-exported here as ``ParamError``).
"""
import math
from dataclasses import dataclass
from typing import Any, Dict, List, Tuple

from agv_common import schema
from agv_common.schema import ParamError, integer, ranged

BRIDGE_MODES = ("auto", "ours", "rosserial_python")   # launch arg `bridge` of platform.launch
SYNC_REQUEST_PERIOD_S = 2.5     # the device's time-request period: sync_timeout_s must exceed it
INF = math.inf

__all__ = ["BRIDGE_MODES", "BridgeParams", "ParamError", "split_bridge_arg"]


def _seconds(doc, default, minimum=0.0, min_open=False):
    return ranged("s", minimum, INF, doc, min_open=min_open, default=default)


@dataclass(frozen=True)
class BridgeParams:
    """Bridge settings; see config/platform.yaml for meaning and units."""

    port: str = schema.text("serial device of the platform's Arduino", default="/dev/ttyACM0")
    baud: int = integer("bit/s", 1, INF, "serial speed (the firmware's ROSSERIAL_BAUD)", default=115200)
    open_wait_s: float = _seconds("wait after opening the port (the Mega resets)", 2.0)
    serial_timeout_s: float = _seconds("a frame may take this long from its first byte", 5.0)
    sync_timeout_s: float = _seconds("no time request this long: resync (> the device's 2.5 s period)", 15.0,
                                     SYNC_REQUEST_PERIOD_S, min_open=True)
    write_timeout_s: float = _seconds("a serial write may block this long", 10.0)
    read_timeout_s: float = _seconds("one serial read waits this long for the first byte", 0.02)
    reopen_period_s: float = _seconds("between attempts to open a missing or lost port", 1.0)
    publisher_queue_size: int = integer("messages", 1, INF, "queue_size of the publishers of device topics", default=10)
    diagnostics_period_s: float = _seconds("/diagnostics period", 1.0)
    log_throttle_s: float = _seconds("period of repeated warnings", 5.0)

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "BridgeParams":
        """Builds from a (private-parameter) dict, keeping defaults for absent keys; raises ParamError."""
        return schema.read(cls, d)


def split_bridge_arg(argv: List[str]) -> Tuple[str, List[str]]:
    """Removes ``--bridge MODE`` / ``--bridge=MODE`` from argv; returns (mode, the other args).

    The mode defaults to "ours"; the rest (ROS remappings) is handed on unchanged, also to
    rosserial_python's serial_node.py when that is exec'd.
    """
    mode, out, i = "ours", [], 0
    while i < len(argv):
        if argv[i] == "--bridge" and i + 1 < len(argv):
            mode, i = argv[i + 1], i + 2
            continue
        if argv[i].startswith("--bridge="):
            mode = argv[i].split("=", 1)[1]
        else:
            out.append(argv[i])
        i += 1
    return mode, out
