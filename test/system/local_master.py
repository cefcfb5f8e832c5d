"""A private rosmaster for a whole-system test (its environment, its start), and the wait of a probe
process for the launch it watches. Shared by test_fuzz, test_faults and their probes; no test logic."""
import os
import signal
import subprocess
import sys
import time
import xmlrpc.client

import rosgraph


def master_env(port, ros_home):
    """os.environ for a master on 127.0.0.1:``port`` with logs under ``ros_home`` (no inherited
    ROS_HOSTNAME / ROS_NAMESPACE, which would move the test's nodes elsewhere)."""
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=ros_home, ROS_IP="127.0.0.1")
    env.pop("ROS_HOSTNAME", None)
    env.pop("ROS_NAMESPACE", None)
    return env


def master_up(uri, caller="/system_test"):
    """True once the master at ``uri`` answers."""
    try:
        return xmlrpc.client.ServerProxy(uri).getPid(caller)[0] == 1
    except OSError:
        return False


def start_master(port, env, log, timeout_s=30.0):
    """``rosmaster --core`` on ``port`` in its own process group, answering before this returns (Popen).
    Raises AssertionError (after killing it) when it does not answer within ``timeout_s``."""
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=log,
                              stderr=subprocess.STDOUT, start_new_session=True)
    t0 = time.monotonic()
    while not master_up(env["ROS_MASTER_URI"]):
        if time.monotonic() - t0 > timeout_s or master.poll() is not None:
            try:
                os.killpg(master.pid, signal.SIGKILL)
            except OSError:
                pass
            raise AssertionError("rosmaster did not come up on port %d" % port)
        time.sleep(0.2)
    return master


def has_param(name, caller):
    """True when the master (ROS_MASTER_URI) holds parameter ``name``; False also while it is not up."""
    try:
        return bool(rosgraph.Master(caller).hasParam(name))
    except Exception:          # noqa: BLE001 - master not up yet
        return False


def wait_for_launch(who, caller, param="/use_sim_time", timeout_s=60.0):
    """Block until the launch a probe watches has loaded its parameters (``param`` exists); exit the
    process naming ``who`` when it has not after ``timeout_s`` (wall)."""
    deadline = time.time() + timeout_s
    while not has_param(param, caller):
        if time.time() > deadline:
            sys.exit("%s: no %s on the master after %.0f s" % (who, param, timeout_s))
        time.sleep(0.2)
