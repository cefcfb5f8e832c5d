"""Helpers of the HIL rostests: harness status file and control FIFO, topic waits."""
import math
import time

import rospy
from sensor_msgs.msg import JointState

RAW_PER_RAD = 1024.0 / 300.0 * 180.0 / math.pi   # SPEC Sec. 2: 1024 steps over 300 deg
CENTER_RAW = 512


def raw_to_rad(raw):
    """theta_p (rad) of a raw AX-12A position."""
    return (raw - CENTER_RAW) / RAW_PER_RAD


def read_status(path):
    """The harness's key=value status file as a dict of floats (strings where not numeric)."""
    out = {}
    with open(path) as f:
        for line in f:
            k, _, v = line.strip().partition("=")
            try:
                out[k] = float(v)
            except ValueError:
                out[k] = v
    return out


def wait_status(path, timeout_s=10.0):
    end = time.time() + timeout_s
    while time.time() < end:
        try:
            return read_status(path)
        except (OSError, ValueError):
            time.sleep(0.1)
    raise AssertionError("no harness status at %s" % path)


SYNC_PERIOD_S = 2.5     # ros_lib: a time request every SYNC_SECONDS x 500 ms
# Median arrival - stamp of the firmware's joint states through a real bridge, limits (s). The stamps are the
# host's clock through rosserial's time sync (not zero, not the Mega's uptime), a few ms before arrival on an
# idle machine; how few is the unit test's (test_rpa_firmware.py, whose host measures its own delays). Here
# the limits hold on a starved machine: ros_lib's clock runs ahead by the time request's way up (the
# bridge's read delay), a starved harness's millis() falls behind by up to one sync period before the next
# sync, and a starved subscriber sees arrivals late; one slow time request puts every stamp until the next
# sync ahead by its delay (-29 ms seen at load 35).
STAMP_LAG_MIN_S, STAMP_LAG_MAX_S = -0.25, 0.05 + SYNC_PERIOD_S


def command(ctl_path, line):
    """One command line to the harness's control FIFO."""
    with open(ctl_path, "w") as f:
        f.write(line + "\n")


class AngleWatcher:
    """Keeps the latest platform angle (rad, platform/joint_states), its arrival wall time, and the
    lag (s) of each message's header stamp behind its arrival (ROS time)."""

    def __init__(self, topic="platform/joint_states"):
        self.value = None
        self.stamp = 0.0
        self.count = 0
        self.names = None
        self.lags = []
        self.sub = rospy.Subscriber(topic, JointState, self._cb, queue_size=50)

    def _cb(self, msg):
        self.lags.append((rospy.Time.now() - msg.header.stamp).to_sec())
        self.names = list(msg.name)
        self.value, self.stamp = msg.position[0], time.time()
        self.count += 1

    def wait_for(self, predicate, timeout_s):
        """Waits until predicate(value) holds; returns the value or None on timeout."""
        end = time.time() + timeout_s
        while time.time() < end and not rospy.is_shutdown():
            if self.value is not None and predicate(self.value):
                return self.value
            time.sleep(0.01)
        return None

    def stops(self, quiet_s, timeout_s):
        """True when, within timeout_s, a gap of quiet_s without messages occurs."""
        end = time.time() + timeout_s
        while time.time() < end:
            if not self.fresh(quiet_s):
                return True
        return False

    def fresh(self, timeout_s):
        """True when a new message arrives within timeout_s."""
        n0, end = self.count, time.time() + timeout_s
        while time.time() < end:
            if self.count > n0:
                return True
            time.sleep(0.01)
        return False
