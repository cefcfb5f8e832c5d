"""The localization filter: filterpy's ExtendedKalmanFilter on the unicycle (SPEC Sec. 7), fed in stamp order.

``Localizer`` keeps a short, time-sorted history of the measurements it applied together with the
filter state after each of them. A measurement stamped before the newest one (a landmark fix
arrives 20-100 ms after the encoder data of its instant) is inserted at its stamp: the filter
goes back to the state just before it, applies it, and re-applies every later measurement.
Measurements older than the history are dropped and counted, never applied as if they were new.

Timing of an encoder interval [t0, t1] (Eqs. 37-42 give the mean speeds over it): its [v, omega]
update is applied at t0, the start of the interval, so the prediction to t1 integrates the
speeds the wheels actually had in between. With the encoders alone the filter is therefore exactly
the Euler dead reckoning of Eq. 25 (up to the gain being slightly below 1).

Gate lock-out recovery (``recovery.LockoutMonitor``): when enough gated-out fixes agree with each
other but not with the filter, a RECOVERY event is inserted at the newest one's stamp: it sets the
pose to their consensus and the pose covariance to that of one fix (cross terms with v, omega
cleared), and every later measurement is re-applied after it. Counted as ``landmark_recovered``.
"""
import bisect
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

from agv_common.angles import wrap_angle
from agv_ekf import models, recovery
from agv_ekf.models import STATE_DIM, THETA, X, Y

# At equal stamps a recovery comes first, then a landmark fix, then the next encoder interval.
RECOVERY, LANDMARK, ENCODER = -1, 0, 1

ACCEPTED = "accepted"
REJECTED_GATE = "rejected_gate"
REJECTED_NONFINITE = "rejected_nonfinite"
REJECTED_COVARIANCE = "rejected_covariance"
REJECTED_TOO_OLD = "rejected_too_old"
REJECTED_NOT_INITIALISED = "rejected_not_initialised"
REJECTED_NUMERICAL = "rejected_numerical"
RECOVERED = "recovered"   # gated out, but with the earlier gated-out fixes it re-initialised the pose
STATUSES = (ACCEPTED, RECOVERED, REJECTED_GATE, REJECTED_NONFINITE, REJECTED_COVARIANCE, REJECTED_TOO_OLD,
            REJECTED_NOT_INITIALISED, REJECTED_NUMERICAL)


class UnicycleEKF(ExtendedKalmanFilter):
    """filterpy's EKF with the nonlinear unicycle prediction of Eq. 25 and its Jacobian (Eqs. 30-32).

    filterpy's ``update`` already uses the Joseph form P = (I-KH) P (I-KH)' + K R K' (Eq. 36).
    """

    def __init__(self):
        super().__init__(dim_x=STATE_DIM, dim_z=3)
        self.x = np.zeros(STATE_DIM)
        self._dt_s = 0.0

    def predict_dt(self, dt_s, process_noise_density):
        """Eqs. 25, 30-33: x = f(x, dt), P = F P F' + Q(dt)."""
        self._dt_s = dt_s
        self.F = models.unicycle_jacobian(self.x, dt_s)
        self.Q = models.process_noise(process_noise_density, dt_s)
        self.predict()
        self.P = 0.5 * (self.P + self.P.T)

    def predict_x(self, u=0):
        self.x = models.unicycle_step(self.x, self._dt_s)


@dataclass
class _Event:
    t_s: float
    kind: int
    seq: int
    z: np.ndarray
    R: np.ndarray
    source: Optional[int] = None   # landmark id of a LANDMARK event (None: unknown)
    servo_confirmed: bool = False  # a LANDMARK event whose platform angle the servo feedback confirms
    x_after: np.ndarray = field(default=None, repr=False)
    P_after: np.ndarray = field(default=None, repr=False)

    @property
    def key(self):
        return (self.t_s, self.kind, self.seq)


