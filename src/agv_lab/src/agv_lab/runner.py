"""``scripts/run_experiment`` and ``scripts/evaluate``: run the simulated experiment, evaluate a bag.

run_experiment: checks the scenario (agv_lab.scenario_check; ``--check`` stops there and prints
the plan), generates the launch of exactly the scenario's team into ``results/<scenario>-<UTC time>/``
(experiment.launch, team.launch, agv.rviz; agv_lab.launch_gen), runs it with roslaunch on a free
master port (so it never disturbs another ROS graph on the machine), shows the experiment node's
progress line, stops at the end of the (simulated) duration, then evaluates the recorded bag into the
same folder (bag, metrics.json, figures/, report.md) and prints the summary. A required node that
dies (the world, every robot's hardware, ekf and control, the experiment node) stops the run: the
runner prints the node's name and the tail of its log (ROS logs in the folder's ros_log/) and exits 3;
so does a run that records no bag or does not finish. No rospy here: the ROS work happens in the
launched nodes.
"""
import argparse
import datetime
import glob
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from typing import Optional

import yaml

from agv_common import config

from agv_lab import evaluation, launch_gen, progress, report, scenario_check
from agv_lab.calibration import apply

HERE = os.path.dirname(os.path.abspath(__file__))
PKG_DIR = os.path.normpath(os.path.join(HERE, "..", ".."))
WS_DIR = os.path.normpath(os.path.join(PKG_DIR, "..", ".."))


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


#: where a scenario name is looked up, in order: the suite and the paper's scenario (agv_description), then this
#: package's own measurement scenarios (config/imperfect_lab_calibration.yaml)
SCENARIO_DIRS = (os.path.join(config.scenario_dir(), "scenarios"), config.scenario_dir(),
                 os.path.join(PKG_DIR, "config"))
EXIT_INVALID = 2        # the scenario failed its check (nothing was started)
EXIT_RUN_FAILED = 3     # a required node died, the run did not finish, or no bag was recorded


def scenario_path(name):
    """A YAML path, or a scenario name: agv_description's config/scenarios/NAME.yaml (the suite), else its
    config/NAME.yaml, else agv_lab's config/NAME.yaml."""
    if name.endswith(".yaml"):
        if not os.path.isfile(name):
            raise SystemExit("run_experiment: no scenario file %s" % name)
        return os.path.abspath(name)
    for directory in SCENARIO_DIRS:
        path = os.path.join(directory, name + ".yaml")
        if os.path.isfile(path):
            return path
    raise SystemExit("run_experiment: no scenario file %s.yaml in %s" % (name, " or ".join(SCENARIO_DIRS)))


def suite_files():
    """The suite: every scenario file of agv_description's config/scenarios/, sorted by name."""
    directory = SCENARIO_DIRS[0]
    return sorted(os.path.join(directory, n) for n in os.listdir(directory) if n.endswith(".yaml"))


def check_file(path):
    """(Scenario or None, [scenario_check.Problem]) of one scenario file, with robot.yaml's body and ids
    and config/evaluation.yaml's check limits."""
    try:
        d = config.load_yaml(path)
    except (OSError, yaml.YAMLError) as err:
        return None, [scenario_check.Problem("scenario", "cannot read the file: %s" % str(err).replace("\n", " "))]
    hardware = config.load_robot(config.default_paths()["robot"])
    evaluation_d = config.load_yaml(report.default_evaluation_path())
    limits = scenario_check.CheckLimits.from_dict(config._get(evaluation_d, "scenario_check", "evaluation"))
    problems = scenario_check.check_scenario(d, hardware, limits, set(evaluation_d["done_criteria"]),
                                             evaluation_d["done_criteria"])
    return (None if problems else config.scenario_from_dict(d)), problems


def print_problems(path, problems):
    for problem in problems:
        print("run_experiment: %s: %s" % (path, problem.line()))
    print("run_experiment: %d problem(s) in %s; nothing was started" % (len(problems), path))


