#!/usr/bin/env bash
# Idempotent set-up of the workspace on a fresh Debian 12 machine:
#   1. Debian ROS 1 (ros_comm 1.15) and build/test packages via apt,
#   2. a venv made from Debian's /usr/bin/python3 (--system-site-packages) with requirements.txt,
#   3. npm packages for the JavaScript test clients (package-lock.json),
#   4. catkin_make of the workspace with -DPYTHON_EXECUTABLE pointing at that venv.
# Each step prints what it does and skips what is already done; a second run only checks.
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$WS"
STAMPS="$WS/.bootstrap"
mkdir -p "$STAMPS"

step() { printf '\033[1m[bootstrap] %s\033[0m\n' "$*"; }
fail() { printf '\033[31m[bootstrap] FAILED: %s\033[0m\n' "$*" >&2; exit 1; }

APT_PACKAGES=(
  # ROS 1 from Debian
  ros-base-dev catkin python3-rospy libroscpp-dev python3-rostest python3-rosbag
  python3-roslaunch python3-rosmsg python3-rostopic python3-rosnode python3-rosservice
  python3-rosparam python3-rosunit rosbash ros-message-generation ros-message-runtime
  libstd-msgs-dev python3-std-msgs libgeometry-msgs-dev python3-geometry-msgs
  libsensor-msgs-dev python3-sensor-msgs libtrajectory-msgs-dev python3-trajectory-msgs
  python3-std-srvs ros-std-srvs ros-robot-state-publisher librobot-state-publisher-dev python3-tf2-ros
  python3-rosdep2
  # build, lint and test tools
  g++ cmake catkin-lint libgtest-dev libgmock-dev googletest python3-venv python3-dev python3-numpy
  python3-yaml stress-ng nodejs npm chromium
)

# ---- 1. Debian packages -------------------------------------------------------------------
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# nodejs/npm may come from the machine image instead of Debian: accept working binaries.
if command -v node >/dev/null && command -v npm >/dev/null; then
  missing=("${missing[@]/nodejs}"); missing=("${missing[@]/npm}")
fi
read -r -a missing <<<"${missing[*]:-}"
if [ ${#missing[@]} -gt 0 ]; then
  step "apt: installing ${#missing[@]} packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q || fail "apt-get update"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" \
    || fail "apt-get install of: ${missing[*]}"
else
  step "apt: all ${#APT_PACKAGES[@]} packages present"
fi

# ---- 2. Python venv ----------------------------------------------------------------------
VENV="$WS/.venv"
if [ ! -x "$VENV/bin/python3" ] || ! "$VENV/bin/python3" -c 'import sys; sys.exit(sys.base_prefix != "/usr")'; then
  step "venv: creating $VENV from /usr/bin/python3 (--system-site-packages)"
  rm -rf "$VENV"
  /usr/bin/python3 -m venv --system-site-packages "$VENV" || fail "venv creation"
fi
req_sum="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ "$(cat "$STAMPS/requirements.sha" 2>/dev/null)" != "$req_sum" ]; then
  step "pip: installing requirements.txt into the venv"
  "$VENV/bin/python3" -m pip install -q --disable-pip-version-check -r requirements.txt \
    || fail "pip install -r requirements.txt"
  echo "$req_sum" >"$STAMPS/requirements.sha"
else
  step "pip: requirements.txt already installed"
fi
"$VENV/bin/python3" -c 'import rospy, pybullet, websockets, rosbags' 2>/dev/null \
  || fail "venv cannot import rospy/pybullet/websockets/rosbags"

# ---- 3. npm packages (JavaScript test clients, browser console) ----------------------------
for dir in $(git ls-files -- '*package-lock.json' 2>/dev/null | xargs -r -n1 dirname); do
  lock_sum="$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)"
  stamp="$STAMPS/npm-$(echo "$dir" | tr '/' '_').sha"
  if [ "$(cat "$stamp" 2>/dev/null)" != "$lock_sum" ] || [ ! -d "$dir/node_modules" ]; then
    step "npm: installing $dir (npm ci)"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) || fail "npm ci in $dir"
    echo "$lock_sum" >"$stamp"
  else
    step "npm: $dir up to date"
  fi
done

# ---- 4. rosdep database (offline: Debian's ROS keys + rosdep/system.yaml) -----------------
rosdep_sum="$(cat rosdep/* /usr/share/python3-rosdep2/debian.yaml | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$STAMPS/rosdep.sha" 2>/dev/null)" != "$rosdep_sum" ]; then
  step "rosdep: building the local rosdep cache"
  mkdir -p "$STAMPS/rosdep.d"
  sed "s#@WS@#$WS#" rosdep/sources.list >"$STAMPS/rosdep.d/10-hand-teleop.list"
  ROSDEP_SOURCE_PATH="$STAMPS/rosdep.d" ROSDISTRO_INDEX_URL="file://$WS/rosdep/index-v4.yaml" \
    rosdep update -q >"$STAMPS/rosdep.log" 2>&1 || { cat "$STAMPS/rosdep.log"; fail "rosdep update (local sources)"; }
  echo "$rosdep_sum" >"$STAMPS/rosdep.sha"
else
  step "rosdep: local cache up to date"
fi
rosdep check --from-paths src --ignore-src -q >/dev/null 2>&1 \
  || { rosdep check --from-paths src --ignore-src; fail "rosdep: package.xml dependencies unresolved or not installed"; }

# ---- 5. catkin build ---------------------------------------------------------------------
"$WS/scripts/build.sh" || fail "catkin_make (see the compiler/cmake output above)"
step "done: source scripts/env.sh to use the workspace"
