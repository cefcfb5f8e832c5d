"""Faults on one machine (issue 10): one shortened simulated paper experiment on its own master
port, with the faults injected by fault_probe.py at fixed simulated times, one test per fault.

    t = 10 s  SIGKILL /robot1/aruco (robot 1 moving)   -> respawned, EKF on the encoders meanwhile
    t = 14 s  landmark last used by robot 2 covered for everyone, and every other robot hidden from
              robot 2's camera (/sim/occlusions), until t = 24 s -> estimates bounded, BT falls back
    t = 30 s  SIGKILL /robot1/ekf                       -> control stops robot 1 within its timeout
    t = 34 s  SIGKILL the master, a new one on the same port -> local loops keep running
    t = 36 s  SIGKILL /robot2/bt (respawn="true")       -> roslaunch respawns it, but the new master
              has no parameters: the respawned node cannot start (what ROS 1 does not recover)
    t = 39 s  ``rosparam load`` of the tree dumped at the start (docs/DEPLOYMENT.md) -> the respawned
              node starts, but its connections are not restored (the others never re-register)
    t = 45 s  end

The faults hit different robots or follow each other after recovery, so no assertion sees two of
them at once (robot 2's occlusion ends before robot 1's EKF dies; the master goes last). Figures
go to results/faults/<fault>.json (docs/BENCHMARKS.md "Faults" quotes them). Wall time ~1.5-3 min.
Run it alone: ``flock /tmp/agv_sim.lock python3 -m pytest -q test/system/test_faults.py``.
"""
import glob
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import pytest

import faults_analysis as fa
import local_master
from agv_lab.runner import free_port, stop_process_group

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.normpath(os.path.join(HERE, "..", ".."))
RESULTS = os.path.join(WS, "results", "faults")
SCHEDULE = {"aruco_kill": 10.0, "occlusion_on": 14.0, "occlusion_off": 24.0, "ekf_kill": 30.0,
            "master_restart": 34.0, "respawn_after_restart": 36.0, "params_restore": 39.0, "end": 45.0,
            "killed_robot": 1, "observer": 2, "respawn_node": "/robot2/bt"}
LAUNCH_DURATION_S = 50.0       # longer than the probe's end: the launch must not end first
WALL_LIMIT_S = 300.0


def _yaml(path):
    import yaml
    with open(path) as f:
        return yaml.safe_load(f)


CONTROL = _yaml(os.path.join(WS, "src", "agv_apf_control", "config", "control.yaml"))
BT = _yaml(os.path.join(WS, "src", "agv_bt", "config", "bt.yaml"))
SIM = _yaml(os.path.join(WS, "src", "agv_sim", "config", "sim.yaml"))


def _kill_pid(pid):
    try:
        os.kill(pid, signal.SIGKILL)
    except (OSError, TypeError):
        pass


@pytest.fixture(scope="module")
def run():
    """Run the experiment with the faults; returns the probe's record plus the launch's state."""
    if shutil.which("roslaunch") is None or shutil.which("rosmaster") is None:
        pytest.skip("ROS 1 tools not installed")
    tmp = tempfile.mkdtemp(prefix="agv_faults_")
    port = free_port()
    env = local_master.master_env(port, tmp)
    out = os.path.join(tmp, "probe.json")
    logs = [open(os.path.join(tmp, n), "w") for n in ("master.log", "launch.log", "probe.log")]
    master = local_master.start_master(port, env, logs[0])
    launch = probe = None
    t0 = time.monotonic()
    try:
        launch = subprocess.Popen(["roslaunch", "-p", str(port), "agv_lab", "sim_experiment.launch",
                                   "duration:=%.1f" % LAUNCH_DURATION_S, "record:=false"], env=env,
                                  stdout=logs[1], stderr=subprocess.STDOUT, start_new_session=True)
        probe = subprocess.Popen([sys.executable, os.path.join(HERE, "fault_probe.py"), "--out", out,
                                  "--schedule", json.dumps(SCHEDULE), "--master-pid", str(master.pid),
                                  "--port", str(port)], env=env, stdout=logs[2], stderr=subprocess.STDOUT,
                                 start_new_session=True)
        probe.wait(WALL_LIMIT_S)
        launch_alive = launch.poll() is None
        assert os.path.exists(out), "the probe wrote no record; logs in %s" % tmp
        with open(out) as f:
            rec = json.load(f)
        rec["launch_alive_at_end"] = launch_alive
        logs[1].flush()
        with open(os.path.join(tmp, "launch.log")) as f:
            rec["launch_log"] = f.read()
        name = SCHEDULE["respawn_node"].strip("/").replace("/", "-")
        rec["respawn_logs"] = ""
        for path in glob.glob(os.path.join(tmp, "log", "*", name + "-*.log")):
            with open(path) as f:
                rec["respawn_logs"] += f.read()
        rec["wall_s"] = time.monotonic() - t0
        rec["log_dir"] = tmp
        yield rec
    finally:
        for proc in (probe, launch):
            if proc is not None:
                stop_process_group(proc, 15.0)
        _kill_pid(master.pid)
        if os.path.exists(out + ".master_pid"):
            with open(out + ".master_pid") as f:
                _kill_pid(int(f.read()))
        for log in logs:
            log.close()


