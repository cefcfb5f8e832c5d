"""A synthetic two-robot run with known errors, shared by the evaluation tests (fixtures in code)."""
import math

import numpy as np

from agv_lab.evaluation import Frames, PoseSeries, RobotRun, RunData, Series

START_S, END_S = 5.0, 65.0
EKF_OFFSET_M = (0.02, 0.0)        # EKF = truth + this, so the position RMSE is exactly 0.02 m
EKF_HEADING_OFFSET_RAD = 0.01
FINAL_LAG_M = 0.03                # truth lags the virtual robot by this along x
STATIC_XY = (1.3, 0.7)


def moving_robot(rid=1, y=1.2):
    t = np.arange(0.0, END_S + 1e-9, 0.02)
    xv = 0.5 + 0.05 * np.clip(t - START_S, 0.0, 60.0)
    virtual = PoseSeries(t, xv, np.full_like(t, y), np.zeros_like(t))
    truth = PoseSeries(t, xv - FINAL_LAG_M, np.full_like(t, y), np.zeros_like(t))
    ekf = PoseSeries(t, truth.x + EKF_OFFSET_M[0], truth.y + EKF_OFFSET_M[1],
                     np.full_like(t, EKF_HEADING_OFFSET_RAD))
    names = ("e_x", "e_y", "e_theta", "apf_x", "apf_y", "v", "omega", "n_active")
    control = Series(t, {n: np.zeros_like(t) for n in names})
    # one observation before the start signal (outside the evaluated window), three inside it
    landmarks = Series(np.array([1.0, 10.0, 20.0, 30.0]), {"id": np.array([1.0, 1.0, 2.0, 2.0])})
    devices = Series(np.array([10.0, 11.0]), {"id": np.array([4.0, 4.0])})
    return RobotRun(rid, True, truth, ekf, virtual, control, landmarks, devices)


def static_robot(rid=4, xy=STATIC_XY):
    t = np.arange(0.0, END_S + 1e-9, 0.1)
    truth = PoseSeries(t, np.full_like(t, xy[0]), np.full_like(t, xy[1]), np.zeros_like(t))
    empty = Series(np.zeros(0), {"id": np.zeros(0)})
    control = Series(np.zeros(0), {})
    return RobotRun(rid, False, truth, truth, PoseSeries.from_rows([]), control, empty, empty)


def two_robot_run():
    return RunData("synthetic", START_S, END_S, {1: moving_robot(), 4: static_robot()})


def expected_min_distance():
    """Robot 1 drives along y = 1.2 over x = 0.47 .. 3.47, robot 4 stands at (1.3, 0.7)."""
    return math.hypot(0.0, 1.2 - STATIC_XY[1])


# The behaviour tree of robot 1 (issue 7), with 10 Hz camera frames at t = 0.05 + 0.1 k s.
BT_CHANGES = [(0.0, "L"), (5.0, "T"), (10.0, "L"), (15.0, "S"), (20.0, "L"), (22.0, "L"), (25.0, "T"), (30.0, "L")]
SETTLE_S = 0.5
NEAR_UNSEEN_XY = (0.5, 2.0)       # robot 3: closer to robot 1 at t = 5 s than robot 4, but not seen before then
LANDMARK_GAP_S = (12.0, 13.0)     # no diamond in these images (inside a landmark phase)
TARGET_GAPS_S = ((7.0, 8.0), (26.0, 27.0))   # robot 4 not seen: nothing, then only robot 3


def _frame_times():
    return 0.05 + 0.1 * np.arange(int(END_S / 0.1))


def perception_run(seen_before_start=True, blind=False):
    """two_robot_run plus robot 3, robot 1's BT phases and its per-image detections.

    Window [5, 65]: landmark phases [10, 15), [20, 25) (the repeat at 22 s continues it), [30, 65) -> 3
    (the one of [0, 5) ends at the window start); tracking [5, 10), [25, 30) -> 2; straight [15, 20) -> 1.
    Counted after 0.5 s: landmark images 45 + 45 + 345 = 435, 10 of them empty; tracking images 45 + 45 = 90,
    robot 4 missing in 20. With seen_before_start False robot 1 sees nothing before 5 s (a recording that
    started late): the first tracking phase's candidates are the robots seen in it, robot 4 again; with
    blind True nothing is ever seen and each phase's target is the closest of all (robot 3, then robot 4).
    """
    run = two_robot_run()
    run.robots[3] = static_robot(3, NEAR_UNSEEN_XY)
    r1 = run.robots[1]
    r1.bt_active = list(BT_CHANGES)
    t = _frame_times()
    in_gap = (t >= LANDMARK_GAP_S[0]) & (t < LANDMARK_GAP_S[1])
    r1.landmark_frames = Frames(t, [frozenset() if g else frozenset([2]) for g in in_gap])
    ids = []
    for tk in t:
        if blind or TARGET_GAPS_S[0][0] <= tk < TARGET_GAPS_S[0][1] or (not seen_before_start and tk < START_S):
            ids.append(frozenset())
        elif TARGET_GAPS_S[1][0] <= tk < TARGET_GAPS_S[1][1]:
            ids.append(frozenset([3]))
        else:
            ids.append(frozenset([4]))
    r1.device_frames = Frames(t, ids)
    return run
