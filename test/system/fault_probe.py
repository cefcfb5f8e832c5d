#!/usr/bin/env python3
"""Fault injector and recorder for test_faults.py: a rospy node inside a running sim experiment.

At scheduled SIMULATED times (``--schedule`` JSON) it kills nodes by pid (SIGKILL, pids via
each node's XML-RPC ``getPid``), covers a landmark and hides robots from a camera
(``/sim/occlusions``), and kills + restarts the ROS master on its port. Meanwhile it records what
the evaluation needs (ground truth is read here only to score the run, never fed back) and at
the end writes one JSON file. The analysis and assertions live in faults_analysis.py / the tests.

Schedule keys (s of simulated time): aruco_kill, occlusion_on, occlusion_off, ekf_kill,
master_restart, respawn_after_restart (SIGKILL ``respawn_node``, a respawning node, after the
restart), end; robot ids: killed_robot (aruco and ekf of this robot), observer (the camera
whose robots are hidden; the covered landmark is the one this robot used last).
"""
import argparse
import json
import os
import signal
import subprocess
import time
import xmlrpc.client

import rosgraph
import rospy
from agv_msgs.msg import DeviceDetectionArray, LandmarkObservationArray
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from agv_common.transforms import yaw_from_quaternion

import local_master

CALLER = "/fault_probe"


def node_pid(master, name):
    """pid of node ``name`` registered with ``master`` (None when unknown or unreachable)."""
    try:
        uri = master.lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(CALLER)
        return int(pid) if code == 1 else None
    except Exception:          # noqa: BLE001 - unknown node, dead node or master: "no pid"
        return None


def _yaw(q):
    return yaw_from_quaternion(q.x, q.y, q.z, q.w)