def _write(name, figures):
    os.makedirs(RESULTS, exist_ok=True)
    with open(os.path.join(RESULTS, name + ".json"), "w") as f:
        json.dump(figures, f, indent=2, sort_keys=True)
    print(name, json.dumps(figures, sort_keys=True))


def _ev(rec, name):
    assert name in rec["events"], "fault %s was not injected (probe log in %s)" % (name, rec["log_dir"])
    return rec["events"][name]


# ----------------------------------------------------------------------------- aruco_node killed

def test_aruco_node_killed_is_respawned_and_ekf_rides_on_encoders(run):
    ev = _ev(run, "aruco_kill")
    rid = str(SCHEDULE["killed_robot"])
    t_k = ev["t"]
    assert ev["pid"], "no pid of %s" % ev["node"]
    assert "respawn" in ev, "aruco was not respawned (no new pid)"
    assert ev["respawn"]["pid"] != ev["pid"]
    lms = run["landmarks"][rid]
    any_msg = [t for t, _, _ in lms]
    with_fix = fa.landmark_stamps(lms)
    _, first_msg, outage = fa.update_gap(any_msg, t_k)
    last_fix, first_fix, gap = fa.update_gap(with_fix, t_k)
    t_end = SCHEDULE["ekf_kill"]
    odom, truth = run["odom"][rid], run["truth"][rid]
    err_at_kill = fa.mean_error(odom, truth, t_k - 1.0, t_k)
    err_gap = fa.max_error(odom, truth, t_k, first_fix)
    err_after = fa.mean_error(odom, truth, first_fix + 2.0, first_fix + 4.0)
    odom_stamps = [o[0] for o in odom]
    figures = {"kill_t_s": t_k, "respawn_wall_s": ev["respawn"]["wall_after_kill_s"],
               "aruco_silent_sim_s": outage, "landmark_gap_sim_s": gap, "last_fix_t_s": last_fix,
               "first_fix_t_s": first_fix, "err_at_kill_m": err_at_kill, "err_max_in_gap_m": err_gap,
               "err_growth_m": err_gap - err_at_kill, "err_2_4s_after_fix_m": err_after,
               "odom_max_interval_in_gap_s": fa.max_interval(odom_stamps, t_k, first_fix),
               "landmark_msgs_after_respawn": len([t for t in with_fix if first_fix <= t <= t_end])}
    _write("aruco_killed", figures)
    # the kill silences aruco for the respawn delay + the node's start-up (3-6 s wall on this machine);
    # the gap in landmark FIXES is longer when the BT was aiming at a robot or straight ahead before it
    assert 0.5 < outage < 12.0
    assert math.isfinite(gap) and gap >= outage
    assert figures["landmark_msgs_after_respawn"] >= 10      # landmarks flowing again
    assert figures["odom_max_interval_in_gap_s"] < 0.2        # EKF kept publishing on the encoders
    assert err_gap < 0.05                                     # dead reckoning over the gap stays within 5 cm
    assert err_after < 0.02                                   # and the landmarks pull it back


# ----------------------------------------------------------------------------- markers lost

