"""Region-of-interest detection against full-frame detection on the same consecutive frames.

Part of agv_aruco's bench (``run_bench.py``; ``--only roi`` runs this part alone). Each sequence is
``--roi-frames-per-sequence`` consecutive frames at the camera's rate (robot.yaml, 15 Hz) rendered by
agv_sim.render: the observing robot (1) turns on the spot at up to 0.3 rad/s while its platform sweeps
+-0.8 rad sinusoidally about the first other robot's initial bearing (peak rate 0.3-1 x ``--turn-rate``,
3 rad/s), the other robots (2-4) drive at
0.1-0.3 m/s on circles through the arena with their platforms turning; the diamonds on the walls are
in view part of the time. Every frame runs through two pipelines of the same parameters, one with
``roi.enabled`` (its state carried from frame to frame) and one without, and through the bare
detection, interleaved; the observer's true pose is the EKF pose (as in the rest of the bench).

Keys (``vision.roi.*``; ``<mode>`` = ``roi`` | ``full``):
- ``device_detect_rate.<mode>``: device estimates / (robot, frame) pairs with the other robot's
  device centre in the image 0.3-3 m away; ``landmark_fix_rate.<mode>``: fixes / frames with a
  diamond's four inner corners in the image 0.3-3 m away;
- ``device_pos_err_{median,p90}_m.<mode>``, ``fix_pos_err_{median,p90}_m.<mode>``: errors of those;
- ``markers_missed``: markers the full-frame scan found and the ROI pipeline did not, per full-frame
  marker; ``corner_max_diff_px``: the largest difference of one corner found by both (0 = identical),
  ``markers_differing``: markers found by both with a corner more than 1e-6 px apart, per full-frame
  marker (OpenCV keeps one of several candidate contours of a marker; with other pixels around it may
  keep another, whose sub-pixel corners end a few thousandths of a pixel away);
- ``pipeline_over_detect.<mode>.{median,p90}``: per frame, the pipeline's CPU time over the bare
  single-thread detection's on that frame (paired; ``time.thread_time``: this thread's CPU, robust to a
  loaded machine, the unit of issue 18); ``mean_cost_over_detect.<mode>``: their sums' ratio;
  ``detect_ms_mean``: the bare detection's mean CPU per frame;
- ``full_scan_fraction``, ``fallback_fraction``: frames of the ROI pipeline scanned whole (prior
  missing or every ``roi.full_scan_every``) and scanned whole after a crop lost a marker;
  ``fallback_recovered_fraction``: frames where that full scan found a lost marker again.
"""
import dataclasses
import math
import time

import numpy as np

from agv_common.device import T_base_camera, T_base_face, device_faces
from agv_common.angles import angle_diff
from agv_common.transforms import T_from_pose2d, inv_T, relative2d

from agv_aruco.pipeline import VisionPipeline, estimate_for

OBSERVER = 1
OTHERS = (2, 3, 4)
MODES = ("roi", "full")


def _in_view(T_cam_map, point_map, K, shape, max_dist=3.0):
    p = T_cam_map @ np.append(point_map, 1.0)
    if not 0.3 <= p[2] <= max_dist:
        return False
    u, v = K[0, 0] * p[0] / p[2] + K[0, 2], K[1, 1] * p[1] / p[2] + K[1, 2]
    return 0.0 <= u < shape[1] and 0.0 <= v < shape[0]


