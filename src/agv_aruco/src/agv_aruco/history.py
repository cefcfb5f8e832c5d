"""Time bookkeeping of the node, no ROS (times in s): the platform-angle history interpolated to an
image's stamp, and the frame gate that rejects out-of-order images and counts dropped ones."""
import bisect
import math


class AngleHistory:
    """Samples (t s, theta_p rad) in time order, kept for ``span_s``; linear interpolation."""

    def __init__(self, span_s):
        self.span_s = float(span_s)
        self.times = []
        self.angles = []

    def add(self, t_s, angle_rad):
        """Add a sample; returns False (and ignores it) when it is not finite or older than the last."""
        if not (math.isfinite(t_s) and math.isfinite(angle_rad)):
            return False
        if self.times and t_s < self.times[-1]:
            return False
        self.times.append(float(t_s))
        self.angles.append(float(angle_rad))
        cut = bisect.bisect_left(self.times, t_s - self.span_s)
        if cut > 0:
            del self.times[:cut]
            del self.angles[:cut]
        return True

    def at(self, t_s, max_gap_s):
        """theta_p at ``t_s``: interpolated between neighbours, or the nearest sample within
        ``max_gap_s`` outside the history; None when no sample is close enough."""
        if not self.times:
            return None
        i = bisect.bisect_left(self.times, t_s)
        if 0 < i < len(self.times):
            t0, t1 = self.times[i - 1], self.times[i]
            if t1 - t0 > 2.0 * max_gap_s and min(t_s - t0, t1 - t_s) > max_gap_s:
                return None
            w = (t_s - t0) / (t1 - t0) if t1 > t0 else 0.0
            return self.angles[i - 1] + w * (self.angles[i] - self.angles[i - 1])
        j = 0 if i == 0 else len(self.times) - 1
        return self.angles[j] if abs(self.times[j] - t_s) <= max_gap_s else None

    def rate(self, t_s, window_s, max_gap_s):
        """|theta_p rate| at ``t_s``, rad/s: the larger |mean rate| over ``window_s`` before and after
        it (``at`` at both ends; beyond the newest sample the angle is held, so a turn that has just
        started still shows in the window before). 0 when the history cannot say."""
        here = self.at(t_s, max_gap_s)
        if here is None:
            return 0.0
        rates = [abs(here - a) / window_s for a in (self.at(t_s - window_s, max_gap_s),
                                                    self.at(t_s + window_s, max_gap_s)) if a is not None]
        return max(rates, default=0.0)

    def timing_sigma(self, t_s, latency_s, window_s, max_gap_s):
        """Standard deviation (rad) of theta_p at ``t_s`` from its timing: a platform/joint_states sample
        without stamp (stamped on arrival) has its time known to ``latency_s``; while the platform turns that is
        ``latency_s`` x |rate| (0 while it stands still)."""
        return latency_s * self.rate(t_s, window_s, max_gap_s)


class FrameGate:
    """Accepts images in stamp order and counts the ones never seen (gaps in header.seq)."""

    def __init__(self):
        self.last_stamp = None
        self.last_seq = None

    def accept(self, stamp_s, seq):
        """(accepted, dropped_before): False for an image older than the last accepted one."""
        dropped = 0
        if self.last_seq is not None and seq > self.last_seq + 1:
            dropped = seq - self.last_seq - 1
        self.last_seq = seq if self.last_seq is None else max(seq, self.last_seq)
        if self.last_stamp is not None and stamp_s < self.last_stamp:
            return False, dropped
        self.last_stamp = stamp_s
        return True, dropped