def is_spd(matrix, symmetry_tol=1e-9):
    """True when ``matrix`` is finite, symmetric (relative tolerance) and positive definite."""
    m = np.asarray(matrix, dtype=float)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or not np.all(np.isfinite(m)):
        return False
    if np.max(np.abs(m - m.T)) > symmetry_tol * max(1.0, np.max(np.abs(m))):
        return False
    try:
        np.linalg.cholesky(m)
    except np.linalg.LinAlgError:
        return False
    return True


class Localizer:
    """EKF on [x, y, theta, v, omega] with encoder and landmark updates applied in stamp order."""

    def __init__(self, params):
        self.params = params
        self.ekf = UnicycleEKF()
        self.R_encoder = np.diag(np.square(params.encoder_std))
        self.R_landmark_param = np.diag(np.square(params.landmark_std))
        self.initialised = False
        self.counters = {"landmark_" + s: 0 for s in STATUSES}
        self.counters.update({"encoder_" + s: 0 for s in (ACCEPTED, REJECTED_NONFINITE, REJECTED_TOO_OLD,
                                                          REJECTED_NOT_INITIALISED, REJECTED_NUMERICAL)})
        self.counters.update({"landmark_out_of_sequence": 0, "replayed_updates": 0, "covariance_repairs": 0,
                              "resets": 0, "landmark_recovered_servo_confirmed": 0})
        self.last_mahalanobis_sq = float("nan")
        self.last_recovery = None   # (recovery.Consensus, pose before (x, y, theta)) of the newest recovery
        self.lockout = recovery.LockoutMonitor(params.recovery_min_fixes, params.recovery_window_s,
                                               params.recovery_min_span_s, params.recovery_consensus_chi2,
                                               params.recovery_min_landmarks, params.recovery_servo_confirmed,
                                               params.recovery_max_heading_spread_rad)
        self._events = []
        self._keys = []
        self._base = None  # (t_s, x, P): the state before the first kept event
        self._horizon_s = None
        self._seq = 0

    # ------------------------------------------------------------------ state

    def reset(self, t_s, pose, pose_covariance):
        """(Re-)initialise at ``t_s`` to ``pose`` (x, y, theta) with 3x3 ``pose_covariance``; v = omega = 0."""
        x = np.array([pose[0], pose[1], wrap_angle(pose[2]), 0.0, 0.0], dtype=float)
        P = np.diag(np.square(self.params.initial_std))
        P[:3, :3] = pose_covariance
        P[:3, 3:] = 0.0
        P[3:, :3] = 0.0
        self._base = (float(t_s), x, P)
        self._events, self._keys = [], []
        self._horizon_s = float(t_s)
        self.initialised = True
        self.lockout.clear()
        self.counters["resets"] += 1

    def reset_prior(self, t_s, pose):
        """Initialise from a prior pose with the covariance of ``initial_std`` (init_from: scenario)."""
        self.reset(t_s, pose, np.diag(np.square(self.params.initial_std[:3])))

    @property
    def time_s(self):
        """Stamp of the newest information (s); None before initialisation."""
        return self._horizon_s

    def estimate(self, t_s=None):
        """(t_s, x (5,), P (5, 5)) at ``t_s`` (default: the newest stamp), predicted from the last update."""
        t_last, x, P = self._last_state()
        t_s = self._horizon_s if t_s is None else t_s
        if t_s > t_last:
            x, P = self._predicted(x, P, t_s - t_last)
            t_last = t_s
        return t_last, x.copy(), P.copy()

    # ------------------------------------------------------------------ measurements

    def add_encoder(self, interval):
        """Encoder speeds over [t_start, t_end] (Eq. 43), applied at t_start (see module doc)."""
        status = self._encoder_status(interval)
        if status == ACCEPTED:
            t_s = max(interval.t_start_s, self._base[0])
            z = np.array([interval.v_m_s, interval.omega_rad_s])
            status = self._insert(_Event(t_s, ENCODER, self._next_seq(), z, self.R_encoder))
            if status == ACCEPTED:
                self._horizon_s = max(self._horizon_s, interval.t_end_s)
        self.counters["encoder_" + status] += 1
        return status

    def add_landmark(self, t_s, pose, covariance=None, landmark_id=None, servo_confirmed=False):
        """Landmark fix z = [x, y, theta] (Eqs. 46-47) stamped ``t_s`` with 3x3 covariance (or the param R),
        from landmark ``landmark_id`` (the lock-out recovery needs fixes of several landmarks, or of one
        with ``servo_confirmed``: the platform angle at ``t_s`` confirmed by the servo feedback)."""
        R = self.R_landmark_param if covariance is None else np.asarray(covariance, dtype=float).reshape(3, 3)
        z = np.asarray(pose, dtype=float).reshape(3)
        status = self._landmark_status(t_s, z, R)
        if status == ACCEPTED:
            status = self._insert(_Event(float(t_s), LANDMARK, self._next_seq(), z, R, landmark_id,
                                         bool(servo_confirmed)))
            if status in (ACCEPTED, RECOVERED):
                self._horizon_s = max(self._horizon_s, float(t_s))
        self.counters["landmark_" + status] += 1
        return status

    def _encoder_status(self, interval):
        if not self.initialised:
            return REJECTED_NOT_INITIALISED
        values = (interval.t_start_s, interval.t_end_s, interval.v_m_s, interval.omega_rad_s)
        if not np.all(np.isfinite(values)) or interval.t_end_s <= interval.t_start_s:
            return REJECTED_NONFINITE
        if interval.t_end_s <= self._base[0]:
            return REJECTED_TOO_OLD
        return ACCEPTED

    def _landmark_status(self, t_s, z, R):
        if not np.isfinite(t_s) or not np.all(np.isfinite(z)):
            return REJECTED_NONFINITE
        if not is_spd(R):
            return REJECTED_COVARIANCE
        if not self.initialised:
            return REJECTED_NOT_INITIALISED
        if t_s < self._base[0]:
            return REJECTED_TOO_OLD
        return ACCEPTED

    # ------------------------------------------------------------------ history

    def _insert(self, event):
        """Put ``event`` at its stamp, apply it (gated if a landmark) and re-apply every later one."""
        index = bisect.bisect_right(self._keys, event.key)
        t_prev, x, P = self._state_before(index)
        x, P = self._predicted(x, P, event.t_s - t_prev)
        if event.kind == LANDMARK:
            if not self._passes_gate(x, P, event):
                return self._gated_out(x, event)
            self.lockout.clear()
            if index < len(self._events):
                self.counters["landmark_out_of_sequence"] += 1
        return self._insert_at(index, x, P, event)

    def _gated_out(self, x_prior, event):
        """A gated-out fix: kept by the lock-out monitor; RECOVERED when it and the earlier ones outvote the filter."""
        consensus = self.lockout.add(recovery.GatedFix(event.t_s, event.z, event.R, x_prior, event.source,
                                                       event.servo_confirmed))
        if consensus is None:
            return REJECTED_GATE
        index = bisect.bisect_right(self._keys, (event.t_s, RECOVERY, self._seq + 1))
        t_prev, x, P = self._state_before(index)
        x, P = self._predicted(x, P, event.t_s - t_prev)
        reset = _Event(event.t_s, RECOVERY, self._next_seq(), np.array(consensus.pose), consensus.covariance)
        if self._insert_at(index, x, P, reset) != ACCEPTED:
            return REJECTED_NUMERICAL
        self.last_recovery = (consensus, pose_of(x_prior))
        if consensus.servo_confirmed:
            self.counters["landmark_recovered_servo_confirmed"] += 1
        return RECOVERED

    def _insert_at(self, index, x, P, event):
        """Apply ``event`` to the prior (x, P) at its stamp, keep it at ``index`` and re-apply the later ones."""
        updated = self._apply(x, P, event)
        if updated is None:
            return REJECTED_NUMERICAL
        event.x_after, event.P_after = updated
        self._events.insert(index, event)
        self._keys.insert(index, event.key)
        self._replay(index + 1)
        self._prune()
        return ACCEPTED

    def _replay(self, start):
        """Re-apply the kept events from ``start`` on, each from the (new) state before it."""
        for i in range(start, len(self._events)):
            t_prev, x, P = self._state_before(i)
            event = self._events[i]
            updated = self._apply(*self._predicted(x, P, event.t_s - t_prev), event)
            if updated is not None:
                event.x_after, event.P_after = updated
            self.counters["replayed_updates"] += 1

    def _prune(self):
        """Forget events older than history_s before the newest one; the oldest state becomes the base."""
        newest = self._events[-1].t_s
        while len(self._events) > 1 and self._events[0].t_s < newest - self.params.history_s:
            oldest = self._events.pop(0)
            self._keys.pop(0)
            self._base = (oldest.t_s, oldest.x_after, oldest.P_after)

    def _state_before(self, index):
        if index == 0:
            return self._base
        event = self._events[index - 1]
        return event.t_s, event.x_after, event.P_after

    def _last_state(self):
        return self._state_before(len(self._events))

    def _next_seq(self):
        self._seq += 1
        return self._seq

    # ------------------------------------------------------------------ filter steps

    def _predicted(self, x, P, dt_s):
        """Eq. 25 and Eqs. 30-33 over ``dt_s`` (no-op for dt_s <= 0), on copies."""
        if dt_s <= 0.0:
            return x, P
        self.ekf.x, self.ekf.P = x.copy(), P.copy()
        self.ekf.predict_dt(dt_s, self.params.process_noise_density)
        return self.ekf.x.copy(), self.ekf.P.copy()

    def _passes_gate(self, x, P, event):
        """Mahalanobis test of a landmark innovation against gate_chi2 (chi-square, 3 DOF)."""
        S = models.H_LANDMARK @ P @ models.H_LANDMARK.T + event.R
        y = models.landmark_residual(event.z, models.landmark_h(x))
        self.last_mahalanobis_sq = float(y @ np.linalg.solve(S, y))
        return self.last_mahalanobis_sq <= self.params.gate_chi2

    def _apply(self, x, P, event):
        """Eqs. 34-36 for one event on copies of (x, P); None when the result would not be finite."""
        if event.kind == RECOVERY:
            return self._recovered(x, P, event)
        self.ekf.x, self.ekf.P = x.copy(), P.copy()
        if event.kind == LANDMARK:
            self.ekf.update(event.z, models.landmark_jacobian, models.landmark_h, R=event.R,
                            residual=models.landmark_residual)
        else:
            self.ekf.update(event.z, models.encoder_jacobian, models.encoder_h, R=event.R)
        x_new = self.ekf.x.copy()
        x_new[THETA] = wrap_angle(x_new[THETA])
        P_new = self._repaired(self.ekf.P)
        if not (np.all(np.isfinite(x_new)) and np.all(np.isfinite(P_new))):
            return None
        return x_new, P_new

    def _recovered(self, x, P, event):
        """RECOVERY event: pose := consensus z, pose covariance := its R, no pose-speed correlation."""
        x_new, P_new = x.copy(), P.copy()
        x_new[:3] = event.z
        x_new[THETA] = wrap_angle(x_new[THETA])
        P_new[:3, :] = 0.0
        P_new[:, :3] = 0.0
        P_new[:3, :3] = event.R
        return x_new, self._repaired(P_new)

    def _repaired(self, P):
        """Symmetric P with eigenvalues >= min_variance (repairs are counted)."""
        P = 0.5 * (P + P.T)
        if not np.all(np.isfinite(P)):
            return P
        if np.min(np.diag(P)) >= self.params.min_variance:
            try:
                np.linalg.cholesky(P)
                return P
            except np.linalg.LinAlgError:
                pass
        self.counters["covariance_repairs"] += 1
        w, V = np.linalg.eigh(P)
        return (V * np.maximum(w, self.params.min_variance)) @ V.T


def pose_of(x):
    """(x, y, theta) of a state vector."""
    return float(x[X]), float(x[Y]), float(x[THETA])
