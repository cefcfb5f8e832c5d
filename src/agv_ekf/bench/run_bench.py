"""Accuracy and cost of agv_ekf on the simulator's models, closed loop, without ROS.

    python3 src/agv_ekf/bench/run_bench.py --out FILE.json

Robot 1 of paper_experiment runs in agv_sim's SimRobot (its drive with wheel-size errors and slip,
int32 encoder counters at 50 Hz, the AX-12A servo model, the camera renderer at 15 Hz, the
scenario's placement error). agv_aruco's VisionPipeline turns each rendered image into landmark
fixes, which reach the EKF 20-100 ms after their image stamp. agv_apf_control's Controller
drives the robot along its virtual robot from the EKF estimate (robot 2 at its virtual pose and
the static robots 3 and 4 are obstacles and are drawn in the images). The camera follows a fixed
schedule with the behaviour tree's durations: look towards the best landmark (agv_bt.aiming,
from the EKF pose) for landmarks_duration_s, then straight ahead for straight_duration_s.
Errors are sampled at every encoder reading for tracking_duration_s from the start signal.
The same run with the landmark fixes dropped gives the dead-reckoning baseline.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
for package in ("agv_ekf", "agv_common", "agv_sim", "agv_aruco", "agv_bt", "agv_apf_control"):
    sys.path.insert(0, os.path.join(HERE, "..", "..", package, "src"))

from agv_apf_control.controller import Controller  # noqa: E402
from agv_apf_control.obstacles import robot_obstacles, static_obstacles  # noqa: E402
from agv_apf_control.params import params_from_dict as control_params_from_dict  # noqa: E402
from agv_apf_control.virtual_robot import VirtualRobot  # noqa: E402
from agv_aruco.params import load_params as load_aruco_params  # noqa: E402
from agv_aruco.pipeline import VisionPipeline  # noqa: E402
from agv_bt.aiming import candidate_aims  # noqa: E402
from agv_common.device import diamond_side_m  # noqa: E402
from agv_bt.params import load_params as load_bt_params  # noqa: E402
from agv_common.angles import angle_diff  # noqa: E402
from agv_common.config import default_paths, load_robot, load_scenario, load_yaml  # noqa: E402
from agv_sim.hardware import CAMERA, TICKS, SimRobot  # noqa: E402
from agv_sim.params import SimParams  # noqa: E402
from agv_sim.world import RobotState  # noqa: E402

from agv_ekf.filter import UnicycleEKF  # noqa: E402
from agv_ekf.models import landmark_h, landmark_jacobian, landmark_residual  # noqa: E402
from agv_ekf.params import drive_from_robot, load_default_params  # noqa: E402
from agv_ekf.pipeline import EkfPipeline, LandmarkFix  # noqa: E402

PACKAGES = os.path.normpath(os.path.join(HERE, "..", ".."))


class World:
    """Scenario, hardware and every package's parameters, loaded once."""

    def __init__(self, cfg):
        paths = default_paths()
        self.cfg = cfg
        self.scenario, self.hw = load_scenario(paths["scenario"]), load_robot(paths["robot"])
        self.ekf = load_default_params()
        self.bt = load_bt_params()
        self.aruco = load_aruco_params()
        self.control = control_params_from_dict(
            load_yaml(os.path.join(PACKAGES, "agv_apf_control", "config", "control.yaml")), self.hw)
        base = SimParams()
        self.sim = base.__class__(render=base.render, drive=base.drive, servo=base.servo,
                                  hardware=base.hardware.__class__(**{**base.hardware.__dict__,
                                                                      "seed": int(cfg["sim_seed"])}),
                                  world=base.world)


def others(world, t_s):
    """RobotStates of the other robots: moving ones at their virtual pose, static ones at their start."""
    states = []
    start = world.scenario.start_time_s
    for spec in world.scenario.robots:
        if spec.id == world.cfg["robot_id"]:
            continue
        pose = spec.initial_pose
        if spec.moving:
            ref = VirtualRobot(spec.trajectory).reference(t_s - start if t_s >= start else None)
            pose = ref.pose
        states.append(RobotState(spec.id, t_s, *pose))
    return states


def aim(world, pose):
    """Platform goal of 'Look towards Landmarks' from the EKF pose (best landmark), or 0."""
    servo = world.hw.servo
    margin = world.bt.servo_margin_rad
    limits = (math.radians(servo.min_angle_deg) + margin, math.radians(servo.max_angle_deg) - margin)
    aims = candidate_aims(pose, world.scenario.landmarks.items, world.hw, limits, world.bt.landmark_max_distance_m,
                          world.bt.landmark_max_view_angle_rad, diamond_side_m(world.scenario.landmarks),
                          world.bt.landmark_fit_margin_px)
    return aims[0].theta_p_rad if aims else 0.0


def looking_at_landmarks(world, t_s):
    cycle = world.bt.landmarks_duration_s + world.bt.straight_duration_s
    return (t_s % cycle) < world.bt.landmarks_duration_s


