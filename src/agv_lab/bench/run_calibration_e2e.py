#!/usr/bin/env python3
"""agv_lab bench part ``calibration_e2e``: the imperfect lab calibrated end to end (issue 17 item 3).

On one scenario (default ``imperfect_lab_calibration``: imperfect_lab's lab, robots that do not
collide) and one simulator seed, three experiments one after the other (run_experiment's runner,
--duration):

1. ``perfect``: the scenario with its imperfections block disabled (the perfect lab);
2. ``uncalibrated``: the imperfect lab, every robot on the nominal robot.yaml and landmark block;
3. ``calibrated``: the same imperfect lab, the robots' side on the files the tools wrote
   (run_experiment --calibration DIR), the simulator on the same truth.

Between 2 and 3 the calibration session: agv_sim's SimRobot (the simulator's hardware model, the
scenario's imperfections block, agv_sim/config/sim.yaml) records the calibration bags of each
robot (checkerboard, a driven path under OptiTrack, wall views turning the platform, the other
robot's device from all around) and the tools of docs/CALIBRATION.md run on them in its order:
calibrate_intrinsics, calibrate_odometry, survey_landmarks (robot FIRST, nominal mount) ->
calibrate_mount (FIRST) -> survey_landmarks again with that mount -> calibrate_mount (every robot),
calibrate_device (each robot's markers seen by the other), the marker offsets merged into every
robot's file. The tools see only the bags; the truth is read here only to score them.

Keys (flat JSON, --out): ``calib.ekf_rmse_xy_{perfect,uncalibrated,calibrated}_m`` (the worst
robot's EKF RMSE against the simulator's truth), per robot ``calib.e2e.<run>.robotN.ekf_rmse_xy_m``,
the landmark fixes' error (median, p90) and consistency (fraction within 2 sigma, Mahalanobis;
the sigma scale that would make 95.4 % of them lie within 2 sigma, the fraction beyond the EKF's
gate) ``calib.e2e.<run>.robotN.fix_*``, the device detections' relative-pose error
``calib.e2e.<run>.device_*``, the calibrated/perfect ratio ``calib.e2e.calibrated_over_perfect``
(criterion: <= 1.5), and the session's recovered-parameter errors ``calib.e2e.session.*``. About
15 minutes (three runs of both cores); scripts/bench.py runs it as part ``calibration_e2e``.
"""
import argparse
import copy
import json
import math
import os
import runpy
import shutil
import sys

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "test", "unit"))

import calibration_sim as sim  # noqa: E402

from agv_common import config, device  # noqa: E402
from agv_common.angles import wrap_angle  # noqa: E402
from agv_common.transforms import T_from_pose2d, make_T, rot_z  # noqa: E402

from agv_sim import imperfections  # noqa: E402
from agv_sim.params import sim_params_from_dict  # noqa: E402

from agv_lab import bag_io, runner  # noqa: E402
from agv_lab.calibration import consistency, io  # noqa: E402

SCRIPTS = os.path.join(HERE, "..", "scripts")
NAN = float("nan")
SIM_YAML = os.path.join(HERE, "..", "..", "agv_sim", "config", "sim.yaml")
EKF_YAML = os.path.join(HERE, "..", "..", "agv_ekf", "config", "ekf.yaml")


def tool(name, argv):
    """Run scripts/<name> in-process (its main(argv)); a non-zero exit stops the bench."""
    print("[calib] %s %s" % (name, " ".join(argv)), flush=True)
    code = runpy.run_path(os.path.join(SCRIPTS, name), run_name="calibration_e2e")["main"](argv)
    if code:
        raise SystemExit("calibration_e2e: %s exited %s" % (name, code))


# ---------------------------------------------------------------- the calibration session (bags + tools)

WALL_POSES = tuple((x, y, math.pi / 2) for x in (0.8, 1.5, 2.2, 2.9) for y in (1.7, 2.2))
WALL_ANGLES = tuple(np.linspace(-0.6, 0.6, 5))


