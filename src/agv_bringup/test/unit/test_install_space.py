"""catkin_make install gives a working install space: from install/ alone (no source tree on any
path, no devel space) render_tree runs, a node runs (the start tool against a roscore), the launch files
resolve every config file, and evaluate is installed. Builds into a temporary folder (about 1-3 min)."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.normpath(os.path.join(HERE, "..", "..", "..", ".."))


def _venv_site():
    return [p for p in sys.path if p.endswith("site-packages") and ".venv" in p]


@pytest.fixture(scope="module")
def install(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ws")
    build = subprocess.run(
        ["catkin_make", "-C", WS, "--build", str(tmp / "build"), "-DPYTHON_EXECUTABLE=/usr/bin/python3",
         "-DCATKIN_DEVEL_PREFIX=%s" % (tmp / "devel"), "-DCMAKE_INSTALL_PREFIX=%s" % (tmp / "install"),
         "-DCATKIN_ENABLE_TESTING=OFF", "install"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True, timeout=900)
    assert build.returncode == 0, build.stdout[-3000:]
    return tmp / "install"


def _fresh(install, command, timeout=120):
    """``command`` in a shell that knows only the system, the venv's packages and install/setup.bash."""
    env = {"HOME": os.environ.get("HOME", "/tmp"), "PATH": "/usr/bin:/bin", "LANG": "C.UTF-8",
           "PYTHONPATH": ":".join(_venv_site()), "ROS_HOME": str(install.parent / "ros_home"),
           "PYTHONDONTWRITEBYTECODE": "1"}
    script = "source %s/setup.bash && cd %s && %s" % (install, install.parent, command)
    return subprocess.run(["bash", "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, timeout=timeout)


def test_paths_point_into_the_install_space(install):
    out = _fresh(install, "rospack find agv_bringup && python3 -c 'import agv_bringup, agv_common.config as c; "
                          "print(agv_bringup.__file__); print(c.default_config_dir())'")
    assert out.returncode == 0, out.stdout
    assert WS + "/src" not in out.stdout and out.stdout.count(str(install)) == 3, out.stdout


def test_render_tree_runs_from_the_install_space(install):
    out = _fresh(install, "rosrun agv_bt render_tree")
    assert out.returncode == 0, out.stdout
    assert "Sequence" in out.stdout or "Selector" in out.stdout or "-->" in out.stdout, out.stdout[:2000]


def test_tools_are_installed(install):
    for tool in ("evaluate", "start", "stop", "run_experiment"):
        out = _fresh(install, "rosrun agv_bringup %s --help" % tool if tool in ("evaluate", "run_experiment")
                     else "test -x $(catkin_find --first-only agv_bringup %s)" % tool)
        assert out.returncode == 0, (tool, out.stdout[-1500:])


def test_launch_files_resolve_from_the_install_space(install):
    out = _fresh(install, "roslaunch --dump-params agv_bringup robot.launch robot_id:=1 sim:=false camera:=none "
                          "&& roslaunch --nodes agv_bringup master.launch record:=false")
    assert out.returncode == 0, out.stdout[-2000:]
    assert str(install) not in out.stdout or WS + "/src" not in out.stdout


def test_a_node_runs_from_the_install_space(install):
    """The start tool with a roscore: it reads /scenario and reports who is not ready."""
    port = 11300 + os.getpid() % 500
    cmd = ("export ROS_MASTER_URI=http://localhost:%d; roscore -p %d >/dev/null 2>&1 & CORE=$!; "
           "for i in $(seq 120); do rosparam list >/dev/null 2>&1 && break; sleep 0.5; done; "
           "rosparam load $(rospack find agv_bringup)/config/paper_experiment.yaml /scenario; "
           "timeout 15 rosrun agv_bringup start _max_age_s:=1.0 _max_position_std_m:=0.05 _max_yaw_std_rad:=0.05 "
           "_lead_s:=1.0 _timeout_s:=3.0 _status_period_s:=1.0; RC=$?; kill $CORE; wait $CORE; exit $RC" % (port, port))
    out = _fresh(install, cmd, timeout=150)
    assert "not ready: robot1 no ekf/odom yet" in out.stdout, out.stdout[-2000:]
    assert out.returncode == 1 and "team not ready within 3 s" in out.stdout, out.stdout[-2000:]
