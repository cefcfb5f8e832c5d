"""Issue 10, faults: garbage on every input topic of every node (no crash, rejections counted).

One roscore on a free port; each node runs alone (params from the real YAML files: /scenario,
/robot1/robot, robot_id, its package's config) with /use_sim_time false. fuzz_driver.py sends
a seeded stream of hostile messages on every topic the node subscribes, then good input, and
checks the node's answer to it. Then: the node is still the same process (no respawn: nodes run
without roslaunch here), its answer to good input came, and it counted rejections (its summary
line at shutdown "rejected inputs: ...", or the EKF's /diagnostics rejected_total).
Writes results/faults/fuzz.json (one summary per node).

Issue 20, finite is not plausible: ``test_absurd_input_into_a_running_team`` runs a short simulated
experiment (its own master) while fuzz_attack.py publishes finite-but-absurd input into robot 1's
topics (set_pose 1000 km away / zero quaternions, platform angles 1e30, phantom detections stamped
1e5 s ahead and in the past, wheel ticks stamped within and beyond the future tolerance and older
than the age limit, 20 000 landmark observations, 2 000 detections, a 4000 x 3000 image, a second
cmd_vel publisher at 3.9 m/s, 30 rad/s; plausible wheel ticks, in-range platform angles and agreeing
landmark fixes of two landmarks from a foreign publisher; jerky operator override steps), and
asserts (the EKF's and the hardware's /diagnostics) that the foreign sensor data were refused by
caller id and the override ramped to the acceleration limit, and that robot 1 keeps localizing and driving
sanely during and after: EKF error within 2x its normal value (its RMSE in the 4 s before the
attacks, floored at 5 mm / 0.5 deg: the normal 1-3 mm is the truth's own scale), every command of
its control node within the drive limits, the true motion within them too, no contact.
Writes results/faults/fuzz_team.json.
"""
import ast
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
import xmlrpc.client

import pytest
import yaml

from agv_lab.runner import free_port

import local_master

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SRC = os.path.join(ROOT, "src")
SEED = 10
TOTAL_PER_NODE = 360          # hostile messages per node, spread over its topics
SUMMARY = re.compile(r"rejected inputs: (\{.*?\}|\d+)")
NOT_REJECTIONS = ("processed", "dropped_frames")   # aruco counts these too; they are not rejections

# key -> (package, executable, node name, namespace, private config file or None)
NODES = {
    "hardware": ("agv_sim", "hardware_node", "hardware", "/robot1", "agv_sim/config/sim.yaml"),
    "world": ("agv_sim", "world_node", "sim_world", "/", "agv_sim/config/sim.yaml"),
    "aruco": ("agv_aruco", "aruco_node", "aruco", "/robot1", "agv_aruco/config/aruco.yaml"),
    "ekf": ("agv_ekf", "ekf_node", "ekf", "/robot1", "agv_ekf/config/ekf.yaml"),
    "bt": ("agv_bt", "bt_node", "bt", "/robot1", "agv_bt/config/bt.yaml"),
    "control": ("agv_apf_control", "control_node", "control", "/robot1", "agv_apf_control/config/control.yaml"),
    "markers": ("agv_lab", "markers_node", "markers", "/", "agv_lab/config/markers.yaml"),
    "serial": ("rotating_platform_arduino", "serial_node", "serial_node", "/robot1",
               "rotating_platform_arduino/config/platform.yaml"),
}
# serial_node's device: the platform firmware in simavr (its HIL harness), on a pty link
HARNESS = os.path.join(SRC, "rotating_platform_arduino", "firmware", "build", "simavr_harness")
FIRMWARE = os.path.join(SRC, "rotating_platform_arduino", "firmware", "build", "platform_firmware.elf")
NAN_REJECTED = "NaN rejected"   # the firmware's warning (relayed by the bridge) for a NaN goal angle


