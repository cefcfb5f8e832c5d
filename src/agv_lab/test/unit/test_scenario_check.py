"""run_experiment --check: one test per rule of agv_lab.scenario_check, each with a bad scenario made
in code from paper_experiment.yaml that must be rejected with a line naming the key at fault; the suite
and the paper scenario pass; the command line exits 2 with one line per problem, 0 with the plan."""
import copy
import math
import os
import subprocess
import sys

import pytest
import yaml

from agv_common import config

from agv_lab import report, runner, scenario_check

HERE = os.path.dirname(os.path.abspath(__file__))
RUN_EXPERIMENT = os.path.normpath(os.path.join(HERE, "..", "..", "scripts", "run_experiment"))


@pytest.fixture(scope="module")
def base():
    return config.load_yaml(config.default_paths()["scenario"])


@pytest.fixture(scope="module")
def hardware():
    return config.load_robot(config.default_paths()["robot"])


@pytest.fixture(scope="module")
def limits():
    d = config.load_yaml(report.default_evaluation_path())["scenario_check"]
    return scenario_check.CheckLimits.from_dict(d)


BOUNDS = config.load_yaml(report.default_evaluation_path())["done_criteria"]


def problems_of(d, hardware, limits):
    return scenario_check.check_scenario(d, hardware, limits, set(BOUNDS), BOUNDS)


def assert_rejected(d, hardware, limits, key, text=""):
    problems = problems_of(d, hardware, limits)
    assert any(p.key == key and text in p.text for p in problems), [p.line() for p in problems]
    return problems


def test_the_paper_scenario_and_every_suite_file_pass(base, hardware, limits):
    assert problems_of(base, hardware, limits) == []
    files = runner.suite_files()
    assert len(files) >= 9
    for path in files:
        d = config.load_yaml(path)
        assert problems_of(d, hardware, limits) == [], path
        assert d["scenario"] == os.path.splitext(os.path.basename(path))[0]     # results folder = file name
        assert open(path).readline().startswith("# Suite: ")                    # the header says what it stresses


def test_schema_missing_key(base, hardware, limits):
    d = copy.deepcopy(base)
    del d["robots"][1]["initial_pose"]["y"]
    assert_rejected(d, hardware, limits, "robots[1].initial_pose.y", "missing")


def test_schema_wrong_type(base, hardware, limits):
    d = copy.deepcopy(base)
    d["robots"][0]["trajectory"][0]["v_m_s"] = "fast"
    assert_rejected(d, hardware, limits, "robots[0].trajectory[0].v_m_s", "number")


def test_schema_unknown_key(base, hardware, limits):
    d = copy.deepcopy(base)
    d["robot"] = d["robots"]                      # a typo of a top-level key
    d["robots"][2]["movng"] = True                # and of a robot key
    assert_rejected(d, hardware, limits, "robot", "unknown key")
    assert_rejected(d, hardware, limits, "robots[2].movng", "unknown key")


def test_duplicate_robot_ids(base, hardware, limits):
    d = copy.deepcopy(base)
    d["robots"][3]["id"] = 2
    assert_rejected(d, hardware, limits, "robots[3].id", "already robots[1]")


def test_robot_id_beyond_marker_capacity(base, hardware, limits):
    d = copy.deepcopy(base)
    size = scenario_check.dictionary_size(d["landmarks"]["dictionary"])
    d["robots"][2]["id"] = size // hardware.ids_per_robot + 1          # its device ids pass the dictionary's end
    assert_rejected(d, hardware, limits, "robots[2].id", "capacity")
    d["robots"][2]["id"] = 0
    assert_rejected(d, hardware, limits, "robots[2].id", "capacity")


def test_team_size(base, hardware, limits):
    d = copy.deepcopy(base)
    d["robots"] = []
    assert_rejected(d, hardware, limits, "robots", "1 to %d" % limits.max_robots)


def test_marker_id_clash_between_landmark_and_device(base, hardware, limits):
    d = copy.deepcopy(base)
    d["landmarks"]["items"][4]["marker_ids"][2] = 35            # robot 4's device owns 31..40
    assert_rejected(d, hardware, limits, "landmarks.items[4].marker_ids", "device marker of robot 4")
    d = copy.deepcopy(base)
    d["landmarks"]["items"][1]["marker_ids"][0] = 501            # also on landmark 1
    assert_rejected(d, hardware, limits, "landmarks.items[1].marker_ids", "also on landmark 1")


