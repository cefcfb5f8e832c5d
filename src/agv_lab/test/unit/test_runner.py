"""run_experiment's pieces without running ROS: the progress contract, the launch command, the bag fix-up."""
import os
import socket
import sys
import time

import pytest

from agv_lab import progress, runner


def test_done_line_round_trips_and_gives_the_real_time_factor():
    line = progress.done_line(75.0, 150.0)
    assert progress.parse_done("[rospy] noise " + line + "\n") == (75.0, 150.0, 0.5)
    assert progress.parse_done(progress.progress_line(1.0, 75.0, 2.0, 0.5)) is None


def test_progress_and_start_lines_are_shown_other_output_is_not():
    assert progress.shown(progress.progress_line(12.34, 75.0, 20.0, 0.617)) == \
        "progress t=12.3/75.0 s wall=20.0 s rtf=0.62"
    assert progress.shown(progress.start_line(5.0)) == "start signal published at t=5.00 s"
    assert progress.shown("[INFO] [123.4]: aruco ready") is None


def test_launch_command_runs_the_generated_launch_on_its_own_port():
    assert runner.launch_command("/r/experiment.launch", 12345) == ["roslaunch", "-p", "12345", "/r/experiment.launch"]


# What roslaunch prints when a required node dies (ros_comm pmon.py, colour codes included).
DEATH = ("\x1b[31m================================================================================"
         "REQUIRED process [robot5/ekf-12] has died!\n",
         "process has died [pid 4242, exit code 1, cmd /x/ekf_node __name:=ekf __log:=/L/robot5-ekf-12.log].\n",
         "log file: {log}*.log\n", "Initiating shutdown!\n")


def test_launch_watch_names_a_required_node_that_died_before_the_end():
    watch = runner.LaunchWatch()
    for line in ("[robot1/bt-7] process has died [pid 1, exit code -9, cmd x].\n", "log file: /L/robot1-bt-7*.log\n",
                 progress.start_line(5.0) + "\n") + DEATH:
        watch.feed(line.format(log="/L/robot5-ekf-12"))
    fatal = watch.fatal_deaths()
    assert [(d.node, d.exit_code, d.log_glob) for d in fatal] == [("robot5/ekf", 1, "/L/robot5-ekf-12*.log")]
    assert not watch.finished                     # the respawning bt's death is not fatal


def test_the_end_of_a_timed_run_is_not_a_failure():
    watch = runner.LaunchWatch()
    for line in (progress.done_line(20.0, 40.0), "REQUIRED process [experiment-3] has died!\n",
                 "process has finished cleanly\n", "log file: /L/experiment-3*.log\n"):
        watch.feed(line)
    assert watch.finished and watch.rtf == 0.5 and watch.fatal_deaths() == []


def test_run_launch_stops_at_a_required_death_and_shows_the_log_tail(tmp_path, capsys):
    """A stand-in for roslaunch that reports a dead required node and would then run on for a minute."""
    log = tmp_path / "robot5-ekf-12"
    lines = "".join("line %d\n" % k for k in range(40))
    (tmp_path / "robot5-ekf-12-stdout.log").write_text(lines + "Traceback: boom\n")
    script = "import sys, time\n" + "".join("sys.stdout.write(%r); sys.stdout.flush()\n" % ln.format(log=log)
                                            for ln in DEATH) + "time.sleep(60)\n"
    t0 = time.monotonic()
    code, watch, _ = runner.run_launch([sys.executable, "-c", script], dict(os.environ),
                                       str(tmp_path / "launch.log"), 120.0)
    assert time.monotonic() - t0 < 30.0                      # stopped, not waited for
    runner.report_failure(watch, code, str(tmp_path / "launch.log"))
    out = capsys.readouterr().out
    assert "FAILED: required node /robot5/ekf died (exit code 1)" in out
    assert "Traceback: boom" in out and "line 39" in out and "line 10\n" not in out


def test_a_failed_launch_shows_roslaunchs_own_log(tmp_path, capsys):
    code, watch, _ = runner.run_launch([sys.executable, "-c", "print('RLException: bad launch'); raise SystemExit(1)"],
                                       dict(os.environ), str(tmp_path / "launch.log"), 60.0)
    runner.report_failure(watch, code, str(tmp_path / "launch.log"))
    out = capsys.readouterr().out
    assert code == 1 and not watch.finished and "did not finish" in out and "RLException: bad launch" in out


def test_free_port_is_bindable():
    port = runner.free_port()
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", port))


def test_scenario_path_resolves_names_and_rejects_unknown(tmp_path):
    assert runner.scenario_path("paper_experiment").endswith(os.path.join("config", "paper_experiment.yaml"))
    assert runner.scenario_path("head_on").endswith(os.path.join("config", "scenarios", "head_on.yaml"))
    with pytest.raises(SystemExit, match="no scenario file"):
        runner.scenario_path("no_such_scenario")


def test_a_missing_calibration_folder_stops_the_run_before_anything_starts(tmp_path, capsys):
    out = tmp_path / "run"
    code = runner.run_experiment(["--scenario", "imperfect_lab_calibration", "--calibration",
                                  str(tmp_path / "nowhere"), "--out", str(out)])
    assert code == runner.EXIT_INVALID
    assert "no calibration folder" in capsys.readouterr().out
    assert not (out / "experiment.launch").exists()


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


def test_a_real_required_node_death_is_named_with_its_log(tmp_path, capsys):
    """roslaunch itself (own master port): the experiment node dies at start (no /scenario) while the recorder
    would run on; the runner's watch names it, with the node's own fatal line from its log."""
    launch = tmp_path / "dies.launch"
    launch.write_text('<launch><node pkg="agv_lab" type="experiment_node" name="experiment" required="true"/>'
                      '<node pkg="rosbag" type="record" name="recorder" args="-O %s /nothing"/></launch>'
                      % (tmp_path / "x.bag"))
    env = dict(os.environ, ROS_LOG_DIR=str(tmp_path / "log"))
    code, watch, _ = runner.run_launch(runner.launch_command(str(launch), runner.free_port()), env,
                                       str(tmp_path / "launch.log"), 120.0)
    assert [(d.node, d.exit_code) for d in watch.fatal_deaths()] == [("experiment", 2)]
    runner.report_failure(watch, code, str(tmp_path / "launch.log"))
    out = capsys.readouterr().out
    assert "FAILED: required node /experiment died (exit code 2)" in out and "missing parameter '/scenario'" in out
