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

The cut is in the middle of robot 1's encounters (CUT_AT_S 20 s, CUT_S 5 s): robot 1 is within
R = 1 m of static robot 4 from 0 to ~30 s and of moving robot 2 from ~21 to ~37 s. The simulator's
physics (the world node on ``lab`` <-> each robot's hardware node: /sim/robot_state, /sim/world_state)
runs over netns_lab's ``phys0`` channel, which the cut does not touch: during the cut the cameras draw
the robots where they are, as real cameras would. Everything else to and from robot 1 (master,
recorder, the other robots' network odometry) is cut; test_link_cut_leaves_only_the_physical_world
checks that routing. Every pair is held to r over the whole run.

The test sets ``/rosout_disable_topics_generation`` (false) right after the master starts, as
master.launch and robot.launch do (docs/DEPLOYMENT.md: unset, every rospy log call asks the master
for it, ros/ros_comm#2337, and blocks on a cut-off robot), and asserts robot 1's vision frame rate
during the cut. Measured figures and the faults this test found: docs/BENCHMARKS.md "Link cut".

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
CUT_AT_S = 20.0             # after the start signal, s: mid-encounter (robot 4 within R, robot 2 entering R)
CUT_S = 5.0                 # link down this long, s
REJOIN_MAX_S = 15.0         # robot 1's topics must reach the master's bag within this after the restore
PARTNER = 2                 # the moving robot robot 1 meets during the cut (within R from ~21 to ~37 s)
RECOVERY_S = 1.0            # the window ends this long after robot 1's rejoin: the APF then has fresh positions
                            # (measured: pair 1-2 >= 0.52 m from 1 s after the rejoin in 13 runs, 0.40-0.51 m at it), s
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

    from agv_lab import bag_io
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


def _active_obstacles(path, robot_id):
    """(stamp s, frozenset of active obstacle ids) of every /robotN/control/state in the bag at ``path``."""
    import rosbag
    with rosbag.Bag(path) as bag:
        return [(m.header.stamp.to_sec(), frozenset(m.active_obstacles)) for _, m, _ in
                bag.read_messages(topics=["/robot%d/control/state" % robot_id])]


def unaware_s(active, other_id, t_d, d, R_m, t0, t1):
    """Seconds within [t0, t1] that the other robot was within R (true distance ``d`` at ``t_d``) but
    not among this robot's active APF obstacles: its controller did not know where it was."""
    total = 0.0
    for (t, ids), (t_next, _) in zip(active, active[1:]):
        if t0 <= t <= t1 and other_id not in ids and np.interp(t, t_d, d) < R_m:
            total += min(t_next - t, 0.5)
    return total


def _master_times(path, topic):
    """(receive times, header stamps) of ``topic`` in the master's bag, s (wall clock: one machine)."""
    import rosbag
    with rosbag.Bag(path) as bag:
        rows = [(t.to_sec(), msg.header.stamp.to_sec()) for _, msg, t in bag.read_messages(topics=[topic])]
    return tuple(np.asarray(column) for column in zip(*rows)) if rows else (np.zeros(0), np.zeros(0))


def _merged_run(master_bag, local_robot, scenario):
    """RunData of the master's bag with robot 1's series replaced by its own recording."""
    import rosbag

    from agv_lab import bag_io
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


def cut_figures(run, cmd_t, frame_t, master_ekf, t_cut, t_restore):
    """Localization / tracking error before, during and after the cut, the loop rates and the rejoin delay.
    ``master_ekf``: (receive times, header stamps) of robot 1's ekf/odom in the master's bag."""
    master_ekf_t, master_ekf_stamp = master_ekf
    from agv_lab import evaluation
    robot = run.robots[CUT_ROBOT]
    t_e, e_xy, _ = evaluation.ekf_errors(robot.truth, robot.ekf)
    t_v, e_tr = evaluation.tracking_errors(robot.truth, robot.virtual)
    lm_t, dev_t = robot.landmarks_seen.t, robot.devices_seen.t
    windows = {"before": (run.start_time_s, t_cut), "during": (t_cut, t_restore), "after": (t_restore, run.end_time_s)}
    out = {"cut_at_s": t_cut - run.start_time_s, "cut_length_s": t_restore - t_cut}
    for name, (t0, t1) in windows.items():
        out["ekf_" + name] = _window_stats(t_e, e_xy, t0, t1)
        out["track_" + name] = _window_stats(t_v, e_tr, t0, t1)
        out["ekf_rate_hz_" + name] = _rate(robot.ekf.t, t0, t1)
        out["cmd_vel_rate_hz_" + name] = _rate(cmd_t, t0, t1)
        out["aruco_frames_rate_hz_" + name] = _rate(frame_t, t0, t1)
        out["landmark_obs_" + name] = int(np.count_nonzero((lm_t >= t0) & (lm_t <= t1)))
        out["device_obs_" + name] = int(np.count_nonzero((dev_t >= t0) & (dev_t <= t1)))
    later = master_ekf_t[master_ekf_t > t_restore]
    out["rejoin_delay_s"] = float(later[0] - t_restore) if len(later) else float("nan")
    # a message robot 1 produced while its link was down (stamped after the cut command plus 1 s for it to
    # take effect) that the master recorded before the restore crossed the cut; one produced before the cut
    # may still be recorded during it (a recorder starved of CPU writes seconds late), which proves nothing
    out["master_ekf_msgs_during_cut"] = int(np.count_nonzero((master_ekf_stamp > t_cut + 1.0)
                                                             & (master_ekf_t < t_restore)))
    out["master_ekf_late_recorded_in_cut"] = int(np.count_nonzero((master_ekf_stamp <= t_cut + 1.0)
                                                                  & (master_ekf_t > t_cut + 1.0)))
    out["master_ekf_rate_hz_after"] = _rate(master_ekf_t, t_restore + REJOIN_MAX_S, run.end_time_s)
    return out


def _sim_contacts(path):
    """(t s, robot name, other name) of every /sim/contacts line ("t=%.3f robotA robotB count=N") in the bag."""
    import rosbag
    out = []
    with rosbag.Bag(path) as bag:
        for _, msg, _ in bag.read_messages(topics=["/sim/contacts"]):
            found = re.match(r"t=([0-9.]+) (\S+) (\S+) count=\d+", msg.data)
            out.append((float(found.group(1)), found.group(2), found.group(3)) if found
                       else (float("nan"), msg.data, ""))
    return out


def encounter_figures(run, active, R_m, contact_m, t_cut, t_restore, rejoin_delay_s, dt_s):
    """Robot 1 and its partner: closest approach (true centre distance) inside the cut's window (the cut
    until RECOVERY_S after robot 1's topics rejoined) and outside it, contacts in the window, and how
    long each one's controller had the other within R but not as an obstacle."""
    from agv_lab import evaluation
    t_d, d = evaluation.pairwise_distance(run.robots[CUT_ROBOT].truth, run.robots[PARTNER].truth,
                                          run.start_time_s, run.end_time_s, dt_s)
    rejoin = rejoin_delay_s if math.isfinite(rejoin_delay_s) else REJOIN_MAX_S
    window = (t_cut, t_restore + rejoin + RECOVERY_S)
    inside = (t_d >= window[0]) & (t_d <= window[1])
    i = int(np.argmin(np.where(inside, d, np.inf)))
    return {"pair": "robot%d-robot%d" % (CUT_ROBOT, PARTNER), "window_s": [w - run.start_time_s for w in window],
            "min_distance_m": float(d[i]), "min_distance_at_s": float(t_d[i] - run.start_time_s),
            "contacts": evaluation.count_contacts(d[inside], contact_m),
            "min_distance_outside_m": float(np.min(d[~inside])) if np.any(~inside) else float("nan"),
            "distance_at_cut_m": float(np.interp(t_cut, t_d, d)),
            "unaware_s": {"robot%d" % a: unaware_s(active[a], b, t_d, d, R_m, *window)
                          for a, b in ((CUT_ROBOT, PARTNER), (PARTNER, CUT_ROBOT))}}


# ----------------------------------------------------------------------------- the run

def _robot_launch(robot_id, moving):
    return ("roslaunch agv_bringup robot.launch robot_id:=%d sim:=true moving:=%s load_scenario:=false"
            % (robot_id, "true" if moving else "false"))


def _start_system(lab, out, scenario):
    """roscore + recorder on master, the robots, robot 1's own recorder, the world; waits until all publish."""
    master_bag, local_bag = os.path.join(out, "master.bag"), os.path.join(out, "robot%d.bag" % CUT_ROBOT)
    master = lab.hosts["master"]
    master.popen(netns_lab.shell("roslaunch -p 11311 agv_lab master.launch rviz:=false markers:=false "
                                 "start:=false record:=true bag:=%s" % master_bag), "master", MASTER_IP)
    _wait(lambda: _cmd(lab, "master", "rosparam get /scenario/scenario").returncode == 0, 60.0, "the master")
    assert _cmd(lab, "master", "rosparam set /use_sim_time false").returncode == 0
    # set, so rospy caches it: unset, every rospy log call asks the master for it (ros/ros_comm#2337) and
    # blocks while the master is unreachable (measured: robot 1's aruco_node stalled ~6.7 s in a cut)
    assert _cmd(lab, "master", "rosparam set /rosout_disable_topics_generation false").returncode == 0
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
    experiment = master.popen(netns_lab.shell("roslaunch agv_lab master.launch rviz:=false markers:=false "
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
        t_restore = time.time()       # before the command: under load `ip` itself takes a while, and the
        lab.restore("robot%d" % CUT_ROBOT)      # messages queued in the cut arrive as soon as the link is up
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


PROBE_PORT = 18213           # TCP port of the routing check's listeners (inside its own namespaces only)
PROBE_SERVER = ("import socket, time; s = socket.socket(); s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1); "
                "s.bind(('0.0.0.0', %d)); s.listen(16)\nwhile True: s.accept()[0].close()" % PROBE_PORT)
PROBE_CLIENT = "import socket, sys; socket.create_connection((sys.argv[1], %d), timeout=0.5).close()" % PROBE_PORT


def _reachable(lab, source, target):
    """A TCP connection from host ``source`` to host ``target``'s ROS_IP succeeds."""
    done = lab.hosts[source].run(["/usr/bin/python3", "-c", PROBE_CLIENT, lab.hosts[target].ip], MASTER_IP)
    return done.returncode == 0


def _route_device(lab, source, target):
    text = lab.hosts[source].run(["ip", "route", "get", lab.hosts[target].ip], MASTER_IP).stdout
    found = re.search(r"\bdev (\S+)", text)
    return found.group(1) if found else text


@pytest.mark.skipif(not _have_netns(), reason="needs root and `ip netns` (network namespaces)")
def test_link_cut_leaves_only_the_physical_world(tmp_path):
    """netns_lab's ``world`` channel: lab <-> robots over phys0, all else over eth0; a cut of robot1's
    eth0 leaves it reachable from the lab (the world node) only, and restore brings everything back."""
    hosts = ["master", "lab", "robot1", "robot2"]
    with netns_lab.Lab(hosts, str(tmp_path), prefix="agvrt", world=("lab", ["robot1", "robot2"])) as lab:
        for name in hosts:
            lab.hosts[name].popen(["/usr/bin/python3", "-c", PROBE_SERVER], "probe", MASTER_IP)
        pairs = [(a, b) for a in hosts for b in hosts if a != b]
        _wait(lambda: _reachable(lab, "robot2", "master"), 10.0, "the probe listeners", period_s=0.2)
        assert _route_device(lab, "lab", "robot1") == "phys0" and _route_device(lab, "robot1", "lab") == "phys0"
        for a, b in (("master", "robot1"), ("robot1", "robot2"), ("master", "lab"), ("robot1", "master")):
            assert _route_device(lab, a, b) == "eth0", (a, b)
        assert [p for p in pairs if not _reachable(lab, *p)] == []
        lab.cut("robot1")
        try:
            reached = sorted(p for p in pairs if _reachable(lab, *p))
        finally:
            lab.restore("robot1")
        with_cut = sorted(p for p in pairs if "robot1" not in p) + [("lab", "robot1"), ("robot1", "lab")]
        assert reached == sorted(with_cut)
        _wait(lambda: all(_reachable(lab, *p) for p in pairs), 10.0, "every pair after the restore", period_s=0.5)


@pytest.mark.skipif(not _have_netns(), reason="needs root and `ip netns` (network namespaces)")
def test_multihost_run_with_link_cut():
    from agv_common import config
    scenario_path = os.path.join(WS, "src", "agv_description", "config", "paper_experiment.yaml")
    scenario = config.load_scenario(scenario_path)
    assert tuple(sorted(s.id for s in scenario.robots)) == ROBOTS
    out = os.path.join(WS, "results", "multihost-%s" % time.strftime("%Y%m%d-%H%M%S", time.gmtime()))
    hosts = ["master", "lab"] + ["robot%d" % r for r in ROBOTS]
    load0 = os.getloadavg()
    previous = signal.signal(signal.SIGTERM, _sigterm)
    try:
        with netns_lab.Lab(hosts, os.path.join(out, "logs"), prefix="agvmh",
                           world=("lab", ["robot%d" % r for r in ROBOTS])) as lab:
            master_bag, local_bag = _start_system(lab, out, scenario)
            start, t_cut, t_restore, wall_s, alive_in_cut = _run_with_cut(lab, scenario.duration_s)
            ekf_alive = _cmd(lab, "robot%d" % CUT_ROBOT, "rosnode ping -c 1 /robot%d/ekf" % CUT_ROBOT).returncode == 0
    finally:
        signal.signal(signal.SIGTERM, previous)
    load1 = os.getloadavg()
    _finish_bag(master_bag)
    _finish_bag(local_bag)

    judge(out, master_bag, local_bag, scenario, start, t_cut, t_restore,
          {"wall_s": wall_s, "loadavg_1min_before": load0[0], "loadavg_1min_after": load1[0]}, alive_in_cut, ekf_alive)


def judge(out, master_bag, local_bag, scenario, start, t_cut, t_restore, extra, alive_in_cut, ekf_alive):
    """Figures (results/faults/link_cut.json) and the assertions of one run, from its two bags."""
    from agv_common import config

    from agv_lab import evaluation, report
    hardware = config.load_robot(config.default_paths()["robot"])
    cfg = report.load_evaluation_config()
    local_robot, cmd_t, frame_t = _local_rows(local_bag)
    run = _merged_run(master_bag, local_robot, scenario)
    assert abs(run.start_time_s - start) < 1e-3, "the bag's start signal differs from the one echoed"
    metrics = evaluation.evaluate(run, evaluation.EvalParams(hardware.body_radius_m, cfg.sample_dt_s))
    checks = evaluation.check_done_criteria(metrics, cfg.bounds)
    cut = cut_figures(run, cmd_t, frame_t, _master_times(master_bag, "/robot%d/ekf/odom" % CUT_ROBOT),
                      t_cut, t_restore)
    active = {CUT_ROBOT: _active_obstacles(local_bag, CUT_ROBOT), PARTNER: _active_obstacles(master_bag, PARTNER)}
    encounter = encounter_figures(run, active, report.apf_radii(cfg)[1], 2.0 * hardware.body_radius_m,
                                  t_cut, t_restore, cut["rejoin_delay_s"], cfg.sample_dt_s)
    sim_contacts = _sim_contacts(master_bag)
    figures = dict(extra, robot="robot%d" % CUT_ROBOT, camera_rate_hz=hardware.camera.rate_hz, out_dir=out)
    figures.update({"cut": cut, "encounter": encounter, "sim_contacts": sim_contacts,
                    "robots": {k: {key: v[key] for key in ("ekf_rmse_xy_m", "ekf_max_xy_m", "track_final_m",
                                                          "min_distance_m", "min_distance_to_m", "contacts")
                                   if key in v}
                               for k, v in metrics["robots"].items()},
                    "checks": [[name, bool(ok), text] for name, ok, text in checks]})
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
    assert not sim_contacts, "the world node counted contacts: %s" % sim_contacts
    if run.sim_contact_count is not None:
        assert run.sim_contact_count == 0, "the world node counted %d contacts" % run.sim_contact_count
    # robot 1 kept its own loop: localizing, detecting, driving, with bounded error, while cut off
    # (mid-encounter the behaviour tree may aim the camera at the robots for the whole cut: landmarks or robots)
    assert cut["ekf_during"]["samples"] > 0 and cut["landmark_obs_during"] + cut["device_obs_during"] > 0, cut
    assert cut["aruco_frames_rate_hz_during"] >= MIN_RATE_FRACTION * cut["aruco_frames_rate_hz_before"], cut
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
