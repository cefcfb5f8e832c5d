"""A synthetic bag (written here with the rosbag API) through bag_io and report.evaluate_bag."""
import json
import math
import os

import pytest
import rosbag
import rospy
from agv_msgs.msg import (ControlState, DeviceDetection, DeviceDetectionArray, LandmarkObservation,
                          LandmarkObservationArray)
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Int32, String, Time

from agv_common import config
from agv_common.transforms import quaternion_from_yaw

from agv_lab import bag_io, report

EKF_ERROR_M = 0.01
START_S = 5.0
# robot 1's behaviour tree (bt/active, no header: bag time); it sees robots 3 and 4 in every image (every 0.25 s)
BT_CHANGES = ((0.1, "Look towards Landmarks"), (5.2, "Look towards Closest Robot"), (10.2, "Look towards Landmarks"),
              (15.2, "Look towards Closest Robot"))


def _pose(msg_pose, x, y, th):
    msg_pose.position.x, msg_pose.position.y = x, y
    (msg_pose.orientation.x, msg_pose.orientation.y, msg_pose.orientation.z,
     msg_pose.orientation.w) = quaternion_from_yaw(th)


def _truth_xy(rid, t):
    """Robot 1 drives +x along y=1.2 from x=0.5, robot 2 -x along y=1.9 from x=3.5; 3 and 4 stand (m, rad)."""
    s = 0.05 * max(0.0, t - START_S)
    return {1: (0.5 + s, 1.2, 0.0), 2: (3.5 - s, 1.9, math.pi), 3: (2.7, 2.4, math.pi), 4: (1.3, 0.7, 0.0)}[rid]


def write_bag(path, duration_s=20.0, targets=()):
    """``targets``: robot 1's bt/tracked_robot messages (t, id) (none: a tree that did not publish it)."""
    with rosbag.Bag(path, "w") as bag:
        for t, rid in targets:
            bag.write("/robot1/bt/tracked_robot", Int32(rid), rospy.Time.from_sec(t))
        start = Time(data=rospy.Time.from_sec(START_S))
        bag.write("/experiment/start", start, rospy.Time.from_sec(START_S))
        bag.write("/sim/contact_count", Int32(2), rospy.Time.from_sec(0.1))
        for t, name in BT_CHANGES:
            bag.write("/robot1/bt/active", String(data=name), rospy.Time.from_sec(t))
        for k in range(int(duration_s / 0.05)):
            t = 0.05 * k
            stamp = rospy.Time.from_sec(t)
            for rid in (1, 2, 3, 4):
                x, y, th = _truth_xy(rid, t)
                gt = PoseStamped()
                gt.header.stamp, gt.header.frame_id = stamp, "map"
                _pose(gt.pose, x, y, th)
                bag.write("/vrpn_client_node/robot%d/pose" % rid, gt, stamp)
                odom = Odometry()
                odom.header.stamp = stamp
                _pose(odom.pose.pose, x + EKF_ERROR_M, y, th)
                bag.write("/robot%d/ekf/odom" % rid, odom, stamp)
                if rid in (1, 2):
                    vr = PoseStamped()
                    vr.header.stamp = stamp
                    _pose(vr.pose, x + 0.02, y, th)
                    bag.write("/robot%d/virtual_robot/pose" % rid, vr, stamp)
                    cs = ControlState(v=0.05, omega=0.0, apf_x=0.1 * rid, active_obstacles=[4])
                    cs.header.stamp = stamp
                    bag.write("/robot%d/control/state" % rid, cs, stamp)
                if k % 5 == 0:
                    la = LandmarkObservationArray(observations=[LandmarkObservation(landmark_id=2)])
                    la.header.stamp = stamp
                    bag.write("/robot%d/aruco/landmarks" % rid, la, stamp)
                    da = DeviceDetectionArray(detections=[DeviceDetection(robot_id=3), DeviceDetection(robot_id=4)]
                                              if rid == 1 else [])
                    da.header.stamp = stamp
                    bag.write("/robot%d/aruco/devices" % rid, da, stamp)


@pytest.fixture(scope="module")
def bag_path(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("bag") / "run.bag")
    write_bag(path)
    return path


def test_bag_io_reads_every_robot(bag_path):
    run = bag_io.read_bag(bag_path, config.load_scenario(config.default_paths()["scenario"]))
    assert sorted(run.robots) == [1, 2, 3, 4]
    assert run.start_time_s == pytest.approx(START_S)
    assert run.end_time_s == pytest.approx(19.95)
    r1 = run.robots[1]
    assert r1.moving and not run.robots[3].moving
    assert len(r1.truth) == 400 and len(r1.virtual) == 400
    assert r1.control.values["apf_x"][0] == pytest.approx(0.1)
    assert r1.control.values["n_active"][0] == 1
    assert len(r1.landmarks_seen) == 80 and len(r1.devices_seen) == 160
    assert len(r1.landmark_frames) == 80 and r1.landmark_frames.ids[0] == frozenset([2])
    assert len(run.robots[2].device_frames) == 80 and run.robots[2].device_frames.ids[0] == frozenset()
    assert [name for _, name in r1.bt_active] == [name for _, name in BT_CHANGES]
    assert r1.bt_active[1][0] == pytest.approx(5.2) and run.robots[2].bt_active == []
    assert run.robots[2].truth.theta[0] == pytest.approx(math.pi)


