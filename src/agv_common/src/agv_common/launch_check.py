"""Launch files resolved offline through the ``roslaunch`` command line (no master, no ROS import).

The launch-file tests of the packages (agv_bringup's robot side, agv_lab's lab side) read what a
launch file would start with ``roslaunch --nodes``, ``--args NODE`` and ``--dump-params``
(``output``), see how it fails (``run``), and stand in for a driver package that is not installed
(``fake_package``). The calling package declares its dependency on roslaunch.
"""
import os
import subprocess

TIMEOUT_S = 60.0     # one roslaunch call (it only parses; a cold start takes a few seconds)


class LaunchError(RuntimeError):
    """roslaunch exited non-zero; the message is its output."""


def run(*argv, package_path=None, timeout_s=TIMEOUT_S):
    """``roslaunch ARGV`` as a CompletedProcess (stdout and stderr merged, text); ``package_path`` (an
    entry such as ``fake_package``'s) is put first on ROS_PACKAGE_PATH."""
    env = dict(os.environ)
    if package_path is not None:
        env["ROS_PACKAGE_PATH"] = str(package_path) + os.pathsep + env.get("ROS_PACKAGE_PATH", "")
    return subprocess.run(["roslaunch"] + [str(a) for a in argv], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, timeout=timeout_s, env=env)


def output(*argv, package_path=None, timeout_s=TIMEOUT_S):
    """The output of ``roslaunch ARGV`` (see ``run``); LaunchError with that output if it fails."""
    out = run(*argv, package_path=package_path, timeout_s=timeout_s)
    if out.returncode != 0:
        raise LaunchError(out.stdout)
    return out.stdout


def fake_package(root, name, files=None):
    """A package ``name`` (a minimal package.xml and ``launch/``) under directory ``root``, with
    ``files`` {path inside the package: text}, standing in for a driver that is not installed.
    Returns the ROS_PACKAGE_PATH entry to pass as ``package_path``."""
    pkg = os.path.join(str(root), name)
    os.makedirs(os.path.join(pkg, "launch"), exist_ok=True)
    with open(os.path.join(pkg, "package.xml"), "w") as stream:
        stream.write('<?xml version="1.0"?><package format="2"><name>%s</name><version>0.0.0</version>'
                     '<description>fake</description><maintainer email="a@b.c">t</maintainer>'
                     '<license>BSD</license></package>' % name)
    for path, text in (files or {}).items():
        target = os.path.join(pkg, path)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target, "w") as stream:
            stream.write(text)
    return str(root)

