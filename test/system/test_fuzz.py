"""Issue 10, faults: garbage on every input topic of every node (no crash, rejections counted).

One roscore on a free port; each node runs alone (params from the real YAML files: /scenario,
/robot1/robot, robot_id, its package's config) with /use_sim_time false. fuzz_driver.py sends
a seeded stream of hostile messages on every topic the node subscribes, then good input, and
checks the node's answer to it. Then: the node is still the same process (no respawn: nodes run
without roslaunch here), its answer to good input came, and it counted rejections (its summary
line at shutdown "rejected inputs: ...", or the EKF's /diagnostics rejected_total).
Writes results/faults/fuzz.json (one summary per node).
"""
import ast
import json
import os
import re
import signal
import subprocess
import sys
import time
import xmlrpc.client

import pytest
import yaml

from agv_bringup.runner import free_port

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
    "relay": ("agv_bringup", "platform_joint_relay", "platform_joint_relay", "/robot1",
              "agv_bringup/config/relay.yaml"),
    "markers": ("agv_bringup", "markers_node", "markers", "/", "agv_bringup/config/markers.yaml"),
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
    for _ in range(150):
        try:
            proxy.getSystemState("/fuzz")
            break
        except OSError:
            time.sleep(0.1)
    else:
        raise RuntimeError("roscore did not come up on port %d" % port)
    proxy.setParam("/fuzz", "/use_sim_time", False)
    proxy.setParam("/fuzz", "/scenario", _load("agv_bringup/config/paper_experiment.yaml"))
    robot = _load("agv_bringup/config/robot.yaml")
    with open(os.path.join(SRC, "agv_bringup", "urdf", "agv.urdf")) as f:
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
