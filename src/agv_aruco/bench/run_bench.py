"""Accuracy, availability, covariance honesty and speed of agv_aruco on agv_sim.render frames.

    python3 src/agv_aruco/bench/run_bench.py --out FILE.json [--seed 1] [--frames 400]

Devices: an observer at a random pose looks at another robot 0.5-3 m away (within +-20 deg of
its optical axis, random heading and platform angles); both methods run on the same frame; the
error is the distance between the estimated and true relative position, and the heading error
where a hexagon face gave one. Landmarks: the observer stands 0.5-3 m from a diamond, up to 40 deg
off its normal, and turns the platform towards it (+-10 deg); error of the robot pose in map.

Range bins: 0.5 m wide, named by their upper edge (``3m`` = 2.5-3 m). Per bin and method: median
and p90 of the position and heading errors, the detection rate (device estimated / frames; for
landmarks: fixes / frames), and ``nees_in_2sigma``: the fraction of errors inside the region a
Gaussian with the claimed covariance fills with 95.45 % (the 1-D 2 sigma), i.e. NEES below the
chi-square 95.45 % point of its dimension (2 for device positions, 3 for landmark fixes).

Conditions (the covariance model was fitted on ``default``): ``default`` (supersample 2, noise
2.5 gray), ``ss4`` (supersample 4), ``blur`` (Gaussian 0.8 px), ``noise`` (7 gray), ``gamma``
(gamma 1.6 and 0.75 contrast applied to the rendered image), ``distortion`` (k1 -0.08, k2 0.03 in
both the renderer and the detector's D). The accuracy keys are of ``default``; the NEES keys exist
per condition and bin, and ``vision.nees_in_2sigma.<method>`` is the worst of them.

Corner bias: noise-free ``default`` frames; each refined corner of a device marker against its
true projection, signed along the direction from the marker's centre (negative = inside the true
outline); ``small``: marker side (sqrt area) <= 20 px. False detections: frames of the arena with
landmarks but no other robot; any device estimate counts. Speed: one frame with 2 devices and 2
diamonds in view, bare marker detection vs. the whole pipeline, CPU time of this thread (OpenCV with
aruco.yaml's ``opencv_threads``, 1: as aruco_node), medians; ``pipeline_over_detect.far``:
the same on a frame with 2 devices 2.4-2.7 m away (small markers: the pattern refinement's cost).

Region of interest (``sequence.py``; ``--only roi`` runs this part and the speed keys alone): the pipeline
with ``roi.enabled`` against the full-frame one on the same sequences of consecutive frames (turning
platform, moving robots), ``vision.roi.*``: detection rates, errors, missed markers, cost over the bare
detection. The speed keys above run the pipeline as configured (aruco.yaml; on the repeated timing frame the
region of interest scans crops but every ``roi.full_scan_every``-th frame); ``.roi_off`` the same with
``roi.enabled: false``. Every other part runs on unrelated random frames and therefore scans whole frames
(``roi.enabled: false``; crops predicted from an unrelated frame would lose the markers for a frame).

Turning platform (``turning.py``; ``--only turning`` runs this part alone): landmark fix and device
errors while the platform turns, with the firmware's stamped joint states against stamping on arrival
(the fallback with ``timing.angle_latency_s``), ``vision.fix_err_turning_deg.{stamped,arrival}.{median,p90}``.
"""
import argparse
import dataclasses
import json
import math
import os
import sys
import time

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "agv_sim", "src"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "agv_common", "src"))

from agv_common.angles import angle_diff  # noqa: E402
from agv_common.config import default_paths, load_robot, load_scenario  # noqa: E402
from agv_common.device import T_base_face, marker_corners_local  # noqa: E402
from agv_common.transforms import T_from_pose2d, inv_T, relative2d  # noqa: E402
from agv_sim.params import RenderParams  # noqa: E402
from agv_sim.render import CameraRenderer, camera_pose_in_map  # noqa: E402

from agv_aruco.params import load_params  # noqa: E402
from agv_aruco.pipeline import VisionPipeline, estimate_for  # noqa: E402

