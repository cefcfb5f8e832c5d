"""A synthetic two-robot run with known errors, shared by the evaluation tests (fixtures in code)."""
import math

import numpy as np

from agv_bringup.evaluation import PoseSeries, RobotRun, RunData, Series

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
    landmarks = Series(np.array([1.0, 2.0, 3.0]), {"id": np.array([1.0, 2.0, 2.0])})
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
