"""The experiment node's parameters, its stdout lines and their parser (the contract between ros_node and
runner; no ROS)."""
import math
import re
from dataclasses import dataclass

from agv_common import schema
from agv_common.schema import flag, ranged


@dataclass(frozen=True)
class ExperimentParams:
    """config/experiment.yaml as its schema (every key required; the file has the meanings)."""
    duration_s: float = ranged("s", 0.0, math.inf, "run length in (simulated) s; 0 = the scenario's", default=0.0)
    shutdown_at_end: bool = flag("leave after duration_s (the node is required: roslaunch ends)", default=True)
    progress_period_s: float = ranged("s", 0.0, math.inf, "a progress line every this many wall-clock s",
                                      min_open=True, default=5.0)
    clock_timeout_s: float = ranged("s", 0.0, math.inf, "with use_sim_time, give up without /clock after this",
                                    min_open=True, default=60.0)

    @staticmethod
    def from_dict(d):
        return schema.read(ExperimentParams, d, require_all=True)

PREFIX = "[experiment] "
_DONE = re.compile(r"\[experiment\] done sim_s=([\d.]+) wall_s=([\d.]+) rtf=([\d.]+)")
_SHOWN = re.compile(r"\[experiment\] (progress .*|start signal .*)")


def real_time_factor(sim_s, wall_s):
    """Simulated seconds per wall second (0 wall time: a tiny floor, not a division by zero)."""
    return sim_s / max(wall_s, 1e-9)


def progress_line(t_rel_s, duration_s, wall_s, rtf):
    """'[experiment] progress t=12.3/75.0 s wall=20.1 s rtf=0.61' (times in s)."""
    return PREFIX + "progress t=%.1f/%.1f s wall=%.1f s rtf=%.2f" % (t_rel_s, duration_s, wall_s, rtf)


def start_line(t_s):
    return PREFIX + "start signal published at t=%.2f s" % t_s


def done_line(sim_s, wall_s):
    """The last line of a timed run: simulated and wall seconds and their ratio (the real-time factor)."""
    return PREFIX + "done sim_s=%.2f wall_s=%.2f rtf=%.3f" % (sim_s, wall_s, real_time_factor(sim_s, wall_s))


def parse_done(line):
    """(sim_s, wall_s, rtf) of a done line, else None."""
    match = _DONE.search(line)
    return tuple(float(v) for v in match.groups()) if match else None


def shown(line):
    """The text to show the user for a progress or start line, else None."""
    match = _SHOWN.search(line)
    return match.group(1) if match else None