sys.path.insert(0, HERE)
import sequence  # noqa: E402
import turning  # noqa: E402

OBSERVER, OTHER = 1, 2
METHODS = ("paper", "rigid")
BIN_EDGES = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
CHI2_2SIGMA = {2: 6.180, 3: 8.025}          # chi-square quantile at 0.9545 (1-D +-2 sigma) for dof 2, 3
SMALL_MARKER_PX = 20.0
CONDITIONS = {
    "default": {},
    "ss4": {"supersample": 4},
    "blur": {"blur_sigma_px": 0.8},
    "noise": {"noise_std_gray": 7.0},
    "gamma": {},
    "distortion": {},
}
GAMMA, CONTRAST = 1.6, 0.75
DISTORTION = (-0.08, 0.03, 0.0, 0.0, 0.0)


def bin_name(dist):
    """Name of the 0.5 m range bin holding ``dist`` (its upper edge: '1m', '1.5m', ..., '3m'), or None."""
    for lo, hi in zip(BIN_EDGES[:-1], BIN_EDGES[1:]):
        if lo <= dist < hi or (dist == hi == BIN_EDGES[-1]):
            return ("%g" % hi) + "m"
    return None


BINS = [("%g" % hi) + "m" for hi in BIN_EDGES[1:]]


def gamma_contrast(image):
    """A camera with another response curve: gamma, then contrast squeezed about mid-gray."""
    x = (image.astype(np.float32) / 255.0) ** GAMMA
    return np.clip(255.0 * (0.5 + CONTRAST * (x - 0.5)), 0, 255).astype(np.uint8)


def make_condition(name, hw, scenario):
    """(renderer, hardware, post-process) of one rendering condition."""
    if name == "distortion":
        hw = dataclasses.replace(hw, camera=dataclasses.replace(hw.camera, distortion=DISTORTION))
    renderer = CameraRenderer(hw, scenario, params=RenderParams(**CONDITIONS[name]))
    return renderer, hw, (gamma_contrast if name == "gamma" else None)


def device_case(rng):
    """(observer pose, theta_p, other pose, other theta_p) in map."""
    obs = (rng.uniform(0.5, 3.5), rng.uniform(0.5, 2.5), rng.uniform(-math.pi, math.pi))
    theta_p = rng.uniform(-1.0, 1.0)
    dist = rng.uniform(0.5, 3.0)
    ray = obs[2] + theta_p + math.radians(rng.uniform(-20.0, 20.0))
    other = (obs[0] + dist * math.cos(ray), obs[1] + dist * math.sin(ray), rng.uniform(-math.pi, math.pi))
    return obs, theta_p, other, rng.uniform(-1.5, 1.5)


def landmark_case(rng, items):
    """(landmark, observer pose, theta_p, distance) with the platform turned towards the landmark."""
    lm = items[rng.integers(len(items))]
    dist = rng.uniform(0.5, 3.0)
    ray = lm.normal_yaw + math.radians(rng.uniform(-40.0, 40.0))    # from the landmark into the arena
    cx, cy = lm.x + dist * math.cos(ray), lm.y + dist * math.sin(ray)
    look = math.atan2(lm.y - cy, lm.x - cx)
    theta_p = rng.uniform(-1.2, 1.2)
    obs = (cx, cy, look - theta_p - math.radians(rng.uniform(-10.0, 10.0)))   # camera ~0.03 m off base: fine
    return lm, obs, theta_p, dist


def new_stats():
    return {b: {"pos": [], "head": [], "nees": [], "frames": 0, "found": 0} for b in BINS}


def render(renderer, post, obs, theta_p, robots, rng):
    image = renderer.render_from_pose(obs, theta_p, robots, rng=rng)
    return post(image) if post is not None else image


