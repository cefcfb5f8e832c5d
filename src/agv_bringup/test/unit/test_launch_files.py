"""The launch files: the four robot includes of sim_experiment.launch match the scenario; robot.launch
resolves to the fixed node names in the robot's namespace with the right parameters (roslaunch loader, no master)."""
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest
import yaml

from agv_common import config

HERE = os.path.dirname(os.path.abspath(__file__))
LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "launch"))
WS_LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "..", "..", "launch"))


def _args(include):
    return {a.get("name"): a.get("value") for a in include.findall("arg")}


def test_sim_experiment_includes_the_scenarios_robots():
    root = ET.parse(os.path.join(LAUNCH, "sim_experiment.launch")).getroot()
    robots = [_args(i) for i in root.findall("include") if i.get("file").endswith("/robot.launch")]
    included = sorted((int(a["robot_id"]), a["moving"] == "true") for a in robots)
    scenario = config.load_scenario(config.default_paths()["scenario"])
    assert included == sorted((r.id, r.moving) for r in scenario.robots)
    assert all(a["load_scenario"] == "false" for a in robots)      # /scenario is loaded once (master.launch)


def _roslaunch(*argv):
    out = subprocess.run(["roslaunch"] + list(argv), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         universal_newlines=True, timeout=60)
    assert out.returncode == 0, out.stdout
    return out.stdout


def test_real_robot_launch_has_the_fixed_node_names():
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=2", "sim:=false").split()
    assert sorted(nodes) == sorted("/robot2/" + n for n in ("robot_state_publisher", "platform_joint_relay",
                                                            "serial_node", "aruco", "ekf", "bt", "control"))
    static = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=4", "sim:=false",
                        "moving:=false").split()
    assert "/robot4/control" not in static and "/robot4/ekf" in static


def _subtree(flat, prefix):
    """roslaunch --dump-params lists leaves (/a/b/c: v); rebuild the dict under prefix."""
    tree = {}
    for key, value in flat.items():
        if key.startswith(prefix + "/"):
            node = tree
            parts = key[len(prefix) + 1:].split("/")
            for part in parts[:-1]:
                node = node.setdefault(part, {})
            node[parts[-1]] = value
    return tree


def test_robot_launch_parameters():
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "robot.launch"), "robot_id:=3",
                                       "sim:=false", "serial_port:=/dev/ttyUSB7"))
    assert params["/robot3/robot_id"] == 3
    hw = config.robot_from_dict(_subtree(params, "/robot3/robot"))
    assert hw.body_radius_m == pytest.approx(0.20)
    assert params["/robot3/robot_state_publisher/tf_prefix"] == "robot3"
    assert params["/robot3/serial_node/port"] == "/dev/ttyUSB7"
    assert config.scenario_from_dict(_subtree(params, "/scenario")).name == "paper_experiment"
    assert params["/robot3/platform_joint_relay/joint_name"] == "platform_joint"
    assert "<robot name=\"agv\">" in params["/robot3/robot_description"]


def test_workspace_entry_point_includes_the_package_launch():
    nodes = _roslaunch("--nodes", os.path.join(WS_LAUNCH, "robot.launch"), "robot_id:=1").split()
    assert "/robot1/control" in nodes and "/robot1/serial_node" in nodes


def test_hil_robot_uses_the_firmware_for_the_platform():
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1",
                                       "hil:=true"))
    assert params["/robot1/hardware/hardware/servo"] == "external"      # sim.yaml hardware.servo
    assert params["/robot1/hardware/servo/feedback_noise_steps"] == 0   # sim.yaml's servo section untouched
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1", "hil:=true").split()
    assert "/robot1/simavr_harness" in nodes and "/robot1/serial_node" in nodes and "/robot1/hardware" in nodes


def test_the_labs_driver_launch_is_included_in_the_robots_namespace(tmp_path):
    drivers = tmp_path / "lab_drivers.launch"
    drivers.write_text('<launch><arg name="robot_id"/>'
                       '<node pkg="agv_bringup" type="platform_joint_relay" name="camera_$(arg robot_id)"/></launch>')
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=2", "sim:=false",
                       "drivers_launch:=%s" % drivers).split()
    assert "/robot2/camera_2" in nodes
    assert "/robot2/camera_2" not in _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=2",
                                                "drivers_launch:=%s" % drivers).split()     # not in the simulator


def _serial_node_args(launch_file, *argv):
    return _roslaunch("--args", "/robot1/serial_node", launch_file, "robot_id:=1", *argv).split()


@pytest.mark.parametrize("extra", [("sim:=false",), ("hil:=true",)])
def test_robot_launch_passes_the_bridge_choice_to_the_platform(extra):
    """Issue 9: serial_node picks rosserial_python when installed (auto, the default); an argument overrides."""
    args = _serial_node_args(os.path.join(LAUNCH, "robot.launch"), *extra)
    assert args[args.index("--bridge") + 1] == "auto"
    args = _serial_node_args(os.path.join(LAUNCH, "robot.launch"), "bridge:=rosserial_python", *extra)
    assert args[args.index("--bridge") + 1] == "rosserial_python"
    args = _serial_node_args(os.path.join(WS_LAUNCH, "robot.launch"), "bridge:=ours")
    assert args[args.index("--bridge") + 1] == "ours"


def test_master_launch_finds_rviz_config_in_the_package():
    args = _roslaunch("--args", "/rviz", os.path.join(LAUNCH, "master.launch"), "record:=false").split()
    config_file = args[args.index("-d") + 1]
    pkg = subprocess.run(["rospack", "find", "agv_bringup"], stdout=subprocess.PIPE, universal_newlines=True,
                         check=True).stdout.strip()
    assert config_file == os.path.join(pkg, "rviz", "agv.rviz") and os.path.isfile(config_file)
    ws_entry = os.path.join(WS_LAUNCH, "..", "rviz", "agv.rviz")          # the workspace's entry: the same file
    assert os.path.samefile(ws_entry, config_file)
    assert "Fixed Frame: map" in open(config_file).read()