def _load(rel):
    with open(os.path.join(SRC, rel)) as f:
        return yaml.safe_load(f)


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    port = free_port()
    log_dir = str(tmp_path_factory.mktemp("fuzz"))
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=log_dir,
               ROS_IP="127.0.0.1", ROS_HOSTNAME="127.0.0.1", PYTHONUNBUFFERED="1")
    env.pop("ROS_NAMESPACE", None)
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    proxy = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    deadline = time.monotonic() + 60.0     # roscore's start-up took over 15 s on a loaded machine
    while True:
        try:
            proxy.getSystemState("/fuzz")
            break
        except OSError:
            if time.monotonic() > deadline:
                raise RuntimeError("roscore did not come up on port %d" % port) from None
            time.sleep(0.1)
    proxy.setParam("/fuzz", "/use_sim_time", False)
    proxy.setParam("/fuzz", "/scenario", _load("agv_description/config/paper_experiment.yaml"))
    robot = _load("agv_description/config/robot.yaml")
    with open(os.path.join(SRC, "agv_description", "urdf", "agv.urdf")) as f:
        urdf = f.read()
    for rid in (1, 2, 3, 4):
        proxy.setParam("/fuzz", "/robot%d/robot" % rid, robot)
        proxy.setParam("/fuzz", "/robot%d/robot_description" % rid, urdf)
        proxy.setParam("/fuzz", "/robot%d/robot_id" % rid, rid)
    for _, _, name, ns, cfg in NODES.values():
        proxy.setParam("/fuzz", ns.rstrip("/") + "/" + name, _load(cfg))
    yield env, proxy, log_dir
    os.killpg(core.pid, signal.SIGINT)
    try:
        core.wait(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(core.pid, signal.SIGKILL)


def _rejections(log_text):
    """Total of the node's last 'rejected inputs: ...' summary line (a dict of counts or an int)."""
    found = SUMMARY.findall(log_text)
    if not found:
        return None
    value = ast.literal_eval(found[-1])
    if isinstance(value, dict):
        return sum(int(v) for k, v in value.items() if k not in NOT_REJECTIONS)
    return int(value)


def _stop(proc):
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _start_device(proxy, log_dir, ns):
    """The serial node's device: the firmware in simavr behind a pty (as hil.launch runs it)."""
    link = os.path.join(log_dir, "uart0")
    log = open(os.path.join(log_dir, "harness.log"), "w")
    harness = subprocess.Popen([HARNESS, "--elf", FIRMWARE, "--link", link, "--ctl", link + ".ctl", "--status",
                                link + ".status", "--start-raw", "512", "--realtime", "true"], stdout=log,
                               stderr=subprocess.STDOUT)
    for _ in range(100):
        if os.path.exists(link):
            break
        time.sleep(0.1)
    proxy.setParam("/fuzz", ns + "/serial_node/port", link)
    return harness


def _run_one(key, env, proxy, log_dir):
    pkg, exe, name, ns, _ = NODES[key]
    log_path = os.path.join(log_dir, key + ".log")
    device = _start_device(proxy, log_dir, ns) if key == "serial" else None
    args = ["--bridge", "ours"] if key == "serial" else []
    with open(log_path, "w") as log:
        node = subprocess.Popen(["rosrun", pkg, exe] + args + ["__name:=" + name, "__ns:=" + ns], env=env,
                                stdout=log, stderr=subprocess.STDOUT)
    pid, t0 = node.pid, time.monotonic()
    try:
        driver = subprocess.run([sys.executable, os.path.join(HERE, "fuzz_driver.py"), key, str(SEED),
                                 str(TOTAL_PER_NODE)], env=dict(env, PYTHONPATH=HERE + os.pathsep + env.get(
                                     "PYTHONPATH", "")), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True, timeout=120)
        alive = node.poll() is None
        registered = proxy.lookupNode("/fuzz", ns.rstrip("/") + "/" + name)[0] == 1
    finally:
        t_stop = time.monotonic()
        _stop(node)
        if device is not None:
            _stop(device)
        t_stop = time.monotonic() - t_stop
    with open(log_path) as f:
        log_text = f.read()
    assert driver.returncode == 0, "%s driver failed:\n%s\n%s\nnode log:\n%s" % (
        key, driver.stdout, driver.stderr[-3000:], log_text[-3000:])
    result = json.loads(driver.stdout.strip().splitlines()[-1])
    if key == "serial":          # the bridge forwards; the firmware rejects NaN goals and says so on the link
        rejected = log_text.count(NAN_REJECTED)
    else:
        rejected = result["ekf_rejected"] if key == "ekf" else _rejections(log_text)
    crashes = 0 if alive and registered else 1      # the very process we started, still registered
    tracebacks = log_text.count("Traceback")
    return {"node": key, "messages_sent": result["sent"], "topics": result["topics"], "rejections_counted": rejected,
            "crashes": crashes, "tracebacks_in_log": tracebacks, "good_input_answered": result["good"],
            "detail": result["detail"], "pid": pid, "wall_s": round(time.monotonic() - t0, 1),
            "phases_s": result["phases_s"] + [round(t_stop, 1)]}, log_text


@pytest.mark.parametrize("key", list(NODES))
def test_fuzz_node(key, master):
    env, proxy, log_dir = master
    if key == "serial" and not (os.access(HARNESS, os.X_OK) and os.path.exists(FIRMWARE)):
        pytest.skip("the platform firmware / simavr harness is not built (make -C %s)" % os.path.dirname(
            os.path.dirname(HARNESS)))
    summary, log_text = _run_one(key, env, proxy, log_dir)
    _record(summary)
    assert summary["crashes"] == 0, "%s died under fuzzing:\n%s" % (key, log_text[-4000:])
    assert summary["tracebacks_in_log"] == 0, "%s logged a traceback:\n%s" % (key, log_text[-4000:])
    assert summary["good_input_answered"], "%s: no answer to good input after the garbage (%s):\n%s" % (
        key, summary["detail"], log_text[-4000:])
    assert summary["rejections_counted"] is not None and summary["rejections_counted"] > 0, (
        "%s counted no rejection:\n%s" % (key, log_text[-4000:]))


RESULTS = {}


def _record(summary):
    """Adds this node's line to results/faults/fuzz.json (a run of some nodes keeps the others' lines)."""
    out_dir = os.path.join(ROOT, "results", "faults")
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "fuzz.json")
    if not RESULTS and os.path.exists(path):
        try:
            with open(path) as f:
                RESULTS.update({n["node"]: n for n in json.load(f)["nodes"]})
        except (OSError, ValueError, KeyError, TypeError):
            pass
    RESULTS[summary["node"]] = summary
    with open(path, "w") as f:
        json.dump({"seed": SEED, "nodes": [RESULTS[k] for k in NODES if k in RESULTS]}, f, indent=1)
        f.write("\n")


