#!/usr/bin/env bash
# Runs every check and test of the workspace after bootstrapping it:
#   1. static checks: ruff check and ruff format --check (ruff.toml), clang-format --dry-run of the C++
#      (.clang-format), eslint of the console JS and the JS test clients (eslint.config.js), catkin_lint -W2
#   2. catkin run_tests: every package's pytest unit suite (src/*/test/unit, src/hand_teleop_system_tests/unit;
#      no roscore; registered by hand_teleop_add_pytest), gtest (regulator policy), roslaunch file checks
#      and every package's rostests, including the system rostests of hand_teleop_system_tests
#   3. the fresh-machine check (scripts/fresh_machine_check.sh: the README's two commands in a new
#      Debian 12 root; its stages and its inner suite's results are counted here too). Not run inside
#      that root (HAND_TELEOP_IN_FRESH_ROOT=1); HAND_TELEOP_FRESH_CHECK=0 skips it, which counts as a skip.
# HAND_TELEOP_TEST_SCOPE=quick runs only the unit tests and the browser console system test in step 2.
# Results (JUnit XML) go to build/test_results, the static checks' output to build/test_results/static;
# each static check counts as one test. The script ends with one summary line "N passed, N failed"
# and exits non-zero if anything failed, errored, was skipped or did not run.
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
mkdir -p "$RESULTS/static"
export ROS_TEST_RESULTS_DIR="$RESULTS"
status=0

SCOPE="${HAND_TELEOP_TEST_SCOPE:-full}"
case "$SCOPE" in
  full) run_tests_targets=(run_tests) ;;
  quick) run_tests_targets=(run_tests_pytest run_tests_hand_teleop_system_tests_rostest_system_console_browser.test) ;;
  *) echo "HAND_TELEOP_TEST_SCOPE must be full or quick, not '$SCOPE'" >&2; exit 2 ;;
esac

echo "== [1/3] static checks"
checks=()
static_check() {  # static_check NAME CMD...: one check; its output goes to static/NAME.txt
  local name="$1"; shift
  if "$@" >"$RESULTS/static/$name.txt" 2>&1; then
    checks+=("$name=1"); echo "   $name: clean"
  else
    checks+=("$name=0"); status=1; echo "   $name: FAILED"; tail -n 40 "$RESULTS/static/$name.txt"
  fi
}
mapfile -t cxx_files < <(find src -name node_modules -prune -o \( -name '*.cpp' -o -name '*.h' -o -name '*.hpp' \) -print | sort)
static_check ruff_check ruff check --no-cache --output-format concise .
static_check ruff_format ruff format --check --no-cache --output-format concise .
static_check clang_format clang-format --dry-run -Werror "${cxx_files[@]}"
static_check eslint src/hand_teleop_console/node_modules/.bin/eslint .
# With the workspace's rosdep cache (bootstrap.sh), so every package.xml key is checked against it.
static_check catkin_lint env ROS_HOME="$WS/.bootstrap/ros_home" catkin_lint --rosdistro debian -W2 --quiet src/

echo "== [2/3] pytest unit suites, gtest, roslaunch checks, rostests (catkin ${run_tests_targets[*]})"
# catkin's run_tests exits 0 even when tests fail: the verdict comes from the XML files below.
# One test at a time: the system tests bring up a whole cell on fixed ports.
BUILD_JOBS=1 "$WS/scripts/build.sh" "${run_tests_targets[@]}" || status=1
grep -E '^(\[ROSTEST\]|\[ RUN|\[  FAILED|\[       OK|-- run_tests|SUMMARY|\s+\* RESULT|[0-9]+ (passed|failed))' \
  "$WS/.bootstrap/build.log" | tail -n 80 || true
# A unit suite that no CMakeLists registers (hand_teleop_add_pytest) would be skipped unseen.
unregistered=()
for d in src/*/test/unit src/hand_teleop_system_tests/unit; do
  [ -d "$d" ] || continue
  pkg="${d#src/}"; pkg="${pkg%%/*}"; name="${d#src/"$pkg"/}"
  [ -f "$RESULTS/$pkg/pytest-${name//\//.}.xml" ] || unregistered+=("$d")
done
if [ ${#unregistered[@]} -eq 0 ]; then
  checks+=("pytest_suites_registered=1")
else
  checks+=("pytest_suites_registered=0"); status=1
  echo "   no pytest results from: ${unregistered[*]} (hand_teleop_add_pytest in its CMakeLists.txt?)"
fi

if [ -n "${HAND_TELEOP_IN_FRESH_ROOT:-}" ]; then
  echo "== [3/3] fresh-machine check: not run inside the fresh root (this run is part of it)"
elif [ "${HAND_TELEOP_FRESH_CHECK:-1}" = 0 ]; then
  echo "== [3/3] fresh-machine check: SKIPPED (HAND_TELEOP_FRESH_CHECK=0)"
  printf '<testsuite name="fresh_machine_check"><testcase classname="fresh_machine_check" name="all"><skipped message="HAND_TELEOP_FRESH_CHECK=0"/></testcase></testsuite>\n' \
    >"$RESULTS/fresh_machine_check.xml"
else
  echo "== [3/3] fresh-machine check (scripts/fresh_machine_check.sh)"
  "$WS/scripts/fresh_machine_check.sh" "$RESULTS" || status=1
fi

python3 "$WS/scripts/summarize_test_results.py" "$RESULTS" "${checks[@]/#/--extra=}" \
  --part "fresh_root=inner suite in the fresh Debian 12 root" || status=1
exit $status
