#!/usr/bin/env python3
"""agv_sim benchmark: render time of a busy frame and the simulator's achieved real-time factor.

    python3 src/agv_sim/bench/run_bench.py --out FILE.json

- ``sim.render_ms_median``: median wall time (ms) of one noisy 640x480 frame with two diamonds and
  two other robots' devices in view (CameraRenderer.render, one core).
- ``sim.rtf_4_robots`` / ``sim.rtf_16_robots``: the real ROS nodes (world node + N hardware nodes,
  cameras rendering at 15 Hz, /use_sim_time true, real_time_factor 0 = as fast as the lock-step
  allows) on a private master; simulated seconds advanced per wall second after start-up. The
  scenario's robots are repeated on a grid when N exceeds it.
"""
import argparse
import json
import math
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
sys.path.insert(0, os.path.join(HERE, "..", "src"))

from agv_common import config  # noqa: E402

from agv_sim.render import CameraRenderer, camera_pose_in_map  # noqa: E402


def render_ms_median(frames=100):
    paths = config.default_paths()
    hw, scenario = config.load_robot(paths["robot"]), config.load_scenario(paths["scenario"])
    renderer = CameraRenderer(hw, scenario)
    lm = scenario.landmarks.items[1]
    T_mc = camera_pose_in_map((lm.x + 0.35, lm.y - 1.8, math.pi / 2), 0.0, hw)
    robots = [(2, (lm.x + 0.1, lm.y - 0.9, 0.3), 0.2), (3, (lm.x + 0.6, lm.y - 1.0, -2.0), 1.0)]
    rng = np.random.default_rng(0)
    renderer.render(T_mc, robots, rng=rng)
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        renderer.render(T_mc, robots, rng=rng)
        times.append(time.perf_counter() - start)
    return 1000.0 * float(np.median(times))


def scenario_with(n_robots):
    """The paper scenario with robots 1..n (extra ones standing on a grid, 0.6 m apart)."""
    d = config.load_yaml(config.default_paths()["scenario"])
    robots = [r for r in d["robots"] if r["id"] <= n_robots]
    k = 0
    while len(robots) < n_robots:
        x, y = 0.4 + 0.6 * (k % 6), 0.35 + 0.6 * (k // 6)
        k += 1
        if any(math.hypot(x - r["initial_pose"]["x"], y - r["initial_pose"]["y"]) < 0.55 for r in robots):
            continue
        robots.append({"id": len(robots) + 1, "moving": False, "initial_pose": {"x": x, "y": y, "theta": 1.57}})
    d["robots"] = robots
    return d


def launch_file(n_robots, scenario_yaml):
    hardware = "\n".join('  <group ns="robot%d"><include file="$(find agv_sim)/launch/hardware.launch">'
                         '<arg name="robot_id" value="%d"/></include></group>' % (i, i) for i in range(1, n_robots + 1))
    return """<launch>
  <param name="/use_sim_time" value="true"/>
  <rosparam command="load" file="%s" ns="scenario"/>
  <include file="$(find agv_sim)/launch/world.launch"><arg name="real_time_factor" value="0.0"/></include>
%s
</launch>
""" % (scenario_yaml, hardware)


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def clock_seconds(env):
    """Simulated time (s) of one /clock message read with rostopic, or None."""
    try:
        out = subprocess.run(["rostopic", "echo", "-n", "1", "/clock"], env=env, capture_output=True, text=True,
                             timeout=20).stdout
        fields = {k.strip(): v.strip() for k, v in (line.split(":", 1) for line in out.splitlines() if ":" in line)}
        return float(fields["secs"]) + float(fields["nsecs"]) * 1e-9
    except (subprocess.TimeoutExpired, ValueError, KeyError):
        return None


def achieved_rtf(n_robots, window_s=10.0, startup_s=60.0):
    tmp = tempfile.mkdtemp(prefix="agv_sim_bench_")
    scenario_yaml = os.path.join(tmp, "scenario.yaml")
    with open(scenario_yaml, "w") as f:
        yaml.safe_dump(scenario_with(n_robots), f)
    launch = os.path.join(tmp, "bench.launch")
    with open(launch, "w") as f:
        f.write(launch_file(n_robots, scenario_yaml))
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOME=tmp)
    proc = subprocess.Popen(["roslaunch", "-p", str(port), launch], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + startup_s
        first = None
        while time.monotonic() < deadline:
            t = clock_seconds(env)
            if t is not None and t > 0.5:       # the lock-step runs: every robot has reported
                first = (time.monotonic(), t)
                break
            time.sleep(1.0)
        if first is None:
            return float("nan")
        time.sleep(window_s)
        t = clock_seconds(env)
        last = (time.monotonic(), t)
        return (last[1] - first[1]) / (last[0] - first[0])
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    result = {"sim.render_ms_median": round(render_ms_median(), 3),
              "sim.rtf_4_robots": round(achieved_rtf(4), 3),
              "sim.rtf_16_robots": round(achieved_rtf(16, startup_s=90.0), 3)}
    with open(args.out, "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
