"""Issue 10: the paper's experiment across hosts (network namespaces), and robot 1's link cut for 5 s.

Hosts (netns_lab, 10.213.0.0/24): ``master`` (roscore + master.launch: /scenario, recorder, later the
/experiment start node), ``lab`` (agv_sim world.launch: ground truth and contacts) and ``robot1..4``
(robot.launch robot_id:=N sim:=true), each with ROS_MASTER_URI=http://10.213.0.1:11311 and its own
ROS_IP, in wall-clock mode (/use_sim_time false), as on the real robots (docs/DEPLOYMENT.md).

One run of the scenario: at CUT_AT_S after the start signal robot 1's link goes down for CUT_S
(``ip link set eth0 down`` in its namespace), then comes back. robot1 also records its own bag
(its EKF, virtual robot, control, detections and the hardware node's true state /sim/robot_state)
inside its namespace, so what it did while nobody could reach it is known. Checks: the one-machine
bounds (config/evaluation.yaml) with robot 1's series from its own bag and the others' from the
master's; robot 1 kept localizing, detecting and driving during the cut; its topics reach the
master's bag again after the restore; no contact. Figures go to results/faults/link_cut.json.

Why the cut is at 40 s and not at 20 s: in the simulator a robot's camera draws the other robots from
the world node's /sim/world_state, which crosses the network. While robot 1 is cut off, its camera
draws the others where they were at the cut, and the others' cameras draw robot 1 there (held
states). Robot 1 is within R of robot 4 from 0 to ~30 s and of robot 2 from ~21 to ~37 s, so a cut
then blinds both robots of an encounter to each other's true position, a fault real cameras do not
have (measured: a cut at 20-25 s gave a contact of robots 1 and 2 at 26.8 s, min distance 0.38 m).
At 40-45 s only static robot 3 is within R (0.92 m; its held state is its true one).

``python3 test_multihost.py --wait-topics T1 T2 ...`` (run inside a namespace by the test) waits
for one message on each topic.
"""
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import netns_lab  # noqa: E402

ROBOTS = (1, 2, 3, 4)
CUT_ROBOT = 1
CUT_AT_S = 40.0             # after the start signal, s: robot 1 is then > R = 1 m from robots 2 and 4 (see below)
CUT_S = 5.0                 # link down this long, s
REJOIN_MAX_S = 15.0         # robot 1's topics must reach the master's bag within this after the restore
MIN_RATE_FRACTION = 0.5     # during the cut, robot 1's own loop runs at >= this fraction of its rate before
STARTUP_TIMEOUT_S = 90.0    # every robot's EKF publishing, wall s
MASTER_IP = "%s.1" % netns_lab.SUBNET
LOCAL_TOPICS = ["/robot%d/%s" % (CUT_ROBOT, t) for t in
                ("ekf/odom", "virtual_robot/pose", "control/state", "aruco/landmarks", "aruco/devices", "cmd_vel")]
LOCAL_TOPICS += ["/sim/robot_state", "/experiment/start"]


