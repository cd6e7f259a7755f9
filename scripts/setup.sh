#!/usr/bin/env bash
# Installs every Debian 12 package thermomap needs to build, test and benchmark.
# Skips apt-get entirely when all of them are already present, so a second run takes seconds.
# Run as root, or as a user with sudo.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  glslang-tools spirv-tools spirv-cross
  libeigen3-dev libglm-dev libopencv-dev
  libcli11-dev libspdlog-dev nlohmann-json3-dev libyaml-cpp-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libvtk9-dev libpcl-dev
  librosbag-storage-dev libsensor-msgs-dev python3-rosbag python3-sensor-msgs python3-numpy
  libceres-dev libnanoflann-dev libpcap-dev libaravis-dev aravis-tools libusb-1.0-0-dev
  clang-14 libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [ "$status" = "installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root (or install sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
