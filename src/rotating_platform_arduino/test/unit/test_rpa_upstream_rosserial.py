"""Interop with UPSTREAM rosserial_python (noetic): runs test/upstream/hil_upstream.test (firmware in
simavr + rosserial_python's serial_node.py as the bridge; its checks in hil_upstream_test.py) when
rosserial_python is on ROS_PACKAGE_PATH, and is reported skipped with the reason otherwise (it is not
installed on this machine; package README "Interop with upstream rosserial_python" shows how to run it
against a checkout built outside the workspace). The only test here that starts a roscore (rostest's)."""
import os
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
LAUNCH = os.path.join(HERE, "..", "upstream", "hil_upstream.test")
REASON = ("upstream rosserial_python not on ROS_PACKAGE_PATH: build rosserial_python + rosserial_msgs "
          "(github ros-drivers/rosserial, noetic-devel) in a catkin workspace outside agv_ws and "
          "'source <it>/devel/setup.bash --extend' (or apt install ros-noetic-rosserial-python)")


def upstream_serial_node():
    try:
        import roslib.packages
        return roslib.packages.find_node("rosserial_python", "serial_node.py")
    except Exception:   # no ROS environment, rospkg.ResourceNotFound
        return []


def test_firmware_with_upstream_rosserial_python():
    if not upstream_serial_node():
        pytest.skip(REASON)
    harness = os.path.join(HERE, "..", "..", "firmware", "build", "simavr_harness")
    if not os.path.exists(harness):
        pytest.skip("no firmware/build/simavr_harness: make build first")
    proc = subprocess.run(["rostest", "--text", LAUNCH], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, timeout=300)
    tail = "\n".join(proc.stdout.splitlines()[-60:])
    assert proc.returncode == 0, "hil_upstream.test failed:\n" + tail
    assert "Ran 5 tests" in proc.stdout and "OK" in proc.stdout, "hil_upstream.test did not run its 5 checks:\n" + tail
    assert "skipped" not in proc.stdout, tail
