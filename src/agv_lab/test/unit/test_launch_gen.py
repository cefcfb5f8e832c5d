"""agv_lab.launch_gen: the launch of exactly a scenario's team (any ids, any moving/static mix), the
recorder's topics and the rviz robot models from the same scenario, resolved by roslaunch's own loader."""
import os
import re
import subprocess

import yaml

from agv_common import config

from agv_lab import launch_gen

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
        scenario = config.load_scenario(os.path.join(config.scenario_dir(), name + ".yaml"))
        with open(path) as stream:
            assert stream.read() == launch_gen.team_launch_xml(scenario), (
                "%s is stale: run src/agv_lab/scripts/generate_launch --teams" % path)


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
    fixes = [x["Topic"] for x in displays if x["Class"] == "rviz/PoseWithCovariance"]
    assert fixes == ["/robot%d/aruco/landmark_poses" % i for i in (2, 5, 9, 16)]
    moving = ["/robot%d/control/tracked_robots" % r.id for r in scenario.robots if r.moving]
    assert moving and [x["Marker Topic"] for x in displays
                       if x["Class"] == "rviz/MarkerArray" and "tracked" in x["Name"]] == moving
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


def _calibration_folder(tmp_path, lab):
    """A calibration folder for the lab's robots: robot<N>.yaml with a focal length, a wheel
    radius and a marker offset of its own, scenario.yaml with landmark 1 moved 7 mm."""
    from agv_lab.calibration import io
    folder = tmp_path / "calibration"
    folder.mkdir()
    nominal = config.load_yaml(config.default_paths()["robot"])
    for k, robot in enumerate(lab["robots"]):
        d = dict(nominal, camera=dict(nominal["camera"], fx_px=600.0 + k), drive=dict(nominal["drive"]),
                 device=dict(nominal["device"], marker_offsets=io.marker_offsets_table({}, {11: [0.001] + [0.0] * 5})))
        d["drive"]["wheel_radius_m"] = nominal["drive"]["wheel_radius_m"] * 1.01
        (folder / ("robot%d.yaml" % robot["id"])).write_text(yaml.safe_dump(d))
    surveyed = yaml.safe_load(yaml.safe_dump(lab))
    surveyed["landmarks"]["items"][0]["x"] += 0.007
    (folder / "scenario.yaml").write_text(yaml.safe_dump(surveyed))
    return folder


def test_calibrated_run_gives_the_robots_the_calibrated_files_and_the_simulator_the_lab(tmp_path):
    """run_experiment --calibration: robotN/robot and /scenario (the estimators' inputs) are the
    calibration folder's; ~sim_robot and /sim/scenario (the simulator's truth) stay the lab's."""
    from agv_lab import runner
    lab_path = runner.scenario_path("imperfect_lab")
    lab = config.load_yaml(lab_path)
    folder = _calibration_folder(tmp_path, lab)
    scenario = config.load_scenario(lab_path)
    out = tmp_path / "run"
    robots_scenario, robot_configs = runner.calibrated_run_files(scenario, lab_path, str(folder), str(out))
    files = launch_gen.write_run_files(scenario, robots_scenario, str(out),
                                       {"record": False, "sim_scenario_file": lab_path}, robot_configs,
                                       config.default_paths()["robot"])
    params = yaml.safe_load(subprocess.run(["roslaunch", "--dump-params", files["experiment"]],
                                           stdout=subprocess.PIPE, universal_newlines=True, timeout=60,
                                           check=True).stdout)
    nominal = config.load_yaml(config.default_paths()["robot"])
    for k, rid in enumerate(r["id"] for r in lab["robots"]):
        assert params["/robot%d/robot/camera/fx_px" % rid] == 600.0 + k
        assert params["/robot%d/robot/drive/wheel_radius_m" % rid] == nominal["drive"]["wheel_radius_m"] * 1.01
        assert params["/robot%d/hardware/sim_robot/camera/fx_px" % rid] == nominal["camera"]["fx_px"]
        assert params["/robot%d/hardware/sim_robot/drive/wheel_radius_m" % rid] == nominal["drive"]["wheel_radius_m"]
        assert params["/robot%d/robot/device/marker_offsets/11" % rid] == [0.001] + [0.0] * 5
    assert params["/scenario/landmarks/items"][0]["x"] == lab["landmarks"]["items"][0]["x"] + 0.007
    assert params["/sim/scenario/landmarks/items"][0]["x"] == lab["landmarks"]["items"][0]["x"]
    assert params["/sim/scenario/imperfections/enabled"] is True
    assert not any(key.startswith("/scenario/imperfections") for key in params)


def test_a_calibration_folder_that_misses_a_robot_or_a_landmark_is_refused(tmp_path):
    import pytest
    from agv_lab import runner
    from agv_lab.calibration import apply
    lab_path = runner.scenario_path("imperfect_lab")
    lab = config.load_yaml(lab_path)
    folder = _calibration_folder(tmp_path, lab)
    scenario = config.load_scenario(lab_path)
    (folder / ("robot%d.yaml" % lab["robots"][-1]["id"])).unlink()
    with pytest.raises(apply.CalibrationDirError, match="robot%d.yaml" % lab["robots"][-1]["id"]):
        runner.calibrated_run_files(scenario, lab_path, str(folder), str(tmp_path / "run"))
    surveyed = yaml.safe_load((folder / "scenario.yaml").read_text())
    surveyed["landmarks"]["items"].pop()
    (folder / "scenario.yaml").write_text(yaml.safe_dump(surveyed))
    with pytest.raises(apply.CalibrationDirError, match="surveys landmarks"):
        apply.estimator_scenario(lab, str(folder))
    with pytest.raises(apply.CalibrationDirError, match="no calibration folder"):
        apply.robot_files(str(tmp_path / "nowhere"), [1])