def sequence_states(rng, frames, rate_hz, max_turn_rate, arena):
    """[(observer pose, observer theta_p, [(id, pose, theta_p)])] of one sequence."""
    dt = 1.0 / rate_hz
    obs = np.array([rng.uniform(0.8, 3.2), rng.uniform(0.8, 2.2), rng.uniform(-math.pi, math.pi)])
    spin = rng.uniform(-0.3, 0.3)
    amp = 0.8
    omega = rng.uniform(0.3, 1.0) * max_turn_rate / amp       # peak platform rate amp * omega
    phase = rng.uniform(0.0, 2.0 * math.pi)
    others = []
    for rid in OTHERS:
        others.append([rid, np.array([rng.uniform(0.4, 3.6), rng.uniform(0.4, 2.6), rng.uniform(-math.pi, math.pi)]),
                       rng.uniform(0.1, 0.3), rng.uniform(-0.4, 0.4), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)])
    first = others[0][1]        # the sweep is centred on the first other robot's bearing at the start
    centre = angle_diff(math.atan2(first[1] - obs[1], first[0] - obs[0]), obs[2])
    out = []
    for k in range(frames):
        t = k * dt
        theta_p = max(-1.5, min(1.5, centre + amp * math.sin(omega * t + phase)))   # the servo's range
        robots = []
        for o in others:
            rid, pose, v, w, tp, tp_rate = o
            pose[0] += v * math.cos(pose[2]) * dt
            pose[1] += v * math.sin(pose[2]) * dt
            pose[2] += w * dt
            # turn back into the arena at its walls
            cx, cy = 0.5 * (arena.x_min + arena.x_max), 0.5 * (arena.y_min + arena.y_max)
            if not (abs(pose[0] - cx) < cx - arena.x_min - 0.3 and abs(pose[1] - cy) < cy - arena.y_min - 0.3):
                pose[2] = math.atan2(cy - pose[1], cx - pose[0])
            o[4] = max(-1.5, min(1.5, tp + tp_rate * dt))
            if abs(o[4]) >= 1.5:
                o[5] = -tp_rate
            robots.append((rid, tuple(float(x) for x in pose), float(o[4])))
        pose = (float(obs[0]), float(obs[1]), float(obs[2] + spin * t))
        # keep the observer out of the others' bodies: the others that come closer than 0.4 m are not drawn
        robots = [r for r in robots if math.hypot(r[1][0] - pose[0], r[1][1] - pose[1]) > 0.4]
        out.append((pose, theta_p, robots))
    return out


def bench_roi(params, hw, scenario, renderer, detect_bare, rng, sequences, frames_per_sequence, max_turn_rate):
    """The ROI pipeline and the full-frame one on the same sequences (module docstring): the raw tallies."""
    on = dataclasses.replace(params, roi=dataclasses.replace(params.roi, enabled=True))
    off = dataclasses.replace(params, roi=dataclasses.replace(params.roi, enabled=False))
    K, D = renderer.K, renderer.D
    res = {m: {"dev_err": [], "fix_err": [], "devices": 0, "fixes": 0, "ratio": [], "time": 0.0} for m in MODES}
    res.update(device_cases=0, fix_cases=0, markers_full=0, markers_missed=0, markers_differing=0, corner_diff=0.0,
               detect_time=0.0,
               frames=0, scans={})
    for _ in range(sequences):
        pipes = {"roi": VisionPipeline(on, OBSERVER, hw, scenario), "full": VisionPipeline(off, OBSERVER, hw, scenario)}
        t0 = 100.0 + rng.uniform(0.0, 10.0)
        for k, (pose, theta_p, robots) in enumerate(sequence_states(rng, frames_per_sequence, hw.camera.rate_hz,
                                                                    max_turn_rate, scenario.arena)):
            image = renderer.render_from_pose(pose, theta_p, robots, rng=rng)
            stamp = t0 + k / hw.camera.rate_hz
            T_cam_map = inv_T(T_from_pose2d(pose) @ T_base_camera(theta_p, hw))
            t_a = time.thread_time()
            detect_bare(image)
            t_b = time.thread_time()
            detect_s = t_b - t_a
            results = {}
            for mode in MODES:          # interleaved on the same frame
                t_a = time.thread_time()
                results[mode] = pipes[mode].process(image, K, D, theta_p, pose, stamp_s=stamp)
                dt = time.thread_time() - t_a
                res[mode]["ratio"].append(dt / detect_s)
                res[mode]["time"] += dt
            res["detect_time"] += detect_s
            res["frames"] += 1
            for rid, other, other_tp in robots:
                T_map_other = T_from_pose2d(other)
                centre = np.mean([(T_map_other @ T_base_face(f, other_tp, hw))[:3, 3] for f in device_faces(rid, hw)],
                                 axis=0)
                if not _in_view(T_cam_map, centre, K, image.shape):
                    continue
                res["device_cases"] += 1
                truth = relative2d(pose, other)
                for mode in MODES:
                    est = estimate_for(results[mode], rid)
                    if est is not None:
                        res[mode]["devices"] += 1
                        res[mode]["dev_err"].append(math.hypot(est.relative[0] - truth[0], est.relative[1] - truth[1]))
            for lm in scenario.landmarks.items:
                inner = _landmark_inner_map(lm, scenario.landmarks)
                if not all(_in_view(T_cam_map, p, K, image.shape) for p in inner):
                    continue
                res["fix_cases"] += 1
                for mode in MODES:
                    for est in results[mode].landmarks:
                        if est.landmark_id == lm.id:
                            res[mode]["fixes"] += 1
                            res[mode]["fix_err"].append(math.hypot(est.robot_pose[0] - pose[0],
                                                                   est.robot_pose[1] - pose[1]))
            full = dict(zip(results["full"].marker_ids, results["full"].marker_corners))
            roi = dict(zip(results["roi"].marker_ids, results["roi"].marker_corners))
            res["markers_full"] += len(full)
            res["markers_missed"] += len(set(full) - set(roi))
            for m in set(full) & set(roi):
                diff = float(np.abs(full[m] - roi[m]).max())
                res["corner_diff"] = max(res["corner_diff"], diff)
                res["markers_differing"] += int(diff > 1e-6)
        for scan, n in pipes["roi"].scans.items():
            res["scans"][scan] = res["scans"].get(scan, 0) + n
    return res


