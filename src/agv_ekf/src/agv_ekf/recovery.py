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
different position.

Agreement: fix i agrees with the reference fix when (p_i - z_ref)' (C_i + R_ref)^-1 (p_i - z_ref)
<= ``consensus_chi2`` (chi-square test of the difference of two independent 3-DOF fixes). The
consensus is the information-weighted mean of the agreeing fixes; its covariance is the mean of
their covariances, i.e. that of a single fix, not the information sum, because the fixes of one
marker share the same bias and are far from independent. Its heading variance is at least the
square of the agreeing fixes' own heading spread (largest deviation from the consensus): the jump
of a recovery is never trusted beyond what the fixes agree on, so a later fix can still correct it.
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


class LockoutMonitor:
    """Keeps the recent gated-out fixes and says when they outvote the filter (module doc)."""

    def __init__(self, min_fixes, window_s, min_span_s, consensus_chi2, min_landmarks=1):
        self.min_fixes = int(min_fixes)
        self.min_landmarks = int(min_landmarks)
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
        if len(agreeing) < self.min_fixes or span_s < self.min_span_s or n_landmarks < self.min_landmarks:
            return None
        self.clear()
        pose, covariance = self._mean(fix, agreeing)
        return Consensus(fix.t_s, pose, covariance, len(agreeing), span_s, n_landmarks)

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
        pose = (float(ref.z[0] + offset[0]), float(ref.z[1] + offset[1]), wrap_angle(float(ref.z[2] + offset[2])))
        covariance = sum(C for _, _, C in agreeing) / len(agreeing)
        spread_rad = max(abs(wrap_angle(float(p[2]) - pose[2])) for _, p, _ in agreeing)
        covariance = 0.5 * (covariance + covariance.T)
        covariance[2, 2] = max(covariance[2, 2], spread_rad ** 2)
        return pose, covariance
