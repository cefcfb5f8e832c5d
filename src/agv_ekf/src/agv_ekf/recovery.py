"""Recovery from a gate lock-out: gated-out landmark fixes that agree with each other (SPEC Sec. 7).

The Mahalanobis gate (Eqs. 45-47, gate_chi2) protects the filter from a wrong fix, but once a wrong
fix has been accepted, or the filter has drifted, with a small covariance P, every later correct
fix is gated out and the filter never comes back. ``LockoutMonitor`` watches the gated-out fixes:
when at least ``min_fixes`` of them, spread over at least ``min_span_s`` inside ``window_s``, agree
with the newest one, the filter (not the fixes) is taken to be wrong, and the caller re-initialises
the pose from their consensus.

Comparing fixes taken at different instants: each kept fix remembers the filter's prior state at
its stamp. Between two gated-out fixes the filter applied encoder updates only, so the relative
motion of its two states, inverse(pose_i) (+) pose_ref, is the encoder dead reckoning in the body
frame, which does not depend on the (wrong) absolute pose. A fix z_i is carried to the reference
instant as z_i (+) that motion, its covariance R_i as J R_i J' (J: Jacobian of the composition with
respect to z_i).

Who may outvote the filter: the agreeing fixes must come from at least ``min_landmarks`` different
landmarks. Fixes of one landmark computed with one wrong platform angle (or one biased marker)
agree with each other; fixes of two landmarks in different directions agree only when the
platform angle and the markers are right, since a wrong angle moves each landmark's fix to a
different position. The one exception (``servo_path``): fixes of a single landmark may outvote
the filter when every one of them is ``servo_confirmed``, i.e. the platform angle at its stamp is
confirmed by the servo's own feedback (``ServoConfirmation``: the feedback came from the robot's
hardware only, and the platform stood still around the image stamp, so the angle the vision used
is the servo's reading whatever the latencies).

Agreement: fix i agrees with the reference fix when (p_i - z_ref)' (C_i + R_ref)^-1 (p_i - z_ref)
<= ``consensus_chi2`` (chi-square test of the difference of two independent 3-DOF fixes). The
consensus is the information-weighted mean of the agreeing fixes; its covariance is the mean of
their covariances, i.e. that of a single fix, not the information sum, because the fixes of one
marker share the same bias and are far from independent. Its heading variance is at least the
square of the agreeing fixes' own heading spread (largest deviation from the consensus): the jump
of a recovery is never trusted beyond what the fixes agree on, so a later fix can still correct it.

Heading cap: the information-weighted mean of 3-DOF fixes with correlated (x, y, theta)
covariances can put the heading outside the range of the fixes' headings (the x-theta terms
extrapolate it). The consensus heading is therefore clamped to the interval the agreeing fixes'
headings span, so the heading never jumps further than the farthest agreeing fix says; and when
that interval is wider than ``max_heading_spread_rad`` the fixes do not agree on a heading and no
recovery happens (counted by the caller as a gated fix).
"""
import math
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from agv_common.angles import wrap_angle
from agv_common.transforms import compose2d, inverse2d


@dataclass(frozen=True)
class GatedFix:
    """A gated-out fix: stamp (s), z = (x, y, theta) (m, m, rad), 3x3 R, filter prior state (5,) at t_s,
    and the landmark it came from (None: unknown, counted as one landmark)."""
    t_s: float
    z: np.ndarray
    R: np.ndarray
    x_prior: np.ndarray
    landmark_id: Optional[int] = None
    servo_confirmed: bool = False


@dataclass(frozen=True)
class Consensus:
    """Pose (m, m, rad) and 3x3 covariance at ``t_s`` agreed by ``n_fixes`` gated-out fixes of
    ``n_landmarks`` landmarks over ``span_s``."""
    t_s: float
    pose: Tuple[float, float, float]
    covariance: np.ndarray
    n_fixes: int
    span_s: float
    n_landmarks: int = 1
    servo_confirmed: bool = False   # admitted through the servo-confirmed single-landmark path


def composition_jacobian(a, b):
    """d (a (+) b) / d a for planar poses (3x3)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return np.array([[1.0, 0.0, -s * b[0] - c * b[1]],
                     [0.0, 1.0, c * b[0] - s * b[1]],
                     [0.0, 0.0, 1.0]])


def transported(fix, x_ref):
    """(pose, covariance) of ``fix`` carried to the instant of the filter state ``x_ref`` (module doc)."""
    motion = compose2d(inverse2d(tuple(fix.x_prior[:3])), tuple(x_ref[:3]))
    J = composition_jacobian(fix.z, motion)
    return np.array(compose2d(tuple(fix.z), motion)), J @ fix.R @ J.T


def pose_difference(a, b):
    """a - b with the heading difference wrapped to (-pi, pi]."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    d[2] = wrap_angle(d[2])
    return d


def heading_interval(ref, agreeing):
    """(lo, hi) rad: the interval the agreeing fixes' headings span, as offsets from ``ref``'s heading."""
    offsets = [wrap_angle(float(p[2]) - float(ref.z[2])) for _, p, _ in agreeing]
    return min(offsets), max(offsets)


