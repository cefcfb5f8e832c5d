"""The robot-side launch files: robot.launch resolves to the fixed node names in the robot's namespace with the right
parameters, and its driver includes pass the documented arguments (roslaunch loader, no master)."""
import os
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


def _args(include):
    return {a.get("name"): a.get("value") for a in include.findall("arg")}


def test_real_robot_launch_has_the_fixed_node_names():
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=2", "sim:=false",
                       "camera:=none").split()
    assert sorted(nodes) == sorted("/robot2/" + n for n in ("robot_state_publisher",
                                                            "serial_node", "aruco", "ekf", "bt", "control",
                                                            "driver_watchdog"))
    static = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=4", "sim:=false",
                        "moving:=false", "camera:=none").split()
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
                                       "sim:=false", "camera:=none", "serial_port:=/dev/ttyUSB7"))
    assert params["/robot3/robot_id"] == 3
    hw = config.robot_from_dict(_subtree(params, "/robot3/robot"))
    assert hw.body_radius_m == pytest.approx(0.20)
    assert params["/robot3/robot_state_publisher/tf_prefix"] == "robot3"
    assert params["/robot3/serial_node/port"] == "/dev/ttyUSB7"
    assert not any(key.startswith("/scenario") for key in params)      # robots never write /scenario
    assert "<robot name=\"agv\">" in params["/robot3/robot_description"]


def test_workspace_entry_point_includes_the_package_launch():
    nodes = _roslaunch("--nodes", os.path.join(WS_LAUNCH, "robot.launch"), "robot_id:=1", "camera:=none").split()
    assert "/robot1/control" in nodes and "/robot1/serial_node" in nodes


def test_hil_robot_uses_the_firmware_for_the_platform():
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1",
                                       "sim:=true", "hil:=true"))
    assert params["/robot1/hardware/hardware/servo"] == "external"      # sim.yaml hardware.servo
    assert params["/robot1/hardware/servo/feedback_noise_steps"] == 0   # sim.yaml's servo section untouched
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1", "sim:=true", "hil:=true").split()
    assert "/robot1/simavr_harness" in nodes and "/robot1/serial_node" in nodes and "/robot1/hardware" in nodes


def test_the_labs_driver_launch_is_included_in_the_robots_namespace(tmp_path):
    drivers = tmp_path / "lab_drivers.launch"
    drivers.write_text('<launch><arg name="robot_id"/>'
                       '<node pkg="agv_bringup" type="base_adapter" name="camera_$(arg robot_id)"/></launch>')
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=2", "sim:=false", "camera:=none",
                       "drivers_launch:=%s" % drivers).split()
    assert "/robot2/camera_2" in nodes
    assert "/robot2/camera_2" not in _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=2",
                                                "sim:=true", "drivers_launch:=%s" % drivers).split()  # not simulated


def _serial_node_args(launch_file, *argv):
    return _roslaunch("--args", "/robot1/serial_node", launch_file, "robot_id:=1", *argv).split()


@pytest.mark.parametrize("extra", [("sim:=false", "camera:=none"), ("sim:=true", "hil:=true")])
def test_robot_launch_passes_the_bridge_choice_to_the_platform(extra):
    """Issue 9: serial_node picks rosserial_python when installed (auto, the default); an argument overrides."""
    args = _serial_node_args(os.path.join(LAUNCH, "robot.launch"), *extra)
    assert args[args.index("--bridge") + 1] == "auto"
    args = _serial_node_args(os.path.join(LAUNCH, "robot.launch"), "bridge:=rosserial_python", *extra)
    assert args[args.index("--bridge") + 1] == "rosserial_python"
    args = _serial_node_args(os.path.join(WS_LAUNCH, "robot.launch"), "bridge:=ours", "camera:=none")
    assert args[args.index("--bridge") + 1] == "ours"


# ----------------------------------------------------------------------------- issue 16: real robots

def test_robot_launch_has_no_silent_simulator_default():
    out = _run("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1")
    assert out.returncode != 0 and "sim" in out.stdout
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1",
                                       "sim:=false", "camera:=none", "load_scenario:=true"))
    assert not any(key.startswith("/scenario") for key in params)      # even when asked: a robot never writes it
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1",
                                       "sim:=true", "load_scenario:=true"))
    assert config.scenario_from_dict(_subtree(params, "/scenario")).name == "paper_experiment"   # a lone sim robot