def session(scenario_path, ids, work, params):
    """Record every robot's calibration bags in the simulator model and run the tools; returns the
    calibration folder (robot<N>.yaml, scenario.yaml) and the session's errors against the truth."""
    scenario = config.load_scenario(scenario_path)
    block = imperfections.imperfections_from_scenario(config.load_yaml(scenario_path))
    nominal = config.default_paths()["robot"]
    cal_dir = os.path.join(work, "calibration")
    os.makedirs(cal_dir, exist_ok=True)
    bags = os.path.join(work, "bags")
    os.makedirs(bags, exist_ok=True)
    files = {}
    for rid in ids:      # 2. intrinsics (a checkerboard in front of the true camera), 3. wheels
        truth = imperfections.draw_robot(block, rid, sim.HW)
        bag = os.path.join(bags, "board%d.bag" % rid)
        bag_io.write_mono8_bag(bag, rid, sim.checkerboard_views(truth.hardware, (8, 6), 0.03, 20, seed=rid))
        intr = os.path.join(work, "robot%d_intrinsics.yaml" % rid)
        tool("calibrate_intrinsics", ["--bag", bag, "--robot", str(rid), "--size", "8x6", "--square", "0.03",
                                      "--robot-yaml", nominal, "--out", intr])
        ticks, ref, _ = sim.drive_path(rid, block, seed=rid, scenario=scenario, params=params)
        bag = os.path.join(bags, "wheels%d.bag" % rid)
        sim.write_bag(bag, rid, ticks, ref)
        files[rid] = os.path.join(work, "robot%d_wheels.yaml" % rid)
        tool("calibrate_odometry", [bag, "--robot", str(rid), "--robot-yaml", intr, "--out", files[rid]])
    wall = {}
    for rid in ids:      # 4./5. wall views turning the platform (survey and mount)
        views, _ = sim.wall_views(rid, block, WALL_POSES, WALL_ANGLES, scenario=scenario, params=params)
        wall[rid] = os.path.join(bags, "wall%d.bag" % rid)
        sim.write_view_bag(wall[rid], rid, views, sim.HW.camera)
    first = ids[0]
    surveyed = os.path.join(work, "scenario_survey1.yaml")
    tool("survey_landmarks", [wall[first], "--robot", str(first), "--scenario", scenario_path,
                              "--robot-yaml", files[first], "--out", surveyed])
    mount1 = os.path.join(work, "robot%d_mount1.yaml" % first)
    tool("calibrate_mount", [wall[first], "--robot", str(first), "--scenario", surveyed, "--robot-yaml",
                             files[first], "--out", mount1])
    final_scenario = os.path.join(cal_dir, "scenario.yaml")
    tool("survey_landmarks", [wall[first], "--robot", str(first), "--scenario", scenario_path,
                              "--robot-yaml", mount1, "--out", final_scenario])
    for rid in ids:
        out = os.path.join(work, "robot%d_mount.yaml" % rid)
        tool("calibrate_mount", [wall[rid], "--robot", str(rid), "--scenario", final_scenario,
                                 "--robot-yaml", files[rid], "--out", out])
        files[rid] = out
    offsets = {}
    for target in ids:   # 6. each robot's device seen by the next robot from all around
        observer = ids[(ids.index(target) + 1) % len(ids)]
        views, others, _ = sim.device_views(block, target, (2.0, 1.5, 0.3), (0.45, 0.6),
                                            np.radians(np.arange(0.0, 360.0, 30.0)), (-0.9, 0.0, 0.9),
                                            observer_id=observer, scenario=scenario, params=params, servo_zero=True)
        bag = os.path.join(bags, "device%d.bag" % target)
        sim.write_view_bag(bag, observer, views, sim.HW.camera, others)
        out = os.path.join(work, "robot%d_device_by%d.yaml" % (target, observer))
        own = os.path.join(work, "robot%d_zero.yaml" % target)     # the target's servo zero, its mount without it
        tool("calibrate_device", [bag, "--robot", str(target), "--observer", str(observer),
                                  "--robot-yaml", files[observer], "--out", out,
                                  "--device-yaml", files[target], "--device-out", own])
        files[target] = own
        table = config.load_yaml(out)["device"]["marker_offsets"]
        offsets.update({int(k): v for k, v in table.items()
                        if int(k) in device.marker_id_range(target, sim.HW.ids_per_robot)})
    for rid in ids:      # every robot's file holds every robot's markers (its detector sees them all)
        d = io.updated_yaml(config.load_yaml(files[rid]),
                            {"device.marker_offsets": io.marker_offsets_table({}, offsets)})
        config.robot_from_dict(d)
        io.write_yaml(os.path.join(cal_dir, "robot%d.yaml" % rid), d, "calibration_e2e",
                      "robot %d: intrinsics, wheels, mount, every robot's marker offsets" % rid)
    return cal_dir, session_errors(block, scenario, ids, cal_dir, params)


