# Source this to get the workspace's environment: system Python first, ROS, the built devel
# space, and the pinned PyPI packages of .venv visible to every interpreter (ROS nodes run
# under /usr/bin/python3 through catkin's relay scripts, so PYTHONPATH carries the venv).
WS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="$WS_ROOT/.venv/bin:/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
export PYENV_VERSION=system
if [ -f "$WS_ROOT/devel/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "$WS_ROOT/devel/setup.bash"
fi
VENV_SITE="$(ls -d "$WS_ROOT"/.venv/lib/python3*/site-packages 2>/dev/null | head -n1)"
if [ -n "$VENV_SITE" ]; then
  export PYTHONPATH="$VENV_SITE${PYTHONPATH:+:$PYTHONPATH}"
fi
export ROS_HOME="${ROS_HOME:-$WS_ROOT/.ros}"
export ROSCONSOLE_STDOUT_LINE_BUFFERED=1
export PYTHONDONTWRITEBYTECODE=1