def launch_command(launch_file, port):
    return ["roslaunch", "-p", str(port), launch_file]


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


# roslaunch's reports (ros_comm roslaunch/pmon.py): a node's own death line starts with [name-N]; a required
# node's death is announced as "REQUIRED process [name-N] has died!" followed by an unprefixed death line.
ANSI_RE = re.compile(r"\x1b\[[0-9;]*m")
DIED_RE = re.compile(r"^(?:\[(?P<node>[^\]]+)-\d+\] )?process has died \[pid \d+, exit code (?P<code>-?\d+)")
CLEAN_RE = re.compile(r"^(?:\[(?P<node>[^\]]+)-\d+\] )?process has finished cleanly")
REQUIRED_RE = re.compile(r"REQUIRED process \[(?P<node>[^\]]+)-\d+\] has died!")
LOG_FILE_RE = re.compile(r"^log file: (?P<path>\S+)")


@dataclass
class NodeDeath:
    """A node roslaunch reported dead: its name (robot1/ekf), exit code (0: finished cleanly; None: not
    reported), the glob of its log files, whether it was required, whether the run had finished by then."""
    node: str
    exit_code: Optional[int]
    log_glob: str = ""
    required: bool = False
    after_end: bool = False


class LaunchWatch:
    """Reads roslaunch's output line by line: the progress lines and the deaths of nodes."""

    def __init__(self):
        self.rtf = None
        self.finished = False          # the experiment node printed its done line
        self.deaths = []               # [NodeDeath]

    def feed(self, line):
        """One line of output; returns the text to show the user (or None)."""
        line = ANSI_RE.sub("", line).strip().lstrip("=")
        done = progress.parse_done(line)
        if done:
            self.rtf, self.finished = done[2], True
            return "finished: %.2f s simulated in %.2f s wall, real-time factor %.3f" % done
        required = REQUIRED_RE.search(line)
        if required:
            self.deaths.append(NodeDeath(required.group("node"), None, required=True, after_end=self.finished))
            return None
        ended = DIED_RE.match(line) or CLEAN_RE.match(line)
        if ended:
            code = int(ended.group("code")) if "code" in ended.groupdict() else 0
            if ended.group("node"):
                self.deaths.append(NodeDeath(ended.group("node"), code, after_end=self.finished))
            elif self.deaths and self.deaths[-1].exit_code is None:    # the required node announced just before
                self.deaths[-1].exit_code = code
            return None
        log_file = LOG_FILE_RE.match(line)
        if log_file and self.deaths and not self.deaths[-1].log_glob:
            self.deaths[-1].log_glob = log_file.group("path")
        return progress.shown(line)

    def fatal_deaths(self):
        """Required nodes that died before the experiment's end."""
        return [d for d in self.deaths if d.required and not d.after_end]


def log_tail(log_glob, lines=15):
    """The last ``lines`` lines of each non-empty log file of a node (roslaunch's 'log file:' glob)."""
    out = []
    for path in sorted(glob.glob(log_glob)) if log_glob else []:
        with open(path, errors="replace") as stream:
            text = stream.read().splitlines()
        if text:
            out.append("---- %s (last %d lines)" % (path, min(lines, len(text))))
            out += text[-lines:]
    return out