def test_evaluate_bag_writes_metrics_figures_report(bag_path, tmp_path):
    paths = config.default_paths()
    metrics, checks = report.evaluate_bag(bag_path, str(tmp_path), paths["scenario"], paths["robot"],
                                          real_time_factor=1.5)
    with open(os.path.join(str(tmp_path), "metrics.json")) as stream:
        on_disk = json.load(stream)
    assert on_disk["scenario"] == "paper_experiment"
    assert on_disk["real_time_factor"] == pytest.approx(1.5)
    assert on_disk["duration_s"] == pytest.approx(14.95)
    assert on_disk["sim_contact_count"] == 2
    r1 = on_disk["robots"]["robot1"]
    assert r1["ekf_rmse_xy_m"] == pytest.approx(EKF_ERROR_M, abs=1e-6)
    assert r1["track_final_m"] == pytest.approx(0.02, abs=1e-6)
    # the evaluated window [5, 19.95] s holds the images at 5.0, 5.25 ... 19.75 s: 60 of the bag's 80
    assert r1["robot_detections"] == 120 and r1["landmark_detections"] == 60
    settle = report.load_evaluation_config().perception.settle_s
    assert settle == pytest.approx(0.5)
    # landmark phases [0.1, 5.2) and [10.2, 15.2) counted from 5.0 and 10.7: 5.0 + 10.75 ... 15.0 -> 1 + 18 images;
    # tracking [5.2, 10.2) and [15.2, 19.95] counted from 5.7 and 15.7: 5.75 ... 10.0 + 15.75 ... 19.75 -> 18 + 17
    assert (r1["landmark_phases"], r1["tracking_phases"], r1["straight_phases"]) == (2, 2, 0)
    assert (r1["landmark_phase_frames"], r1["tracking_phase_frames"]) == (19, 35)
    assert r1["landmark_phase_fix_fraction"] == pytest.approx(1.0)
    assert r1["tracking_target_fraction"] == pytest.approx(1.0) and r1["tracked_robots"] == [4, 4]
    assert on_disk["robots"]["robot2"]["landmark_phases"] == 0        # no bt/active recorded for robot 2
    assert on_disk["robots"]["robot2"]["landmark_phase_fix_fraction"] is None
    assert r1["contacts"] == 0
    x1_end, x2_end = _truth_xy(1, 19.95)[0], _truth_xy(2, 19.95)[0]     # closest at the end of this short bag
    assert r1["min_distance_to_m"]["robot4"] == pytest.approx(math.hypot(1.3 - x1_end, 0.5), abs=1e-6)
    assert r1["min_distance_to_m"]["robot2"] == pytest.approx(math.hypot(x2_end - x1_end, 0.7), abs=1e-6)
    figures_dir = os.path.join(str(tmp_path), "figures")
    names = sorted(os.listdir(figures_dir))
    assert len(names) == 23 and "fig8.png" in names and "fig8_v.png" in names
    assert all(os.path.getsize(os.path.join(figures_dir, n)) > 5000 for n in names)
    text = open(os.path.join(str(tmp_path), "report.md")).read()
    assert "| robot1 | yes | 1.0 |" in text and "figures/fig8.png" in text
    assert "| robot1 | 2 | 19 | 1.000 | 2 | 35 | 1.000 | 4 4 | 0 |" in text and "Acceptance (issues 7, 8)" in text
    failed = sorted(name for name, ok, _ in checks if not ok)
    # issue 8: 8 checks, all pass; issue 14: one stall check per moving robot (2); issue 7: robot 1 passes both,
    # robots 2-4 have no BT phase in this bag
    assert len(checks) == 8 + 2 + 2 + 3 and failed == ["robot%d landmark phase fixes" % r for r in (2, 3, 4)]
    assert metrics["robots"]["robot3"]["moving"] is False
    assert metrics["robots"]["robot1"]["stall_s"] == 0.0 and "stall_s" not in metrics["robots"]["robot3"]


def test_the_window_ends_duration_after_the_start_signal():
    scenario = config.load_scenario(config.default_paths()["scenario"])
    rows = {1: {"truth": [(0.0, 0, 0, 0), (90.0, 1, 0, 0)], "ekf": [(0.0, 0, 0, 0)], "virtual": [], "control": [],
                "landmarks": [], "devices": []}}
    run = bag_io.run_from_rows(rows, 12.0, 0.0, 90.0, scenario)
    assert run.start_time_s == 12.0
    assert run.end_time_s == pytest.approx(12.0 + scenario.duration_s - scenario.start_time_s)
    run = bag_io.run_from_rows(rows, None, 0.0, 30.0, scenario)      # no start signal: from the first message
    assert (run.start_time_s, run.end_time_s) == (0.0, 30.0)


def test_figures_count_time_from_the_start_signal(bag_path):
    from agv_lab import figures
    run = bag_io.read_bag(bag_path, config.load_scenario(config.default_paths()["scenario"]))
    shifted = figures.shift_time(run, run.start_time_s)
    assert shifted.start_time_s == 0.0 and shifted.end_time_s == pytest.approx(14.95)
    assert shifted.robots[1].truth.t[0] == pytest.approx(-START_S)
    assert shifted.robots[1].truth.x[0] == run.robots[1].truth.x[0]
    assert run.robots[1].truth.t[0] == 0.0          # the original is untouched


def test_the_trees_own_targets_split_its_tracking_phases(tmp_path):
    path = str(tmp_path / "targets.bag")
    write_bag(path, targets=((0.1, -1), (5.22, 3), (7.5, 4), (10.22, -1), (15.22, 3)))
    paths = config.default_paths()
    metrics, _ = report.evaluate_bag(path, str(tmp_path), paths["scenario"], paths["robot"])
    r1 = metrics["robots"]["robot1"]
    # [5.2, 7.5) on 3, [7.5, 10.2) on 4 (settle from 8.0), [15.2, 19.95] on 3: 18 - 2 images less than unsplit
    assert r1["tracked_robots"] == [3, 4, 3]
    assert r1["tracking_phase_frames"] == 35 - 2
    assert r1["tracking_target_fraction"] == pytest.approx(1.0)        # 3 and 4 are in every image