def session_errors(block, scenario, ids, cal_dir, params):
    """The calibrated values against the simulator's truth (scoring only)."""
    out = {}
    truth_lm = imperfections.true_scenario(block, scenario).landmarks
    got_lm = config.load_scenario(os.path.join(cal_dir, "scenario.yaml")).landmarks
    out["landmark_pos_err_max_m"] = max(math.dist((g.x, g.y, g.z), (t.x, t.y, t.z))
                                        for g, t in zip(got_lm.items, truth_lm.items))
    out["landmark_yaw_err_max_rad"] = max(abs(wrap_angle(g.normal_yaw - t.normal_yaw))
                                          for g, t in zip(got_lm.items, truth_lm.items))
    marker_err, marker_rot, hexagon_yaw = [], [], []
    for rid in ids:
        truth = imperfections.draw_robot(block, rid, sim.HW)
        cal = config.load_robot(os.path.join(cal_dir, "robot%d.yaml" % rid))
        eff = (1.0 - params.drive.slip_mean) * sim.HW.drive.wheel_radius_m
        r_true = [eff * (1.0 + e + t) for e, t in zip(params.drive.wheel_radius_error, truth.wheel_radius_error)]
        out["robot%d.wheel_radius_err_frac" % rid] = cal.drive.wheel_radius_m / float(np.mean(r_true)) - 1.0
        sep_true = sim.HW.drive.wheel_separation_m * (1.0 + params.drive.wheel_separation_error
                                                       + truth.wheel_separation_error)
        out["robot%d.wheel_separation_err_frac" % rid] = cal.drive.wheel_separation_m / sep_true - 1.0
        out["robot%d.focal_err_frac" % rid] = cal.camera.fx_px / truth.hardware.camera.fx_px - 1.0
        # the camera chain on the platform at the reported angle (servo zero + mount), and the parts
        zero_true, zero_cal = make_T(rot_z(truth.servo_zero_rad), np.zeros(3)), make_T(rot_z(
            cal.servo.zero_offset_rad), np.zeros(3))
        T_true = zero_true @ device.T_platform_camera(truth.hardware)
        T_cal = zero_cal @ device.T_platform_camera(cal)
        out["robot%d.mount_pos_err_m" % rid] = float(np.linalg.norm(T_cal[:3, 3] - T_true[:3, 3]))
        out["robot%d.mount_rot_err_rad" % rid] = _angle(T_cal[:3, :3].T @ T_true[:3, :3])
        out["robot%d.servo_zero_rad" % rid] = truth.servo_zero_rad
        out["robot%d.servo_zero_err_rad" % rid] = cal.servo.zero_offset_rad - truth.servo_zero_rad
        R = device.T_platform_camera(cal)[:3, :3].T @ device.T_platform_camera(truth.hardware)[:3, :3]
        out["robot%d.mount_alone_rot_err_rad" % rid] = _angle(R)
        true_faces = {f.marker_id: f for f in device.device_faces(rid, truth.hardware)}
        for face in device.device_faces(rid, cal):
            if face.T_face_marker is None or face.marker_id not in dict(truth.hardware.marker_offsets):
                continue
            got, want = face.T_part_face, true_faces[face.marker_id].T_part_face
            if face.part == device.CUBE:       # in platform_link at the reported angle
                got, want = zero_cal @ got, zero_true @ want
            d = np.linalg.inv(want) @ got
            marker_err.append(float(np.linalg.norm(got[:3, 3] - want[:3, 3])))
            marker_rot.append(_angle(d[:3, :3]))
            if face.part == device.HEXAGON:    # the turn about the vertical (face y): Eq. 18's heading
                hexagon_yaw.append(abs(math.atan2(d[0, 2], d[2, 2])))
    for key, values, unit in (("marker_pos_err", marker_err, "m"), ("marker_rot_err", marker_rot, "rad"),
                              ("hexagon_marker_heading_err", hexagon_yaw, "rad")):
        out["%s_median_%s" % (key, unit)] = float(np.median(values)) if values else NAN
        out["%s_max_%s" % (key, unit)] = float(np.max(values)) if values else NAN
    out["markers_calibrated"] = len(marker_err)
    return out


def _angle(R):
    return math.acos(max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0)))


# ---------------------------------------------------------------- the runs and their scores