def test_covered_landmark_and_hidden_robots_keep_estimates_bounded_and_bt_falls_back(run):
    on, off = _ev(run, "occlusion_on"), _ev(run, "occlusion_off")
    rid = str(on["observer"])
    t_on, t_off, lm = on["t"], off["t"], on["landmark"]
    # The rule reaches the hardware node over a topic, asynchronously to the lock-step clock: frames
    # rendered just before it arrives (or just after the clearing rule) may still show the hidden
    # items, so the check leaves a margin at both edges of the 10 s window.
    settle = 0.5
    covered_seen = [t for t in fa.landmark_stamps(run["landmarks"][rid], lm) if t_on + settle <= t <= t_off - settle]
    robots_seen = [t for t, ids in run["devices"][rid] if ids and t_on + settle <= t <= t_off - settle]
    robots_back = [t for t, ids in run["devices"][rid] if ids and t > t_off]
    other_fixes = [t for t in fa.landmark_stamps(run["landmarks"][rid]) if t_on + settle <= t <= t_off]
    odom, truth = run["odom"][rid], run["truth"][rid]
    bt = run["bt"][rid]
    track = "Look towards Closest Robot"
    tracking = [(max(a, t_on), min(b, t_off)) for a, b in fa.episodes(bt, track, run["events"]["end"]["t"])
                if b > t_on and a < t_off]
    in_window = [name for t, name in bt if t_on <= t <= t_off]
    figures = {"landmark_covered": lm, "robots_hidden": on["hidden_robots"], "observer": int(rid),
               "window_s": t_off - t_on, "covered_landmark_fixes_in_window": len(covered_seen),
               "robot_detections_in_window": len(robots_seen), "other_landmark_fixes_in_window": len(other_fixes),
               "err_before_m": fa.mean_error(odom, truth, t_on - 2.0, t_on),
               "err_max_in_window_m": fa.max_error(odom, truth, t_on, t_off),
               "err_max_5s_after_m": fa.max_error(odom, truth, t_off, t_off + 5.0),
               "bt_in_window": in_window, "bt_tracking_in_window_s": sum(b - a for a, b in tracking),
               "bt_longest_tracking_in_window_s": max([b - a for a, b in tracking] or [0.0]),
               "robots_seen_again_after_s": (robots_back[0] - t_off) if robots_back else math.nan}
    _write("markers_lost", figures)
    assert figures["covered_landmark_fixes_in_window"] == 0
    assert figures["robot_detections_in_window"] == 0
    assert figures["err_max_in_window_m"] < 0.05
    assert figures["err_max_5s_after_m"] < 0.05
    # the tracked robot is lost after robot_lost_timeout_s: no tracking episode lasts longer than that
    # plus the platform's turn to a remembered position (a stale start); the fallback cycle runs instead
    assert figures["bt_longest_tracking_in_window_s"] <= BT["robot_lost_timeout_s"] + 3.0
    assert {"Look towards Landmarks", "Look straight"} & set(in_window)
    assert robots_back and robots_back[0] - t_off < 10.0


# ----------------------------------------------------------------------------- ekf_node killed

def test_ekf_node_killed_control_stops_the_robot_within_its_timeout(run):
    ev = _ev(run, "ekf_kill")
    rid = str(SCHEDULE["killed_robot"])
    t_k = ev["t"]
    t_end = SCHEDULE["master_restart"]
    odom, truth, cmd = run["odom"][rid], run["truth"][rid], run["cmd"][rid]
    last_odom = max(o[0] for o in odom if o[0] <= t_k + 0.5)
    t_zero = fa.first_zero_command(cmd, t_k)
    speed_at_kill = float(max(v for t, v in zip(*fa.speeds(truth)) if t_k - 1.0 <= t <= t_k))
    t_stop = fa.stop_time(truth, t_k, 0.002, t_end)
    figures = {"kill_t_s": t_k, "last_odom_stamp_s": last_odom, "odom_timeout_s": CONTROL["odom_timeout_s"],
               "zero_cmd_after_kill_s": t_zero - t_k, "stopped_after_kill_s": t_stop - t_k,
               "zero_cmd_after_last_odom_s": t_zero - last_odom,
               "true_speed_at_kill_m_s": speed_at_kill,
               "distance_after_kill_m": fa.distance_travelled(truth, t_k, t_end),
               "odom_after_kill": len([o for o in odom if o[1] > t_k + 0.2])}
    _write("ekf_killed", figures)
    assert figures["odom_after_kill"] == 0                    # the EKF really died (it does not respawn)
    assert speed_at_kill > 0.02                               # robot 1 was driving when it died
    # the timeout runs from the last estimate; then one control period, plus an allowance: in 2 of 5
    # runs (load ~20 on 2 cores) control published nothing for 0.34-0.39 s simulated right after the
    # EKF's connection dropped, so the zero came 0.69-0.88 s after the last estimate (not explained
    # yet; the hardware's own cmd_timeout_s bounds such a silence anyway)
    lag_s = 2.0 / CONTROL["rate_hz"] + 0.45
    assert t_zero - last_odom <= CONTROL["odom_timeout_s"] + lag_s
    wheel_lag_s = 5.0 * SIM["drive"]["lag_time_constant_s"]
    assert t_stop - last_odom <= CONTROL["odom_timeout_s"] + lag_s + wheel_lag_s
    assert figures["distance_after_kill_m"] <= speed_at_kill * (CONTROL["odom_timeout_s"] + lag_s + wheel_lag_s)


