"""The ROS adapter's message translation, without a master."""
import pytest

from agv_common import config

rospy = pytest.importorskip("rospy")
ros_node = pytest.importorskip("agv_sim.ros_node")

from agv_sim.world import FIELDS, RobotState, decode_states  # noqa: E402


def test_state_messages_round_trip_and_label_their_fields():
    states = [RobotState(1, 3.25, 0.1, 0.2, 0.3, 0.04, 0.5, -0.2, 0.1, 0.0, 0.01), RobotState(4, 3.25, 2.0, 1.0, 3.0)]
    msg = ros_node.states_msg(states)
    assert decode_states(msg.data) == states
    assert msg.layout.dim[0].size == 2 and msg.layout.dim[1].label == ",".join(FIELDS)


def test_camera_info_carries_robot_yaml_intrinsics():
    cam = config.load_robot(config.default_paths()["robot"]).camera
    info = ros_node.camera_info_msg(cam, "robot2/camera_color_optical_frame")
    assert (info.width, info.height) == (cam.width_px, cam.height_px)
    assert info.header.frame_id == "robot2/camera_color_optical_frame"
    assert list(info.K) == [cam.fx_px, 0.0, cam.cx_px, 0.0, cam.fy_px, cam.cy_px, 0.0, 0.0, 1.0]
    assert info.distortion_model == "plumb_bob" and list(info.D) == list(cam.distortion)
    assert info.P[0] == cam.fx_px and info.P[2] == cam.cx_px


def test_ground_truth_message_is_in_map():
    msg = ros_node._pose_msg(RobotState(1, 1.0, 0.5, 1.5, 1.0), rospy.Time.from_sec(1.0))
    assert msg.header.frame_id == "map" and msg.pose.position.x == 0.5 and msg.pose.position.y == 1.5
    assert msg.pose.orientation.z == pytest.approx(0.479425538604203)


def test_bad_input_is_counted_and_never_applied():
    import threading

    from geometry_msgs.msg import Twist
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float32, Float64MultiArray

    from agv_common import plausibility
    from agv_sim import command
    from agv_sim.hardware import SimRobot
    from agv_sim.params import SimParams

    paths = config.default_paths()
    hw, scenario = config.load_robot(paths["robot"]), config.load_scenario(paths["scenario"])
    node = object.__new__(ros_node.HardwareNode)
    node.hardware, node.lock, node.rejections = hw, threading.Lock(), ros_node.Rejections()
    node.health, node.clock = ros_node.diagnostics.NodeHealth(lambda: 0.0), lambda: 0.0
    node.robot = SimRobot(1, hw, scenario, SimParams(), render=False)
    node.name, node.mux = "robot1", command.CommandMux((), plausibility.bounds_from(hw, scenario), hw.drive, 10.0, 0.5)
    bad = Twist()
    bad.linear.x = float("nan")
    node.on_cmd_vel(bad)
    node.on_goal_angle(Float32(float("inf")))
    node.on_external_angle(JointState(name=["platform_joint"], position=[3.0]))    # beyond +150 deg
    node.on_external_angle(JointState(name=["other_joint"], position=[0.1]))       # not the platform
    node.on_world_state(Float64MultiArray(data=[1.0, 2.0, 3.0]))
    assert node.rejections.counts == {"cmd_vel/malformed": 1, "platform/goal_angle": 1, "platform/joint_states": 2,
                                      "/sim/world_state": 1}
    assert node.robot.drive.cmd == (0.0, 0.0) and node.robot.servo.goal_rad == 0.0
    good = Twist()
    good.linear.x = 0.1
    node.on_cmd_vel(good)
    assert node.robot.drive.cmd == (0.1, 0.0)