class ServoConfirmation:
    """Whether the platform angle at a stamp is confirmed by the servo's own feedback (module doc).

    ``add(t_s, angle_rad, trusted)`` records one platform/joint_states sample (``trusted``: from one of
    the robot's hardware publishers); ``confirmed(t_s)`` is True when trusted samples exist within
    ``window_s`` before and after ``t_s``, every trusted sample of [t_s - window_s, t_s + window_s]
    lies within ``tolerance_rad`` of the others (the platform stood still), and no untrusted sample
    arrived within ``history_s`` of ``t_s`` (a foreign publisher on the topic may have fed the vision
    its angle). Samples older than ``history_s`` behind the newest are forgotten.
    """

    def __init__(self, window_s, tolerance_rad, history_s):
        self.window_s, self.tolerance_rad, self.history_s = float(window_s), float(tolerance_rad), float(history_s)
        self._samples = []   # (t_s, angle, trusted), in arrival order

    def add(self, t_s, angle_rad, trusted):
        if not (math.isfinite(t_s) and math.isfinite(angle_rad)):
            return
        self._samples.append((float(t_s), float(angle_rad), bool(trusted)))
        newest = max(t for t, _, _ in self._samples)
        self._samples = [s for s in self._samples if s[0] >= newest - self.history_s]

    def confirmed(self, t_s):
        if any(not trusted and abs(t - t_s) <= self.history_s for t, _, trusted in self._samples):
            return False
        near = [(t, a) for t, a, trusted in self._samples if trusted and abs(t - t_s) <= self.window_s]
        if not any(t <= t_s for t, _ in near) or not any(t >= t_s for t, _ in near):
            return False
        angles = [a for _, a in near]
        return max(angles) - min(angles) <= self.tolerance_rad


class LockoutMonitor:
    """Keeps the recent gated-out fixes and says when they outvote the filter (module doc)."""

    def __init__(self, min_fixes, window_s, min_span_s, consensus_chi2, min_landmarks=1, servo_path=False,
                 max_heading_spread_rad=math.pi):
        self.min_fixes = int(min_fixes)
        self.min_landmarks = int(min_landmarks)
        self.servo_path = bool(servo_path)
        self.max_heading_spread_rad = float(max_heading_spread_rad)
        self.window_s = float(window_s)
        self.min_span_s = float(min_span_s)
        self.consensus_chi2 = float(consensus_chi2)
        self._fixes: List[GatedFix] = []

    def __len__(self):
        return len(self._fixes)

    def clear(self):
        """Forget the gated-out fixes (a fix was accepted, or the filter was re-initialised)."""
        self._fixes = []

    def add(self, fix) -> Optional[Consensus]:
        """Keep a gated-out ``fix``; the consensus when recovery is due (the kept fixes are then cleared)."""
        newest = max([fix.t_s] + [f.t_s for f in self._fixes])
        self._fixes = [f for f in self._fixes if f.t_s >= newest - self.window_s] + [fix]
        if len(self._fixes) < self.min_fixes:
            return None
        agreeing = self._agreeing(fix)
        stamps = [f.t_s for f, _, _ in agreeing]
        span_s = max(stamps) - min(stamps)
        n_landmarks = len({f.landmark_id for f, _, _ in agreeing})
        confirmed = all(f.servo_confirmed for f, _, _ in agreeing)
        enough_landmarks = n_landmarks >= self.min_landmarks or (self.servo_path and confirmed)
        if len(agreeing) < self.min_fixes or span_s < self.min_span_s or not enough_landmarks:
            return None
        lo, hi = heading_interval(fix, agreeing)
        if hi - lo > self.max_heading_spread_rad:
            return None
        self.clear()
        pose, covariance = self._mean(fix, agreeing)
        return Consensus(fix.t_s, pose, covariance, len(agreeing), span_s, n_landmarks,
                         confirmed and n_landmarks < self.min_landmarks)

    def _agreeing(self, ref):
        """[(fix, pose, covariance)] of the kept fixes, carried to ``ref``'s stamp, that agree with ``ref``."""
        out = []
        for f in self._fixes:
            pose, C = (np.asarray(ref.z, dtype=float), ref.R) if f is ref else transported(f, ref.x_prior)
            d = pose_difference(pose, ref.z)
            if f is ref or float(d @ np.linalg.solve(C + ref.R, d)) <= self.consensus_chi2:
                out.append((f, pose, C))
        return out

    @staticmethod
    def _mean(ref, agreeing):
        """Information-weighted mean pose (headings as offsets from ref's) and the mean covariance, its
        heading variance floored to the squared heading spread of the agreeing fixes (module doc)."""
        info = np.zeros((3, 3))
        weighted = np.zeros(3)
        for _, pose, C in agreeing:
            W = np.linalg.inv(C)
            info += W
            weighted += W @ pose_difference(pose, ref.z)
        offset = np.linalg.solve(info, weighted)
        lo, hi = heading_interval(ref, agreeing)
        offset[2] = min(max(offset[2], lo), hi)   # the heading cap (module doc)
        pose = (float(ref.z[0] + offset[0]), float(ref.z[1] + offset[1]), wrap_angle(float(ref.z[2] + offset[2])))
        covariance = sum(C for _, _, C in agreeing) / len(agreeing)
        spread_rad = max(abs(wrap_angle(float(p[2]) - pose[2])) for _, p, _ in agreeing)
        covariance = 0.5 * (covariance + covariance.T)
        covariance[2, 2] = max(covariance[2, 2], spread_rad ** 2)
        return pose, covariance