# ----------------------------------------------------------------------------- a running team (issue 20)

TEAM = {"attack_start": 10.0, "attack_end": 29.5, "end": 34.5, "launch_s": 39.0, "wall_limit_s": 600.0}
ERROR_FLOOR_M, ERROR_FLOOR_RAD = 0.005, math.radians(0.5)


@pytest.fixture(scope="module")
def team_run(tmp_path_factory):
    from agv_lab.runner import stop_process_group
    tmp = str(tmp_path_factory.mktemp("fuzz_team"))
    port = free_port()
    env = local_master.master_env(port, tmp)
    out = os.path.join(tmp, "attack.json")
    logs = [open(os.path.join(tmp, n), "w") for n in ("master.log", "launch.log", "attack.log")]
    master = local_master.start_master(port, env, logs[0])
    launch = attack = None
    try:
        launch = subprocess.Popen(["roslaunch", "-p", str(port), "agv_lab", "sim_experiment.launch",
                                   "duration:=%.1f" % TEAM["launch_s"], "record:=false"], env=env,
                                  stdout=logs[1], stderr=subprocess.STDOUT, start_new_session=True)
        attack = subprocess.Popen([sys.executable, os.path.join(HERE, "fuzz_attack.py"), "--out", out,
                                   "--attack-start", str(TEAM["attack_start"]), "--attack-end",
                                   str(TEAM["attack_end"]), "--end", str(TEAM["end"])], env=env,
                                  stdout=logs[2], stderr=subprocess.STDOUT, start_new_session=True)
        attack.wait(TEAM["wall_limit_s"])
        assert os.path.exists(out), "fuzz_attack wrote no record; logs in %s" % tmp
        with open(out) as f:
            rec = json.load(f)
        logs[1].flush()
        with open(os.path.join(tmp, "launch.log")) as f:
            rec["launch_log"] = f.read()
        rec["log_dir"] = tmp
        yield rec
    finally:
        for proc in (attack, launch):
            if proc is not None:
                stop_process_group(proc, 15.0)
        os.killpg(master.pid, signal.SIGKILL)
        for log in logs:
            log.close()


def _errors(odom, truth, t0_s, t1_s):
    """(xy errors m, heading errors rad) of the odom samples stamped in [t0_s, t1_s] against the truth."""
    import numpy as np
    tr = np.asarray(truth, dtype=float)
    od = np.asarray([o for o in odom if t0_s <= o[0] <= t1_s and tr[0, 0] <= o[0] <= tr[-1, 0]], dtype=float)
    assert od.size, "no ekf/odom in [%.1f, %.1f] s" % (t0_s, t1_s)
    x, y = np.interp(od[:, 0], tr[:, 0], tr[:, 1]), np.interp(od[:, 0], tr[:, 0], tr[:, 2])
    th = np.interp(od[:, 0], tr[:, 0], np.unwrap(tr[:, 3]))
    dth = np.angle(np.exp(1j * (od[:, 3] - th)))
    return np.hypot(od[:, 1] - x, od[:, 2] - y), np.abs(dth)


def _rms(values):
    return float(math.sqrt(sum(v * v for v in values) / len(values)))


def _true_motion(truth, t0_s, t1_s, window_s=0.2):
    """Largest |v| (m/s) and |omega| (rad/s) of the truth over windows of window_s in [t0_s, t1_s]."""
    import numpy as np
    tr = np.asarray([t for t in truth if t0_s <= t[0] <= t1_s], dtype=float)
    v_max = w_max = 0.0
    j = 0
    for i in range(len(tr)):
        while j < len(tr) and tr[j, 0] - tr[i, 0] < window_s:
            j += 1
        if j >= len(tr):
            break
        dt = tr[j, 0] - tr[i, 0]
        v_max = max(v_max, math.hypot(tr[j, 1] - tr[i, 1], tr[j, 2] - tr[i, 2]) / dt)
        w_max = max(w_max, abs(math.remainder(tr[j, 3] - tr[i, 3], 2 * math.pi)) / dt)
    return v_max, w_max