def bench_devices(pipe, renderer, post, rng, frames):
    stats = {m: new_stats() for m in METHODS}
    for _ in range(frames):
        obs, theta_p, other, other_tp = device_case(rng)
        image = render(renderer, post, obs, theta_p, [(OTHER, other, other_tp)], rng)
        truth = relative2d(obs, other)
        b = bin_name(math.hypot(truth[0], truth[1]))
        for method in METHODS:
            s = stats[method][b]
            s["frames"] += 1
            est = estimate_for(pipe.process(image, renderer.K, renderer.D, theta_p, obs, method=method), OTHER)
            if est is None:
                continue
            s["found"] += 1
            e = np.array([est.relative[0] - truth[0], est.relative[1] - truth[1]])
            s["pos"].append(float(np.hypot(*e)))
            s["nees"].append(float(e @ np.linalg.solve(est.covariance[:2, :2], e)))
            if est.heading_valid:
                s["head"].append(abs(math.degrees(angle_diff(est.relative[2], truth[2]))))
    return stats


def bench_landmarks(pipe, renderer, post, rng, frames):
    stats = new_stats()
    for _ in range(frames):
        lm, obs, theta_p, dist = landmark_case(rng, pipe.landmarks.items)
        image = render(renderer, post, obs, theta_p, [], rng)
        s = stats[bin_name(dist)]
        s["frames"] += 1
        for est in pipe.process(image, renderer.K, renderer.D, theta_p, None).landmarks:
            if est.landmark_id != lm.id:
                continue
            s["found"] += 1
            e = np.array([est.robot_pose[0] - obs[0], est.robot_pose[1] - obs[1],
                          angle_diff(est.robot_pose[2], obs[2])])
            s["pos"].append(math.hypot(e[0], e[1]))
            s["head"].append(abs(math.degrees(e[2])))
            s["nees"].append(float(e @ np.linalg.solve(est.covariance, e)))
    return stats


def true_corners(face, other, other_tp, obs, theta_p, renderer, hw):
    """The true image corners (4, 2) of a device face of the robot at ``other``."""
    T_cam = inv_T(camera_pose_in_map(obs, theta_p, hw)) @ T_from_pose2d(other) @ T_base_face(face, other_tp, hw)
    local = np.column_stack([marker_corners_local(face.marker_size_m), np.ones(4)])
    pts = (T_cam @ local.T).T[:, :3]
    px, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), renderer.K, renderer.D)
    return px.reshape(4, 2)


def bench_corner_bias(pipe, renderer, hw, rng, frames):
    """Signed outward corner error (px) of the refined device-marker corners on noise-free frames:
    {'small': [...], 'large': [...]} by marker side."""
    bias = {"small": [], "large": []}
    for _ in range(frames):
        obs, theta_p, other, other_tp = device_case(rng)
        image = renderer.render_from_pose(obs, theta_p, [(OTHER, other, other_tp)], rng=None)
        est = estimate_for(pipe.process(image, renderer.K, renderer.D, theta_p, obs, method="paper"), OTHER)
        if est is None:
            continue
        for f in est.faces:
            truth = true_corners(f.face, other, other_tp, obs, theta_p, renderer, hw)
            outward = truth - truth.mean(axis=0)
            outward /= np.linalg.norm(outward, axis=1, keepdims=True)
            signed = np.sum((f.pose.corners_px - truth) * outward, axis=1)
            bias["small" if math.sqrt(f.pose.area_px) <= SMALL_MARKER_PX else "large"].extend(signed.tolist())
    return bias


def bench_false_detections(pipe, renderer, rng, frames):
    """Device estimates per frame on frames of the arena (landmarks, walls) without any robot."""
    found = 0
    for _ in range(frames):
        obs = (rng.uniform(0.3, 3.7), rng.uniform(0.3, 2.7), rng.uniform(-math.pi, math.pi))
        theta_p = rng.uniform(-1.5, 1.5)
        image = renderer.render_from_pose(obs, theta_p, [], rng=rng)
        for method in METHODS:
            found += len(pipe.process(image, renderer.K, renderer.D, theta_p, obs, method=method).devices)
    return found / float(frames * len(METHODS))


