#!/usr/bin/env python3
"""The perception loop without ROS: agv_sim's camera renderer -> agv_aruco's pipeline -> this tree.

One observer robot of the scenario looks around with the tree while every robot drives its
scenario path exactly (the moving ones follow their virtual robot from ``start_time_s``, the
static ones stand). The servo turns at its speed limit (robot.yaml), the camera renders at its
rate, a detection reaches the tree one frame period later, the tree ticks at ``tick_rate_hz``.
The tree gets the TRUE pose as its EKF pose (the check is about where the camera looks, not
about localization). Prints (and with --out writes) how often the camera delivered what each
phase looks for:

- ``landmark_frame_rate``: frames of the landmark phase, once the platform has reached its
  goal, in which at least one diamond gave a pose;
- ``tracked_frame_rate``: frames of the tracking phase in which the tracked robot was detected
  (``..._once_found``: counting from its first detection in the phase, i.e. after the turn to
  where it was remembered);
- the seconds spent in each action and the number of tracking phases.

Usage: python3 src/agv_bt/tools/vision_loop.py [--observer 1] [--duration 40] [--out FILE.json]
"""
import argparse
import collections
import json
import math
import sys

import numpy as np

from agv_aruco.params import load_params as load_aruco_params
from agv_aruco.pipeline import FrameResult, VisionPipeline
from agv_bt import behaviours
from agv_bt.inputs import DeviceSighting
from agv_bt.params import load_params
from agv_bt.tree import PerceptionTree
from agv_common.config import default_paths, load_robot, load_scenario
from agv_common.device import camera_matrix, diamond_side_m
from agv_common.transforms import compose2d
from agv_sim.render import CameraRenderer

SETTLED_RAD = 0.05   # a landmark-phase frame counts once the platform is this close to its goal


def path_pose(spec, t_s, start_s):
    """Pose of robot ``spec`` at time t: its straight segments driven at v from start_s (or standing)."""
    if not spec.moving:
        return spec.initial_pose
    remaining = max(0.0, t_s - start_s)
    for seg in spec.trajectory:
        (x0, y0, th0), (x1, y1, _) = seg.start, seg.end
        length = math.hypot(x1 - x0, y1 - y0)
        if remaining * seg.v_m_s <= length:
            s = remaining * seg.v_m_s / length
            return (x0 + s * (x1 - x0), y0 + s * (y1 - y0), th0)
        remaining -= length / seg.v_m_s
    return spec.trajectory[-1].end


def run(observer, duration_s, seed=1):
    paths = default_paths()
    scenario, hardware = load_scenario(paths["scenario"]), load_robot(paths["robot"])
    params = load_params()
    tree = PerceptionTree(params, scenario.landmarks.items, hardware, diamond_side_m=diamond_side_m(scenario.landmarks))
    pipeline = VisionPipeline(load_aruco_params(), observer, hardware, scenario)
    renderer = CameraRenderer(hardware, scenario)
    K, D = camera_matrix(hardware.camera)
    rng = np.random.default_rng(seed)
    frame_s, tick_s = 1.0 / hardware.camera.rate_hz, params.tick_period_s
    spec = scenario.robot(observer)
    theta, goal, active, t = 0.0, 0.0, "", 0.0
    pending, next_frame, next_tick = [], 0.0, 0.0
    stats = collections.Counter()
    seconds = collections.Counter()
    dt_s = 0.01
    while t < duration_s:
        pose = path_pose(spec, t, scenario.start_time_s)
        tree.inputs.set_pose(*pose)
        tree.inputs.set_platform_angle(theta)
        while pending and pending[0][0] <= t:
            for sighting in pending.pop(0)[1]:
                tree.inputs.add_sighting(sighting)
        if t >= next_tick - 1e-9:
            new_goal, new_active = tree.tick(t)
            goal = goal if new_goal is None else new_goal
            if new_active == behaviours.LOOK_CLOSEST_ROBOT and active != new_active:
                stats["tracking_phases"] += 1
                stats["found"] = 0
            active = new_active
            next_tick += tick_s
        if t >= next_frame - 1e-9:
            others = [(r.id, path_pose(r, t, scenario.start_time_s), 0.0) for r in scenario.robots if r.id != observer]
            image = renderer.render_from_pose(pose, theta, others, rng)
            try:
                result = pipeline.process(image, K, D, theta, pose)
            except Exception as err:  # another package's failure: count it, say where, keep going
                stats["pipeline_errors"] += 1
                print("pipeline error at t=%.3f pose=%s theta_p=%.4f: %r" % (t, pose, theta, err), file=sys.stderr)
                result = FrameResult()
            sightings = [DeviceSighting(d.robot_id, t, float(d.bearing), math.hypot(d.relative[0], d.relative[1]),
                                        theta, compose2d(pose, d.relative)[:2]) for d in result.devices]
            pending.append((t + frame_s, sightings))
            count_frame(stats, active, tree, result, abs(goal - theta) < SETTLED_RAD)
            next_frame += frame_s
        step = hardware.servo.max_speed_rad_s * dt_s
        theta += min(max(goal - theta, -step), step)
        seconds[active] += dt_s
        t += dt_s
    return summary(stats, seconds)


def count_frame(stats, active, tree, result, settled):
    if active == behaviours.LOOK_LANDMARKS and settled:
        stats["landmark_frames"] += 1
        stats["landmark_frames_with_fix"] += bool(result.landmarks)
    if active == behaviours.LOOK_CLOSEST_ROBOT:
        target = tree.root.decorated.children[1].children[0].children[1].target_id
        seen = any(d.robot_id == target for d in result.devices)
        stats["found"] = stats["found"] or seen
        stats["tracking_frames"] += 1
        stats["tracking_frames_with_target"] += seen
        stats["tracking_frames_after_found"] += bool(stats["found"])
        stats["tracking_frames_after_found_with_target"] += seen


def summary(stats, seconds):
    rate = lambda a, b: stats[a] / stats[b] if stats[b] else float("nan")
    return {"landmark_frame_rate": rate("landmark_frames_with_fix", "landmark_frames"),
            "tracked_frame_rate": rate("tracking_frames_with_target", "tracking_frames"),
            "tracked_frame_rate_once_found": rate("tracking_frames_after_found_with_target",
                                                  "tracking_frames_after_found"),
            "landmark_frames": stats["landmark_frames"], "tracking_frames": stats["tracking_frames"],
            "tracking_phases": stats["tracking_phases"], "pipeline_errors": stats["pipeline_errors"],
            "landmarks_s": round(seconds[behaviours.LOOK_LANDMARKS], 2),
            "closest_robot_s": round(seconds[behaviours.LOOK_CLOSEST_ROBOT], 2),
            "straight_s": round(seconds[behaviours.LOOK_STRAIGHT], 2)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--observer", type=int, default=1)
    parser.add_argument("--duration", type=float, default=40.0, help="simulated seconds")
    parser.add_argument("--out", help="write the figures as one JSON object")
    args = parser.parse_args(argv)
    figures = run(args.observer, args.duration)
    print(json.dumps(figures, indent=1))
    if args.out:
        with open(args.out, "w") as stream:
            json.dump(figures, stream)
    return 0


if __name__ == "__main__":
    sys.exit(main())