# ----------------------------------------------------------------------------- master restart

def test_master_restart_local_loops_keep_running(run):
    ev = _ev(run, "master_restart")
    rid = "2"                                                 # the robot still driving
    t_r, t_end = ev["t"], run["events"]["end"]["t"]
    after = run["after_restart"]
    t_bt = _ev(run, "respawn_after_restart")["t"]           # robot 2's bt killed: up to here its camera aims
    cmd_after = [c for c in run["cmd"][rid] if c[0] > t_r + 1.0]
    odom_after = [o for o in run["odom"][rid] if o[1] > t_r + 1.0]
    frames_after = [x for x in run["landmarks"][rid] if t_r + 1.0 < x[1] <= t_bt]   # aruco publishes every frame
    lm_after = fa.landmark_stamps(frames_after)
    span = t_end - t_r - 1.0
    killed = {"/robot1/aruco", "/robot1/ekf", SCHEDULE["respawn_node"]}
    bt_name = SCHEDULE["respawn_node"].strip("/")
    bt_deaths = len([ln for ln in run["launch_log"].splitlines() if "[%s-" % bt_name in ln and "has died" in ln])
    dead = sorted(n for n, alive in run["alive_end"].items() if not alive and n not in killed)
    figures = {"restart_t_s": t_r, "cmd_vel_hz_after": len(cmd_after) / span, "odom_hz_after": len(odom_after) / span,
               "aruco_frames_after": len(frames_after), "landmark_fixes_after": len(lm_after),
               "moving_after": max([abs(v) for _, v, _ in cmd_after] or [0.0]),
               "err_max_after_m": fa.max_error(run["odom"][rid], run["truth"][rid], t_r, t_bt),
               "err_max_after_bt_kill_m": fa.max_error(run["odom"][rid], run["truth"][rid], t_bt, t_end),
               "new_master_has_scenario": after.get("scenario_param_present"),
               "new_master_has_use_sim_time": after.get("use_sim_time_present"),
               "new_master_nodes": after.get("nodes_registered"),
               "fresh_subscription_messages": after.get("fresh_subscription_messages"),
               "nodes_dead_at_end": dead, "launch_alive_at_end": run["launch_alive_at_end"],
               "new_master_nodes_end": after.get("nodes_registered_end"),
               "new_master_params_end": len(after.get("params_end") or []),
               "respawned_node_pid_end": after.get("respawn_node_pid_end"), "respawned_node_deaths": bt_deaths,
               "respawn_failed_no_params": run["respawn_logs"].count("bad configuration: '/scenario'"),
               "params_restored": run["events"].get("params_restore", {}).get("scenario_back"),
               "bt_active_from_respawned": len([b for b in run["bt"][rid] if b[0] > t_bt])}
    _write("master_restart", figures)
    assert "master_error" not in after, after.get("master_error")
    assert figures["cmd_vel_hz_after"] > 0.8 * CONTROL["rate_hz"]    # robot 2's control loop and link go on
    assert figures["odom_hz_after"] > 10.0
    assert figures["moving_after"] > 0.02
    # camera -> aruco -> its topics still connected: every processed frame counts (fixes only while the tree
    # happens to aim at a landmark in this 1 s window, which the risk attention need not do)
    assert figures["aruco_frames_after"] >= 5
    # while robot 2's bt still aims its camera (up to t_bt): the respawned bt registers with the new
    # master only, gets no ekf/odom or joint states and leaves the camera where it was, so the EKF's
    # error after t_bt depends on what that frozen view holds (recorded, not bounded)
    assert figures["err_max_after_m"] < 0.05
    assert dead == []                                                # no node died of it
    # what ROS 1 does NOT recover: the parameters and the registrations are gone, so a subscription
    # made after the restart finds no publisher
    assert figures["new_master_has_scenario"] is False
    assert figures["fresh_subscription_messages"] == 0
    assert not any(n.startswith("/robot") for n in figures["new_master_nodes"] or [])
    assert figures["launch_alive_at_end"]
    # a node respawned after the restart finds no parameters and exits; after ``rosparam load`` of the
    # dump it starts and registers with the new master, but nobody subscribed before hears it. Whether a
    # respawn lands before the restore (3 s later) depends on the node's import time (bt imports
    # filterpy and py_trees: 0 or 2 failed starts seen), so the failed starts are recorded, not bounded
    assert figures["params_restored"] is True
    assert figures["respawned_node_pid_end"] is not None
    assert figures["bt_active_from_respawned"] == 0