def timing_scene(renderer):
    """2 devices and 2 diamonds (landmarks 2 and 3) in view; the devices stand in the gaps."""
    obs, theta_p = (1.65, 1.2, math.pi / 2.0), 0.0
    robots = [(2, (1.25, 2.23, 0.4), 0.0), (3, (2.05, 2.23, 2.6), 0.3)]
    image = renderer.render_from_pose(obs, theta_p, robots, rng=np.random.default_rng(7))
    return image, obs, theta_p


def far_timing_scene(renderer):
    """2 devices 2.4-2.7 m away (12-20 px markers: the pattern refinement's case), no diamond."""
    obs, theta_p = (0.6, 1.5, 0.0), 0.0
    robots = [(2, (3.0, 1.2, 2.8), 0.0), (3, (3.2, 1.75, -2.7), 0.3)]
    image = renderer.render_from_pose(obs, theta_p, robots, rng=np.random.default_rng(7))
    return image, obs, theta_p


def bench_speed(pipe, renderer, repeats, scene=timing_scene):
    image, obs, theta_p = scene(renderer)
    result = pipe.process(image, renderer.K, renderer.D, theta_p, obs)
    seen = (len(result.devices), len(result.landmarks))
    detect, pipeline = [], []
    for _ in range(repeats):
        t0 = time.thread_time()
        pipe.detect_bare(image)
        t1 = time.thread_time()
        pipe.process(image, renderer.K, renderer.D, theta_p, obs)
        t2 = time.thread_time()
        detect.append(t1 - t0)
        pipeline.append(t2 - t1)
    ratio = float(np.median(np.array(pipeline) / np.array(detect)))     # paired: robust to load drift
    return 1e3 * float(np.median(detect)), 1e3 * float(np.median(pipeline)), ratio, seen


def speed_keys(pipe, renderer, params, hw, scenario, repeats):
    """The speed keys: the pipeline as configured, and ``.roi_off`` without the region of interest."""
    detect_ms, pipeline_ms, ratio, seen = bench_speed(pipe, renderer, repeats)
    out = {"vision.detect_ms_median": detect_ms, "vision.pipeline_ms_median": pipeline_ms,
           "vision.pipeline_over_detect": ratio, "seen": seen}
    _, _, out["vision.pipeline_over_detect.far"], out["seen_far"] = bench_speed(pipe, renderer, repeats,
                                                                                far_timing_scene)
    off = VisionPipeline(without_roi(params), OBSERVER, hw, scenario)
    _, _, out["vision.pipeline_over_detect.roi_off"], _ = bench_speed(off, renderer, repeats)
    _, _, out["vision.pipeline_over_detect.far.roi_off"], _ = bench_speed(off, renderer, repeats, far_timing_scene)
    return out


def without_roi(params):
    """``params`` with every frame scanned whole: the parts of the bench on unrelated random frames."""
    return dataclasses.replace(params, roi=dataclasses.replace(params.roi, enabled=False))


def roi_part(out, params, hw, scenario, renderer, pipe, args):
    res = sequence.bench_roi(params, hw, scenario, renderer, pipe.detect_bare, np.random.default_rng(args.seed + 2000),
                             args.roi_sequences, args.roi_frames_per_sequence, args.turn_rate)
    sequence.roi_keys(out, res, median, p90)


def median(values):
    return float(np.median(values)) if values else float("nan")


def p90(values):
    return float(np.percentile(values, 90)) if values else float("nan")


def in_2sigma(nees, dof):
    return float(np.mean(np.asarray(nees) <= CHI2_2SIGMA[dof])) if nees else float("nan")


def pooled(stats, key):
    return [v for b in BINS for v in stats[b][key]]


def accuracy_keys(out, prefix, stats):
    """Per-bin medians/p90 of position and heading errors and the detection rates, plus totals."""
    for b in BINS:
        s = stats[b]
        out["%s.pos_err_median_m.%s" % (prefix, b)] = median(s["pos"])
        out["%s.pos_err_p90_m.%s" % (prefix, b)] = p90(s["pos"])
        out["%s.heading_err_median_deg.%s" % (prefix, b)] = median(s["head"])
        out["%s.heading_err_p90_deg.%s" % (prefix, b)] = p90(s["head"])
        out["%s.detect_rate.%s" % (prefix, b)] = s["found"] / float(max(s["frames"], 1))
    out["%s.heading_err_median_deg" % prefix] = median(pooled(stats, "head"))
    out["%s.heading_err_p90_deg" % prefix] = p90(pooled(stats, "head"))


