"""The latency case of agv_apf_control's kinematic bench in paper mode (issue 22): agv_bt.closed_loop.

    python3 src/agv_bt/bench/run_bench.py --out FILE.json [--seeds 5]

The paper scenario's robots 1 and 2 under their controllers with the latency conditions of
agv_apf_control's bench (3 cm / 0.03 rad pose noise, 0.3 s command delay, 0.3 s drive lag, 3 cm /
0.05 rad placement error), but knowing the other robots only from their own cameras: each moving
robot's perception tree (bt.yaml) aims its camera, a detection feeds the control's RobotTracker
(control.yaml) and the tree's. Per target policy (risk, the default, and closest, the paper's rule),
over ``--seeds`` seeds: the smallest centre distance of any pair (r = 0.45 m), the worst final position
error, and the share of (robot, seed) in which each moving robot had detected the other before they
first came within R.
"""
import argparse
import dataclasses
import json
import math
import os
import sys

import numpy as np
import py_trees
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
for package in ("agv_bt", "agv_apf_control", "agv_common"):
    sys.path.insert(0, os.path.join(HERE, "..", "..", package, "src"))

from agv_apf_control.params import params_from_dict  # noqa: E402
from agv_bt.closed_loop import simulate_paper  # noqa: E402
from agv_bt.params import load_params  # noqa: E402
from agv_common import config  # noqa: E402
from agv_common.config import package_dir  # noqa: E402

LATENCY = dict(noise_xy_m=0.03, noise_theta_rad=0.03, delay_steps=6, lag_s=0.3)   # agv_apf_control bench's


def paper_latency(scenario, control, bt, hardware, seeds):
    """(min pair distance m, worst final position error m, share of moving robots that saw the other before R)."""
    worst_d, worst_e, seen = math.inf, 0.0, []
    moving = [r.id for r in scenario.robots if r.moving]
    for seed in range(seeds):
        rng = np.random.default_rng(100 + seed)                       # as agv_apf_control's worst_case
        offsets = {i: (rng.normal(0, 0.03), rng.normal(0, 0.03), rng.normal(0, 0.05)) for i in moving}
        py_trees.blackboard.Blackboard.clear()
        run = simulate_paper(scenario, control, bt, hardware, seed=seed, initial_offsets=offsets, **LATENCY)
        worst_d = min(worst_d, run.min_distance_m())
        worst_e = max(worst_e, max(run.final_error_m(i) for i in moving))
        seen += [run.seen_before_R(a, b, control.R_m) for a in moving for b in moving if a != b]
    return worst_d, worst_e, float(np.mean(seen))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--seeds", type=int, default=5)
    args = parser.parse_args()
    paths = config.default_paths()
    scenario, hardware = config.load_scenario(paths["scenario"]), config.load_robot(paths["robot"])
    control_file = os.path.join(package_dir("agv_apf_control", os.path.join(HERE, "..", "..", "agv_apf_control")),
                                "config", "control.yaml")
    with open(control_file) as stream:
        control = params_from_dict(yaml.safe_load(stream), hardware)
    bt = load_params()
    figures = {}
    for policy in ("risk", "closest"):
        d, e, s = paper_latency(scenario, control, dataclasses.replace(bt, target_policy=policy), hardware, args.seeds)
        prefix = "bt.paper_latency.%s." % policy
        figures.update({prefix + "min_distance_min_m": d, prefix + "final_pos_err_max_m": e,
                        prefix + "seen_before_R_share": s})
    figures["bt.paper_latency.seeds"] = args.seeds
    with open(args.out, "w") as stream:
        json.dump(figures, stream, indent=1, sort_keys=True)
    print(json.dumps(figures, indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
