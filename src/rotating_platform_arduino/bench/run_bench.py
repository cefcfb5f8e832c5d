#!/usr/bin/env python3
"""Firmware benchmarks: goal -> feedback latency through bridge, firmware and AX-12A emulator,
simulated-to-wall speed of the free-running harness, static RAM use of the firmware.

    python3 src/rotating_platform_arduino/bench/run_bench.py --out FILE.json

Keys: firmware.goal_to_feedback_ms (median over the steps, ms, our bridge),
firmware.goal_to_feedback_ms.rosserial_python (the same with upstream rosserial_python's serial_node.py,
only when it is on ROS_PACKAGE_PATH: package README "Interop with upstream rosserial_python"),
firmware.harness_speed (simulated s per wall s, --free), firmware.ram_percent (.data + .bss of 8192 B).
"""
import argparse
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.dirname(HERE)
FW = os.path.join(PKG, "firmware")
ELF = os.path.join(FW, "build", "platform_firmware.elf")
HARNESS = os.path.join(FW, "build", "simavr_harness")
sys.path.insert(0, os.path.join(PKG, "src"))
from rotating_platform_arduino import rosserial_protocol as rp  # noqa: E402

MEGA_RAM_BYTES = 8192
SPEED_SIM_SECONDS = 10.0
LATENCY_STEPS = 20
STEP_RAD = 0.2
STEP_PERIOD_S = 1.0


def ram_percent():
    out = subprocess.run(["avr-size", "-A", ELF], check=True, stdout=subprocess.PIPE, universal_newlines=True)
    s = {p[0]: int(p[1]) for p in (ln.split() for ln in out.stdout.splitlines()) if len(p) >= 2 and p[1].isdigit()}
    return 100.0 * (s[".data"] + s.get(".bss", 0)) / MEGA_RAM_BYTES


def harness_speed(tmp):
    """Free-running harness with a host that handshakes and answers time requests."""
    status = os.path.join(tmp, "speed.status")
    proc = subprocess.Popen([HARNESS, "--elf", ELF, "--free", "--status", status, "--seconds", str(SPEED_SIM_SECONDS)],
                            stdout=subprocess.PIPE, universal_newlines=True)
    import serial
    line = ""
    while not line.startswith("uart0:"):
        line = proc.stdout.readline()
    ser = serial.Serial(line.split()[1], 115200, timeout=0.02)
    ser.write(rp.TOPIC_REQUEST)
    parser = rp.FrameParser()
    while proc.poll() is None:
        try:
            data = ser.read(max(1, ser.in_waiting))
        except (serial.SerialException, OSError):
            break
        for tid, _ in parser.feed(data, time.time()):
            if tid == rp.ID_TIME:
                ser.write(rp.frame(rp.ID_TIME, rp.encode_time(int(time.time()), 0)))
            elif tid == rp.ID_PARAMETER_REQUEST:
                ser.write(rp.frame(rp.ID_PARAMETER_REQUEST, rp.encode_param_response(3.0)))
    proc.wait()
    st = dict(ln.strip().split("=", 1) for ln in open(status) if "=" in ln)
    return float(st["sim_time_s"]) / float(st["wall_time_s"]), parser.counters.frames


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def upstream_found():
    import roslib.packages
    try:
        return bool(roslib.packages.find_node("rosserial_python", "serial_node.py"))
    except Exception:   # rospkg.ResourceNotFound
        return False


def goal_to_feedback_ms(bridge="ours"):
    """roscore + harness (real time) + bridge; time from a goal step to the first feedback that moved."""
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % free_port())
    os.environ.update(env)
    launch = subprocess.Popen(["roslaunch", "-p", env["ROS_MASTER_URI"].rsplit(":", 1)[1],
                               os.path.join(HERE, "bench_hil.launch"), "bridge:=" + bridge], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=os.setsid)
    try:
        import rospy
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float32
        time.sleep(3.0)
        rospy.init_node("firmware_bench", anonymous=True, disable_signals=True)
        state = {"last": None, "t_goal": None, "dir": 0, "start": None, "lat": []}

        def on_angle(msg):
            now = time.time()
            state["last"] = angle = msg.position[0]
            if state["t_goal"] is not None and (angle - state["start"]) * state["dir"] > 1e-3:
                state["lat"].append(1000.0 * (now - state["t_goal"]))
                state["t_goal"] = None

        rospy.Subscriber("/robot1/platform/joint_states", JointState, on_angle, queue_size=100)
        pub = rospy.Publisher("/robot1/platform/goal_angle", Float32, queue_size=10)
        end = time.time() + 30.0
        while state["last"] is None and time.time() < end:
            time.sleep(0.05)
        if state["last"] is None:
            raise RuntimeError("no platform/joint_states from the HIL chain")
        time.sleep(1.0)
        for i in range(LATENCY_STEPS):
            target = STEP_RAD if i % 2 == 0 else 0.0
            state["start"], state["dir"] = state["last"], 1 if target > state["last"] else -1
            state["t_goal"] = time.time()
            pub.publish(Float32(target))
            time.sleep(STEP_PERIOD_S)
        return statistics.median(state["lat"]), len(state["lat"])
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--latency-only", choices=("ours", "rosserial_python"),
                    help="only goal_to_feedback_ms with this bridge (one rospy node per process)")
    args = ap.parse_args()
    subprocess.run(["make", "-s", "-C", FW], check=True, stdout=subprocess.PIPE)
    if args.latency_only:
        lat, n = goal_to_feedback_ms(args.latency_only)
        with open(args.out, "w") as f:
            json.dump({"median_ms": lat, "steps": n}, f)
        return
    tmp = os.path.dirname(os.path.abspath(args.out))
    speed, frames = harness_speed(tmp)
    lat, n = goal_to_feedback_ms()
    ram = ram_percent()
    sys.stderr.write("firmware bench: free-running %.2fx real time (%d frames), goal->feedback median %.1f ms "
                     "over %d steps, RAM %.1f %%\n" % (speed, frames, lat, n, ram))
    out = {"firmware.goal_to_feedback_ms": lat, "firmware.harness_speed": speed, "firmware.ram_percent": ram}
    if upstream_found():
        up_path = args.out + ".rosserial_python"
        subprocess.run([sys.executable, os.path.abspath(__file__), "--out", up_path, "--latency-only",
                        "rosserial_python"], check=True)
        with open(up_path) as f:
            up = json.load(f)
        os.unlink(up_path)
        lat_up, n_up = up["median_ms"], up["steps"]
        sys.stderr.write("firmware bench: rosserial_python goal->feedback median %.1f ms over %d steps\n"
                         % (lat_up, n_up))
        out["firmware.goal_to_feedback_ms.rosserial_python"] = lat_up
    with open(args.out, "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