def _landmark_inner_map(landmark, landmarks):
    from agv_common.device import T_map_landmark, diamond_inner_corners_local
    local = diamond_inner_corners_local(landmarks)
    T = T_map_landmark(landmark)
    return [(T @ np.append(p, 1.0))[:3] for p in local]


def roi_keys(out, res, median, p90):
    for mode in MODES:
        r = res[mode]
        out["vision.roi.device_detect_rate.%s" % mode] = r["devices"] / float(max(res["device_cases"], 1))
        out["vision.roi.landmark_fix_rate.%s" % mode] = r["fixes"] / float(max(res["fix_cases"], 1))
        out["vision.roi.device_pos_err_median_m.%s" % mode] = median(r["dev_err"])
        out["vision.roi.device_pos_err_p90_m.%s" % mode] = p90(r["dev_err"])
        out["vision.roi.fix_pos_err_median_m.%s" % mode] = median(r["fix_err"])
        out["vision.roi.fix_pos_err_p90_m.%s" % mode] = p90(r["fix_err"])
        out["vision.roi.pipeline_over_detect.%s.median" % mode] = median(r["ratio"])
        out["vision.roi.pipeline_over_detect.%s.p90" % mode] = p90(r["ratio"])
        out["vision.roi.mean_cost_over_detect.%s" % mode] = r["time"] / max(res["detect_time"], 1e-12)
    out["vision.roi.markers_missed"] = res["markers_missed"] / float(max(res["markers_full"], 1))
    out["vision.roi.corner_max_diff_px"] = res["corner_diff"]
    out["vision.roi.markers_differing"] = res["markers_differing"] / float(max(res["markers_full"], 1))
    frames = float(max(res["frames"], 1))
    out["vision.roi.full_scan_fraction"] = res["scans"].get("full", 0) / frames
    out["vision.roi.fallback_fraction"] = res["scans"].get("fallback", 0) / frames
    out["vision.roi.fallback_recovered_fraction"] = res["scans"].get("fallback_recovered", 0) / frames
    out["vision.roi.frames"] = res["frames"]
    out["vision.roi.device_cases"] = res["device_cases"]
    out["vision.roi.fix_cases"] = res["fix_cases"]
    out["vision.roi.detect_ms_mean"] = 1e3 * res["detect_time"] / frames
