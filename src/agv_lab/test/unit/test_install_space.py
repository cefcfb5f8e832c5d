"""catkin_make install gives a working install space: from install/ alone (no source tree on any
path, no devel space) render_tree runs, a node runs (the start tool against a master), the launch files
resolve every config file, and evaluate is installed.

Cost: the install space is built in ``build/install_space_test/`` (under the workspace's build folder:
``make clean`` removes it), whose build tree is kept between runs. Every run whose sources differ from
the last successful one (a hash of every file git would see under src/ and the top CMakeLists.txt:
path, executable bit, content) wipes ``install/`` and installs again into an empty folder, so no file
of an earlier install can hide a missing install rule; an unchanged source tree reuses the install of
its own hash. Measured CPU of this file (user + sys of every process; wall time depends on the load):
31 s with a cold cache (as every run before the cache), 16-17 s after a source change (incremental build
and a full install into the empty folder), 8-9 s with unchanged sources (the checks alone: four fresh
shells, rosmaster, the start tool)."""
import fcntl
import hashlib
import os
import pathlib
import shutil
import stat
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
WS = os.path.normpath(os.path.join(HERE, "..", "..", "..", ".."))


def _venv_site():
    return [p for p in sys.path if p.endswith("site-packages") and ".venv" in p]


CACHE = os.path.join(WS, "build", "install_space_test")


def _catkin_make_install(root):
    return ["catkin_make", "-C", WS, "--build", os.path.join(root, "build"), "-DPYTHON_EXECUTABLE=/usr/bin/python3",
            "-DCATKIN_DEVEL_PREFIX=%s" % os.path.join(root, "devel"),
            "-DCMAKE_INSTALL_PREFIX=%s" % os.path.join(root, "install"), "-DCATKIN_ENABLE_TESTING=OFF", "install"]


def source_hash(root=CACHE):
    """Hash of what the install depends on: every file git sees (tracked or not ignored) under src/ and
    the top CMakeLists.txt, by path, executable bit and content, and the install command."""
    files = subprocess.run(["git", "-C", WS, "ls-files", "-co", "--exclude-standard", "--", "src", "CMakeLists.txt"],
                           stdout=subprocess.PIPE, universal_newlines=True, check=True).stdout.split()
    h = hashlib.sha1(" ".join(_catkin_make_install(root)).encode())
    for rel in sorted(set(files)):
        path = os.path.join(WS, rel)
        if not os.path.isfile(path):    # deleted but still in the index
            continue
        h.update(rel.encode() + b"\0" + (b"x" if os.stat(path).st_mode & stat.S_IXUSR else b"-"))
        with open(path, "rb") as f:
            h.update(hashlib.sha1(f.read()).digest())
    return h.hexdigest()


@pytest.fixture(scope="module")
def install():
    os.makedirs(CACHE, exist_ok=True)
    target = os.path.join(CACHE, "install")
    stamp = os.path.join(CACHE, "install.sha1")
    with open(os.path.join(CACHE, "lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)    # two test sessions of one worktree never share a half install
        shutil.rmtree(os.path.join(CACHE, "ros_home"), ignore_errors=True)
        digest = source_hash()
        if os.path.isdir(target) and os.path.exists(stamp) and open(stamp).read() == digest:
            yield pathlib.Path(target)
            return
        if os.path.exists(stamp):
            os.unlink(stamp)
        shutil.rmtree(target, ignore_errors=True)     # install into an empty folder, every time
        build = subprocess.run(_catkin_make_install(CACHE), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               universal_newlines=True, timeout=900)
        assert build.returncode == 0, build.stdout[-3000:]
        with open(stamp, "w") as f:
            f.write(digest)
        yield pathlib.Path(target)


def _fresh(install, command, timeout=120):
    """``command`` in a shell that knows only the system, the venv's packages and install/setup.bash."""
    env = {"HOME": os.environ.get("HOME", "/tmp"), "PATH": "/usr/bin:/bin", "LANG": "C.UTF-8",
           "PYTHONPATH": ":".join(_venv_site()), "ROS_HOME": str(install.parent / "ros_home"),
           "PYTHONDONTWRITEBYTECODE": "1"}
    script = "source %s/setup.bash && cd %s && %s" % (install, install.parent, command)
    return subprocess.run(["bash", "-c", script], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, timeout=timeout)


def test_paths_point_into_the_install_space(install):
    out = _fresh(install, "rospack find agv_bringup && rospack find agv_lab && python3 -c 'import agv_bringup, "
                          "agv_lab, agv_common.config as c; print(agv_bringup.__file__); print(agv_lab.__file__); "
                          "print(c.scenario_dir())'")
    assert out.returncode == 0, out.stdout
    assert WS + "/src" not in out.stdout and out.stdout.count(str(install)) == 5, out.stdout


def test_render_tree_runs_from_the_install_space(install):
    out = _fresh(install, "rosrun agv_bt render_tree")
    assert out.returncode == 0, out.stdout
    assert "Sequence" in out.stdout or "Selector" in out.stdout or "-->" in out.stdout, out.stdout[:2000]


def test_tools_are_installed(install):
    checks = ["rosrun agv_lab evaluate --help", "rosrun agv_lab run_experiment --help"]
    checks += ["test -x $(catkin_find --first-only agv_bringup %s)" % tool for tool in ("start", "stop")]
    out = _fresh(install, " && ".join("{ %s >/dev/null || { echo 'FAILED: %s'; exit 1; }; }" % (c, c) for c in checks))
    assert out.returncode == 0, out.stdout[-1500:]


def test_launch_files_resolve_from_the_install_space(install):
    out = _fresh(install, "roslaunch --dump-params agv_bringup robot.launch robot_id:=1 sim:=false camera:=none "
                          "&& roslaunch --nodes agv_lab master.launch record:=false")
    assert out.returncode == 0, out.stdout[-2000:]
    assert str(install) not in out.stdout or WS + "/src" not in out.stdout


def test_a_node_runs_from_the_install_space(install):
    """The start tool with a master (rosmaster alone: the tool needs no rosout): it reads /scenario and
    reports who is not ready."""
    port = 11300 + os.getpid() % 500
    cmd = ("export ROS_MASTER_URI=http://localhost:%d; rosmaster --core -p %d >/dev/null 2>&1 & CORE=$!; "
           "for i in $(seq 240); do (exec 3<>/dev/tcp/localhost/%d) 2>/dev/null && break; sleep 0.25; done; "
           "rosparam load $(rospack find agv_description)/config/paper_experiment.yaml /scenario; "
           "timeout 90 rosrun agv_bringup start _max_age_s:=1.0 _max_position_std_m:=0.05 _max_yaw_std_rad:=0.05 "
           "_lead_s:=1.0 _timeout_s:=3.0 _status_period_s:=1.0; RC=$?; kill $CORE; wait $CORE; exit $RC"
           % (port, port, port))
    out = _fresh(install, cmd, timeout=240)   # wall time at a load average of 40: slow, still correct
    assert "not ready: robot1 no ekf/odom yet" in out.stdout, out.stdout[-2000:]
    assert out.returncode == 1 and "team not ready within 3 s" in out.stdout, out.stdout[-2000:]
