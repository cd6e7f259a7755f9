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
  libsqlite3-dev sqlite3 libzstd-dev liblz4-dev zstd
  libembree-dev libtinyobjloader-dev
  chromium fonts-liberation poppler-utils
  libwebsocketpp-dev libasio-dev libjs-three
  libproj-dev proj-bin
  clang-14 libclang-rt-14-dev
)
# node and npm run the tests' independent readers (tests/node): Debian's, where the machine has
# none of its own.
command -v node >/dev/null && command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [ "$status" = "installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: run as root (or install sudo) to install: ${missing[*]}" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The tests' independent readers (MCAP, CDR, LAS, glTF, 3D Tiles, CesiumJS), at the versions
# pinned in tests/node's package-lock.json; installed again only when the lock file changes,
# never while the tests run.
node_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/node"
if ! cmp -s "$node_dir/package-lock.json" "$node_dir/node_modules/.thermomap-lock"; then
  echo "setup: npm ci in $node_dir"
  (cd "$node_dir" && npm ci --no-audit --no-fund && cp package-lock.json node_modules/.thermomap-lock)
fi
