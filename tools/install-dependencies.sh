#!/usr/bin/env bash
# Installs every Debian 12 package rave needs to build, test, benchmark and plot.
# The one list of dependencies: CMake's configure step names the same packages when one is missing.
set -euo pipefail

packages=(
  # build
  cmake g++ make pkg-config
  # core and plugins
  libeigen3-dev libtomlplusplus-dev libceres-dev libnlopt-cxx-dev
  # Student's t quantiles of rave experiment's statistics (Boost.Math, header-only)
  libboost-dev
  # data set readers (RadarScenes HDF5, nuScenes JSON)
  libhdf5-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # ROS 1 bag reader (rave::io bag source)
  librosbag-storage-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev pluginlib-dev
  librcpputils-dev libclass-loader-dev libament-index-cpp-dev
  # ROS 1 node (core/ros) and its tests against a real master (tests/ros)
  libroscpp-dev libdiagnostic-updater-dev python3-rosmaster python3-roslaunch
  # plots of `rave experiment --plots`
  python3 python3-matplotlib
  # fuzzers and sanitizers (tests/fuzz, tests/sanitize.sh)
  clang libclang-rt-14-dev lld
  # the format check (tools/check-format.sh)
  clang-format
  # the single-node Slurm cluster of tests/slurm (tools/slurm/ is run there for real as root)
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-dependencies: all ${#packages[@]} packages are installed"
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-dependencies: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
