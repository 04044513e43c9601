#!/usr/bin/env bash
# Installs every Debian package relief needs to build, test and run. Idempotent: packages that
# are already present are left alone and nothing is fetched from outside Debian's archive.
# Pass --with-pcl to also install PCL for the optional peer benchmark.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libomp-dev
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  libembree-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libstb-dev
  clang libclang-rt-14-dev
  python3-matplotlib python3-venv
  # ROS 1 for bags and relief_node (docs/ros.md); catkin because the message packages' CMake
  # configs load it, ros-core for rosmaster (the node's test starts one).
  libroscpp-dev librosbag-dev libtf2-ros-dev libtf2-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev
  libnav-msgs-dev libvisualization-msgs-dev libstd-msgs-dev catkin ros-core
)
if [[ "${1:-}" == "--with-pcl" ]]; then
  packages+=(libpcl-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
