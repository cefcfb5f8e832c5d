"""agv_bt.closed_loop: the kinematic paper mode (controllers, trackers, trees, cameras) on the suite's
crossing at 90 degrees, over its first 30 s of 47 (the crossing happens at about 20 s)."""
import os

import py_trees
import pytest
import yaml

from agv_apf_control.params import params_from_dict
from agv_bt.closed_loop import simulate_paper
from agv_bt.params import BtParams
from agv_common.config import default_paths, load_robot, load_scenario, scenario_dir

HW = load_robot(default_paths()["robot"])
SCENARIOS = os.path.join(scenario_dir(), "scenarios")
CROSSING = load_scenario(os.path.join(SCENARIOS, "crossing_90.yaml"))
CONTROL_YAML = os.path.join(os.path.dirname(__file__), "..", "..", "..", "agv_apf_control", "config", "control.yaml")


@pytest.fixture(scope="module")
def control():
    with open(CONTROL_YAML) as stream:
        return params_from_dict(yaml.safe_load(stream), HW)


@pytest.fixture(autouse=True)
def clean_blackboard():
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


def test_robots_know_each_other_only_from_their_cameras(control):
    run = simulate_paper(CROSSING, control, BtParams(), HW, seed=1, noise_xy_m=0.01, duration_s=30.0)
    assert set(run.first_seen_s[2]) == {5} and set(run.first_seen_s[5]) == {2}   # each found the other
    assert run.seen_before_R(2, 5, control.R_m) and run.seen_before_R(5, 2, control.R_m)
    assert run.min_distance_m() > control.r_m
    py_trees.blackboard.Blackboard.clear()
    blind = simulate_paper(CROSSING, control, BtParams(), HW, seed=1, noise_xy_m=0.01, duration_s=30.0,
                           camera_range_m=0.01)                      # a camera that sees nobody
    assert blind.first_seen_s == {2: {}, 5: {}}
    assert blind.distance(2, 5).min() < control.R_m                 # unseen, they drive into each other's R
    assert not blind.seen_before_R(2, 5, control.R_m)