def run_launch(cmd, env, log_path, wall_timeout_s):
    """Run roslaunch (it starts its own master on the given port); stream its output to log_path and
    the progress lines to the terminal; a watchdog stops it after wall_timeout_s. A required node that
    dies before the end stops the launch at once (roslaunch then shuts the rest down).

    Returns (exit code, LaunchWatch, wall s).
    """
    t0 = time.monotonic()
    watch = LaunchWatch()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True,
                            universal_newlines=True, bufsize=1)
    watchdog = threading.Timer(wall_timeout_s, stop_process_group, (proc, 20.0))
    watchdog.start()
    try:
        with open(log_path, "w") as log:
            for line in proc.stdout:
                log.write(line)
                log.flush()
                text = watch.feed(line)
                if text and watch.finished and text.startswith("finished"):
                    sys.stdout.write(("\r" if sys.stdout.isatty() else "") + "[run] %-70s\n" % text)
                elif text:     # one line updated in place on a terminal, one line each in a log
                    sys.stdout.write(("\r[run] %-70s" if sys.stdout.isatty() else "[run] %s\n") % text)
                sys.stdout.flush()
                fatal = watch.fatal_deaths()
                if fatal and all(d.log_glob for d in fatal):     # named, exit code and log known: stop now
                    break
        if watch.fatal_deaths():
            stop_process_group(proc, 10.0)
        proc.wait()
    finally:
        watchdog.cancel()
        stop_process_group(proc, 20.0)
    if time.monotonic() - t0 >= wall_timeout_s:
        sys.stdout.write("\n[run] stopped at the wall-clock limit of %.0f s\n" % wall_timeout_s)
    return proc.returncode, watch, time.monotonic() - t0


def report_failure(watch, code, launch_log):
    """Print why a run failed: each required node that died (name, exit code, its log's tail), else the
    tail of roslaunch's own log."""
    print("")
    for death in watch.fatal_deaths():
        how = {None: "died", 0: "finished (exit code 0)"}.get(death.exit_code, "died (exit code %s)" % death.exit_code)
        print("[run] FAILED: required node /%s %s before the end of the run" % (death.node, how))
        for line in log_tail(death.log_glob):
            print("[run]   " + line)
    if not watch.fatal_deaths():
        print("[run] FAILED: the run did not finish (roslaunch exit %s); last lines of %s:" % (code, launch_log))
        for line in log_tail(launch_log, 25):
            print("[run]   " + line)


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
    ap = argparse.ArgumentParser(
        description="Run a scenario's experiment in the simulator headless, record, evaluate, report. Exit codes: "
                    "0 run done (and, with --strict, every check passed), 1 a check failed (--strict), 2 the "
                    "scenario is invalid (nothing started), 3 the run failed (a required node died, no bag, "
                    "not finished).")
    ap.add_argument("--scenario", default="paper_experiment",
                    help="scenario name (agv_description's config/scenarios/NAME.yaml or config/NAME.yaml) "
                         "or YAML path")
    ap.add_argument("--check", metavar="SCENARIO", default=None,
                    help="only validate SCENARIO and print its plan (exit 0), or one line per problem (exit 2)")
    ap.add_argument("--duration", type=float, default=0.0, help="simulated seconds (default: the scenario's)")
    ap.add_argument("--seed", type=int, default=None, help="the simulator's noise seed (default: agv_sim's sim.yaml)")
    ap.add_argument("--out", default=None, help="results directory (default results/<scenario>-<time>)")
    ap.add_argument("--rviz", action="store_true", help="also open rviz")
    ap.add_argument("--wall-timeout", type=float, default=570.0, help="stop the run after this many wall s")
    ap.add_argument("--strict", action="store_true", help="exit 1 when an acceptance check fails")
    ap.add_argument("--calibration", metavar="DIR", default=None,
                    help="the robots' side loads the calibrated files of DIR (robot<N>.yaml or robot.yaml, optional "
                         "scenario.yaml with the surveyed landmarks; agv_lab.calibration.apply) while the "
                         "simulator keeps the scenario's lab (nominal robot.yaml + its imperfections block)")
    args = ap.parse_args(argv)
    path = scenario_path(args.check or args.scenario)
    scenario, problems = check_file(path)
    if problems:
        print_problems(path, problems)
        return EXIT_INVALID
    if args.check:
        print("\n".join(scenario_check.plan_lines(scenario, path)))
        print("check: OK")
        return 0
    try:
        result = run_scenario(scenario, path, args.duration, args.out, seed=args.seed, rviz=args.rviz,
                              wall_timeout_s=args.wall_timeout, calibration=args.calibration)
    except apply.CalibrationDirError as err:
        print("run_experiment: %s; nothing was started" % err)
        return EXIT_INVALID
    if result.code:
        return result.code
    print_summary(result.metrics, result.checks)
    print("[run] report: %s" % os.path.join(result.out, "report.md"))
    return 1 if args.strict and not all(ok for _, ok, _ in result.checks) else 0


