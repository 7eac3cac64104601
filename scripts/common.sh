# Sourced by the scripts in this folder. Sets up the environment, installs
# the Debian packages the package needs (idempotent: nothing is downloaded
# when everything is installed) and builds the catkin workspace.
#
# Environment:
#   FDM_WS     catkin workspace (default: <repo>/.ws, git-ignored)
#   FDM_JOBS   parallel build jobs (default: number of cores)

set -euo pipefail

# A pyenv (or other) python3 first on PATH lacks the ROS Python modules and
# breaks catkin's CMake and rostest: Debian's ROS lives in /usr.
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
unset PYTHONPATH PYTHONHOME || true

FDM_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FDM_WS="${FDM_WS:-$FDM_REPO/.ws}"
FDM_JOBS="${FDM_JOBS:-$(nproc)}"
export FDM_REPO FDM_WS

FDM_DEB_PACKAGES=(
  build-essential cmake pkg-config git
  catkin ros-core-dev ros-base-dev rosbash ros-message-generation
  libroscpp-dev librosbag-dev libtf2-ros-dev libtf2-geometry-msgs-dev
  libcv-bridge-dev libimage-transport-dev libimage-geometry-dev
  libcamera-calibration-parsers-dev libroslib-dev
  libnodelet-dev libdiagnostic-updater-dev libpcl-conversions-dev
  libdepth-image-proc-dev libstd-srvs-dev libnav-msgs-dev libtopic-tools-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  librostest-dev python3-rostest python3-rosbag python3-geometry-msgs python3-sensor-msgs python3-tf2-msgs python3-std-srvs python3-diagnostic-msgs python3-nav-msgs
  libopencv-dev libeigen3-dev libgtest-dev googletest catkin-lint
  clang libclang-rt-14-dev tcl
  libcli11-dev libyaml-cpp-dev libssl-dev
)

fdm_log() { printf '\033[1m[fdm]\033[0m %s\n' "$*" >&2; }

fdm_install_deps() {
  local missing=()
  for p in "${FDM_DEB_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    return 0
  fi
  fdm_log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# ROS resolves "localhost" for the master and roslaunch. Every installed
# Debian has it in /etc/hosts; a bare root file system (debootstrap, some
# containers) may have no /etc/hosts at all.
fdm_check_localhost() {
  if getent hosts localhost > /dev/null 2>&1; then
    return 0
  fi
  if [ "$(id -u)" -eq 0 ] && [ ! -e /etc/hosts ]; then
    fdm_log "localhost does not resolve and there is no /etc/hosts: writing the standard one"
    printf '127.0.0.1\tlocalhost\n::1\t\tlocalhost ip6-localhost ip6-loopback\n' > /etc/hosts
    return 0
  fi
  fdm_log "error: 'localhost' does not resolve; ROS needs it (add '127.0.0.1 localhost' to /etc/hosts)"
  return 1
}

# The workspace's source space holds the package as $FDM_WS/src/fpga_depth_mapper.
# With the workspace outside the repo that is a link to the repo. With it
# inside (the default .ws), a link to the repo would be a file system loop
# (repo/.ws/src/fpga_depth_mapper -> repo), which every `rosrun` crawls with
# `find -L` ("find: File system loop detected", and the whole build tree
# searched): there it is a folder of links to each of the repo's entries
# but the workspace.
fdm_link_source() {
  local pkg="$FDM_WS/src/fpga_depth_mapper"
  mkdir -p "$FDM_WS/src"
  case "$FDM_WS/" in
    "$FDM_REPO"/*) ;;
    *)
      if [ ! -e "$pkg" ]; then ln -s "$FDM_REPO" "$pkg"; fi
      return 0
      ;;
  esac
  local ws_top="${FDM_WS#"$FDM_REPO"/}"
  ws_top="${ws_top%%/*}"
  if [ -L "$pkg" ]; then rm "$pkg"; fi  # the link of earlier versions
  mkdir -p "$pkg"
  local entry name
  for entry in "$FDM_REPO"/* "$FDM_REPO"/.[!.]*; do
    [ -e "$entry" ] || [ -L "$entry" ] || continue
    name="$(basename "$entry")"
    [ "$name" != "$ws_top" ] || continue
    [ -L "$pkg/$name" ] || ln -s "$entry" "$pkg/$name"
  done
  for entry in "$pkg"/* "$pkg"/.[!.]*; do
    if [ -L "$entry" ] && [ ! -e "$entry" ]; then rm "$entry"; fi  # removed from the repo
  done
}

fdm_build() {
  fdm_link_source
  fdm_log "building in $FDM_WS (jobs: $FDM_JOBS)"
  (cd "$FDM_WS" && catkin_make -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON \
      -j"$FDM_JOBS" "$@" > "$FDM_WS/build.log" 2>&1) || {
    tail -n 80 "$FDM_WS/build.log" >&2
    fdm_log "build failed; full log: $FDM_WS/build.log"
    return 1
  }
}

fdm_source_ws() {
  # setup.bash reads unset variables.
  set +u
  # shellcheck disable=SC1091
  source "$FDM_WS/devel/setup.bash"
  set -u
}

fdm_bin() {
  echo "$FDM_WS/devel/lib/fpga_depth_mapper/$1"
}