@pytest.mark.parametrize("launch_file, argv, package, apt", [
    ("robot.launch", ["robot_id:=1", "sim:=false"], "realsense2_camera", "ros-noetic-realsense2-camera"),
    ("robot.launch", ["robot_id:=1", "sim:=false", "camera:=usb_cam"], "usb_cam", "ros-noetic-usb-cam"),
])
def test_a_missing_driver_package_is_named(launch_file, argv, package, apt):
    """The driver packages are not installed here: parsing fails with the package and its apt name."""
    out = _run("--nodes", os.path.join(LAUNCH, launch_file), *argv)
    assert out.returncode != 0
    assert "not found" in out.stdout and package in out.stdout and "apt install " + apt in out.stdout


# realsense2_camera's stand-in: its launch/rs_camera.launch declares the arguments of the documented interface that
# the workspace passes (an argument it does not declare fails the include) and echoes them as parameters
RS_LAUNCH = "launch/rs_camera.launch"
RS_ARGS = ("camera", "tf_prefix", "publish_tf", "serial_no", "enable_color", "color_width", "color_height",
           "color_fps", "enable_depth", "enable_infra1", "enable_infra2", "enable_pointcloud")


def test_realsense_driver_arguments(tmp_path):
    fake = "<launch>%s<group ns=\"$(arg camera)\">%s</group></launch>" % (
        "".join('<arg name="%s"/>' % a for a in RS_ARGS),
        "".join('<param name="seen/%s" value="$(arg %s)"/>' % (a, a) for a in RS_ARGS))
    drivers = os.path.join(LAUNCH, "drivers", "camera_realsense.launch")
    params = yaml.safe_load(_roslaunch("--dump-params", drivers, "robot_id:=3",
                                       package_path=fake_package(tmp_path, "realsense2_camera", {RS_LAUNCH: fake})))
    seen = {k.split("/")[-1]: v for k, v in params.items() if "/seen/" in k}
    hw = config.load_robot(config.default_paths()["robot"])
    assert seen["camera"] == "camera" and seen["tf_prefix"] == "robot3/camera" and seen["publish_tf"] is False
    assert (seen["color_width"], seen["color_height"], seen["color_fps"]) == (
        hw.camera.width_px, hw.camera.height_px, hw.camera.rate_hz)
    assert seen["enable_depth"] is False and seen["enable_color"] is True


def test_usb_cam_driver_topics_and_size(tmp_path):
    drivers = os.path.join(LAUNCH, "drivers", "camera_usb_cam.launch")
    params = yaml.safe_load(_roslaunch("--dump-params", drivers, "robot_id:=2",
                                       package_path=fake_package(tmp_path, "usb_cam")))
    hw = config.load_robot(config.default_paths()["robot"])
    assert (params["/usb_cam/image_width"], params["/usb_cam/image_height"], params["/usb_cam/framerate"]) == (
        hw.camera.width_px, hw.camera.height_px, hw.camera.rate_hz)
    assert params["/usb_cam/camera_frame_id"] == "robot2/camera_color_optical_frame"
    root = ET.parse(drivers).getroot()
    remaps = {r.get("from"): r.get("to") for r in root.iter("remap")}
    assert remaps == {"usb_cam/image_raw": "camera/color/image_raw", "usb_cam/camera_info": "camera/color/camera_info"}


def test_base_adapter_is_selected_by_the_base_argument():
    params = yaml.safe_load(_roslaunch("--dump-params", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1",
                                       "sim:=false", "camera:=none", "base:=odometry"))
    assert params["/robot1/base_adapter/input"] == "odometry"
    nodes = _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"), "robot_id:=1", "sim:=false",
                       "camera:=none").split()
    assert "/robot1/base_adapter" not in nodes and "/robot1/driver_watchdog" in nodes
    assert "/robot1/driver_watchdog" not in _roslaunch("--nodes", os.path.join(LAUNCH, "robot.launch"),
                                                       "robot_id:=1", "sim:=true").split()
