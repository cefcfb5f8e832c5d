"""config/diagnostics_aggregator.yaml sorts the status of every node's diagnostic_updater task into one
group, and nodes/diagnostics_aggregator fails clearly when diagnostic_aggregator is not installed."""
import glob
import os
import re
import subprocess
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
PKG = os.path.normpath(os.path.join(HERE, "..", ".."))
SRC = os.path.dirname(PKG)


def analyzers():
    with open(os.path.join(PKG, "config", "diagnostics_aggregator.yaml")) as f:
        return yaml.safe_load(f)["analyzers"]["agv"]["analyzers"]


def matches(analyzer, name):
    return (any(c in name for c in analyzer.get("contains", ()))
            or any(name.startswith(s) for s in analyzer.get("startswith", ())))


def task_names():
    """The task names every node registers with diagnostic_updater (``updater.add("NAME", ...)``)."""
    names = {}
    for path in glob.glob(os.path.join(SRC, "*", "src", "*", "ros_node.py")):
        with open(path) as f:
            for task in re.findall(r'updater\.add\("([^"]+)"', f.read()):
                names[task] = path
    return names


def test_every_node_task_lands_in_exactly_one_group():
    tasks = task_names()
    assert {"drive", "world", "vision", "estimate", "tree", "tracking", "rosserial link",
            "watchdog", "base", "readiness", "run", "markers"} <= set(tasks)
    groups = analyzers()
    for task in tasks:
        node = "sim_world" if task == "world" else "robot1/node"
        name = "%s: %s" % (node, task)
        hits = [key for key, a in groups.items() if matches(a, name)]
        assert len(hits) == 1, (name, hits, tasks[task])
    for a in groups.values():
        assert a["type"] == "diagnostic_aggregator/GenericAnalyzer" and a["timeout"] > 1.0


def test_wrapper_exits_with_a_clear_error_without_diagnostic_aggregator(tmp_path):
    env = dict(os.environ, ROS_PACKAGE_PATH=str(tmp_path))   # no package can be found
    run = subprocess.run([sys.executable, os.path.join(PKG, "nodes", "diagnostics_aggregator")], env=env,
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 1
    assert "diagnostic_aggregator" in run.stderr and "not installed" in run.stderr
