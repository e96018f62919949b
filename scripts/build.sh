#!/usr/bin/env bash
# catkin_make the workspace with the venv interpreter (serialised with a lock so parallel
# callers don't corrupt build/). Extra arguments go to catkin_make (e.g. run_tests);
# BUILD_JOBS sets make's -j (default 2; run_tests.sh uses 1 so tests run one at a time).
set -eo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$WS"
exec 9>"$WS/.bootstrap/build.lock" 2>/dev/null || { mkdir -p "$WS/.bootstrap"; exec 9>"$WS/.bootstrap/build.lock"; }
flock 9
printf '\033[1m[build] catkin_make %s\033[0m\n' "$*"
export PATH="$WS/.venv/bin:$PATH"
catkin_make -DPYTHON_EXECUTABLE="$WS/.venv/bin/python3" -DCATKIN_ENABLE_TESTING=ON \
  -DCMAKE_BUILD_TYPE=Release -j"${BUILD_JOBS:-2}" "$@" >"$WS/.bootstrap/build.log" 2>&1 \
  || { tail -n 60 "$WS/.bootstrap/build.log"; echo "[build] FAILED (full log: .bootstrap/build.log)" >&2; exit 1; }
grep -E '^\[ *[0-9]+%\] (Built|Linking)|Error|error:' "$WS/.bootstrap/build.log" | tail -n 5 || true