def _have_netns():
    if os.geteuid() != 0 or shutil.which("ip") is None:
        return False
    return subprocess.run(["ip", "netns", "list"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode == 0


def _cmd(lab, host, command, timeout=30.0):
    """Run a workspace command (string) in a host's namespace; returns CompletedProcess."""
    return lab.hosts[host].run(netns_lab.shell(command), MASTER_IP, timeout=timeout)


def _wait(predicate, timeout_s, what, period_s=1.0):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(period_s)
    raise AssertionError("timed out after %.0f s waiting for %s" % (timeout_s, what))


def _sigterm(signum, frame):
    """SIGTERM (a test runner's timeout) ends the test through its cleanup instead of skipping it."""
    raise SystemExit("terminated by signal %d" % signum)


def _alive(processes):
    return [p for p in processes if p.poll() is None]


def _finish_bag(bag):
    """A bag killed before closing is NAME.bag.active: reindex it."""
    active = bag + ".active"
    if not os.path.exists(bag) and os.path.exists(active):
        subprocess.call(["rosbag", "reindex", active], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.rename(active, bag)
    assert os.path.exists(bag), "no bag %s was written" % bag


def _start_stamp(text):
    """The std_msgs/Time of ``rostopic echo -n 1 /experiment/start`` (secs, nsecs lines), s."""
    secs = re.search(r"secs:\s*(\d+)", text)
    nsecs = re.search(r"nsecs:\s*(\d+)", text)
    assert secs and nsecs, "no start signal in %r" % text
    return int(secs.group(1)) + 1e-9 * int(nsecs.group(1))


# ----------------------------------------------------------------------------- reading the bags

def _local_rows(path):
    """robot 1's rows (bag_io layout) from its own bag, truth from its hardware node's /sim/robot_state,
    and the bag receive times of its ekf/odom (s)."""
    import rosbag

    from agv_bringup import bag_io
    with rosbag.Bag(path) as bag:
        rows, _, _, _ = bag_io.read_rows(bag)
        truth = []
        for _, msg, _ in bag.read_messages(topics=["/sim/robot_state"]):
            for r in np.asarray(msg.data, dtype=float).reshape(-1, 11):
                if int(r[0]) == CUT_ROBOT:
                    truth.append((r[1], r[2], r[3], r[4]))
        cmd_t = [t.to_sec() for _, _, t in bag.read_messages(topics=["/robot%d/cmd_vel" % CUT_ROBOT])]
        frame_t = [m.header.stamp.to_sec() for _, m, _ in
                   bag.read_messages(topics=["/robot%d/aruco/landmarks" % CUT_ROBOT])]
    robot = rows[CUT_ROBOT]
    robot["truth"] = truth
    return robot, np.asarray(cmd_t), np.asarray(frame_t)


def _master_receive_times(path, topic):
    import rosbag
    with rosbag.Bag(path) as bag:
        return np.asarray([t.to_sec() for _, _, t in bag.read_messages(topics=[topic])])


def _merged_run(master_bag, local_robot, scenario):
    """RunData of the master's bag with robot 1's series replaced by its own recording."""
    import rosbag

    from agv_bringup import bag_io
    with rosbag.Bag(master_bag) as bag:
        rows, start, first, last = bag_io.read_rows(bag)
    rows[CUT_ROBOT] = local_robot
    return bag_io.run_from_rows(rows, start, first, last, scenario)


def _window_stats(t, e, t0, t1):
    m = (t >= t0) & (t <= t1)
    if not np.any(m):
        return {"rmse_m": float("nan"), "max_m": float("nan"), "samples": 0}
    return {"rmse_m": float(np.sqrt(np.mean(e[m] ** 2))), "max_m": float(np.max(e[m])), "samples": int(np.sum(m))}


def _rate(times, t0, t1):
    return float(np.count_nonzero((times >= t0) & (times <= t1)) / max(t1 - t0, 1e-9))


def cut_figures(run, cmd_t, frame_t, master_ekf_t, t_cut, t_restore):
    """Localization / tracking error before, during and after the cut, the loop rates and the rejoin delay."""
    from agv_bringup import evaluation
    robot = run.robots[CUT_ROBOT]
    t_e, e_xy, _ = evaluation.ekf_errors(robot.truth, robot.ekf)
    t_v, e_tr = evaluation.tracking_errors(robot.truth, robot.virtual)
    lm_t = robot.landmarks_seen.t
    windows = {"before": (run.start_time_s, t_cut), "during": (t_cut, t_restore), "after": (t_restore, run.end_time_s)}
    out = {"cut_at_s": t_cut - run.start_time_s, "cut_length_s": t_restore - t_cut}
    for name, (t0, t1) in windows.items():
        out["ekf_" + name] = _window_stats(t_e, e_xy, t0, t1)
        out["track_" + name] = _window_stats(t_v, e_tr, t0, t1)
        out["ekf_rate_hz_" + name] = _rate(robot.ekf.t, t0, t1)
        out["cmd_vel_rate_hz_" + name] = _rate(cmd_t, t0, t1)
        out["aruco_frames_rate_hz_" + name] = _rate(frame_t, t0, t1)
        out["landmark_obs_" + name] = int(np.count_nonzero((lm_t >= t0) & (lm_t <= t1)))
    later = master_ekf_t[master_ekf_t > t_restore]
    out["rejoin_delay_s"] = float(later[0] - t_restore) if len(later) else float("nan")
    out["master_ekf_msgs_during_cut"] = int(np.count_nonzero((master_ekf_t > t_cut + 1.0) & (master_ekf_t < t_restore)))
    out["master_ekf_rate_hz_after"] = _rate(master_ekf_t, t_restore + REJOIN_MAX_S, run.end_time_s)
    return out


# ----------------------------------------------------------------------------- the run

def _robot_launch(robot_id, moving):
    return ("roslaunch agv_bringup robot.launch robot_id:=%d sim:=true moving:=%s load_scenario:=false"
            % (robot_id, "true" if moving else "false"))


def _start_system(lab, out, scenario):
    """roscore + recorder on master, the robots, robot 1's own recorder, the world; waits until all publish."""
    master_bag, local_bag = os.path.join(out, "master.bag"), os.path.join(out, "robot%d.bag" % CUT_ROBOT)
    master = lab.hosts["master"]
    master.popen(netns_lab.shell("roslaunch -p 11311 agv_bringup master.launch rviz:=false markers:=false "
                                 "start:=false record:=true bag:=%s" % master_bag), "master", MASTER_IP)
    _wait(lambda: _cmd(lab, "master", "rosparam get /scenario/scenario").returncode == 0, 60.0, "the master")
    assert _cmd(lab, "master", "rosparam set /use_sim_time false").returncode == 0
    for spec in scenario.robots:
        name = "robot%d" % spec.id
        lab.hosts[name].popen(netns_lab.shell(_robot_launch(spec.id, spec.moving)), "launch", MASTER_IP)
    lab.hosts["robot%d" % CUT_ROBOT].popen(
        netns_lab.shell("rosbag record --lz4 -O %s %s" % (local_bag, " ".join(LOCAL_TOPICS))), "record", MASTER_IP)
    _wait(lambda: all(_cmd(lab, "master", "rosparam get /robot%d/robot_id" % r).returncode == 0 for r in ROBOTS),
          60.0, "every robot's parameters")
    lab.hosts["lab"].popen(netns_lab.shell("roslaunch agv_sim world.launch robots:=[%s]"
                                           % ",".join(str(r) for r in ROBOTS)), "world", MASTER_IP)
    topics = ["/robot%d/ekf/odom" % r for r in ROBOTS] + ["/vrpn_client_node/robot%d/pose" % r for r in ROBOTS]
    waited = _cmd(lab, "master", "python3 %s --wait-topics %s" % (os.path.abspath(__file__), " ".join(topics)),
                  timeout=STARTUP_TIMEOUT_S + 10.0)
    assert waited.returncode == 0, "the system did not come up: %s" % waited.stdout[-2000:]
    return master_bag, local_bag


def _run_with_cut(lab, duration_s):
    """Start the experiment; cut robot 1 at CUT_AT_S after the start signal for CUT_S; wait for the end.
    Returns (start stamp, t_cut, t_restore, wall s, robot 1's processes alive at the end of the cut)."""
    master = lab.hosts["master"]
    t0 = time.monotonic()
    experiment = master.popen(netns_lab.shell("roslaunch agv_bringup master.launch rviz:=false markers:=false "
                                              "record:=false start:=true timed:=true duration:=%.1f" % duration_s),
                              "experiment", MASTER_IP)
    echo = _cmd(lab, "master", "rostopic echo -n 1 /experiment/start", timeout=90.0)
    start = _start_stamp(echo.stdout)
    time.sleep(max(0.0, start + CUT_AT_S - time.time()))
    robot_procs = _alive(lab.hosts["robot%d" % CUT_ROBOT].processes)
    t_cut = time.time()
    lab.cut("robot%d" % CUT_ROBOT)
    try:
        time.sleep(CUT_S)
        alive_in_cut = len(_alive(robot_procs)) == len(robot_procs)
    finally:
        lab.restore("robot%d" % CUT_ROBOT)
    t_restore = time.time()
    experiment.wait(timeout=max(10.0, start + duration_s - time.time()) + 60.0)
    return start, t_cut, t_restore, time.monotonic() - t0, alive_in_cut


def _wait_topics_main(topics):
    import rospy
    from rospy.msg import AnyMsg
    seen = set()
    rospy.init_node("wait_topics", anonymous=True, disable_signals=True)
    subs = [rospy.Subscriber(t, AnyMsg, lambda _m, t=t: seen.add(t)) for t in topics]
    deadline = time.monotonic() + STARTUP_TIMEOUT_S
    while len(seen) < len(topics) and time.monotonic() < deadline:
        time.sleep(0.2)
    for s in subs:
        s.unregister()
    missing = sorted(set(topics) - seen)
    print("missing: %s" % missing if missing else "all topics publish")
    return 1 if missing else 0


@pytest.mark.skipif(not _have_netns(), reason="needs root and `ip netns` (network namespaces)")
def test_multihost_run_with_link_cut():
    from agv_common import config

    from agv_bringup import evaluation, report
    scenario_path = os.path.join(WS, "src", "agv_bringup", "config", "paper_experiment.yaml")
    scenario = config.load_scenario(scenario_path)
    assert tuple(sorted(s.id for s in scenario.robots)) == ROBOTS
    hardware = config.load_robot(config.default_paths()["robot"])
    cfg = report.load_evaluation_config()
    out = os.path.join(WS, "results", "multihost-%s" % time.strftime("%Y%m%d-%H%M%S", time.gmtime()))
    hosts = ["master", "lab"] + ["robot%d" % r for r in ROBOTS]
    load0 = os.getloadavg()
    previous = signal.signal(signal.SIGTERM, _sigterm)
    try:
        with netns_lab.Lab(hosts, os.path.join(out, "logs"), prefix="agvmh") as lab:
            master_bag, local_bag = _start_system(lab, out, scenario)
            start, t_cut, t_restore, wall_s, alive_in_cut = _run_with_cut(lab, scenario.duration_s)
            ekf_alive = _cmd(lab, "robot%d" % CUT_ROBOT, "rosnode ping -c 1 /robot%d/ekf" % CUT_ROBOT).returncode == 0
    finally:
        signal.signal(signal.SIGTERM, previous)
    load1 = os.getloadavg()
    _finish_bag(master_bag)
    _finish_bag(local_bag)

    local_robot, cmd_t, frame_t = _local_rows(local_bag)
    run = _merged_run(master_bag, local_robot, scenario)
    assert abs(run.start_time_s - start) < 1e-3, "the bag's start signal differs from the one echoed"
    metrics = evaluation.evaluate(run, evaluation.EvalParams(hardware.body_radius_m, cfg.sample_dt_s))
    checks = evaluation.check_done_criteria(metrics, cfg.bounds)
    cut = cut_figures(run, cmd_t, frame_t, _master_receive_times(master_bag, "/robot%d/ekf/odom" % CUT_ROBOT),
                      t_cut, t_restore)
    figures = {"robot": "robot%d" % CUT_ROBOT, "wall_s": wall_s, "camera_rate_hz": hardware.camera.rate_hz,
               "loadavg_1min_before": load0[0],
               "loadavg_1min_after": load1[0], "out_dir": out, "cut": cut,
               "robots": {k: {key: v[key] for key in ("ekf_rmse_xy_m", "ekf_max_xy_m", "track_final_m",
                                                     "min_distance_m", "contacts") if key in v}
                          for k, v in metrics["robots"].items()},
               "checks": [[name, bool(ok), text] for name, ok, text in checks]}
    os.makedirs(os.path.join(WS, "results", "faults"), exist_ok=True)
    for path in (os.path.join(out, "link_cut.json"), os.path.join(WS, "results", "faults", "link_cut.json")):
        with open(path, "w") as stream:
            json.dump(report._json_clean(figures), stream, indent=2)
            stream.write("\n")

    assert alive_in_cut, "a process of robot %d ended during the cut" % CUT_ROBOT
    assert ekf_alive, "robot %d's EKF node did not answer after the run" % CUT_ROBOT
    failed = [c for c in checks if not c[1]]
    assert not failed, "one-machine bounds not met across hosts: %s" % failed
    for name, m in metrics["robots"].items():
        assert m["contacts"] == 0, "%s touched another robot" % name
    if run.sim_contact_count is not None:
        assert run.sim_contact_count == 0, "the world node counted %d contacts" % run.sim_contact_count
    # robot 1 kept its own loop: localizing, detecting, driving, with bounded error, while cut off
    assert cut["ekf_during"]["samples"] > 0 and cut["landmark_obs_during"] > 0
    assert cut["ekf_rate_hz_during"] >= MIN_RATE_FRACTION * cut["ekf_rate_hz_before"], cut
    assert cut["cmd_vel_rate_hz_during"] >= MIN_RATE_FRACTION * cut["cmd_vel_rate_hz_before"], cut
    assert cut["ekf_during"]["rmse_m"] <= cfg.bounds["ekf_rmse_xy_m"], cut["ekf_during"]
    assert cut["ekf_after"]["rmse_m"] <= cfg.bounds["ekf_rmse_xy_m"], cut["ekf_after"]
    # nothing of robot 1 reached the master while cut; then it rejoined
    assert cut["master_ekf_msgs_during_cut"] == 0, cut
    assert math.isfinite(cut["rejoin_delay_s"]) and cut["rejoin_delay_s"] <= REJOIN_MAX_S, cut
    assert cut["master_ekf_rate_hz_after"] >= MIN_RATE_FRACTION * cut["ekf_rate_hz_after"], cut


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--wait-topics":
        sys.exit(_wait_topics_main(sys.argv[2:]))
    sys.exit("usage: test_multihost.py --wait-topics TOPIC...")
