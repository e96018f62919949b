#!/usr/bin/env bash
# Fresh-machine check: proves that the README's two commands work on a machine that has only Debian 12.
#   1. builds a minimal Debian 12 (bookworm) root from Debian's packages (mmdebstrap, minbase + git),
#      with only the host's package-client settings copied in (CA bundle, apt sources/config, pip and
#      npm config, their environment variables, an /etc/hosts),
#   2. inside it: git clones this workspace's HEAD and runs scripts/bootstrap.sh (the only stage with
#      network: it reaches the package registries),
#   3. in its own network namespace (loopback only): ./scripts/run_demo.sh --no-cameras, which must
#      end with the demo's SUCCESS line, then ./scripts/run_tests.sh with 0 failed: only its unit +
#      console stages (FRESH_CHECK_SCOPE=quick, the default in CI: the host's run of the same commit
#      runs every rostest, and the root adds to that the install, the demo and the browser tests) or
#      the whole suite (=full, ~11 min more).
# Usage: scripts/fresh_machine_check.sh [RESULTS_DIR]. Writes RESULTS_DIR/fresh_machine_check.xml (one
# JUnit case per stage) and copies the inner suite's results to RESULTS_DIR/fresh_root/. Downloads
# (.debs, wheels, npm tarballs) are cached in $FRESH_CHECK_CACHE (default /var/cache/hand_teleop_ci).
# Needs root (chroot, mounts). Inside the root HAND_TELEOP_IN_FRESH_ROOT=1 stops run_tests.sh from
# starting another check. Mounts and the root are removed on exit, also on failure or interrupt
# (FRESH_CHECK_KEEP=1 keeps the root, unmounted, for a look inside: its path is printed).
set -uo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
RESULTS="$(mkdir -p "${1:-$WS/build/test_results}" && cd "${1:-$WS/build/test_results}" && pwd)"
CACHE="${FRESH_CHECK_CACHE:-/var/cache/hand_teleop_ci}"
SCOPE="${FRESH_CHECK_SCOPE:-quick}"
# Stage time limits (s): a stage that exceeds its limit fails (a hung stage must not hang CI).
T_ROOT=900 T_BOOTSTRAP=1800 T_DEMO=900 T_TESTS=2400
SUITE="$RESULTS/fresh_machine_check.xml"
LOGS="$RESULTS/fresh_machine_logs"

say() { printf '\033[1m[fresh] %s\033[0m\n' "$*"; }
cases=()
record() {  # record NAME OK(0/1) SECONDS MESSAGE: one JUnit case; rewrites the suite file
  local msg="${4//&/&amp;}"; msg="${msg//</&lt;}"; msg="${msg//\"/&quot;}"
  if [ "$2" = 1 ]; then
    cases+=("  <testcase classname=\"fresh_machine_check\" name=\"$1\" time=\"$3\"/>")
  else
    cases+=("  <testcase classname=\"fresh_machine_check\" name=\"$1\" time=\"$3\"><failure message=\"$msg\"/></testcase>")
    say "FAILED: $1: $4"
  fi
  { echo '<?xml version="1.0" encoding="utf-8"?>'; echo '<testsuite name="fresh_machine_check">'
    printf '%s\n' "${cases[@]}"; echo '</testsuite>'; } >"$SUITE"
}

