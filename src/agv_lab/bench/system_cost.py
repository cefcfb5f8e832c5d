"""The system cost benchmark's ROS-free parts: CPU of a process tree from /proc, node types, the
8-robot team, the latency and fusion figures of a recorded run.

CPU: utime + stime (/proc/PID/stat fields 14, 15) of roslaunch and every descendant, summed per
node type (the node's ``__name:=`` argument, else the program name).
"""
import bisect
import math
import os

import numpy as np

# Node name (or program) -> the type the breakdown reports. Names not listed are reported as they are.
NODE_TYPES = {"sim_world": "world", "hardware": "hardware", "aruco": "aruco", "ekf": "ekf", "bt": "bt",
              "control": "control", "robot_state_publisher": "robot_state_publisher",
              "platform_joint_relay": "joint_relay", "recorder": "rosbag", "rosout": "rosout",
              "experiment": "experiment", "rosmaster": "rosmaster", "roslaunch": "roslaunch",
              "sim_team": "sim_team"}
CLOCK_TICKS_S = os.sysconf("SC_CLK_TCK")


def read_stat(pid):
    """(ppid, cpu s) of a process from /proc/PID/stat, None when it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as stream:
            text = stream.read()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()      # after "pid (comm) ": state is fields[0]
    return int(fields[1]), (int(fields[11]) + int(fields[12])) / CLOCK_TICKS_S


def node_type(cmdline):
    """Breakdown label of a process from its argv list."""
    for arg in cmdline:
        if arg.startswith("__name:="):
            name = arg.split(":=", 1)[1]
            return NODE_TYPES.get(name, name)
    for arg in cmdline[:3]:
        base = os.path.basename(arg)
        if base in NODE_TYPES:
            return NODE_TYPES[base]
    return os.path.basename(cmdline[0]) if cmdline else "?"


def _cmdline(pid):
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as stream:
            return [a.decode(errors="replace") for a in stream.read().split(b"\0") if a]
    except OSError:
        return []


def tree_cpu(root_pid):
    """{pid: (type, cpu s)} of root_pid and all its descendants (one scan of /proc)."""
    stats = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            stat = read_stat(int(entry))
            if stat is not None:
                stats[int(entry)] = stat
    children = {}
    for pid, (ppid, _) in stats.items():
        children.setdefault(ppid, []).append(pid)
    out, todo = {}, [root_pid]
    while todo:
        pid = todo.pop()
        if pid in stats:
            out[pid] = (node_type(_cmdline(pid)), stats[pid][1])
            todo.extend(children.get(pid, []))
    return out


def cpu_by_type(before, after):
    """CPU s spent between two tree_cpu samples, per node type (processes present in both, or born
    in between: their whole CPU counts)."""
    totals = {}
    for pid, (kind, cpu) in after.items():
        spent = cpu - (before[pid][1] if pid in before else 0.0)
        totals[kind] = totals.get(kind, 0.0) + max(spent, 0.0)
    return totals


def team_scenario(base, n_robots):
    """The scenario dict of a team of n_robots: the base scenario's robots, then pairs (one moving on
    a lane parallel to the wall, one static beside the lane) mirrored alternately, inside the arena."""
    scenario = dict(base)
    robots = [dict(r) for r in base["robots"]][:n_robots]
    arena = base["arena"]
    x0, x1 = arena["x_min"] + 0.5, arena["x_max"] - 0.5
    lanes = [arena["y_min"] + 0.45, arena["y_max"] - 0.45, arena["y_min"] + 0.75, arena["y_max"] - 0.75]
    next_id = max(r["id"] for r in robots) + 1
    k = 0
    while len(robots) < n_robots:
        y = lanes[(k // 2) % len(lanes)]
        if k % 2 == 0:      # moving, direction alternating with the lane
            forward = (k // 2) % 2 == 0
            a, b = ((x0, 0.0), (x1, 0.0)) if forward else ((x1, math.pi), (x0, math.pi))
            start = {"x": a[0], "y": y, "theta": a[1]}
            robots.append({"id": next_id, "moving": True, "initial_pose": dict(start), "trajectory": [
                {"type": "line", "start": start, "end": {"x": b[0], "y": y, "theta": b[1]}, "v_m_s": 0.05}]})
        else:               # static, off the lane's middle
            robots.append({"id": next_id, "moving": False,
                           "initial_pose": {"x": 0.5 * (x0 + x1) + 0.6 * (1 if k % 4 == 1 else -1),
                                            "y": y + (0.35 if y < 0.5 * (arena["y_min"] + arena["y_max"]) else -0.35),
                                            "theta": 0.0}})
        next_id += 1
        k += 1
    scenario["robots"] = robots
    scenario["scenario"] = "%s_team%d" % (base.get("scenario", "team"), n_robots)
    return scenario


def percentile(values, q):
    return float(np.percentile(values, q)) if len(values) else float("nan")


def first_at_or_after(times, t):
    """The first element of the sorted list ``times`` >= t, or None."""
    i = bisect.bisect_left(times, t)
    return times[i] if i < len(times) else None


def frame_to_cmd_latencies(infos, odom_times, cmd_times):
    """Simulated s from each frame's stamp to the first cmd_vel computed with it.

    infos: (image stamp, receive time, via) of every non-empty aruco message, via "ekf" (landmarks:
    the EKF's next ekf/odom carries it, the control's next cmd_vel uses that) or "direct" (devices:
    the control node reads them). Receive times are the recorder's (simulated) clock; a frame with no
    later cmd_vel is left out. Sorted lists expected.
    """
    out = []
    for stamp, received, via in infos:
        t = received
        if via == "ekf":
            t = first_at_or_after(odom_times, received)
            if t is None:
                continue
        cmd = first_at_or_after(cmd_times, t)
        if cmd is not None:
            out.append(cmd - stamp)
    return out


def interp_position(truth, t):
    """(x, y) of the sorted truth rows (t, x, y) at time t (linear), None outside them."""
    times = truth[:, 0]
    if t < times[0] or t > times[-1]:
        return None
    return float(np.interp(t, times, truth[:, 1])), float(np.interp(t, times, truth[:, 2]))


def position_rmse(rows, truth, t0, t1):
    """RMSE (m) of rows (t, x, y) against the truth between t0 and t1, and the count used."""
    sq = []
    for t, x, y in rows:
        if t0 <= t <= t1:
            p = interp_position(truth, t)
            if p is not None:
                sq.append((x - p[0]) ** 2 + (y - p[1]) ** 2)
    return (math.sqrt(sum(sq) / len(sq)) if sq else float("nan")), len(sq)
