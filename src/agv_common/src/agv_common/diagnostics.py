"""What every node reports on /diagnostics, without ROS (issue 21: one status per node).

A node keeps one ``NodeHealth``: it calls ``received(topic)`` for every input message and
``sent(topic)`` for every output, and gives ``report(rejections)`` its rejection counters (the
``agv_common.plausibility`` reasons and the node's own, ``{name: count}``, each a refused input;
``rejection_counters`` picks them from a node's counters by name). ``report`` returns a ``Report``: the level
(diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR), a one-line message and the key/value pairs
that the node's diagnostic_updater task adds:

- ``in/<topic>/rate_hz`` and ``out/<topic>/rate_hz``: messages per second over the last
  ``window_s`` (by the clock the node passes, ROS time: simulated seconds in a simulation);
- ``in/<topic>/age_s``: time since the newest message (``never`` before the first);
- ``rejected/<counter>``: every rejection counter, ``rejected_in_period``: new rejections since
  the previous report.

Level rule (docs/DEVELOPING.md "Log levels and diagnostics"): an input listed in ``stale_after_s``
that has been silent longer than its limit (or never arrived ``stale_after_s`` after the start) is
stale: WARN; a new rejection since the previous report: WARN; a node-specific fault the node adds
with ``Report.worse``: WARN or ERROR. Otherwise OK.
"""
import math
from collections import deque
from dataclasses import dataclass, field
from typing import Dict, List, Tuple

OK, WARN, ERROR = 0, 1, 2   # diagnostic_msgs/DiagnosticStatus levels (STALE = 3 is the aggregator's)


def rejection_counters(counters):
    """The counters of ``counters`` whose name says a refused input (``rejected`` or ``wrong_source``)."""
    return {k: v for k, v in counters.items() if "rejected" in k or "wrong_source" in k}


@dataclass
class Report:
    level: int
    message: str
    values: List[Tuple[str, str]] = field(default_factory=list)

    def worse(self, level, message):
        """Raise the level to ``level`` (never lower it), putting ``message`` first."""
        if level > self.level:
            self.level = level
        if level > OK:
            self.message = message if self.message in ("", "ok") else message + "; " + self.message

    def add(self, key, value):
        self.values.append((str(key), _text(value)))


def _text(value):
    if isinstance(value, float):
        return "%.6g" % value
    return str(value)


class RateMeter:
    """Events per second over the last ``window_s`` of ``clock`` (s)."""

    def __init__(self, window_s):
        self.window_s = float(window_s)
        self._times = deque()

    def tick(self, now_s):
        self._times.append(now_s)
        self._trim(now_s)

    def rate_hz(self, now_s):
        self._trim(now_s)
        return len(self._times) / self.window_s

    def newest(self):
        return self._times[-1] if self._times else None

    def _trim(self, now_s):
        while self._times and (self._times[0] < now_s - self.window_s or self._times[0] > now_s + 1e-9 + self.window_s):
            self._times.popleft()


class NodeHealth:
    """Rates, staleness and rejections of one node (module doc). ``clock()`` returns the time in s."""

    def __init__(self, clock, stale_after_s=None, window_s=5.0):
        self.clock = clock
        self.stale_after_s: Dict[str, float] = dict(stale_after_s or {})
        self.window_s = float(window_s)
        self.start_s = clock()
        self._in: Dict[str, RateMeter] = {}
        self._out: Dict[str, RateMeter] = {}
        self._last_rejections = {}
        self._newest = {}

    def received(self, topic):
        now = self.clock()
        self._in.setdefault(topic, RateMeter(self.window_s)).tick(now)
        self._newest[topic] = now

    def sent(self, topic):
        self._out.setdefault(topic, RateMeter(self.window_s)).tick(self.clock())

    def stale(self):
        """{topic: age_s (inf: never)} of the watched inputs silent beyond their limit."""
        now = self.clock()
        if now < self.start_s:   # the clock jumped back (simulation restarted)
            self.start_s, self._newest = now, {}
        out = {}
        for topic, limit in self.stale_after_s.items():
            newest = self._newest.get(topic)
            age = math.inf if newest is None else now - newest
            if (newest is None and now - self.start_s > limit) or (newest is not None and age > limit):
                out[topic] = age
        return out

    def report(self, rejections=None):
        now = self.clock()
        report = Report(OK, "ok")
        for topic in sorted(set(self._in) | set(self.stale_after_s)):
            meter = self._in.get(topic)
            report.add("in/%s/rate_hz" % topic, meter.rate_hz(now) if meter else 0.0)
            newest = self._newest.get(topic)
            report.add("in/%s/age_s" % topic, "never" if newest is None else now - newest)
        for topic in sorted(self._out):
            report.add("out/%s/rate_hz" % topic, self._out[topic].rate_hz(now))
        rejections = dict(sorted((rejections or {}).items()))
        for name, count in rejections.items():
            report.add("rejected/%s" % name, count)
        grown = {k: v - self._last_rejections.get(k, 0) for k, v in rejections.items()
                 if v > self._last_rejections.get(k, 0)}
        self._last_rejections = rejections
        new = sum(grown.values())
        report.add("rejected_in_period", new)
        stale = self.stale()
        if new:
            worst = sorted(grown.items(), key=lambda kv: -kv[1])[0][0]
            report.worse(WARN, "%d inputs rejected since the last report (most: %s)" % (new, worst))
        if stale:
            report.worse(WARN, "stale input: %s" % ", ".join(
                "%s (%s)" % (t, "never" if math.isinf(a) else "%.1f s" % a) for t, a in sorted(stale.items())))
        return report
