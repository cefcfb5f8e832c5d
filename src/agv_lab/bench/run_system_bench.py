"""System cost benchmark: the whole simulated experiment's CPU per simulated second, in units of
this machine's bare ArUco detection, plus frame-to-command latency and what fusion buys.
Latency: per moving robot, for each non-empty aruco message in the window, the first cmd_vel the
recorder got after it (devices: read by the control node) or after the first ekf/odom that followed
it (landmarks), minus the image stamp, in simulated time (bag receive times: within one 20 ms
lock-step). RMSE: EKF poses and raw landmark fixes against the interpolated ground truth in the window.

    python3 src/agv_lab/bench/run_system_bench.py --out FILE.json [--teams 4 8] [--window-s 12]
        [--arg NAME:=VALUE ...]     (sim_experiment.launch arguments, e.g. description:=true)

Per team size N (the paper experiment for 4; for 8 its robots plus generated pairs,
system_cost.team_scenario), in its own process: launch sim_experiment.launch with the team launch
of agv_lab.launch_gen (recording, headless) on a free master port; once the simulated clock
passes --warmup-s, sum utime+stime of roslaunch and every descendant (/proc) over --window-s
simulated seconds, per node type. The bench takes --frames-per-robot camera frames of every robot
just before the window and, during the window, times the bare single-thread ArUco detection on
them one at a time (cv2.setNumThreads(1), VisionPipeline.detect_bare, the thread's CPU): the unit
sees the run's load. Keys:
  system.cpu_per_sim_s_N            CPU-s per simulated s of all the launch's processes
  system.cpu_per_sim_s_N.TYPE       the same per node type (summed over robots)
  system.detect_cpu_ms (_N)         bare detection CPU per frame, ms (median over the run's frames; N=4)
  system.cost_over_detection_N      cpu_per_sim_s_N / (frames per simulated s x detect_cpu_ms_N / 1000)
  system.rtf_N                      simulated s per wall s in the window (noisy on a shared machine)
  system.frame_to_cmd_ms_p95 (_median)   image stamp -> first cmd_vel using it, simulated ms, N=4
  ekf.rmse_over_landmark_only       EKF position RMSE / raw landmark fixes' RMSE, same run (N=4)
Only the ratios are comparable between machines and between loads.
"""
import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
WS = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
for _pkg in ("agv_aruco", "agv_common", "agv_bringup", "agv_lab"):
    sys.path.insert(0, os.path.join(WS, "src", _pkg, "src"))

import system_cost  # noqa: E402

from agv_lab import launch_gen  # noqa: E402
from agv_common import config  # noqa: E402
from agv_common.config import scenario_from_dict  # noqa: E402