def test_robots_overlapping_at_the_start(base, hardware, limits):
    d = copy.deepcopy(base)
    gap = 2.0 * hardware.body_radius_m + limits.start_margin_m
    x, y = d["robots"][0]["initial_pose"]["x"], d["robots"][0]["initial_pose"]["y"]
    d["robots"][3]["initial_pose"].update(x=x + 0.9 * gap, y=y)
    assert_rejected(d, hardware, limits, "robots[3].initial_pose", "closer than two body radii")


def test_robots_ending_too_close_to_keep_apart(base, hardware, limits):
    """Robots 2 and 4 of the first overtaking scenario ended 0.40 m apart (r = 0.45 m): whichever
    arrived second could not get within 5 cm of its goal without entering r."""
    from agv_apf_control.virtual_robot import VirtualRobot
    d = copy.deepcopy(base)
    scenario = config.scenario_from_dict(d)
    index = next(i for i, r in enumerate(scenario.robots) if r.moving)
    static = next(i for i, r in enumerate(scenario.robots) if not r.moving)
    x, y, _ = VirtualRobot(scenario.robots[index].trajectory).end_pose
    gap = BOUNDS["min_distance_m"] + 2.0 * BOUNDS["track_final_m"]
    d["robots"][static]["initial_pose"].update(x=x + (-0.9 if x > 2.0 else 0.9) * gap, y=y)
    assert_rejected(d, hardware, limits, "robots[%d].trajectory" % index, "cannot reach its goal")
    d["done_criteria"] = {"track_final_m": 0.0}          # its own bound, with a reason in a real file
    d["robots"][static]["initial_pose"].update(x=x + (-1.0 if x > 2.0 else 1.0) * 0.95 * gap, y=y)
    assert not [p for p in problems_of(d, hardware, limits) if "cannot reach" in p.text]


def test_start_pose_outside_the_arena(base, hardware, limits):
    d = copy.deepcopy(base)
    d["robots"][2]["initial_pose"]["x"] = d["arena"]["x_max"] - 0.5 * hardware.body_radius_m   # the body sticks out
    assert_rejected(d, hardware, limits, "robots[2].initial_pose", "outside the arena")


def test_leader_path_outside_the_arena(base, hardware, limits):
    d = copy.deepcopy(base)
    d["robots"][0]["trajectory"][0]["end"]["x"] = d["arena"]["x_max"] + 1.0
    assert_rejected(d, hardware, limits, "robots[0].trajectory[0]", "leaves the arena")
    d = copy.deepcopy(base)                                      # an arc that turns into the wall
    d["robots"][1]["trajectory"].append({"type": "arc", "start": {"x": 0.5, "y": 1.9, "theta": math.pi},
                                         "v_m_s": 0.05, "omega_rad_s": -0.1, "duration_s": 30.0})
    assert_rejected(d, hardware, limits, "robots[1].trajectory[1]", "leaves the arena")


def test_landmark_not_on_the_boundary(base, hardware, limits):
    d = copy.deepcopy(base)
    d["landmarks"]["items"][2]["y"] = d["arena"]["y_max"] - 0.3
    assert_rejected(d, hardware, limits, "landmarks.items[2]", "not on the arena's boundary")


def test_landmark_not_facing_into_the_arena(base, hardware, limits):
    d = copy.deepcopy(base)
    d["landmarks"]["items"][0]["normal_yaw"] = math.pi / 2.0     # on the +y wall but facing out
    assert_rejected(d, hardware, limits, "landmarks.items[0].normal_yaw", "away from the arena's inside")


def test_start_time_after_the_end(base, hardware, limits):
    d = copy.deepcopy(base)
    d["start_time_s"] = d["duration_s"] + 1.0
    assert_rejected(d, hardware, limits, "start_time_s")


def _run_check(path):
    return subprocess.run([sys.executable, RUN_EXPERIMENT, "--check", str(path)], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, universal_newlines=True, timeout=120)


def test_check_command_one_line_per_problem_and_exit_2(base, tmp_path):
    d = copy.deepcopy(base)
    d["robots"][3]["initial_pose"].update(x=0.55, y=1.2)          # on robot 1
    d["landmarks"]["items"][0]["normal_yaw"] = 0.0                 # facing along the wall
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(d))
    out = _run_check(path)
    assert out.returncode == runner.EXIT_INVALID, out.stdout
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("run_experiment: %s: " % path)]
    assert len(lines) == 2 and "robots[3].initial_pose" in lines[0] and "landmarks.items[0].normal_yaw" in lines[1]


def test_check_command_prints_the_plan():
    out = _run_check("six_robots")
    assert out.returncode == 0, out.stdout
    assert "robots (6: 3 moving, 3 static)" in out.stdout and "robot16" in out.stdout and "check: OK" in out.stdout
    assert len(out.stdout.splitlines()) <= 25                   # one screen
