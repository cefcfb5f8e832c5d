"""Figures of a fault run recorded by fault_probe.py (plain numpy, no ROS): localization error
against the ground truth, gaps in the landmark updates, time to stop, message counts.

Records (lists of tuples, times in s of simulated time): odom (stamp, received, x, y, yaw),
truth (stamp, x, y, yaw), landmarks (stamp, received, [landmark ids]), devices (stamp, [robot ids]),
bt (received, active behaviour), cmd (received, v, omega).
"""
import math

import numpy as np


def position_errors(odom, truth, t0_s=-math.inf, t1_s=math.inf):
    """(stamps, |estimate - truth| in m) of the odom samples stamped in [t0_s, t1_s]."""
    tr = np.asarray(truth, dtype=float)
    od = np.asarray([o for o in odom if t0_s <= o[0] <= t1_s and tr[0, 0] <= o[0] <= tr[-1, 0]], dtype=float)
    if od.size == 0:
        return np.zeros(0), np.zeros(0)
    x = np.interp(od[:, 0], tr[:, 0], tr[:, 1])
    y = np.interp(od[:, 0], tr[:, 0], tr[:, 2])
    return od[:, 0], np.hypot(od[:, 2] - x, od[:, 3] - y)


def max_error(odom, truth, t0_s, t1_s):
    _, err = position_errors(odom, truth, t0_s, t1_s)
    return float(err.max()) if err.size else math.nan


def mean_error(odom, truth, t0_s, t1_s):
    _, err = position_errors(odom, truth, t0_s, t1_s)
    return float(err.mean()) if err.size else math.nan


def landmark_stamps(landmarks, landmark_id=None):
    """Stamps of the messages with at least one observation (of ``landmark_id`` when given)."""
    return [t for t, _, ids in landmarks if ids and (landmark_id is None or landmark_id in ids)]


def update_gap(stamps, t_fault_s):
    """(last stamp before the fault, first after it, gap s) of a sorted list of update stamps."""
    before = [t for t in stamps if t <= t_fault_s]
    after = [t for t in stamps if t > t_fault_s]
    if not before or not after:
        return (before[-1] if before else math.nan), (after[0] if after else math.nan), math.nan
    return before[-1], after[0], after[0] - before[-1]


def max_interval(stamps, t0_s, t1_s):
    """Longest interval between consecutive stamps within [t0_s, t1_s] (inf if fewer than 2)."""
    ts = sorted(t for t in stamps if t0_s <= t <= t1_s)
    return float(np.max(np.diff(ts))) if len(ts) > 1 else math.inf


def first_zero_command(cmd, t_fault_s, eps=1e-9):
    """Received time of the first all-zero cmd_vel after ``t_fault_s`` that is followed by zeros only."""
    after = [c for c in cmd if c[0] > t_fault_s]
    for i, (t, _v, _w) in enumerate(after):
        if all(abs(cv) <= eps and abs(cw) <= eps for _, cv, cw in after[i:]):
            return t
    return math.nan


def speeds(truth):
    """(mid stamps, true speed m/s) from consecutive ground-truth samples."""
    tr = np.asarray(truth, dtype=float)
    dt = np.diff(tr[:, 0])
    ok = dt > 1e-6
    v = np.hypot(np.diff(tr[:, 1]), np.diff(tr[:, 2]))[ok] / dt[ok]
    return (0.5 * (tr[1:, 0] + tr[:-1, 0]))[ok], v


def stop_time(truth, t_fault_s, still_m_s, t_end_s=math.inf):
    """First time after the fault from which the true speed stays below ``still_m_s`` until t_end_s."""
    t, v = speeds(truth)
    sel = (t > t_fault_s) & (t <= t_end_s)
    t, v = t[sel], v[sel]
    moving = np.nonzero(v >= still_m_s)[0]
    if t.size == 0:
        return math.nan
    if moving.size == 0:
        return float(t[0])
    return float(t[moving[-1] + 1]) if moving[-1] + 1 < t.size else math.nan


def position_at(truth, t_s):
    tr = np.asarray(truth, dtype=float)
    return np.array([np.interp(t_s, tr[:, 0], tr[:, 1]), np.interp(t_s, tr[:, 0], tr[:, 2])])


def distance_travelled(truth, t0_s, t1_s):
    """Path length of the ground truth between t0_s and t1_s, m."""
    tr = np.asarray([s for s in truth if t0_s <= s[0] <= t1_s], dtype=float)
    pts = np.vstack([position_at(truth, t0_s), tr[:, 1:3]]) if tr.size else position_at(truth, t0_s)[None]
    return float(np.sum(np.hypot(*np.diff(pts, axis=0).T))) if len(pts) > 1 else 0.0


def episodes(bt, name, t_end_s):
    """[(start, end)] of the periods in which behaviour ``name`` was active (bt is latched, on change)."""
    out = []
    for i, (t, active) in enumerate(bt):
        if active == name:
            end = bt[i + 1][0] if i + 1 < len(bt) else t_end_s
            out.append((t, end))
    return out