CONFIG = os.path.join(WS, "src", "agv_description", "config")   # the scenarios


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(proc):
    for sig, wait_s in ((signal.SIGINT, 30.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        if proc.poll() is not None:
            return
        try:
            os.killpg(proc.pid, sig)
            proc.wait(wait_s)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            continue


# ---------------------------------------------------------------- one team, in its own process

class Probe:
    """The bench's own rospy node: the simulated clock and a few camera frames."""

    def __init__(self, robot_ids):
        import rospy
        from rosgraph_msgs.msg import Clock
        self.rospy = rospy
        self.now = None
        rospy.init_node("system_bench", anonymous=True, disable_signals=True)
        rospy.Subscriber("/clock", Clock, self._on_clock, queue_size=1)
        self.robot_ids = robot_ids

    def _on_clock(self, msg):
        self.now = msg.clock.to_sec()

    def wait_clock(self, t_s, wall_limit_s, while_waiting=None):
        """Wait until the simulated clock passes t_s, calling while_waiting() between polls."""
        t_end = time.monotonic() + wall_limit_s
        while (self.now is None or self.now < t_s) and time.monotonic() < t_end:
            if while_waiting is not None:
                while_waiting()
            time.sleep(0.05)
        if self.now is None or self.now < t_s:
            raise RuntimeError("simulated clock did not reach %.1f s (at %s)" % (t_s, self.now))
        return self.now

    def frames(self, per_robot, wall_limit_s):
        from sensor_msgs.msg import Image
        got = {rid: [] for rid in self.robot_ids}

        def take(msg, rid):
            if len(got[rid]) < per_robot and msg.encoding == "mono8":
                got[rid].append(np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)[:, :msg.width].copy())
        subs = [self.rospy.Subscriber("/robot%d/camera/color/image_raw" % rid, Image, take, callback_args=rid,
                                      queue_size=1, buff_size=2 ** 24) for rid in self.robot_ids]
        t_end = time.monotonic() + wall_limit_s
        while any(len(v) < per_robot for v in got.values()) and time.monotonic() < t_end:
            time.sleep(0.05)
        for sub in subs:
            sub.unregister()
        return [f for rid in self.robot_ids for f in got[rid]]


class DetectionTimer:
    """Bare single-thread detection CPU (ms, this thread's CPU) of the run's frames, timed one at a
    time while the run goes on: the unit then sees the same load on the cores as the run."""

    def __init__(self, frames):
        import cv2
        from agv_common.config import default_paths, load_robot, load_scenario
        from agv_aruco.params import load_params
        from agv_aruco.pipeline import VisionPipeline
        cv2.setNumThreads(1)
        paths = default_paths()
        self.pipe = VisionPipeline(load_params(), 1, load_robot(paths["robot"]), load_scenario(paths["scenario"]))
        self.frames, self.next, self.cpu_ms = frames, 0, []
        for frame in frames:
            self.pipe.detect_bare(frame)      # warm caches

    def __call__(self):
        frame = self.frames[self.next % len(self.frames)]
        self.next += 1
        t0 = time.thread_time()
        self.pipe.detect_bare(frame)
        self.cpu_ms.append(1e3 * (time.thread_time() - t0))

    def median_ms(self):
        return float(np.median(self.cpu_ms)) if self.cpu_ms else float("nan")


def bag_figures(bag_path, t0, t1):
    """frame_to_cmd latencies (s) of moving robots and the RMSE ratio, over [t0, t1] simulated."""
    import rosbag
    info, odom, cmd, ekf_rows, fix_rows, truth = {}, {}, {}, {}, {}, {}
    with rosbag.Bag(bag_path) as bag:
        for topic, msg, t_bag in bag.read_messages():
            parts = topic.strip("/").split("/")
            t = t_bag.to_sec()
            if parts[0] == "vrpn_client_node":
                p = msg.pose.position
                truth.setdefault(parts[1], []).append((msg.header.stamp.to_sec(), p.x, p.y))
                continue
            rid, kind = parts[0], "/".join(parts[1:])
            if kind == "aruco/landmarks" and msg.observations:
                info.setdefault(rid, []).append((msg.header.stamp.to_sec(), t, "ekf"))
                fix_rows.setdefault(rid, []).extend(
                    (msg.header.stamp.to_sec(), o.robot_pose.x, o.robot_pose.y) for o in msg.observations)
            elif kind == "aruco/devices" and msg.detections:
                info.setdefault(rid, []).append((msg.header.stamp.to_sec(), t, "direct"))
            elif kind == "ekf/odom":
                odom.setdefault(rid, []).append(t)
                p = msg.pose.pose.position
                ekf_rows.setdefault(rid, []).append((msg.header.stamp.to_sec(), p.x, p.y))
            elif kind == "cmd_vel":
                cmd.setdefault(rid, []).append(t)
    latencies = []
    for rid, times in cmd.items():
        frames = sorted(x for x in info.get(rid, []) if t0 <= x[0] <= t1)
        latencies += system_cost.frame_to_cmd_latencies(frames, sorted(odom.get(rid, [])), sorted(times))
    ekf_sq, fix_sq = [], []
    for rid, rows in truth.items():
        tr = np.array(sorted(rows))
        for store, src in ((ekf_sq, ekf_rows), (fix_sq, fix_rows)):
            rmse, n = system_cost.position_rmse(src.get(rid, []), tr, t0, t1)
            if n:
                store.append((rmse ** 2, n))

    def pooled(parts):
        return float(np.sqrt(sum(m * n for m, n in parts) / sum(n for _, n in parts))) if parts else float("nan")
    return latencies, pooled(ekf_sq), pooled(fix_sq)


def run_team(n_robots, args, out_path):
    with open(os.path.join(CONFIG, "paper_experiment.yaml")) as stream:
        base = yaml.safe_load(stream)
    tmp = tempfile.mkdtemp(prefix="system_bench_")
    scenario = system_cost.team_scenario(base, n_robots)
    scenario_file = os.path.join(tmp, "scenario.yaml")
    with open(scenario_file, "w") as stream:
        yaml.safe_dump(scenario, stream)
    bag = os.path.join(tmp, "run.bag")
    team, team_file, launch_file = scenario_from_dict(scenario), os.path.join(tmp, "team.launch"), os.path.join(
        tmp, "experiment.launch")
    launch_args = {"record": True, "bag": bag, "timed": False}
    launch_args.update(a.split(":=", 1) for a in args.arg)
    with open(team_file, "w") as stream:
        stream.write(launch_gen.team_launch_xml(team))
    with open(launch_file, "w") as stream:
        stream.write(launch_gen.experiment_launch_xml(team, scenario_file, team_file, launch_args))
    port = free_port()
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    log = open(os.path.join(tmp, "launch.log"), "w")
    proc = subprocess.Popen(["roslaunch", "-p", str(port), launch_file], stdout=log, stderr=subprocess.STDOUT,
                            start_new_session=True)
    figures = {}
    try:
        import rosgraph
        master = rosgraph.Master("/system_bench")
        t_end = time.monotonic() + args.wall_limit_s
        while True:             # rospy reads /use_sim_time once, at init_node
            try:
                if master.hasParam("/use_sim_time"):
                    break
            except OSError:
                pass
            if time.monotonic() > t_end:
                raise RuntimeError("no master on port %d" % port)
            time.sleep(0.2)
        probe = Probe([r["id"] for r in scenario["robots"]])
        probe.wait_clock(args.warmup_s - 2.0, args.wall_limit_s)
        timer = DetectionTimer(probe.frames(args.frames_per_robot, 120.0))
        sim0 = probe.wait_clock(args.warmup_s, args.wall_limit_s)
        cpu0, wall0 = system_cost.tree_cpu(proc.pid), time.monotonic()
        sim1 = probe.wait_clock(sim0 + args.window_s, args.wall_limit_s, timer)
        cpu1, wall1 = system_cost.tree_cpu(proc.pid), time.monotonic()
        sim_s = sim1 - sim0
        per_type = system_cost.cpu_by_type(cpu0, cpu1)
        key = "system.cpu_per_sim_s_%d" % n_robots
        figures[key] = sum(per_type.values()) / sim_s
        for kind, cpu in per_type.items():
            figures["%s.%s" % (key, kind)] = cpu / sim_s
        figures["system.rtf_%d" % n_robots] = sim_s / (wall1 - wall0)
        figures["_window"] = [sim0, sim1]
    finally:
        stop(proc)
        log.close()
    figures["_frames_per_sim_s"] = camera_rate_hz() * n_robots
    figures["_detect_cpu_ms"], figures["_detections"] = timer.median_ms(), len(timer.cpu_ms)
    if os.path.exists(bag + ".active") and not os.path.exists(bag):
        subprocess.call(["rosbag", "reindex", bag + ".active"], stdout=subprocess.DEVNULL)
        os.rename(bag + ".active", bag)
    latencies, ekf_rmse, fix_rmse = bag_figures(bag, *figures["_window"])
    figures["_latencies_s"] = latencies
    figures["_ekf_rmse_m"], figures["_fix_rmse_m"] = ekf_rmse, fix_rmse
    with open(out_path, "w") as stream:
        json.dump(figures, stream)
    if not args.keep:
        subprocess.call(["rm", "-rf", tmp])
    else:
        print("system bench: kept %s" % tmp)


def camera_rate_hz():
    with open(config.default_paths()["robot"]) as stream:
        return float(yaml.safe_load(stream)["camera"]["rate_hz"])


# ---------------------------------------------------------------- all teams

def combine(parts):
    """The published figures from the per-team results {N: figures}."""
    out = {}
    first = parts[min(parts)]
    out["system.detect_cpu_ms"] = first["_detect_cpu_ms"]
    for n, fig in sorted(parts.items()):      # each team in units of the detection timed in its own run
        out.update({k: v for k, v in fig.items() if not k.startswith("_")})
        out["system.detect_cpu_ms_%d" % n] = fig["_detect_cpu_ms"]
        out["system.cost_over_detection_%d" % n] = (
            fig["system.cpu_per_sim_s_%d" % n] / (fig["_frames_per_sim_s"] * fig["_detect_cpu_ms"] / 1e3))
    lat = first["_latencies_s"]
    out["system.frame_to_cmd_ms_p95"] = 1e3 * system_cost.percentile(lat, 95)
    out["system.frame_to_cmd_ms_median"] = 1e3 * system_cost.percentile(lat, 50)
    out["system.frame_to_cmd_count"] = len(lat)
    out["ekf.rmse_over_landmark_only"] = first["_ekf_rmse_m"] / first["_fix_rmse_m"]
    out["ekf.system_rmse_m"], out["ekf.system_landmark_fix_rmse_m"] = first["_ekf_rmse_m"], first["_fix_rmse_m"]
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--teams", type=int, nargs="+", default=[4, 8], help="team sizes (the first: unit, latency)")
    parser.add_argument("--warmup-s", type=float, default=8.0, help="simulated s before the window (start at 5 s)")
    parser.add_argument("--window-s", type=float, default=12.0, help="simulated s measured")
    parser.add_argument("--frames-per-robot", type=int, default=5)
    parser.add_argument("--wall-limit-s", type=float, default=400.0, help="wall s to wait for a clock target")
    parser.add_argument("--arg", action="append", default=[], help="sim_experiment.launch argument NAME:=VALUE")
    parser.add_argument("--keep", action="store_true", help="keep the run directory (bag, launch log)")
    parser.add_argument("--team", type=int, default=0, help=argparse.SUPPRESS)    # internal: one team
    args = parser.parse_args()
    if args.team:
        run_team(args.team, args, args.out)
        return 0
    parts = {}
    for n in args.teams:
        part = args.out + ".team%d" % n
        cmd = [sys.executable, __file__, "--team", str(n), "--out", part, "--warmup-s", str(args.warmup_s),
               "--window-s", str(args.window_s), "--frames-per-robot", str(args.frames_per_robot),
               "--wall-limit-s", str(args.wall_limit_s)]
        cmd += sum((["--arg", a] for a in args.arg), []) + (["--keep"] if args.keep else [])
        print("system bench: %d robots" % n, flush=True)
        subprocess.run(cmd, check=True)
        with open(part) as stream:
            parts[n] = json.load(stream)
        print("system bench: %d robots: %.3f CPU-s per simulated s, detection %.2f ms, rtf %.2f" % (
            n, parts[n]["system.cpu_per_sim_s_%d" % n], parts[n]["_detect_cpu_ms"], parts[n]["system.rtf_%d" % n]),
            flush=True)
        os.unlink(part)
    out = combine(parts)
    with open(args.out, "w") as stream:
        json.dump(out, stream, indent=2, sort_keys=True)
    print(json.dumps(out, indent=2, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