def run(world, use_landmarks):
    """One closed-loop run; per reading (t, position error m, heading error rad, pose NEES), and counters."""
    cfg, rid = world.cfg, world.cfg["robot_id"]
    robot = SimRobot(rid, world.hw, world.scenario, world.sim)
    spec = world.scenario.robot(rid)
    ids = [lm.id for lm in world.scenario.landmarks.items]
    ekf = EkfPipeline(world.ekf, drive_from_robot(world.hw), spec.initial_pose, ids)
    controller = Controller(world.control, VirtualRobot(spec.trajectory),
                            static_obstacles(world.scenario.static_obstacles))
    vision = VisionPipeline(world.aruco, rid, world.hw, world.scenario)
    rng = np.random.default_rng(int(cfg["latency_seed"]))
    lat_lo, lat_hi = cfg["landmark_latency_s"]
    start, end = world.scenario.start_time_s, world.scenario.start_time_s + float(cfg["tracking_duration_s"])
    dt = robot.drive.dt_s
    next_control, next_bt, pending, errors = 0.0, 0.0, [], []
    for k in range(int(round(end / dt)) + 1):
        t = k * dt
        robot.update_others(others(world, t))
        robot.advance_to(t)
        for item in [p for p in pending if p[0] <= t]:
            pending.remove(item)
            ekf.on_landmarks(item[1], item[2], "map")
        out = ekf.output()
        est = tuple(out.x[:3]) if out is not None else spec.initial_pose
        if t + 1e-9 >= next_bt:
            next_bt += world.bt.tick_period_s
            robot.set_goal_angle(aim(world, est) if looking_at_landmarks(world, t) else 0.0)
        if t + 1e-9 >= next_control:
            next_control += 1.0 / world.control.rate_hz
            obstacles = robot_obstacles({s.robot_id: (s.x, s.y) for s in others(world, t)}, world.control.r_m,
                                        world.control.R_m)
            cmd = controller.step(est, t - start if t >= start else None, obstacles)
            robot.set_cmd(cmd.v_m_s, cmd.omega_rad_s)
        for output in robot.due_outputs(t):
            if output == TICKS:
                ekf.on_ticks(t, *robot.drive.ticks())
                out = ekf.output()
                if out is not None and start <= t <= end:
                    truth = robot.drive.pose
                    e = np.array([out.x[0] - truth[0], out.x[1] - truth[1], angle_diff(out.x[2], truth[2])])
                    errors.append((t, math.hypot(e[0], e[1]), e[2], float(e @ np.linalg.solve(out.P[:3, :3], e))))
            elif output == CAMERA and use_landmarks and looking_at_landmarks(world, t):
                result = vision.process(robot.render(t), robot.renderer.K, robot.renderer.D,
                                        robot.servo.feedback_rad(), est)
                fixes = [LandmarkFix(e.landmark_id, tuple(e.robot_pose), tuple(np.asarray(e.covariance).reshape(9)))
                         for e in result.landmarks]
                if fixes:
                    pending.append((t + rng.uniform(lat_lo, lat_hi), t, fixes))
    return np.array(errors), ekf.counters


def rmse(values):
    return float(np.sqrt(np.mean(np.square(values))))


def median_us(fn, repeats):
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return 1e6 * float(np.median(samples))


def bench_cost(world, repeats):
    """Median cost of one predict (Eq. 25, 30-33) and one landmark update (Eqs. 34-36, Joseph form), us."""
    ekf = UnicycleEKF()
    x0 = np.array([1.0, 1.2, 0.3, 0.05, 0.01])
    P0 = np.diag([1e-4, 1e-4, 1e-4, 1e-4, 1e-4])
    z, R = np.array([1.01, 1.19, 0.31]), np.diag([4e-4, 4e-4, 1e-4])
    q = world.ekf.process_noise_density

    def predict():
        ekf.x, ekf.P = x0, P0
        ekf.predict_dt(0.02, q)

    def update():
        ekf.x, ekf.P = x0, P0
        ekf.update(z, landmark_jacobian, landmark_h, R=R, residual=landmark_residual)

    return median_us(predict, repeats), median_us(update, repeats)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--config", default=os.path.join(HERE, "bench.yaml"))
    args = parser.parse_args()
    world = World(load_yaml(args.config))
    predict_us, update_us = bench_cost(world, int(world.cfg["timing_repeats"]))
    fused, counters = run(world, use_landmarks=True)
    dead, _ = run(world, use_landmarks=False)
    out = {"ekf.predict_us": predict_us, "ekf.update_us": update_us,
           "ekf.rmse_xy_m": rmse(fused[:, 1]), "ekf.rmse_theta_deg": math.degrees(rmse(fused[:, 2])),
           "ekf.no_landmarks_rmse_xy_m": rmse(dead[:, 1])}
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=2, sort_keys=True)
    print(json.dumps(out, indent=2, sort_keys=True))
    print("landmark fixes: %d accepted, %d gated, %d out of sequence; fused: max error %.3f m, mean pose NEES %.2f "
          "(3 dof); dead reckoning: heading RMSE %.2f deg, mean pose NEES %.2f"
          % (counters["landmark_accepted"], counters["landmark_rejected_gate"], counters["landmark_out_of_sequence"],
             float(np.max(fused[:, 1])), float(np.mean(fused[:, 3])), math.degrees(rmse(dead[:, 2])),
             float(np.mean(dead[:, 3]))), file=sys.stderr)
    start = world.scenario.start_time_s
    for name, errors in (("fused", fused), ("dead reckoning", dead)):
        marks = [errors[np.argmin(np.abs(errors[:, 0] - start - s)), 1] for s in range(0, 61, 10)]
        print("%s position error at +0, +10, ... +60 s: %s m" % (name, " ".join("%.3f" % m for m in marks)),
              file=sys.stderr)


if __name__ == "__main__":
    main()