def device_errors(bag_path, ids):
    """Relative-pose errors of every device detection (observer's base_link) against the truth:
    (xy errors m, heading errors rad of the detections with a valid heading)."""
    import rosbag
    truth = {rid: io.read_ticks_and_truth(bag_path, rid)[1] for rid in ids}
    xy, th = [], []
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, _ in bag.read_messages(topics=["/robot%d/aruco/devices" % rid for rid in ids]):
            observer = int(topic.split("/")[1][len("robot"):])
            t = msg.header.stamp.to_sec()
            for d in msg.detections:
                if d.robot_id not in truth:
                    continue
                poses = [_at(truth[observer], t), _at(truth[d.robot_id], t)]
                if any(p is None for p in poses):
                    continue
                rel = np.linalg.inv(T_from_pose2d(poses[0])) @ T_from_pose2d(poses[1])
                xy.append(math.hypot(d.relative.x - rel[0, 3], d.relative.y - rel[1, 3]))
                if d.heading_valid:
                    th.append(abs(wrap_angle(d.relative.theta - math.atan2(rel[1, 0], rel[0, 0]))))
    return np.array(xy), np.array(th)


def _at(rows, t):
    if not len(rows) or not rows[0, 0] <= t <= rows[-1, 0]:
        return None
    return (float(np.interp(t, rows[:, 0], rows[:, 1])), float(np.interp(t, rows[:, 0], rows[:, 2])),
            float(np.interp(t, rows[:, 0], np.unwrap(rows[:, 3]))))


def scale_for_2sigma(errors, covs):
    """The factor on the fixes' sigmas (ekf.yaml landmark_covariance_scale is its square) that puts
    95.4 % of them within 2 sigma (squared Mahalanobis distance below chi-square(3) 8.03); < 1:
    the covariance is conservative by that much."""
    d2 = np.array([e @ np.linalg.solve(c, e) for e, c in zip(errors, covs)])
    return float(math.sqrt(np.percentile(d2, 95.4) / consistency.CHI2_3DOF_2SIGMA))


def beyond_gate(errors, covs):
    """Fraction of the fixes whose error against the truth, in their own covariance, exceeds the
    EKF's gate (ekf.yaml gate_chi2): the fixes a filter sitting exactly on the truth would still
    refuse (its innovation covariance is the fix's plus its own, so this bounds the rate from above)."""
    gate = float(config.load_yaml(EKF_YAML)["gate_chi2"])
    d2 = np.array([e @ np.linalg.solve(c, e) for e, c in zip(errors, covs)])
    return float(np.mean(d2 > gate))


def score(result, ids, name, out):
    """The bench keys of one run (its metrics.json and bag)."""
    bag = os.path.join(result.out, result.metrics["bag"])
    worst = 0.0
    for rid in ids:
        m = result.metrics["robots"]["robot%d" % rid]
        out["calib.e2e.%s.robot%d.ekf_rmse_xy_m" % (name, rid)] = m["ekf_rmse_xy_m"]
        out["calib.e2e.%s.robot%d.ekf_rmse_theta_deg" % (name, rid)] = m["ekf_rmse_theta_deg"]
        worst = max(worst, m["ekf_rmse_xy_m"])
        _, truth = io.read_ticks_and_truth(bag, rid)
        errors, covs = consistency.fix_errors(consistency.read_fixes(bag, rid), truth)
        if len(errors):
            c = consistency.consistency(errors, covs)
            for key in ("fixes", "within_2sigma_x", "within_2sigma_y", "within_2sigma_theta",
                        "within_2sigma_mahalanobis", "error_xy_median_m", "error_xy_p90_m"):
                out["calib.e2e.%s.robot%d.fix_%s" % (name, rid, key)] = getattr(c, key)
            out["calib.e2e.%s.robot%d.fix_error_theta_median_rad" % (name, rid)] = float(
                np.median(np.abs(errors[:, 2])))
            out["calib.e2e.%s.robot%d.fix_scale_for_2sigma" % (name, rid)] = scale_for_2sigma(errors, covs)
            out["calib.e2e.%s.robot%d.fix_beyond_gate_fraction" % (name, rid)] = beyond_gate(errors, covs)
    out["calib.ekf_rmse_xy_%s_m" % name] = worst
    xy, th = device_errors(bag, ids)
    for key, values in (("device_xy_err", xy), ("device_theta_err", th)):
        unit = "m" if key.endswith("xy_err") else "rad"
        out["calib.e2e.%s.%s_median_%s" % (name, key, unit)] = float(np.median(values)) if len(values) else NAN
        out["calib.e2e.%s.%s_p90_%s" % (name, key, unit)] = float(np.percentile(values, 90)) if len(values) else NAN
    out["calib.e2e.%s.device_detections" % name] = int(len(xy))
    print("[calib] %s run: %s" % (name, result.out))