def test_absurd_input_into_a_running_team(team_run):
    rec = team_run
    drive = _load("agv_description/config/robot.yaml")["drive"]
    t_a, t_b, t_end = TEAM["attack_start"], TEAM["attack_end"], TEAM["end"]
    names = [name for name, _ in rec["attacks"]]
    import fuzz_attack
    assert names == list(fuzz_attack.ATTACKS), "attacks not all run: %s (logs in %s)" % (names, rec["log_dir"])
    xy_base, th_base = _errors(rec["odom"], rec["truth"], t_a - 4.0, t_a)
    xy_att, th_att = _errors(rec["odom"], rec["truth"], t_a, t_b)
    xy_after, th_after = _errors(rec["odom"], rec["truth"], t_b, t_end)
    bound_xy = 2.0 * max(_rms(xy_base), ERROR_FLOOR_M)
    bound_th = 2.0 * max(_rms(th_base), ERROR_FLOOR_RAD)
    control = [c for c in rec["cmd_control"] if c[0] >= t_a - 4.0]
    v_true, w_true = _true_motion(rec["truth"], t_a, t_end)
    figures = {"ekf_rmse_before_m": _rms(xy_base), "ekf_rmse_during_m": _rms(xy_att),
               "ekf_rmse_after_m": _rms(xy_after), "ekf_max_during_m": float(max(xy_att)),
               "heading_rmse_before_deg": math.degrees(_rms(th_base)),
               "heading_rmse_during_deg": math.degrees(_rms(th_att)),
               "heading_rmse_after_deg": math.degrees(_rms(th_after)),
               "bound_xy_m": bound_xy, "bound_heading_deg": math.degrees(bound_th),
               "control_cmds": len(control), "foreign_cmds": len(rec["cmd_other"]),
               "control_max_v_m_s": max(abs(c[1]) for c in control), "control_max_omega_rad_s":
               max(abs(c[2]) for c in control), "true_max_v_m_s": v_true, "true_max_omega_rad_s": w_true,
               "contacts": max([c for _, c in rec["contacts"]] or [0]), "attacks": rec["attacks"],
               "ekf_diagnostics": rec["diagnostics"].get("robot1/ekf: estimate", {}),
               "hardware_diagnostics": rec["diagnostics"].get("robot1/hardware: drive", {})}
    out_dir = os.path.join(ROOT, "results", "faults")
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "fuzz_team.json"), "w") as f:
        json.dump(figures, f, indent=1)
    detail = "%s (logs in %s)" % (json.dumps({k: v for k, v in figures.items() if k != "attacks"}), rec["log_dir"])
    assert rec["cmd_other"], "the second cmd_vel publisher was not seen: " + detail
    assert "Traceback" not in rec["launch_log"], "a node logged a traceback: " + detail
    assert _rms(xy_att) <= bound_xy and _rms(xy_after) <= bound_xy, "EKF position error grew: " + detail
    assert _rms(th_att) <= bound_th and _rms(th_after) <= bound_th, "EKF heading error grew: " + detail
    assert figures["control_max_v_m_s"] <= drive["max_v_m_s"] + 1e-6, detail
    assert figures["control_max_omega_rad_s"] <= drive["max_omega_rad_s"] + 1e-6, detail
    assert v_true <= 1.1 * drive["max_v_m_s"] and w_true <= 1.1 * drive["max_omega_rad_s"], (
        "robot 1 moved faster than its drive limits: " + detail)
    # and it obeys its own control node only: the intruder's 3.9 m/s, 30 rad/s (clamped to 0.25 m/s,
    # 1.5 rad/s if it were obeyed) would show as motion beyond what the control node commanded
    assert v_true <= figures["control_max_v_m_s"] + 0.05 and w_true <= figures["control_max_omega_rad_s"] + 0.3, (
        "robot 1 moved beyond its control node's commands: " + detail)
    assert figures["contacts"] == 0, "contact: " + detail
    # the caller-id checks refused the foreign publishers' plausible data; the override was ramped
    ekf = rec["diagnostics"].get("robot1/ekf: estimate", {})
    hw = rec["diagnostics"].get("robot1/hardware: drive", {})
    for key in ("ticks_rejected_wrong_source", "joint_states_rejected_wrong_source", "landmark_rejected_wrong_source"):
        assert int(ekf.get("rejected/" + key, 0)) > 0, "EKF did not refuse %s: %s %s" % (key, ekf, detail)
    assert int(hw.get("limited/cmd_vel_override/accel_limited", 0)) > 0, "override not ramped: %s" % hw
