"""agv_bringup.launch_gen: the launch of exactly a scenario's team (any ids, any moving/static mix), the
recorder's topics and the rviz robot models from the same scenario, resolved by roslaunch's own loader."""
import os
import re
import subprocess

import yaml

from agv_common import config

from agv_bringup import launch_gen

# A team nobody hand-wrote a launch for: ids 2, 5, 9 and 16, moving 5 and 16 (not 1-2 moving / 3-4 static).
TEAM = ((2, False), (5, True), (9, False), (16, True))


def scenario_dict(team=TEAM):
    d = config.load_yaml(config.default_paths()["scenario"])
    d["scenario"] = "any_team"
    line = d["robots"][0]["trajectory"]
    d["robots"] = []
    for k, (rid, moving) in enumerate(team):
        robot = {"id": rid, "moving": moving, "initial_pose": {"x": 0.5 + 0.8 * k, "y": 1.0, "theta": 0.0}}
        if moving:
            robot["trajectory"] = line
        d["robots"].append(robot)
    return d


def test_team_launch_has_one_include_per_robot_with_its_role():
    scenario = config.scenario_from_dict(scenario_dict())
    xml = launch_gen.team_launch_xml(scenario)
    assert launch_gen.team_of_launch(xml) == list(TEAM)
    assert "robot1\"" not in xml and 'value="1"' not in xml


def test_committed_team_files_are_the_generators_output():
    for name in launch_gen.COMMITTED_TEAMS:
        path = launch_gen.team_file(name)
        scenario = config.load_scenario(os.path.join(config.default_config_dir(), name + ".yaml"))
        with open(path) as stream:
            assert stream.read() == launch_gen.team_launch_xml(scenario), (
                "%s is stale: run src/agv_bringup/scripts/generate_launch --teams" % path)


def test_record_regex_takes_exactly_the_teams_robots():
    regex = re.compile(launch_gen.record_topics_regex(config.scenario_from_dict(scenario_dict())))
    for topic in ("/robot16/ekf/odom", "/robot2/bt/active", "/vrpn_client_node/robot9/pose", "/sim/contacts"):
        assert regex.fullmatch(topic), topic
    for topic in ("/robot1/ekf/odom", "/robot3/cmd_vel", "/robot16/camera/color/image_raw", "/robot161/ekf/odom"):
        assert not regex.fullmatch(topic), topic


def test_rviz_config_has_a_model_per_robot_and_the_arena_centred():
    d = scenario_dict()
    d["arena"].update(x_max=6.0, y_max=4.0, wall_y=4.0)
    scenario = config.scenario_from_dict(d)
    with open(launch_gen.RVIZ_TEMPLATE) as stream:
        text = launch_gen.rviz_config(scenario, stream.read())
    parsed = yaml.safe_load(text)
    displays = parsed["Visualization Manager"]["Displays"]
    models = [x["TF Prefix"] for x in displays if x["Class"] == "rviz/RobotModel"]
    assert models == ["robot2", "robot5", "robot9", "robot16"]
    grid = [x for x in displays if x["Class"] == "rviz/Grid"][0]
    assert (grid["Offset"]["X"], grid["Offset"]["Y"]) == (3.0, 2.0)
    assert parsed["Visualization Manager"]["Views"]["Current"]["X"] == 3.0
    assert [x["Image Topic"] for x in displays if x["Class"] == "rviz/Image"] == ["/robot2/aruco/debug_image"]


def test_team_mismatch_names_both_teams():
    scenario = config.scenario_from_dict(scenario_dict())
    assert launch_gen.team_mismatch(scenario, [16, 9, 5, 2], [16, 5]) is None
    wrong = launch_gen.team_mismatch(scenario, [1, 2, 3, 4], [1, 2])
    assert "[1, 2, 3, 4]" in wrong and "[2, 5, 9, 16]" in wrong


def test_generated_experiment_resolves_to_exactly_the_teams_nodes(tmp_path):
    """roslaunch's loader (no master) on the generated experiment.launch: the team's nodes, its params."""
    scenario_file = tmp_path / "any_team.yaml"
    scenario_file.write_text(yaml.safe_dump(scenario_dict()))
    scenario = config.load_scenario(str(scenario_file))
    files = launch_gen.write_run_files(scenario, str(scenario_file), str(tmp_path / "run"),
                                       {"record": True, "bag": str(tmp_path / "run" / "x.bag"), "required": True,
                                        "seed": "7", "duration": 20.0})
    nodes = subprocess.run(["roslaunch", "--nodes", files["experiment"]], stdout=subprocess.PIPE,
                           universal_newlines=True, timeout=60, check=True).stdout.split()
    controls = sorted(n for n in nodes if n.endswith("/control"))
    assert controls == ["/robot16/control", "/robot5/control"]
    assert sorted(n for n in nodes if n.endswith("/ekf")) == ["/robot16/ekf", "/robot2/ekf", "/robot5/ekf",
                                                                 "/robot9/ekf"]
    assert "/sim_world" in nodes and "/recorder" in nodes and "/experiment" in nodes
    params = yaml.safe_load(subprocess.run(["roslaunch", "--dump-params", files["experiment"]],
                                           stdout=subprocess.PIPE, universal_newlines=True, timeout=60,
                                           check=True).stdout)
    assert params["/team/robots"] == [2, 5, 9, 16] and params["/team/moving"] == [5, 16]
    assert params["/robot9/hardware/hardware/seed"] == 7
    args = subprocess.run(["roslaunch", "--args", "/recorder", files["experiment"]], stdout=subprocess.PIPE,
                          universal_newlines=True, timeout=60, check=True).stdout
    assert "/robot(2|5|9|16)/" in args
