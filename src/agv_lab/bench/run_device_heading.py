#!/usr/bin/env python3
"""agv_lab bench part ``device_heading``: the device calibration and the detector's device heading
in process, on rendered frames (no ROS, no experiment lock; about 2 minutes).

The lab of ``--scenario`` (default imperfect_lab_calibration: its imperfections block and seed; the
camera intrinsics and distortion left exact, the intrinsics tool is measured on its own): robot
``--target``'s device is seen by robot ``--observer``, whose camera carries the lab's mount and servo
zero errors. Two sets of frames:

1. calibration views, as the end-to-end session records them (calibration_sim.device_views: 0.45
   and 0.6 m, every 30 deg, the target's platform at -0.9, 0, 0.9 rad and its true servo zero), fed
   to the device calibration core (agv_lab.calibration.device_markers) with the observer's exact
   chain: each marker's recovered pose against the injected one;
2. detection views (0.6-1.5 m, every 20 deg, random platform angles of both robots), run through
   agv_aruco's VisionPipeline (paper and rigid methods) with the detector knowing
   - ``perfect``: the perfect lab (imperfections off), nominal files;
   - ``nominal``: the imperfect lab, nominal files;
   - ``exact``: the imperfect lab, the observer's true chain and the target's true marker placement;
   - ``calibrated``: the imperfect lab, the observer's true chain and the recovered placement.

Keys (flat JSON, --out), ``calib.device_heading.``: ``marker_pos_err_{median,max}_m``,
``hexagon_heading_rot_err_{median,max}_rad`` (each hexagon marker's recovered rotation about its
face's vertical, what Eq. 18 reads), ``servo_zero_err_rad``, and per variant and method
``<variant>.<method>.heading_err_{median,p90}_rad``, ``.xy_err_{median,p90}_m``, ``.detections``.
"""
import argparse
import dataclasses
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "unit"))

import calibration_sim as sim  # noqa: E402

from agv_common import config, device  # noqa: E402

from agv_sim import imperfections  # noqa: E402

from agv_lab import runner  # noqa: E402

EXACT_CAMERA = dict(distortion_mean=[0.0] * 5, distortion_std=[0.0] * 5, focal_std_frac=0.0,
                    principal_point_std_px=0.0, landmark_xyz_std_m=0.0, landmark_yaw_std_rad=0.0)
TARGET_POSE = (2.0, 1.5, 0.3)
DETECTION_DISTANCES = (0.6, 0.9, 1.2, 1.5)
DETECTION_BEARINGS = tuple(np.radians(np.arange(0.0, 360.0, 20.0)))


def lab_block(scenario_dict, seed=None):
    """The scenario's imperfections block with the camera's intrinsics exact (its seed, or ``seed``)."""
    block = dict(scenario_dict["imperfections"])
    block["spreads"] = dict(block.get("spreads") or {}, **EXACT_CAMERA)
    if seed is not None:
        block["seed"] = int(seed)
    return imperfections.imperfections_from_scenario({"imperfections": block})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="bench JSON")
    ap.add_argument("--scenario", default="imperfect_lab_calibration", help="an imperfect-lab scenario (name or YAML)")
    ap.add_argument("--observer", type=int, default=5)
    ap.add_argument("--target", type=int, default=2)
    ap.add_argument("--lab-seed", type=int, default=None, help="the imperfections' seed (default: the scenario's)")
    args = ap.parse_args(argv)
    path = runner.scenario_path(args.scenario)
    raw = config.load_yaml(path)
    scenario = config.scenario_from_dict(raw)
    block = lab_block(raw, args.lab_seed)
    obs_truth = imperfections.draw_robot(block, args.observer, sim.HW)
    tgt_truth = imperfections.draw_robot(block, args.target, sim.HW)
    prefix = "calib.device_heading."
    out = {prefix + "lab_seed": block.seed}
    offsets, zero = sim.calibrated_offsets(block, args.target, TARGET_POSE, args.observer, scenario)
    rows = sim.marker_pose_errors(offsets, tgt_truth.hardware, args.target)
    for mid, part, pos, rot in rows:
        print("marker %d (%s): position %.2f mm, rotation about the vertical %.2f deg off" % (
            mid, part, 1000 * pos, math.degrees(rot)))
    pos = [r[2] for r in rows]
    rot = [abs(r[3]) for r in rows if r[1] == device.HEXAGON]
    out.update({prefix + "marker_pos_err_median_m": float(np.median(pos)), prefix + "marker_pos_err_max_m": max(pos),
                prefix + "hexagon_heading_rot_err_median_rad": float(np.median(rot)),
                prefix + "hexagon_heading_rot_err_max_rad": max(rot), prefix + "markers_calibrated": len(rows),
                prefix + "servo_zero_err_rad": (zero.zero_offset_rad - tgt_truth.servo_zero_rad) if zero else None})
    chain = sim.exact_chain(obs_truth)
    detectors = {"perfect": sim.HW, "nominal": sim.HW,
                 "exact": dataclasses.replace(chain, marker_offsets=tgt_truth.hardware.marker_offsets),
                 "calibrated": dataclasses.replace(chain, marker_offsets=tuple((m.marker_id, m.offset)
                                                                              for m in offsets))}
    views = {name: sim.device_detection_views(b, args.target, TARGET_POSE, DETECTION_DISTANCES, DETECTION_BEARINGS,
                                              args.observer, scenario)
             for name, b in (("perfect", imperfections.Imperfections()), ("imperfect", block))}
    for variant, hw in detectors.items():
        frames = views["perfect" if variant == "perfect" else "imperfect"]
        for method in ("paper", "rigid"):
            heading, xy = sim.device_estimate_errors(frames, hw, args.target, method, args.observer, scenario)
            key = "%s%s.%s." % (prefix, variant, method)
            out.update({key + "heading_err_median_rad": float(np.median(heading)),
                        key + "heading_err_p90_rad": float(np.percentile(heading, 90)),
                        key + "xy_err_median_m": float(np.median(xy)),
                        key + "xy_err_p90_m": float(np.percentile(xy, 90)),
                        key + "detections": int(len(xy))})
            print("%-10s %-5s heading median %.2f p90 %.2f deg, xy median %.1f p90 %.1f mm (%d)" % (
                variant, method, math.degrees(np.median(heading)), math.degrees(np.percentile(heading, 90)),
                1000 * np.median(xy), 1000 * np.percentile(xy, 90), len(xy)))
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
