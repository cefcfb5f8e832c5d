"""run_experiment's pieces without running ROS: the progress contract, the launch command, the bag fix-up."""
import os
import socket

import pytest

from agv_bringup import progress, runner


def test_done_line_round_trips_and_gives_the_real_time_factor():
    line = progress.done_line(75.0, 150.0)
    assert progress.parse_done("[rospy] noise " + line + "\n") == (75.0, 150.0, 0.5)
    assert progress.parse_done(progress.progress_line(1.0, 75.0, 2.0, 0.5)) is None


def test_progress_and_start_lines_are_shown_other_output_is_not():
    assert progress.shown(progress.progress_line(12.34, 75.0, 20.0, 0.617)) == \
        "progress t=12.3/75.0 s wall=20.0 s rtf=0.62"
    assert progress.shown(progress.start_line(5.0)) == "start signal published at t=5.00 s"
    assert progress.shown("[INFO] [123.4]: aruco ready") is None


def test_launch_command_records_on_its_own_port():
    cmd = runner.launch_command("/x/s.yaml", "/r/s.bag", 20.0, 12345, False)
    assert cmd[:3] == ["roslaunch", "-p", "12345"]
    assert "sim_experiment.launch" in cmd and "record:=true" in cmd and "bag:=/r/s.bag" in cmd
    assert "duration:=20.000" in cmd and "rviz:=false" in cmd and "scenario_file:=/x/s.yaml" in cmd


def test_free_port_is_bindable():
    port = runner.free_port()
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", port))


def test_scenario_path_resolves_names_and_rejects_unknown(tmp_path):
    assert runner.scenario_path("paper_experiment").endswith(os.path.join("config", "paper_experiment.yaml"))
    with pytest.raises(SystemExit, match="no scenario file"):
        runner.scenario_path("no_such_scenario")


def test_an_unclosed_bag_is_reindexed(tmp_path):
    import rosbag
    from std_msgs.msg import Int32
    import rospy
    bag = str(tmp_path / "run.bag")
    with rosbag.Bag(bag + ".active", "w") as b:
        for k in range(10):
            b.write("/x", Int32(k), rospy.Time(1 + k))
    assert runner._finish_bag(bag)
    with rosbag.Bag(bag) as b:
        assert [m.data for _, m, _ in b.read_messages()] == list(range(10))
    assert not runner._finish_bag(str(tmp_path / "missing.bag"))
