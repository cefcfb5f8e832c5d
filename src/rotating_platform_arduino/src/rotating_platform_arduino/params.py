"""Validated parameters of the host bridge (config/platform.yaml), ROS-free."""
from dataclasses import dataclass, fields
from typing import Any, Dict, List, Tuple

from agv_common import schema

BRIDGE_MODES = ("auto", "ours", "rosserial_python")   # launch arg `bridge` of platform.launch


class ParamError(schema.ParamError):
    """A missing, mistyped or out-of-range bridge parameter."""


@dataclass(frozen=True)
class BridgeParams:
    """Bridge settings; see config/platform.yaml for meaning and units."""

    port: str = "/dev/ttyACM0"
    baud: int = 115200
    open_wait_s: float = 2.0
    serial_timeout_s: float = 5.0
    sync_timeout_s: float = 15.0
    write_timeout_s: float = 10.0
    read_timeout_s: float = 0.02
    reopen_period_s: float = 1.0
    publisher_queue_size: int = 10
    diagnostics_period_s: float = 1.0
    log_throttle_s: float = 5.0

    @classmethod
    def from_dict(cls, d: Dict[str, Any]) -> "BridgeParams":
        """Builds from a (private-parameter) dict, keeping defaults for absent keys; raises ParamError."""
        schema.reject_unknown(d, schema.key_tree(cls), "~", ParamError)
        kw = {}
        for f in fields(cls):
            if f.name not in d:
                continue
            v = d[f.name]
            want = type(f.default)
            if want is float and isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            if not isinstance(v, want) or isinstance(v, bool):
                raise ParamError("~%s must be %s, got %r" % (f.name, want.__name__, v))
            kw[f.name] = v
        p = cls(**kw)
        p.validate()
        return p

    def validate(self) -> None:
        """Raises ParamError when a value is out of range."""
        if not self.port:
            raise ParamError("~port must name a serial device")
        for name in ("baud", "publisher_queue_size"):
            if getattr(self, name) <= 0:
                raise ParamError("~%s must be > 0" % name)
        for f in fields(self):
            if f.name.endswith("_s") and not getattr(self, f.name) >= 0.0:
                raise ParamError("~%s must be >= 0 s" % f.name)
        if self.sync_timeout_s <= 2.5:
            raise ParamError("~sync_timeout_s must exceed the device's 2.5 s time-request period")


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
