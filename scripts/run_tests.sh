#!/usr/bin/env bash
# make test: lint, Python 3.8 check, pytest over every package's core tests, then the rostests
# through catkin_make run_tests. Prints one closing line "N passed, M failed" and exits non-zero
# when anything failed or when no test ran.
set -o pipefail
WS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$WS_ROOT"
# shellcheck disable=SC1091
source scripts/env.sh
RESULTS="$WS_ROOT/build/test_results"
rm -rf "$RESULTS"; mkdir -p "$RESULTS/lint"
export ROS_HOME="$WS_ROOT/build/ros_home"; mkdir -p "$ROS_HOME"

mapfile -t PY_FILES < <(scripts/python_files.sh)

record() {  # record NAME STATUS(0 ok) MESSAGE -> one JUnit file per lint step
  local name=$1 status=$2 message=$3
  local failure=""
  [ "$status" = 0 ] || failure="<failure message=\"$name failed\"><![CDATA[$message]]></failure>"
  printf '<?xml version="1.0"?>\n<testsuite name="lint" tests="1" errors="0" failures="%d"><testcase classname="lint" name="%s">%s</testcase></testsuite>\n' \
    "$([ "$status" = 0 ] && echo 0 || echo 1)" "$name" "$failure" > "$RESULTS/lint/$name.xml"
}

echo "== ruff"
out=$(ruff check --no-cache "${PY_FILES[@]}" 2>&1); st=$?; echo "$out" | tail -n 30; record ruff $st "$out"

echo "== Python 3.8 compatibility (vermin)"
out=$(vermin -q --no-tips --eval-annotations --target=3.8- --violations "${PY_FILES[@]}" 2>&1); st=$?
echo "$out" | tail -n 30; record vermin_py38 $st "$out"

echo "== pytest (package cores)"
mapfile -t UNIT_DIRS < <(ls -d src/*/test/unit test/system 2>/dev/null)
python3 -m pytest -q -p no:cacheprovider --junitxml="$RESULTS/pytest/pytest.xml" "${UNIT_DIRS[@]}"

echo "== rostest (catkin_make run_tests)"
catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON run_tests > "$RESULTS/run_tests.log" 2>&1
st=$?
grep -E "^\[ROSTEST\]|SUMMARY|FAILURE|ERROR|passed|failed" "$RESULTS/run_tests.log" | tail -n 40
[ $st = 0 ] || echo "catkin_make run_tests exited $st (log: $RESULTS/run_tests.log)"
record catkin_run_tests $st "$(tail -n 50 "$RESULTS/run_tests.log")"

echo "== summary"
catkin_test_results --all "$RESULTS" | tail -n 3 || true
python3 scripts/junit_summary.py "$RESULTS"
