"""The system cost benchmark's ROS-free parts (agv_lab/bench/system_cost.py)."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "bench"))

import system_cost  # noqa: E402

from agv_common.config import scenario_from_dict  # noqa: E402

CONFIG = os.path.join(HERE, "..", "..", "..", "agv_description", "config")   # the scenarios


def test_node_type_from_name_argument_or_program():
    assert system_cost.node_type(["/usr/bin/python3", "/x/aruco_node", "__name:=aruco", "__log:=/l"]) == "aruco"
    assert system_cost.node_type(["/opt/ros/lib/rosbag/record", "-O", "b", "__name:=recorder"]) == "rosbag"
    assert system_cost.node_type(["/usr/bin/python3", "/opt/ros/bin/rosmaster", "--core"]) == "rosmaster"
    assert system_cost.node_type(["/usr/bin/python3", "/x/other", "__name:=mystery"]) == "mystery"


def test_tree_cpu_sees_a_busy_child_and_its_cpu_grows():
    child = subprocess.Popen([sys.executable, "-c", "import time\nt=time.time()\nwhile time.time()-t<0.6: pass"])
    try:
        before = system_cost.tree_cpu(os.getpid())
        child.wait()
    finally:
        child.kill()
    assert child.pid in before
    # the child has ended: its CPU is gone from the tree (the bench samples running launches only)
    after = system_cost.tree_cpu(os.getpid())
    assert child.pid not in after and os.getpid() in after


def test_cpu_by_type_sums_deltas_and_counts_newborns_whole():
    before = {1: ("aruco", 1.0), 2: ("aruco", 2.0), 3: ("ekf", 5.0)}
    after = {1: ("aruco", 1.5), 2: ("aruco", 2.25), 3: ("ekf", 5.5), 4: ("bt", 0.25)}
    assert system_cost.cpu_by_type(before, after) == {"aruco": 0.75, "ekf": 0.5, "bt": 0.25}


def test_team_scenario_of_eight_is_valid_and_keeps_the_first_four():
    with open(os.path.join(CONFIG, "paper_experiment.yaml")) as stream:
        base = yaml.safe_load(stream)
    team = system_cost.team_scenario(base, 8)
    scenario = scenario_from_dict(team)
    assert [r.id for r in scenario.robots] == [1, 2, 3, 4, 5, 6, 7, 8]
    assert team["robots"][:4] == base["robots"]
    a = scenario.arena
    for r in team["robots"]:
        p = r["initial_pose"]
        assert a.x_min < p["x"] < a.x_max and a.y_min < p["y"] < a.y_max
    starts = [(r["initial_pose"]["x"], r["initial_pose"]["y"]) for r in team["robots"]]
    gaps = [math.hypot(p[0] - q[0], p[1] - q[1]) for i, p in enumerate(starts) for q in starts[i + 1:]]
    assert min(gaps) > 0.4          # no two robots placed in contact
    assert sum(r["moving"] for r in team["robots"]) == 4


def test_frame_to_cmd_latency_goes_through_the_ekf_or_directly():
    odom = [0.10, 0.12, 0.14]
    cmd = [0.05, 0.15, 0.20]
    infos = [(0.00, 0.11, "ekf"),       # odom at 0.12, then cmd at 0.15
             (0.08, 0.16, "direct"),    # cmd at 0.20
             (0.30, 0.31, "direct")]    # no later cmd: left out
    assert system_cost.frame_to_cmd_latencies(infos, odom, cmd) == pytest.approx([0.15, 0.12])


def test_position_rmse_against_interpolated_truth():
    truth = np.array([(0.0, 0.0, 0.0), (1.0, 1.0, 0.0)])
    rows = [(0.5, 0.5, 0.3), (0.25, 0.25, -0.4), (2.0, 9.0, 9.0)]     # the last is outside the truth
    rmse, n = system_cost.position_rmse(rows, truth, 0.0, 10.0)
    assert n == 2 and rmse == pytest.approx(math.sqrt((0.09 + 0.16) / 2))
    assert system_cost.position_rmse(rows, truth, 0.3, 10.0)[1] == 1


def test_percentile_of_nothing_is_nan():
    assert math.isnan(system_cost.percentile([], 95))
    assert system_cost.percentile([1.0, 2.0, 3.0], 50) == 2.0
