#!/usr/bin/env python3
"""Test helper: start Xvfb on a free display, then rviz with the given config on it.

Usage (as a node): xvfb_rviz.py CONFIG WIDTHxHEIGHT. Sets the global param /xvfb_display (":N") once
Xvfb accepts clients; stops both on SIGINT/SIGTERM.
"""
import os
import signal
import subprocess
import sys
import time

import rospy


def free_display():
    for n in range(90, 200):
        if not os.path.exists("/tmp/.X%d-lock" % n) and not os.path.exists("/tmp/.X11-unix/X%d" % n):
            return ":%d" % n
    raise RuntimeError("no free X display")


def main():
    config_path, size = sys.argv[1], sys.argv[2]
    rospy.init_node("xvfb_rviz")
    display = free_display()
    xvfb = subprocess.Popen(["Xvfb", display, "-screen", "0", size + "x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
    for _ in range(100):
        if subprocess.call(["xdpyinfo"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) == 0:
            break
        time.sleep(0.1)
    rviz = subprocess.Popen(["rviz", "-d", config_path, "__name:=rviz"], env=env)
    rospy.set_param("/xvfb_display", display)

    def stop(*_):
        for proc in (rviz, xvfb):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(5)
                except subprocess.TimeoutExpired:
                    proc.kill()
        sys.exit(0)
    signal.signal(signal.SIGTERM, stop)
    rospy.on_shutdown(stop)
    rospy.spin()
    stop()


if __name__ == "__main__":
    main()
