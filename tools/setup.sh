#!/usr/bin/env bash
# Installs the Debian 12 packages evigrid needs, only those missing (idempotent). Run as root.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libopencv-dev libpng-dev libeigen3-dev libtbb-dev libboost-dev libaravis-dev aravis-tools libusb-1.0-0-dev
  libspdlog-dev libyaml-cpp-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy can-utils iproute2 clang-14 libfuzzer-14-dev libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "evigrid setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "evigrid setup: these packages are missing and installing them needs root" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