def nees_keys(out, name, condition, stats, dof, worst, needed):
    """NEES-in-2-sigma per bin; ``worst`` keeps the lowest per output, ``needed`` the largest factor
    on the sigmas that would put 90 % of a bin's errors inside the 2-sigma region (sqrt of the NEES
    90 % quantile over the chi-square 95.45 % point; below 1: the model is wide enough there)."""
    for b in BINS:
        nees = stats[b]["nees"]
        value = in_2sigma(nees, dof)
        out["vision.nees_in_2sigma.%s.%s.%s" % (name, condition, b)] = value
        if math.isfinite(value):
            worst[name] = min(worst.get(name, 1.0), value)
        if len(nees) >= 5:
            factor = math.sqrt(float(np.percentile(nees, 90)) / CHI2_2SIGMA[dof])
            needed[name] = max(needed.get(name, 0.0), factor)
            needed.setdefault("by_bin", {})["%s.%s.%s" % (name, condition, b)] = round(factor, 2)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--frames", type=int, default=400, help="device frames of the default condition")
    parser.add_argument("--landmark-frames", type=int, default=250, help="landmark frames of the default condition")
    parser.add_argument("--condition-frames", type=int, default=150,
                        help="device and landmark frames of each other condition")
    parser.add_argument("--bias-frames", type=int, default=120)
    parser.add_argument("--empty-frames", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=100)
    parser.add_argument("--conditions", default=",".join(CONDITIONS))
    parser.add_argument("--only", choices=("all", "turning", "roi"), default="all",
                        help="turning: that part alone; roi: the speed keys and the ROI sequences")
    parser.add_argument("--roi-sequences", type=int, default=10, help="ROI bench: sequences of consecutive frames")
    parser.add_argument("--roi-frames-per-sequence", type=int, default=60, help="ROI bench: frames per sequence")
    parser.add_argument("--turning-frames", type=int, default=150, help="landmark and device frames, turning")
    parser.add_argument("--turn-rate", type=float, default=3.0, help="largest |platform rate|, rad/s")
    parser.add_argument("--baud", type=int, default=115200, help="rosserial link (platform.launch)")
    parser.add_argument("--host-ms", default="1,5", help="USB serial + bridge read latency range, ms")
    parser.add_argument("--delivery-ms", default="3,31", help="bridge -> aruco callback, lognormal median,p90 ms")
    parser.add_argument("--clock-ppm", type=float, default=2000.0, help="Mega clock error between time syncs")
    parser.add_argument("--image-latency-ms", type=float, default=30.0, help="image stamp to processing")
    args = parser.parse_args()
    paths = default_paths()
    scenario, hw = load_scenario(paths["scenario"]), load_robot(paths["robot"])
    params = load_params()
    cv2.setNumThreads(params.opencv_threads)      # as aruco_node (1: the speed keys are single-thread CPU)
    configured = VisionPipeline(params, OBSERVER, hw, scenario)       # the speed keys: as aruco.yaml says
    pipe = VisionPipeline(without_roi(params), OBSERVER, hw, scenario)   # unrelated random frames: full frames
    renderer = CameraRenderer(hw, scenario)
    rng = np.random.default_rng(args.seed)
    host_ms = tuple(float(v) for v in args.host_ms.split(","))
    link = turning.LinkModel(args.baud, host_ms, args.clock_ppm, args.image_latency_ms,
                             tuple(float(v) for v in args.delivery_ms.split(",")))
    if args.only == "roi":
        out = speed_keys(configured, renderer, params, hw, scenario, args.repeats)
        out.pop("seen"), out.pop("seen_far")
        roi_part(out, params, hw, scenario, renderer, pipe, args)
        with open(args.out, "w") as stream:
            json.dump(out, stream, indent=2, sort_keys=True)
        print(json.dumps(out, indent=2, sort_keys=True))
        return
    res = turning.bench_turning(pipe, renderer, np.random.default_rng(args.seed + 1000), link, params.timing,
                                args.turning_frames, args.turn_rate, landmark_case, device_case, OTHER)
    turned = {}
    turning.turning_keys(turned, res, CHI2_2SIGMA[3], median, p90)
    if args.only == "turning":
        with open(args.out, "w") as stream:
            json.dump(turned, stream, indent=2, sort_keys=True)
        print(json.dumps(turned, indent=2, sort_keys=True))
        return
    out = speed_keys(configured, renderer, params, hw, scenario, args.repeats)
    seen, seen_far = out.pop("seen"), out.pop("seen_far")
    bias = bench_corner_bias(pipe, renderer, hw, rng, args.bias_frames)
    out["vision.corner_bias_px.small"] = float(np.mean(bias["small"])) if bias["small"] else float("nan")
    out["vision.corner_bias_px.large"] = float(np.mean(bias["large"])) if bias["large"] else float("nan")
    out["vision.false_detections_per_1000_frames"] = 1000.0 * bench_false_detections(pipe, renderer, rng,
                                                                                     args.empty_frames)
    worst, needed, info = {}, {}, {"timing_scene_devices_landmarks": seen, "far_timing_scene_devices": seen_far,
                       "corner_markers": {k: len(v) // 4 for k, v in bias.items()}}
    for condition in args.conditions.split(","):
        cond_renderer, cond_hw, post = make_condition(condition, hw, scenario)
        cond_pipe = pipe if condition != "distortion" else VisionPipeline(without_roi(params), OBSERVER, cond_hw,
                                                                         scenario)
        n_dev = args.frames if condition == "default" else args.condition_frames
        n_lm = args.landmark_frames if condition == "default" else args.condition_frames
        devices = bench_devices(cond_pipe, cond_renderer, post, rng, n_dev)
        landmarks = bench_landmarks(cond_pipe, cond_renderer, post, rng, n_lm)
        for m in METHODS:
            nees_keys(out, m, condition, devices[m], 2, worst, needed)
        nees_keys(out, "landmark", condition, landmarks, 3, worst, needed)
        if condition == "default":
            for m in METHODS:
                accuracy_keys(out, "vision.%s" % m, devices[m])
                near = [v for b in BINS[:3] for v in devices[m][b]["pos"]]
                far = [v for b in BINS[3:] for v in devices[m][b]["pos"]]
                out["vision.%s.rel_pos_err_median_m.near" % m] = median(near)
                out["vision.%s.rel_pos_err_median_m.far" % m] = median(far)
            accuracy_keys(out, "vision.landmark", landmarks)
            out["vision.landmark_pos_err_median_m"] = median(pooled(landmarks, "pos"))
            out["vision.landmark_heading_err_median_deg"] = median(pooled(landmarks, "head"))
            for b in BINS:
                out["vision.device_detect_rate.%s" % b] = out["vision.paper.detect_rate.%s" % b]
                out["vision.landmark_fix_rate.%s" % b] = out["vision.landmark.detect_rate.%s" % b]
        else:
            info[condition] = {"device_detect_rate.3m": devices["paper"]["3m"]["found"] / max(
                devices["paper"]["3m"]["frames"], 1), "landmark_fix_rate.3m": landmarks["3m"]["found"] / max(
                landmarks["3m"]["frames"], 1)}
    info["sigma_factor_needed_by_bin"] = needed.pop("by_bin", {})
    for name, value in worst.items():
        out["vision.nees_in_2sigma.%s" % name] = value
        out["vision.nees_sigma_factor_needed.%s" % name] = needed.get(name, float("nan"))
    info["rejections"] = dict(pipe.counters)
    out.update(turned)
    roi_part(out, params, hw, scenario, renderer, pipe, args)
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=2, sort_keys=True)
    print(json.dumps(out, indent=2, sort_keys=True))
    print(json.dumps(info, indent=2), file=sys.stderr)


if __name__ == "__main__":
    main()
