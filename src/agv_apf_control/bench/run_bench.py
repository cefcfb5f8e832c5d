"""Safety, accuracy and speed of agv_apf_control in the closed-loop kinematic paper experiment.

    python3 src/agv_apf_control/bench/run_bench.py --out FILE.json [--seeds 10] [--candidates vortex_yield]

Robots 1 and 2 of paper_experiment.yaml drive the unicycle (Eq. 53) under this controller at
20 Hz, with the static robots 3, 4 and each other as APF obstacles (agv_apf_control.simulation).
"clean": true poses. "noisy": 4 cm / 0.04 rad white noise on the pose the controller sees, 0.2 s
command delay, 3 cm / 0.05 rad placement error, the other robot frozen 5 s of every 10 s (camera
on the landmarks), over ``--seeds`` seeds (worst case reported). "latency": as noisy with 3 cm / 0.03 rad noise,
but a 0.3 s first-order drive lag and a 0.3 s command delay. "gain1": the same clean run with
the potential of Eq. 52 unscaled (apf_gain 1), showing why the default scales it. Distances are
centre to centre over the whole run (r = 0.45 m); final errors at duration_s against the virtual
robot's end pose. "linkcut": the latency conditions (seed 3, no periodic blindness) with robots 1
and 2 getting no report of each other for 5 / 5.85 / 6.7 s from 19 / 20 / 21 / 22 / 22.5 s after
the start (issue 10's WiFi cut mid-encounter), 15 cuts, smallest pair 1-2 distance and worst final
error; "linkcut_nogrowth" the same with stale_growth_m_s 0 (every report used as if current).
Speed: median wall time of one Controller.step with 3 obstacles.

"random" (issue 15): ``--cases`` seeded random cases (agv_apf_control.random_cases, seed
``--seed``: 2-6 moving robots, 0-4 static robots in their paths) with the default avoidance and
with the pure paper field (avoidance paper, approach limit off); the other candidates
(``CANDIDATES``) on the first ``--compare-cases`` of them, for the README's comparison table.
A case succeeds when every robot reaches its goal (5 cm) within 2 x its longest straight-path time
+ 30 s with no pair closer than r and no robot centre closer than the body radius (0.20 m) to the
area's walls; the time ratio is a robot's arrival time over its straight time. Failures are counted
by kind (pair, wall, goal) and the failed case indices listed.
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))
sys.path.insert(0, os.path.join(HERE, "..", "..", "agv_common", "src"))

from agv_common import config  # noqa: E402

from agv_apf_control import random_cases  # noqa: E402
from agv_apf_control.controller import Controller  # noqa: E402
from agv_apf_control.obstacles import robot_obstacles  # noqa: E402
from agv_apf_control.params import params_from_dict  # noqa: E402
from agv_apf_control.simulation import simulate  # noqa: E402
from agv_apf_control.virtual_robot import VirtualRobot  # noqa: E402


def summary(result):
    """(min distance m, worst final position error m, worst final heading error deg, max tracking error m)."""
    finals = [result.final_error(i) for i in result.poses]
    tracking = max(float(np.hypot(*(result.poses[i][:, :2] - result.virtual[i][:, :2]).T).max()) for i in result.poses)
    return (result.min_distance_m(), max(f[0] for f in finals), math.degrees(max(f[1] for f in finals)), tracking)


NOISY = dict(noise_xy_m=0.04, noise_theta_rad=0.04, delay_steps=4, blind_s=5.0, seen_s=5.0)
LATENCY = dict(noise_xy_m=0.03, noise_theta_rad=0.03, delay_steps=6, lag_s=0.3, blind_s=5.0, seen_s=5.0)
CUT = dict(noise_xy_m=0.03, noise_theta_rad=0.03, delay_steps=6, lag_s=0.3)
CUT_STARTS_S = (19.0, 20.0, 21.0, 22.0, 22.5)     # after the start signal, s
CUT_DURATIONS_S = (5.0, 5.85, 6.7)                # the 5 s cut plus a rejoin of 0-1.7 s, s


def worst_case(scenario, params, seeds, conditions):
    worst_d, worst_e = math.inf, 0.0
    for seed in range(seeds):
        rng = np.random.default_rng(100 + seed)
        offsets = {i: (rng.normal(0, 0.03), rng.normal(0, 0.03), rng.normal(0, 0.05)) for i in (1, 2)}
        d, e, _, _ = summary(simulate(scenario, params, seed=seed, initial_offsets=offsets, **conditions))
        worst_d, worst_e = min(worst_d, d), max(worst_e, e)
    return worst_d, worst_e


def link_cut(scenario, params):
    """(smallest pair 1-2 distance m, worst final position error m) over the 15 link cuts."""
    worst_d, worst_e = math.inf, 0.0
    for since_start_s in CUT_STARTS_S:
        for duration_s in CUT_DURATIONS_S:
            a = scenario.start_time_s + since_start_s
            withheld = ((a, a + duration_s, 1, 2), (a, a + duration_s, 2, 1))
            result = simulate(scenario, params, seed=3, withheld=withheld, **CUT)
            pair = float(np.hypot(*(result.poses[1][:, :2] - result.poses[2][:, :2]).T).min())
            worst_d = min(worst_d, pair)
            worst_e = max(worst_e, max(result.final_error(i)[0] for i in result.poses))
    return worst_d, worst_e


#: Candidates of the comparison: name -> parameter overrides of control.yaml.
CANDIDATES = {
    "paper": dict(avoidance="paper", approach_rate_per_s=0.0),      # Eqs. 50-52 alone
    "paper_limit": dict(avoidance="paper"),                          # + the approach limit
    "vortex": dict(avoidance="vortex"),
    "stall": dict(avoidance="stall"),
    "yield": dict(avoidance="yield"),
    "vortex_yield": dict(avoidance="vortex_yield"),
}


def random_figures(params, seed, cases):
    """(success rate, worst min pair distance m, worst wall distance m, time ratios of the robots of
    successful cases, failure counts by kind: pair / wall / goal, failed case indices)."""
    successes, worst, wall, ratios, kinds, failed = 0, math.inf, math.inf, [], {"pair": 0, "wall": 0, "goal": 0}, []
    for index in range(cases):
        outcome = random_cases.run(random_cases.generate(seed, index), params)
        successes += outcome.success
        worst = min(worst, outcome.min_distance_m)
        wall = min(wall, outcome.min_wall_distance_m)
        if outcome.success:
            ratios += list(outcome.time_ratios.values())
        else:
            failed.append(index)
        for kind in outcome.failures:
            kinds[kind] += 1
    return successes / cases, worst, wall, ratios, kinds, failed


def random_benchmark(control, hardware, seed, cases, compare_cases, candidates=None):
    """``candidates``: names of CANDIDATES to run (None: all); the default avoidance always runs."""
    default = control["avoidance"]
    figures = {}
    for name, overrides in CANDIDATES.items():
        n = cases if name in (default, "paper") else compare_cases
        if n <= 0 or (candidates is not None and name not in candidates and name != default):
            continue
        rate, worst, wall, ratios, kinds, failed = random_figures(
            params_from_dict(dict(control, **overrides), hardware), seed, n)
        prefix = "control.random.%s." % name
        print("random %s: failed cases %s" % (name, failed), file=sys.stderr, flush=True)
        figures.update({prefix + "success_rate": rate, prefix + "min_pair_distance_m": worst,
                        prefix + "min_wall_distance_m": wall, prefix + "cases": n,
                        **{prefix + "failures_" + kind: count for kind, count in kinds.items()},
                        prefix + "median_time_ratio": float(np.median(ratios)) if ratios else math.nan,
                        prefix + "p90_time_ratio": float(np.percentile(ratios, 90)) if ratios else math.nan})
    mine = "control.random.%s." % default
    figures.update({"control.random.success_rate": figures[mine + "success_rate"],
                    "control.random.min_pair_distance_m": figures[mine + "min_pair_distance_m"],
                    "control.random.min_wall_distance_m": figures[mine + "min_wall_distance_m"],
                    "control.random.median_time_ratio": figures[mine + "median_time_ratio"],
                    "control.random.p90_time_ratio": figures[mine + "p90_time_ratio"],
                    "control.random.cases": cases})
    if "control.random.paper.success_rate" in figures:
        figures["control.random.paper_success_rate"] = figures["control.random.paper.success_rate"]
    return figures


def step_time_us(scenario, params, repeats=2000):
    spec = scenario.robot(1)
    controller = Controller(params, VirtualRobot(spec.trajectory))
    obstacles = robot_obstacles({2: (1.9, 1.7), 3: (2.7, 2.1), 4: (1.3, 1.0)}, params.r_m, params.R_m)
    samples = []
    for k in range(repeats):
        start = time.perf_counter()
        controller.step((1.5, 1.4, 0.1), 0.01 * k, obstacles)
        samples.append(time.perf_counter() - start)
    return float(np.median(samples)) * 1e6


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1, help="random benchmark seed")
    parser.add_argument("--cases", type=int, default=300, help="random cases of the default and the paper field")
    parser.add_argument("--compare-cases", type=int, default=60, help="random cases of the other candidates")
    parser.add_argument("--candidates", default=None,
                        help="comma-separated candidates of the random benchmark to run (default: all of %s; "
                             "the default avoidance always runs)" % ", ".join(CANDIDATES))
    args = parser.parse_args()
    candidates = None if args.candidates is None else set(args.candidates.split(","))
    unknown = sorted((candidates or set()) - set(CANDIDATES))
    if unknown:
        parser.error("unknown candidates %s (known: %s)" % (", ".join(unknown), ", ".join(CANDIDATES)))
    paths = config.default_paths()
    scenario, hardware = config.load_scenario(paths["scenario"]), config.load_robot(paths["robot"])
    with open(os.path.join(HERE, "..", "config", "control.yaml")) as stream:
        control = yaml.safe_load(stream)
    params = params_from_dict(control, hardware)
    d, e, h, tracking = summary(simulate(scenario, params))
    nd, ne = worst_case(scenario, params, args.seeds, NOISY)
    ld, le = worst_case(scenario, params, args.seeds, LATENCY)
    gd, ge, _, _ = summary(simulate(scenario, params_from_dict(dict(control, apf_gain=1.0), hardware)))
    cd, ce = link_cut(scenario, params)
    cd0, ce0 = link_cut(scenario, params_from_dict(dict(control, stale_growth_m_s=0.0), hardware))
    figures = {
        "control.clean_min_distance_m": d, "control.clean_final_pos_err_max_m": e,
        "control.clean_final_heading_err_max_deg": h, "control.clean_max_tracking_err_m": tracking,
        "control.noisy_min_distance_min_m": nd, "control.noisy_final_pos_err_max_m": ne,
        "control.latency_min_distance_min_m": ld, "control.latency_final_pos_err_max_m": le,
        "control.gain1_min_distance_m": gd, "control.gain1_final_pos_err_max_m": ge,
        "control.linkcut_pair_min_distance_min_m": cd, "control.linkcut_final_pos_err_max_m": ce,
        "control.linkcut_nogrowth_pair_min_distance_min_m": cd0, "control.linkcut_nogrowth_final_pos_err_max_m": ce0,
        "control.step_us_median": step_time_us(scenario, params),
    }
    figures.update(random_benchmark(control, hardware, args.seed, args.cases, args.compare_cases, candidates))
    with open(args.out, "w") as stream:
        json.dump(figures, stream, indent=1, sort_keys=True)
    print(json.dumps(figures, indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
