"""``scripts/run_experiment`` and ``scripts/evaluate``: run the simulated experiment, evaluate a bag.

run_experiment: starts ``roslaunch agv_bringup sim_experiment.launch record:=true`` on a free
master port (so it never disturbs another ROS graph on the machine), shows the experiment node's
progress line, stops at the end of the (simulated) duration, then evaluates the recorded bag into
``results/<scenario>-<UTC time>/`` (bag, metrics.json, figures/, report.md) and prints the summary.
No rospy here: the ROS work happens in the launched nodes.
"""
import argparse
import datetime
import os
import signal
import socket
import subprocess
import sys
import threading
import time

from agv_common import config

from agv_bringup import evaluation, progress, report

HERE = os.path.dirname(os.path.abspath(__file__))
PKG_DIR = os.path.normpath(os.path.join(HERE, "..", ".."))
WS_DIR = os.path.normpath(os.path.join(PKG_DIR, "..", ".."))


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def scenario_path(name):
    path = name if name.endswith(".yaml") else os.path.join(PKG_DIR, "config", name + ".yaml")
    if not os.path.isfile(path):
        raise SystemExit("run_experiment: no scenario file %s" % path)
    return path


def launch_command(scenario_file, bag, duration_s, port, rviz):
    return ["roslaunch", "-p", str(port), "agv_bringup", "sim_experiment.launch",
            "scenario_file:=%s" % scenario_file, "record:=true", "bag:=%s" % bag,
            "duration:=%.3f" % duration_s, "rviz:=%s" % ("true" if rviz else "false")]


def stop_process_group(proc, grace_s):
    """SIGINT the launch's process group (rosbag closes the bag), then SIGTERM/SIGKILL if needed."""
    for sig, wait_s in ((signal.SIGINT, grace_s), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        if proc.poll() is not None:
            return
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(wait_s)
        except subprocess.TimeoutExpired:
            continue


def run_launch(cmd, env, log_path, wall_timeout_s):
    """Run roslaunch (it starts its own master on the given port); stream its output to log_path and
    the progress lines to the terminal; a watchdog stops it after wall_timeout_s.

    Returns (exit code, rtf or None, wall s).
    """
    t0 = time.monotonic()
    rtf = None
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True,
                            universal_newlines=True, bufsize=1)
    watchdog = threading.Timer(wall_timeout_s, stop_process_group, (proc, 20.0))
    watchdog.start()
    try:
        with open(log_path, "w") as log:
            for line in proc.stdout:
                log.write(line)
                text = progress.shown(line)
                if text:       # one line updated in place on a terminal, one line each in a log
                    sys.stdout.write(("\r[run] %-70s" if sys.stdout.isatty() else "[run] %s\n") % text)
                    sys.stdout.flush()
                done = progress.parse_done(line)
                if done:
                    rtf = done[2]
                    sys.stdout.write(("\r" if sys.stdout.isatty() else "") + "[run] %-70s\n" % (
                        "finished: %.2f s simulated in %.2f s wall, real-time factor %.3f" % done))
        proc.wait()
    finally:
        watchdog.cancel()
        stop_process_group(proc, 20.0)
    if time.monotonic() - t0 >= wall_timeout_s:
        sys.stdout.write("\n[run] stopped at the wall-clock limit of %.0f s\n" % wall_timeout_s)
    return proc.returncode, rtf, time.monotonic() - t0


def _finish_bag(bag):
    """rosbag leaves NAME.bag.active when killed; reindex it into NAME.bag."""
    active = bag + ".active"
    if not os.path.exists(bag) and os.path.exists(active):
        subprocess.call(["rosbag", "reindex", active], stdout=subprocess.DEVNULL)
        os.rename(active, bag)
    return os.path.exists(bag)


def print_summary(metrics, checks):
    print(evaluation.format_table(evaluation.summary_rows(metrics)))
    perception = evaluation.perception_rows(metrics)
    if perception:
        print(evaluation.format_table(perception, evaluation.PERCEPTION_HEADER))
    rtf = metrics.get("real_time_factor")
    print("real-time factor: %s" % ("-" if rtf is None or rtf != rtf else "%.2f" % rtf))
    for name, ok, text in checks:
        print("%s %s: %s" % ("PASS" if ok else "FAIL", name, text))
    print("acceptance: %d/%d checks pass" % (sum(ok for _, ok, _ in checks), len(checks)))


def run_experiment(argv=None):
    ap = argparse.ArgumentParser(description="Run the simulated experiment headless, record, evaluate, report.")
    ap.add_argument("--scenario", default="paper_experiment", help="scenario name (config/NAME.yaml) or YAML path")
    ap.add_argument("--duration", type=float, default=0.0, help="simulated seconds (default: the scenario's)")
    ap.add_argument("--out", default=None, help="results directory (default results/<scenario>-<time>)")
    ap.add_argument("--rviz", action="store_true", help="also open rviz")
    ap.add_argument("--wall-timeout", type=float, default=570.0, help="stop the run after this many wall s")
    ap.add_argument("--strict", action="store_true", help="exit 1 when an acceptance check fails")
    args = ap.parse_args(argv)
    path = scenario_path(args.scenario)
    scenario = config.load_scenario(path)
    duration = args.duration if args.duration > 0.0 else scenario.duration_s
    stamp = datetime.datetime.utcnow().strftime("%Y%m%d-%H%M%S")
    out = os.path.abspath(args.out or os.path.join(WS_DIR, "results", "%s-%s" % (scenario.name, stamp)))
    os.makedirs(out, exist_ok=True)
    bag = os.path.join(out, "%s.bag" % scenario.name)
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port)
    print("[run] scenario %s, %.1f s simulated, results in %s" % (scenario.name, duration, out))
    code, rtf, wall = run_launch(launch_command(path, bag, duration, port, args.rviz), env,
                                 os.path.join(out, "launch.log"), args.wall_timeout)
    if not _finish_bag(bag):
        print("[run] no bag was recorded (launch exit %s); see %s" % (code, os.path.join(out, "launch.log")))
        return 2
    if rtf is None:
        print("[run] the run did not finish normally (launch exit %s); evaluating what was recorded" % code)
    metrics, checks = report.evaluate_bag(bag, out, path, config.default_paths()["robot"], real_time_factor=rtf,
                                          extra={"wall_time_s": wall, "bag": os.path.basename(bag)})
    print_summary(metrics, checks)
    print("[run] report: %s" % os.path.join(out, "report.md"))
    return 1 if args.strict and not all(ok for _, ok, _ in checks) else 0


def evaluate_cli(argv=None):
    ap = argparse.ArgumentParser(description="Evaluate a recorded bag (simulator or real robots with OptiTrack).")
    ap.add_argument("bag")
    ap.add_argument("--scenario", default="paper_experiment", help="scenario name or YAML path")
    ap.add_argument("--robot-config", default=config.default_paths()["robot"], help="robot.yaml")
    ap.add_argument("--out", default=None, help="output directory (default: next to the bag)")
    ap.add_argument("--rtf", type=float, default=None, help="real-time factor of the run, if known")
    args = ap.parse_args(argv)
    out = args.out or os.path.splitext(os.path.abspath(args.bag))[0] + "_eval"
    metrics, checks = report.evaluate_bag(args.bag, out, scenario_path(args.scenario), args.robot_config,
                                          real_time_factor=args.rtf)
    print_summary(metrics, checks)
    print("report: %s" % os.path.join(out, "report.md"))
    return 0
