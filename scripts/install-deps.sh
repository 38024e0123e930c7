#!/usr/bin/env bash
# Installs the Debian 12 packages QuadScan needs to build, test and run. Idempotent: packages
# already installed are skipped and nothing is downloaded when all are present.
# Works as root, or through sudo for a normal user. No stdin needed (CI).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache clang
  qtbase5-dev libqt5opengl5-dev libvtk9-qt-dev libvtk9-dev
  libeigen3-dev libusb-1.0-0-dev libuvc-dev libmodbus-dev libopencv-dev libtbb-dev libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libocct-data-exchange-dev
  xvfb xauth mesa-utils libgl1-mesa-dri socat
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
fi
echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