[ "$(id -u)" -eq 0 ] || { echo "[fresh] needs root (chroot, mount)" >&2; record setup 0 0 "not root"; exit 1; }
mkdir -p "$LOGS" "$CACHE/apt" "$CACHE/pip" "$CACHE/npm"
rm -rf "$RESULTS/fresh_root" "$LOGS"/*
ROOT="$(mktemp -d /var/tmp/hand_teleop_fresh.XXXXXX)"

STAGE_PID=""
cleanup() {
  local pids p
  [ -n "$STAGE_PID" ] && kill "$STAGE_PID" 2>/dev/null
  # End what still runs inside the root (a killed stage can leave roslaunch's session behind).
  for sig in TERM KILL; do
    pids=""
    for p in /proc/[0-9]*; do
      [ "$(readlink "$p/root" 2>/dev/null)" = "$ROOT" ] && pids+=" ${p#/proc/}"
    done
    [ -z "$pids" ] && break
    # shellcheck disable=SC2086
    kill -s "$sig" $pids 2>/dev/null; sleep 2
  done
  findmnt -rn -o TARGET | grep -F "$ROOT/" | sort -r | while read -r m; do umount -l "$m"; done
  if findmnt -rn -o TARGET | grep -qF "$ROOT/"; then
    echo "[fresh] mounts left under $ROOT: not deleting it" >&2
  elif [ "${FRESH_CHECK_KEEP:-0}" = 1 ]; then
    echo "[fresh] kept the root: $ROOT" >&2
  else
    rm -rf --one-file-system "$ROOT"
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# run_stage NAME LIMIT LOG CMD...: runs CMD with a time limit, output to LOG (and its tail on failure).
run_stage() {
  local name="$1" limit="$2" log="$3" t0 rc; shift 3
  say "$name (limit ${limit} s, log $(basename "$log"))"
  t0=$(date +%s)
  # In the background + wait, so that a signal to this script is handled at once (cleanup trap).
  timeout --kill-after=20 "$limit" "$@" >"$log" 2>&1 & STAGE_PID=$!
  wait $STAGE_PID; rc=$?; STAGE_PID=""
  STAGE_SECONDS=$(( $(date +%s) - t0 ))
  if [ $rc -eq 0 ]; then
    say "$name: done in ${STAGE_SECONDS} s"
  else
    [ $rc -eq 124 ] && say "$name: timed out after ${limit} s"
    tail -n 40 "$log" | sed 's/^/    /'
  fi
  return $rc
}

# ---- 1. the root ------------------------------------------------------------------------
rev="$(git -C "$WS" rev-parse HEAD)"
git -C "$WS" diff --quiet HEAD 2>/dev/null || say "note: uncommitted changes are not checked (the root clones ${rev:0:12})"
mirror=/etc/apt/sources.list.d/debian.sources; [ -f "$mirror" ] || mirror=/etc/apt/sources.list
aptopts=(); for f in /etc/apt/apt.conf.d/99artifact-registry; do [ -f "$f" ] && aptopts+=("--aptopt=$f"); done
if ! run_stage "debian 12 root (mmdebstrap)" $T_ROOT "$LOGS/mmdebstrap.log" \
    mmdebstrap --mode=root --variant=minbase --include=git,ca-certificates "${aptopts[@]}" \
      bookworm "$ROOT" "$mirror"; then
  record debian12_root 0 "$STAGE_SECONDS" "mmdebstrap failed: see fresh_machine_logs/mmdebstrap.log"; exit 1
fi
record debian12_root 1 "$STAGE_SECONDS" ""

# Package-client settings of this machine (nothing else of the host).
rm -f "$ROOT"/etc/apt/sources.list "$ROOT"/etc/apt/sources.list.d/*
cp "$mirror" "$ROOT/etc/apt/sources.list.d/"
for f in /etc/apt/apt.conf.d/99artifact-registry; do [ -f "$f" ] && cp "$f" "$ROOT/etc/apt/apt.conf.d/"; done
cp /etc/ssl/certs/ca-certificates.crt "$ROOT/etc/ssl/certs/ca-certificates.crt"
mkdir -p "$ROOT/usr/local/share/ca-certificates"   # kept if a package re-runs update-ca-certificates
cp /etc/ssl/certs/ca-certificates.crt "$ROOT/usr/local/share/ca-certificates/host-ca-bundle.crt"
[ -f /etc/pip.conf ] && cp /etc/pip.conf "$ROOT/etc/pip.conf"
[ -d /etc/xdg/pip ] && mkdir -p "$ROOT/etc/xdg" && cp -r /etc/xdg/pip "$ROOT/etc/xdg/"
INNER_HOME=/root   # $HOME of the root user inside the fresh root (HOME= in envs below)
[ -f "$HOME/.npmrc" ] && cp "$HOME/.npmrc" "$ROOT$INNER_HOME/.npmrc"
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"      # name resolution for the registries
printf '127.0.0.1 localhost\n::1 localhost ip6-localhost\n127.0.1.1 %s\n' "$(hostname)" >"$ROOT/etc/hosts"
envs=(HOME=$INNER_HOME LANG=C.UTF-8 PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
      HAND_TELEOP_IN_FRESH_ROOT=1)
# PIP_FIND_LINKS names a directory of this host, which the root does not have.
while IFS= read -r v; do envs+=("$v"); done < <(env | grep -v '^PIP_FIND_LINKS=' | grep -E \
  '^(PIP_[A-Z_]*|SSL_CERT_(FILE|DIR)|REQUESTS_CA_BUNDLE|CURL_CA_BUNDLE|NODE_EXTRA_CA_CERTS|GIT_SSL_CAINFO|(https?|no)_proxy|(HTTPS?|NO)_PROXY|npm_config_[a-z_]*|CI)=')

# Kernel file systems, the download caches, and this workspace's commit as a git source.
mount -t proc proc "$ROOT/proc"
mount --bind /dev "$ROOT/dev"
mount --bind /dev/shm "$ROOT/dev/shm"
mkdir -p "$ROOT/var/cache/apt/archives" "$ROOT$INNER_HOME/.cache/pip" "$ROOT$INNER_HOME/.npm/_cacache"
mount --bind "$CACHE/apt" "$ROOT/var/cache/apt/archives"
mount --bind "$CACHE/pip" "$ROOT$INNER_HOME/.cache/pip"
mount --bind "$CACHE/npm" "$ROOT$INNER_HOME/.npm/_cacache"
git clone -q --bare --no-local "$WS" "$ROOT/srv/ws.git" 2>"$LOGS/clone.log" \
  && git -C "$ROOT/srv/ws.git" update-ref refs/heads/fresh-check "$rev" \
  || { record clone 0 0 "cannot clone $WS"; exit 1; }

INROOT=(chroot "$ROOT" /usr/bin/env -i "${envs[@]}" bash -c)
OFFLINE=(unshare -n bash -c 'ip link set lo up && exec "$@"' _ "${INROOT[@]}")   # loopback only

# ---- 2. clone + bootstrap (network) ------------------------------------------------------
if ! run_stage "inner bootstrap" $T_BOOTSTRAP "$LOGS/bootstrap.log" \
    "${INROOT[@]}" 'git clone -q -b fresh-check /srv/ws.git /root/ws && cd /root/ws && ./scripts/bootstrap.sh'; then
  record inner_bootstrap 0 "$STAGE_SECONDS" "see fresh_machine_logs/bootstrap.log"; exit 1
fi
record inner_bootstrap 1 "$STAGE_SECONDS" ""

# ---- 3. demo and tests, loopback only ----------------------------------------------------
ok=1
if run_stage "inner demo (run_demo.sh --no-cameras)" $T_DEMO "$LOGS/demo.log" \
    "${OFFLINE[@]}" 'cd /root/ws && ./scripts/run_demo.sh --no-cameras' \
    && grep -qE '^outcome +SUCCESS$' "$LOGS/demo.log"; then
  record inner_demo 1 "$STAGE_SECONDS" ""
else
  record inner_demo 0 "$STAGE_SECONDS" "no SUCCESS line: $(grep -v '^\s*$' "$LOGS/demo.log" | tail -n 3 | tr '\n' ' ')"
  ok=0
  mkdir -p "$LOGS/demo_logs"       # roslaunch's output and the nodes' logs, for the diagnosis
  cp "$ROOT"/root/ws/report/*/*.log "$LOGS/demo_logs/" 2>/dev/null
  cp -rL "$ROOT/root/.ros/log/latest" "$LOGS/demo_logs/ros_log" 2>/dev/null
fi
[ "$SCOPE" = demo ] && { [ $ok = 1 ]; exit $?; }
run_stage "inner tests (run_tests.sh, scope $SCOPE)" $T_TESTS "$LOGS/tests.log" \
  "${OFFLINE[@]}" "cd /root/ws && HAND_TELEOP_TEST_SCOPE=$SCOPE ./scripts/run_tests.sh"; rc=$?
summary="$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$LOGS/tests.log" | tail -n 1)"
[ -d "$ROOT/root/ws/build/test_results" ] && cp -r "$ROOT/root/ws/build/test_results" "$RESULTS/fresh_root"
if [ $rc -eq 0 ] && [ -n "$summary" ]; then
  record inner_tests 1 "$STAGE_SECONDS" ""
else
  record inner_tests 0 "$STAGE_SECONDS" "run_tests.sh exit $rc: ${summary:-no summary line}"; ok=0
fi
say "inner suite: ${summary:-no summary line} (results in $(basename "$RESULTS")/fresh_root/)"
[ $ok = 1 ]
