#!/usr/bin/env bash
# make setup: install everything agv_ws needs on Debian 12, unattended and idempotent.
# A second run only checks (a few seconds): apt runs only when a package is missing, pip only
# when the requirement files changed.
set -euo pipefail
WS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
cd "$WS_ROOT"

APT_PACKAGES=(
  # ROS 1 (Noetic level in Debian): build, core tools, rospy, launch, test, bag, TF, messages
  catkin ros-core-dev ros-base-dev python3-rospy python3-roslaunch python3-rostest librostest-dev
  python3-rosbag librosbag-dev python3-rosmsg python3-rostopic python3-rosnode python3-rosservice
  python3-tf2-ros libtf2-ros-dev python3-tf2-geometry-msgs ros-robot-state-publisher rviz
  python3-cv-bridge ros-message-generation ros-message-runtime
  ros-std-msgs ros-geometry-msgs ros-nav-msgs ros-sensor-msgs ros-visualization-msgs
  ros-diagnostic-msgs ros-rosgraph-msgs ros-tf2-msgs
  python3-diagnostic-updater   # rosdep key diagnostic_updater: every node's /diagnostics
  # rosdep key dynamic_reconfigure: live-tunable parameters (cfg/*.cfg generators, dynparam)
  python3-dynamic-reconfigure libdynamic-reconfigure-config-init-mutex-dev
  python3-std-msgs python3-geometry-msgs python3-nav-msgs python3-sensor-msgs
  python3-visualization-msgs python3-diagnostic-msgs python3-rosgraph-msgs python3-tf2-msgs
  # camera intrinsics (docs/CALIBRATION.md step 2): ROS's camera_calibration (cameracalibrator.py,
  # the camera_calibration Python module); its calibrator imports image_geometry, which the Debian
  # package does not depend on
  ros-camera-calibration python3-camera-calibration python3-image-geometry
  # Python side
  python3-venv python3-pip python3-yaml python3-numpy python3-matplotlib python3-scipy python3-serial
  # headless rviz and screenshots
  xvfb x11-apps imagemagick
  # firmware: AVR toolchain, Arduino core, simavr for hardware-in-the-loop tests
  gcc-avr avr-libc arduino-core-avr arduino-mk simavr libsimavr-dev libsimavrparts1 libelf-dev
  pkg-config build-essential
  # multi-host tests (network namespaces, veth)
  iproute2 procps psmisc
)

missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
else
  echo "setup: Debian packages present"
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv (system site packages, /usr/bin/python3)"
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
stamp=.venv/.requirements.sha
want="$(cat requirements.txt requirements-dev.txt constraints.txt | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing pinned PyPI packages"
  .venv/bin/pip install -q --disable-pip-version-check -c constraints.txt -r requirements-dev.txt
  echo "$want" > "$stamp"
else
  echo "setup: PyPI packages up to date"
fi
.venv/bin/python -c "import numpy, cv2, py_trees, filterpy; assert numpy.__version__.startswith('1.24'), numpy.__version__" \
  || { echo "setup: the venv is broken (numpy must stay 1.24); remove .venv and rerun"; exit 1; }
echo "setup: done"