class Probe:
    def __init__(self, args):
        self.args = args
        self.sched = json.loads(args.schedule)
        self.robots = [int(r) for r in args.robots.split(",")]
        self.master = rosgraph.Master(CALLER)
        self.rec = {"schedule": self.sched, "events": {}, "odom": {}, "truth": {}, "landmarks": {}, "devices": {},
                    "bt": {}, "cmd": {}, "after_restart": {}, "pids_start": {}, "alive_end": {}}
        self.done = set()
        self.truth_count = {}
        for rid in self.robots:
            ns = "/robot%d/" % rid
            key = str(rid)
            for name in ("odom", "truth", "landmarks", "devices", "bt", "cmd"):
                self.rec[name][key] = []
            rospy.Subscriber(ns + "ekf/odom", Odometry, self.on_odom, key, queue_size=50)
            rospy.Subscriber("/vrpn_client_node/robot%d/pose" % rid, PoseStamped, self.on_truth, key, queue_size=200)
            rospy.Subscriber(ns + "aruco/landmarks", LandmarkObservationArray, self.on_landmarks, key, queue_size=20)
            rospy.Subscriber(ns + "aruco/devices", DeviceDetectionArray, self.on_devices, key, queue_size=20)
            rospy.Subscriber(ns + "bt/active", String, self.on_bt, key, queue_size=10)
            rospy.Subscriber(ns + "cmd_vel", Twist, self.on_cmd, key, queue_size=50)
        self.pub_occ = rospy.Publisher("/sim/occlusions", String, queue_size=1, latch=True)
        self.new_master = None

    # ------------------------------------------------------------------ recording

    def now(self):
        return rospy.Time.now().to_sec()

    def on_odom(self, msg, key):
        p = msg.pose.pose
        self.rec["odom"][key].append((msg.header.stamp.to_sec(), self.now(), p.position.x, p.position.y,
                                      _yaw(p.orientation)))

    def on_truth(self, msg, key):
        n = self.truth_count.get(key, 0)
        self.truth_count[key] = n + 1
        if n % 5 == 0:                                       # 100 Hz -> 20 Hz is plenty
            p = msg.pose
            self.rec["truth"][key].append((msg.header.stamp.to_sec(), p.position.x, p.position.y,
                                           _yaw(p.orientation)))

    def on_landmarks(self, msg, key):
        self.rec["landmarks"][key].append((msg.header.stamp.to_sec(), self.now(),
                                           [int(o.landmark_id) for o in msg.observations]))

    def on_devices(self, msg, key):
        self.rec["devices"][key].append((msg.header.stamp.to_sec(), [int(d.robot_id) for d in msg.detections]))

    def on_bt(self, msg, key):
        self.rec["bt"][key].append((self.now(), msg.data))

    def on_cmd(self, msg, key):
        self.rec["cmd"][key].append((self.now(), msg.linear.x, msg.angular.z))

    # ------------------------------------------------------------------ faults

    def kill(self, name, event):
        pid = node_pid(self.master, name)
        self.rec["events"][event] = {"t": self.now(), "node": name, "pid": pid, "wall": time.time()}
        if pid:
            os.kill(pid, signal.SIGKILL)
        rospy.loginfo("fault_probe: SIGKILL %s (pid %s) at t=%.2f", name, pid, self.now())

    def watch_respawn(self, name, event):
        old = self.rec["events"][event]["pid"]
        pid = node_pid(self.master, name)
        if pid and pid != old and "respawn" not in self.rec["events"][event]:
            wall_s = time.time() - self.rec["events"][event]["wall"]
            self.rec["events"][event]["respawn"] = {"t": self.now(), "pid": pid, "wall_after_kill_s": wall_s}

    def occlusion_on(self):
        lms = self.rec["landmarks"][str(self.sched["observer"])]
        seen = [ids for _, _, ids in lms if ids]
        landmark = seen[-1][0] if seen else 1
        others = [r for r in self.args_all_robots() if r != self.sched["observer"]]
        doc = {"rules": [{"landmarks": [landmark]}, {"robots": others, "observers": [self.sched["observer"]]}]}
        self.pub_occ.publish(String(json.dumps(doc)))
        self.rec["events"]["occlusion_on"] = {"t": self.now(), "landmark": landmark, "hidden_robots": others,
                                              "observer": self.sched["observer"]}

    def args_all_robots(self):
        return [int(r) for r in self.args.all_robots.split(",")]

    def occlusion_off(self):
        self.pub_occ.publish(String("{}"))
        self.rec["events"]["occlusion_off"] = {"t": self.now()}

    def master_restart(self):
        t = self.now()
        os.kill(self.args.master_pid, signal.SIGKILL)
        time.sleep(0.5)
        self.new_master = subprocess.Popen(["rosmaster", "--core", "-p", str(self.args.port)],
                                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                           start_new_session=True)
        self.rec["events"]["master_restart"] = {"t": t, "old_pid": self.args.master_pid,
                                                "new_pid": self.new_master.pid}
        with open(self.args.out + ".master_pid", "w") as f:
            f.write(str(self.new_master.pid))
        rospy.loginfo("fault_probe: master restarted (pid %d) at t=%.2f", self.new_master.pid, t)

    def check_new_master(self):
        """What the new master knows, and whether a subscription made now finds a publisher."""
        out = self.rec["after_restart"]
        deadline = time.time() + 10.0
        while time.time() < deadline:
            try:
                self.master.getPid()
                break
            except Exception:      # noqa: BLE001 - the new master is still starting
                time.sleep(0.2)
        try:
            out["scenario_param_present"] = bool(self.master.hasParam("/scenario"))
            out["use_sim_time_present"] = bool(self.master.hasParam("/use_sim_time"))
            pubs, subs, _ = self.master.getSystemState()
            out["topics_with_publishers"] = sorted(t for t, _ in pubs)
            out["nodes_registered"] = sorted({n for _, ns in pubs + subs for n in ns})
        except Exception as err:   # noqa: BLE001
            out["master_error"] = str(err)
        rid = self.sched["observer"]
        self.fresh = []
        rospy.Subscriber("/robot%d/platform/joint_states" % rid, JointState, lambda m: self.fresh.append(self.now()))
        out["fresh_subscription_t"] = self.now()

    def dump_params(self):
        """The remedy of docs/DEPLOYMENT.md "Master restart", step 1: ``rosparam dump FILE /``."""
        self.param_file = self.args.out + ".params.yaml"
        subprocess.run(["rosparam", "dump", self.param_file, "/"], check=False, timeout=60)

    def restore_params(self):
        """Step 2, after the restart: ``rosparam load FILE /``; respawning nodes can start again."""
        t = self.now()
        code = subprocess.run(["rosparam", "load", self.param_file, "/"], check=False, timeout=60).returncode
        self.rec["events"]["params_restore"] = {"t": t, "rosparam_load_exit": code,
                                                "scenario_back": _has_param("/scenario")}

    def kill_by_start_pid(self, name, event):
        """Kill a node the new master does not know (by its pid from the start)."""
        pid = self.rec["pids_start"].get(name)
        self.rec["events"][event] = {"t": self.now(), "node": name, "pid": pid, "wall": time.time()}
        if pid:
            os.kill(pid, signal.SIGKILL)

    # ------------------------------------------------------------------ loop

    def due(self, key):
        if key in self.done or key not in self.sched or self.now() < self.sched[key]:
            return False
        self.done.add(key)
        return True

    def registered_nodes(self):
        pubs, subs, srvs = self.master.getSystemState()
        return {n for _, ns in pubs + subs + srvs for n in ns} - {CALLER}

    def record_pids(self, wanted, timeout_s=60.0):
        """Pids of every registered node, once the ``wanted`` ones are registered (a slow node, e.g. a bt
        importing filterpy at load, may register after 1 s of sim time; its pid is needed later)."""
        deadline = time.time() + timeout_s
        while not wanted <= self.registered_nodes() and time.time() < deadline:
            time.sleep(0.2)
        self.rec["pids_start"] = {n: node_pid(self.master, n) for n in sorted(self.registered_nodes())}

    def run(self):
        killed = "/robot%d" % self.sched["killed_robot"]
        while not rospy.is_shutdown() and self.now() < 1.0:
            time.sleep(0.05)
        wanted = {killed + "/aruco", killed + "/ekf"} | ({self.sched["respawn_node"]} if "respawn_node" in self.sched
                                                         else set())
        self.record_pids(wanted)
        if "params_restore" in self.sched:
            self.dump_params()
        while not rospy.is_shutdown():
            if self.due("aruco_kill"):
                self.kill(killed + "/aruco", "aruco_kill")
            if "aruco_kill" in self.rec["events"] and "master_restart" not in self.rec["events"]:
                self.watch_respawn(killed + "/aruco", "aruco_kill")
            if self.due("occlusion_on"):
                self.occlusion_on()
            if self.due("occlusion_off"):
                self.occlusion_off()
            if self.due("ekf_kill"):
                self.kill(killed + "/ekf", "ekf_kill")
            if self.due("master_restart"):
                self.master_restart()
                self.check_new_master()
            if self.due("respawn_after_restart"):
                self.kill_by_start_pid(self.sched["respawn_node"], "respawn_after_restart")
            if self.due("params_restore"):
                self.restore_params()
            if self.due("end"):
                break
            time.sleep(0.02)
        self.finish()

    def finish(self):
        out = self.rec["after_restart"]
        out["fresh_subscription_messages"] = len(getattr(self, "fresh", []))
        for name, pid in self.rec["pids_start"].items():
            alive = False
            if pid:
                try:
                    os.kill(pid, 0)
                    alive = True
                except OSError:
                    alive = False
            self.rec["alive_end"][name] = alive
        if "respawn_node" in self.sched:          # the respawned node may still be starting: wait a little
            deadline = time.time() + 15.0
            out["respawn_node_pid_end"] = None
            while out["respawn_node_pid_end"] is None and time.time() < deadline:
                out["respawn_node_pid_end"] = node_pid(self.master, self.sched["respawn_node"])
                time.sleep(0.3)
        try:
            pubs, subs, srvs = self.master.getSystemState()
            out["nodes_registered_end"] = sorted({n for _, ns in pubs + subs + srvs for n in ns})
            out["params_end"] = sorted(self.master.getParamNames())
        except Exception as err:   # noqa: BLE001
            out["master_error_end"] = str(err)
        self.rec["events"]["end"] = {"t": self.now()}
        with open(self.args.out, "w") as f:
            json.dump(self.rec, f)


def _has_param(name):
    return local_master.has_param(name, CALLER)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--schedule", required=True, help="JSON: simulated times of the faults")
    ap.add_argument("--robots", default="1,2", help="robots to record")
    ap.add_argument("--all-robots", default="1,2,3,4")
    ap.add_argument("--master-pid", type=int, required=True)
    ap.add_argument("--port", type=int, required=True)
    args = ap.parse_args(rospy.myargv()[1:])
    local_master.wait_for_launch("fault_probe", CALLER)
    rospy.init_node("fault_probe", disable_signals=True)
    Probe(args).run()


if __name__ == "__main__":
    main()