def run(name, scenario_path, args, calibration=None):
    scenario, problems = runner.check_file(scenario_path)
    if problems:
        runner.print_problems(scenario_path, problems)
        raise SystemExit(runner.EXIT_INVALID)
    out = os.path.join(args.results, name)
    shutil.rmtree(out, ignore_errors=True)
    result = runner.run_scenario(scenario, scenario_path, args.duration, out, seed=args.seed,
                                 wall_timeout_s=args.wall_timeout, calibration=calibration)
    if result.code:
        raise SystemExit("calibration_e2e: the %s run failed (exit %d); see %s" % (name, result.code, out))
    return result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="bench JSON")
    ap.add_argument("--scenario", default="imperfect_lab_calibration", help="an imperfect-lab scenario (name or YAML)")
    ap.add_argument("--duration", type=float, default=30.0, help="simulated s per run (default 30)")
    ap.add_argument("--seed", type=int, default=1, help="the simulator's noise seed of all three runs (default 1)")
    ap.add_argument("--results", default=None, help="folder of the runs and the session (default results/calib_e2e)")
    ap.add_argument("--wall-timeout", type=float, default=570.0)
    ap.add_argument("--only", choices=("perfect", "uncalibrated", "session", "calibrated"), action="append",
                    help="run only these steps (repeatable; the calibrated run needs the session's folder)")
    ap.add_argument("--rescore", action="store_true",
                    help="run nothing: score the runs already in --results (their metrics.json and bags)")
    args = ap.parse_args(argv)
    args.results = os.path.abspath(args.results or os.path.join(runner.WS_DIR, "results", "calib_e2e"))
    os.makedirs(args.results, exist_ok=True)
    steps = [] if args.rescore else (args.only or ["perfect", "uncalibrated", "session", "calibrated"])
    path = runner.scenario_path(args.scenario)
    lab = config.load_yaml(path)
    if not imperfections.imperfections_from_scenario(lab).enabled:
        raise SystemExit("calibration_e2e: %s has no enabled imperfections block" % path)
    ids = [r.id for r in config.scenario_from_dict(lab).robots]
    out = {}
    if (args.only or args.rescore) and os.path.exists(args.out) and os.path.getsize(args.out):   # keep the rest
        with open(args.out) as stream:
            out = {k: v for k, v in json.load(stream).items() if k.startswith("calib.e2e") or k.startswith("calib.ekf")}
    if "perfect" in steps:
        perfect = copy.deepcopy(lab)
        perfect["imperfections"]["enabled"] = False
        perfect_path = os.path.join(args.results, "%s_perfect.yaml" % lab["scenario"])
        with open(perfect_path, "w") as stream:
            stream.write("# %s with its imperfections block disabled: the perfect lab (calibration_e2e)\n" % path)
            yaml.safe_dump(perfect, stream, default_flow_style=None, sort_keys=False)
        score(run("perfect", perfect_path, args), ids, "perfect", out)
    if "uncalibrated" in steps:
        score(run("uncalibrated", path, args), ids, "uncalibrated", out)
    work = os.path.join(args.results, "session")
    if "session" in steps:
        shutil.rmtree(work, ignore_errors=True)
        with open(SIM_YAML) as stream:
            params = sim_params_from_dict(yaml.safe_load(stream))
        _, errors = session(path, ids, work, params)
        out.update({"calib.e2e.session.%s" % k: v for k, v in errors.items()})
    if "calibrated" in steps:
        score(run("calibrated", path, args, calibration=os.path.join(work, "calibration")), ids, "calibrated", out)
    for name in ("perfect", "uncalibrated", "calibrated") if args.rescore else ():
        folder = os.path.join(args.results, name)
        with open(os.path.join(folder, "metrics.json")) as stream:
            score(runner.RunResult(folder, 0, json.load(stream)), ids, name, out)
    if "calib.ekf_rmse_xy_perfect_m" in out and "calib.ekf_rmse_xy_calibrated_m" in out:
        out["calib.e2e.calibrated_over_perfect"] = out["calib.ekf_rmse_xy_calibrated_m"] / out[
            "calib.ekf_rmse_xy_perfect_m"]
    out.update({"calib.e2e.duration_s": args.duration, "calib.e2e.seed": args.seed,
                "calib.e2e.lab_seed": int(lab["imperfections"].get("seed", 1))})
    print("[calib] scenario %s, runs and session in %s" % (path, args.results))
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=1, sort_keys=True)
    print(json.dumps(out, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
