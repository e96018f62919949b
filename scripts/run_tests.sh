#!/usr/bin/env bash
# Runs every test of the workspace after bootstrapping it:
#   1. pytest unit tests of the pure modules (no roscore): src/*/test/unit, src/hand_teleop_system_tests/unit
#   2. catkin run_tests: gtest (regulator policy) and every package's rostests, including the
#      system rostests of tests/ (package hand_teleop_system_tests)
#   3. catkin_lint of all packages
#   4. the fresh-machine check (scripts/fresh_machine_check.sh: the README's two commands in a new
#      Debian 12 root; its stages and its inner suite's results are counted here too). Not run inside
#      that root (HAND_TELEOP_IN_FRESH_ROOT=1); HAND_TELEOP_FRESH_CHECK=0 skips it, which counts as a skip.
# HAND_TELEOP_TEST_SCOPE=quick runs only the unit tests and the browser console system test in step 2.
# Results (JUnit XML) go to build/test_results; the script ends with one summary line
# "N passed, N failed" and exits non-zero if anything failed, errored, was skipped or did not run.
set -uo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$WS"
"$WS/scripts/bootstrap.sh" || exit 1
set +u
# shellcheck disable=SC1091
source "$WS/scripts/env.sh"
set -u

RESULTS="$WS/build/test_results"
rm -rf "$RESULTS"
mkdir -p "$RESULTS/pytest"
export ROS_TEST_RESULTS_DIR="$RESULTS"
status=0

SCOPE="${HAND_TELEOP_TEST_SCOPE:-full}"
case "$SCOPE" in
  full) run_tests_target=run_tests ;;
  quick) run_tests_target=run_tests_hand_teleop_system_tests_rostest_system_console_browser.test ;;
  *) echo "HAND_TELEOP_TEST_SCOPE must be full or quick, not '$SCOPE'" >&2; exit 2 ;;
esac

echo "== [1/4] unit tests (pytest, no roscore)"
mapfile -t unit_dirs < <(ls -d src/*/test/unit src/hand_teleop_system_tests/unit 2>/dev/null)
python3 -m pytest -q -p no:cacheprovider "${unit_dirs[@]}" --junitxml="$RESULTS/pytest/unit.xml" \
  || status=1

echo "== [2/4] gtest + rostests (catkin $run_tests_target)"
# catkin's run_tests exits 0 even when tests fail: the verdict comes from the XML files below.
# One test at a time: the system tests bring up a whole cell on fixed ports.
BUILD_JOBS=1 "$WS/scripts/build.sh" "$run_tests_target" || status=1
grep -E '^(\[ROSTEST\]|\[ RUN|\[  FAILED|\[       OK|-- run_tests|SUMMARY|\s+\* RESULT)' \
  "$WS/.bootstrap/build.log" | tail -n 80 || true

echo "== [3/4] catkin_lint"
# With the workspace's rosdep cache (bootstrap.sh), so every package.xml key is checked against it.
if ROS_HOME="$WS/.bootstrap/ros_home" catkin_lint --rosdistro debian -W1 --quiet src/ \
    >"$RESULTS/catkin_lint.txt" 2>&1; then
  lint_ok=1
else
  lint_ok=0; status=1; cat "$RESULTS/catkin_lint.txt"
fi

if [ -n "${HAND_TELEOP_IN_FRESH_ROOT:-}" ]; then
  echo "== [4/4] fresh-machine check: not run inside the fresh root (this run is part of it)"
elif [ "${HAND_TELEOP_FRESH_CHECK:-1}" = 0 ]; then
  echo "== [4/4] fresh-machine check: SKIPPED (HAND_TELEOP_FRESH_CHECK=0)"
  printf '<testsuite name="fresh_machine_check"><testcase classname="fresh_machine_check" name="all"><skipped message="HAND_TELEOP_FRESH_CHECK=0"/></testcase></testsuite>\n' \
    >"$RESULTS/fresh_machine_check.xml"
else
  echo "== [4/4] fresh-machine check (scripts/fresh_machine_check.sh)"
  "$WS/scripts/fresh_machine_check.sh" "$RESULTS" || status=1
fi

python3 "$WS/scripts/summarize_test_results.py" "$RESULTS" --extra "catkin_lint=$lint_ok" \
  --part "fresh_root=inner suite in the fresh Debian 12 root" || status=1
exit $status
