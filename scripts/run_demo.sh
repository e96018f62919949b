#!/usr/bin/env bash
# The main job: bootstrap, then bring up the whole graph on the simulator (src/hand_teleop_bringup/launch/demo.launch:
# roscore, ur5_sim, drivers, regulator, control nodes, bridge), play the reference hand session
# into it, record the run and print the outcome table; the report goes to report/<date>/.
set -uo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$WS"
"$WS/scripts/bootstrap.sh" || exit 1
set +u
# shellcheck disable=SC1091
source "$WS/scripts/env.sh"
set -u
exec python3 "$WS/scripts/demo.py" "$@"
