"""Accuracy and speed of agv_aruco on agv_sim.render frames with the simulator's default noise.

    python3 src/agv_aruco/bench/run_bench.py --out FILE.json [--seed 1] [--frames 160]

Devices: an observer at a random pose looks at another robot 0.5-3 m away (within +-20 deg of
its optical axis, random heading and platform angles); both methods run on the same frame; the
error is the distance between the estimated and true relative position, and the heading error
where a hexagon face gave one. Landmarks: the observer stands 1-2.5 m from a diamond and turns
the platform towards it (+-10 deg); error of the robot pose in map. Speed: one frame with 2
devices and 2 diamonds in view, bare marker detection vs. the whole pipeline, medians.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "agv_sim", "src"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "agv_common", "src"))

from agv_common.angles import angle_diff  # noqa: E402
from agv_common.config import default_paths, load_robot, load_scenario  # noqa: E402
from agv_common.transforms import relative2d  # noqa: E402
from agv_sim.render import CameraRenderer  # noqa: E402

from agv_aruco.params import load_params  # noqa: E402
from agv_aruco.pipeline import VisionPipeline, estimate_for  # noqa: E402

OBSERVER, OTHER = 1, 2
METHODS = ("paper", "rigid")


def device_case(rng, hw):
    """(observer pose, theta_p, other pose, other theta_p, distance) in map."""
    obs = (rng.uniform(0.5, 3.5), rng.uniform(0.5, 2.5), rng.uniform(-math.pi, math.pi))
    theta_p = rng.uniform(-1.0, 1.0)
    dist = rng.uniform(0.5, 3.0)
    ray = obs[2] + theta_p + math.radians(rng.uniform(-20.0, 20.0))
    other = (obs[0] + dist * math.cos(ray), obs[1] + dist * math.sin(ray), rng.uniform(-math.pi, math.pi))
    return obs, theta_p, other, rng.uniform(-1.5, 1.5), dist


def bench_devices(pipe, renderer, rng, frames):
    errors = {m: {"near": [], "far": [], "heading": []} for m in METHODS}
    sigmas = {m: [] for m in METHODS}
    for _ in range(frames):
        obs, theta_p, other, other_tp, _ = device_case(rng, pipe.hardware)
        image = renderer.render_from_pose(obs, theta_p, [(OTHER, other, other_tp)], rng=rng)
        truth = relative2d(obs, other)
        dist = math.hypot(truth[0], truth[1])
        for method in METHODS:
            est = estimate_for(pipe.process(image, renderer.K, renderer.D, theta_p, obs, method=method), OTHER)
            if est is None:
                continue
            err = math.hypot(est.relative[0] - truth[0], est.relative[1] - truth[1])
            errors[method]["near" if dist < 2.0 else "far"].append(err)
            if est.heading_valid:
                errors[method]["heading"].append(abs(math.degrees(angle_diff(est.relative[2], truth[2]))))
            e = np.array([est.relative[0] - truth[0], est.relative[1] - truth[1]])
            sigmas[method].append(float(e @ np.linalg.solve(est.covariance[:2, :2], e)))
    return errors, sigmas


def bench_landmarks(pipe, renderer, rng, frames, hw):
    pos, head, nees = [], [], []
    items = pipe.landmarks.items
    for _ in range(frames):
        lm = items[rng.integers(len(items))]
        dist = rng.uniform(1.0, 2.5)
        ray = lm.normal_yaw + math.radians(rng.uniform(-40.0, 40.0))    # from the landmark into the arena
        cx, cy = lm.x + dist * math.cos(ray), lm.y + dist * math.sin(ray)
        look = math.atan2(lm.y - cy, lm.x - cx)
        theta_p = rng.uniform(-1.2, 1.2)
        obs_theta = look - theta_p - math.radians(rng.uniform(-10.0, 10.0))
        obs = (cx, cy, obs_theta)       # the camera axis is ~0.03 m off the base origin: close enough
        image = renderer.render_from_pose(obs, theta_p, [], rng=rng)
        result = pipe.process(image, renderer.K, renderer.D, theta_p, None)
        for est in result.landmarks:
            if est.landmark_id != lm.id:
                continue
            e = np.array([est.robot_pose[0] - obs[0], est.robot_pose[1] - obs[1],
                          angle_diff(est.robot_pose[2], obs[2])])
            pos.append(math.hypot(e[0], e[1]))
            head.append(abs(math.degrees(e[2])))
            nees.append(float(e @ np.linalg.solve(est.covariance, e)))
    return pos, head, nees


def timing_scene(pipe, renderer):
    """2 devices and 2 diamonds (landmarks 2 and 3) in view; the devices stand in the gaps."""
    obs, theta_p = (1.65, 1.2, math.pi / 2.0), 0.0
    robots = [(2, (1.25, 2.23, 0.4), 0.0), (3, (2.05, 2.23, 2.6), 0.3)]
    image = renderer.render_from_pose(obs, theta_p, robots, rng=np.random.default_rng(7))
    return image, obs, theta_p


def bench_speed(pipe, renderer, repeats):
    image, obs, theta_p = timing_scene(pipe, renderer)
    result = pipe.process(image, renderer.K, renderer.D, theta_p, obs)
    seen = (len(result.devices), len(result.landmarks))
    detect, pipeline = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        pipe.detect_bare(image)
        t1 = time.perf_counter()
        pipe.process(image, renderer.K, renderer.D, theta_p, obs)
        t2 = time.perf_counter()
        detect.append(t1 - t0)
        pipeline.append(t2 - t1)
    ratio = float(np.median(np.array(pipeline) / np.array(detect)))     # paired: robust to load drift
    return 1e3 * float(np.median(detect)), 1e3 * float(np.median(pipeline)), ratio, seen


def median(values):
    return float(np.median(values)) if values else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--frames", type=int, default=400)
    parser.add_argument("--landmark-frames", type=int, default=150)
    parser.add_argument("--repeats", type=int, default=100)
    args = parser.parse_args()
    paths = default_paths()
    scenario, hw = load_scenario(paths["scenario"]), load_robot(paths["robot"])
    pipe = VisionPipeline(load_params(), OBSERVER, hw, scenario)
    renderer = CameraRenderer(hw, scenario)
    rng = np.random.default_rng(args.seed)
    detect_ms, pipeline_ms, ratio, seen = bench_speed(pipe, renderer, args.repeats)
    errors, dev_nees = bench_devices(pipe, renderer, rng, args.frames)
    pos, head, lm_nees = bench_landmarks(pipe, renderer, rng, args.landmark_frames, hw)
    out = {"vision.detect_ms_median": detect_ms, "vision.pipeline_ms_median": pipeline_ms,
           "vision.pipeline_over_detect": ratio,
           "vision.landmark_pos_err_median_m": median(pos), "vision.landmark_heading_err_median_deg": median(head)}
    for m in METHODS:
        out["vision.%s.rel_pos_err_median_m.near" % m] = median(errors[m]["near"])
        out["vision.%s.rel_pos_err_median_m.far" % m] = median(errors[m]["far"])
        out["vision.%s.heading_err_median_deg" % m] = median(errors[m]["heading"])
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=2, sort_keys=True)
    info = {"timing_scene_devices_landmarks": seen, "landmark_fixes": len(pos),
            "landmark_nees_median(3dof, expect ~2.37)": median(lm_nees)}
    for m in METHODS:
        info[m] = {"near_n": len(errors[m]["near"]), "far_n": len(errors[m]["far"]),
                   "heading_n": len(errors[m]["heading"]),
                   "pos_nees_median(2dof, expect ~1.39)": median(dev_nees[m]),
                   "heading_p90_deg": float(np.percentile(errors[m]["heading"], 90)) if errors[m]["heading"] else None}
    print(json.dumps(out, indent=2, sort_keys=True))
    print(json.dumps(info, indent=2), file=sys.stderr)


if __name__ == "__main__":
    main()