@dataclass
class RunResult:
    out: str                  # the results folder
    code: int                 # 0, or EXIT_RUN_FAILED
    metrics: Optional[dict] = None
    checks: Optional[list] = None


def calibrated_run_files(scenario, path, directory, out):
    """A run whose robots load the calibration folder ``directory``: (the scenario file the robots
    load, written into ``out``; {robot id: robot.yaml}). Raises apply.CalibrationDirError."""
    robot_configs = apply.robot_files(directory, [r.id for r in scenario.robots])
    scenario_dict, source = apply.estimator_scenario(config.load_yaml(path), directory)
    os.makedirs(out, exist_ok=True)
    estimator_path = os.path.join(out, "scenario_calibrated.yaml")
    with open(estimator_path, "w") as stream:
        stream.write("# The robots' /scenario of this run (run_experiment --calibration %s): %s without its\n"
                     "# imperfections block, landmarks from %s. The simulator built %s.\n" % (
                         directory, path, source, path))
        yaml.safe_dump(scenario_dict, stream, default_flow_style=None, sort_keys=False)
    print("[run] calibrated robots' side: %s; landmarks from %s" % (
        ", ".join("robot%d %s" % (rid, p) for rid, p in sorted(robot_configs.items())), source))
    return estimator_path, robot_configs


def run_scenario(scenario, path, duration_s=0.0, out=None, seed=None, rviz=False, wall_timeout_s=570.0,
                 calibration=None):
    """One run of a checked scenario: generate its launch into the results folder, run it, evaluate the bag.
    ``calibration``: a calibration folder for the robots' side (calibrated_run_files), or None."""
    duration = duration_s if duration_s > 0.0 else scenario.duration_s
    stamp = datetime.datetime.utcnow().strftime("%Y%m%d-%H%M%S")
    out = os.path.abspath(out or os.path.join(WS_DIR, "results", "%s-%s" % (scenario.name, stamp)))
    bag = os.path.join(out, "%s.bag" % scenario.name)
    launch_args = {"record": True, "bag": bag, "duration": float(duration), "rviz": bool(rviz), "required": True,
                   "timed": True, "sim_scenario_file": os.path.abspath(path)}
    if seed is not None:
        launch_args["seed"] = str(int(seed))
    robots_scenario, robot_configs = path, None
    if calibration:
        robots_scenario, robot_configs = calibrated_run_files(scenario, path, calibration, out)
    files = launch_gen.write_run_files(scenario, robots_scenario, out, launch_args, robot_configs,
                                       config.default_paths()["robot"])
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_LOG_DIR=os.path.join(out, "ros_log"))
    print("[run] scenario %s (%d robots), %.1f s simulated%s, results in %s" % (
        scenario.name, len(scenario.robots), duration, "" if seed is None else ", seed %d" % seed, out))
    print("[run] launch: roslaunch -p PORT %s" % files["experiment"])
    launch_log = os.path.join(out, "launch.log")
    code, watch, wall = run_launch(launch_command(files["experiment"], port), env, launch_log, wall_timeout_s)
    has_bag = _finish_bag(bag)
    if watch.fatal_deaths() or not watch.finished:
        report_failure(watch, code, launch_log)
        return RunResult(out, EXIT_RUN_FAILED)
    if not has_bag:
        print("[run] FAILED: no bag was recorded (launch exit %s); see %s" % (code, launch_log))
        return RunResult(out, EXIT_RUN_FAILED)
    metrics, checks = report.evaluate_bag(bag, out, path, config.default_paths()["robot"], real_time_factor=watch.rtf,
                                          extra={"wall_time_s": wall, "bag": os.path.basename(bag),
                                                 "seed": seed})
    return RunResult(out, 0, metrics, checks)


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
