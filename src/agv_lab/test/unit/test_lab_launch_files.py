"""The lab PC's launch files: sim_experiment.launch starts the scenario's generated team (no robot written by hand),
master.launch never starts a real run by itself, finds its rviz configuration in agv_lab and names a missing
OptiTrack driver (roslaunch loader, no master)."""
import os
import subprocess
import xml.etree.ElementTree as ET

import pytest
import yaml

from agv_common import config
from agv_common.launch_check import fake_package
from agv_common.launch_check import output as _roslaunch
from agv_common.launch_check import run as _run

HERE = os.path.dirname(os.path.abspath(__file__))
LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "launch"))
WS_LAUNCH = os.path.normpath(os.path.join(HERE, "..", "..", "..", "..", "launch"))


def test_sim_experiment_takes_its_robots_from_the_generated_team():
    """No hand-written robot includes: the robots come from the scenario's generated team launch."""
    root = ET.parse(os.path.join(LAUNCH, "sim_experiment.launch")).getroot()
    assert not [i for i in root.findall("include") if i.get("file").endswith("/robot.launch")]
    assert [i for i in root.findall("include") if i.get("file") == "$(arg team)"]
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "sim_experiment.launch")).split()
    scenario = config.load_scenario(config.default_paths()["scenario"])
    assert sorted(n for n in nodes if n.endswith("/control")) == sorted(
        "/%s/control" % r.name for r in scenario.robots if r.moving)
    assert sorted(n for n in nodes if n.endswith("/ekf")) == sorted("/%s/ekf" % r.name for r in scenario.robots)


def test_rostests_of_the_experiment_use_the_generated_team():
    for name in ("short_experiment.test", "rviz_screenshot.test"):
        root = ET.parse(os.path.join(LAUNCH, "..", "test", "rostest", name)).getroot()
        assert not [i for i in root.iter("include") if i.get("file").endswith("/robot.launch")], name


def test_master_launch_finds_rviz_config_in_the_package():
    args = _roslaunch("--args", "/rviz", os.path.join(LAUNCH, "master.launch"), "record:=false").split()
    config_file = args[args.index("-d") + 1]
    pkg = subprocess.run(["rospack", "find", "agv_lab"], stdout=subprocess.PIPE, universal_newlines=True,
                         check=True).stdout.strip()
    assert config_file == os.path.join(pkg, "rviz", "agv_lab.rviz") and os.path.isfile(config_file)
    ws_entry = os.path.join(WS_LAUNCH, "..", "rviz", "agv.rviz")          # the workspace's entry: the sim's file
    assert os.path.samefile(ws_entry, os.path.join(pkg, "rviz", "agv.rviz"))
    assert "Fixed Frame: map" in open(config_file).read()


def _displays(path):
    return yaml.safe_load(open(path))["Visualization Manager"]["Displays"]


def test_lab_rviz_fits_wifi_and_changes_nothing_on_the_robots():
    """Issue 16: poses (TF), markers and paths on; camera images off by default and compressed when on;
    never aruco/debug_image (its subscriber switches the detector's debug drawing on)."""
    path = os.path.join(LAUNCH, "..", "rviz", "agv_lab.rviz")
    displays = _displays(path)
    by_class = {}
    for d in displays:
        by_class.setdefault(d["Class"], []).append(d)
    assert by_class["rviz/TF"][0]["Enabled"] and by_class["rviz/MarkerArray"][0]["Marker Topic"] == "/viz/markers"
    images = [d for d in displays if d["Class"] in ("rviz/Image", "rviz/Camera")]
    assert images and not any(d["Enabled"] for d in images)
    assert all(d["Transport Hint"] == "compressed" for d in images)
    topics = [str(v) for d in displays for k, v in d.items() if "Topic" in k]
    assert topics and not any("debug_image" in t for t in topics)
    assert not any(d["Class"] in ("rviz/InteractiveMarkers",) for d in displays)   # nothing that publishes
    fixes = sorted(d["Topic"] for d in displays if d["Class"] == "rviz/PoseWithCovariance" and d["Enabled"])
    paper = config.load_scenario(config.default_paths()["scenario"])
    assert fixes == sorted("/%s/aruco/landmark_poses" % r.name for r in paper.robots)   # landmark fixes, every robot


def test_master_launch_does_not_start_by_itself():
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "master.launch"), "rviz:=false", "record:=false").split()
    assert "/experiment" not in nodes
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "master.launch"), "rviz:=false", "record:=false",
                       "start:=true").split()
    assert "/experiment" in nodes
    sim = _roslaunch("--nodes", os.path.join(LAUNCH, "sim_experiment.launch")).split()
    assert "/experiment" in sim                                        # the simulated run still starts itself


@pytest.mark.parametrize("launch_file, argv, package, apt", [
    ("master.launch", ["rviz:=false", "record:=false", "mocap:=vrpn"], "vrpn_client_ros", "ros-noetic-vrpn-client-ros"),
])
def test_a_missing_driver_package_is_named(launch_file, argv, package, apt):
    """The driver packages are not installed here: parsing fails with the package and its apt name."""
    out = _run("--nodes", os.path.join(LAUNCH, launch_file), *argv)
    assert out.returncode != 0
    assert "not found" in out.stdout and package in out.stdout and "apt install " + apt in out.stdout


def test_vrpn_driver_parameters(tmp_path):
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "drivers", "mocap_vrpn.launch"),
                                       "server:=10.0.0.9", package_path=fake_package(tmp_path, "vrpn_client_ros")))
    assert params["/vrpn_client_node/frame_id"] == "map" and params["/vrpn_client_node/broadcast_tf"] is False
    assert params["/vrpn_client_node/server"] == "10.0.0.9"
    assert params["/vrpn_client_node/trackers"] == ["robot1", "robot2", "robot3", "robot4"]
