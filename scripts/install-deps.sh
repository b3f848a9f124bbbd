#!/usr/bin/env bash
# Installs the Debian 12 packages hullcap needs to build, test and run.
# Idempotent and non-interactive: packages already present are left alone.
set -euo pipefail

PACKAGES=(
  build-essential cmake git pkg-config ninja-build ccache lld
  libeigen3-dev libtbb-dev
  libopencv-dev libopencv-contrib-dev libdeflate-dev libpng-dev libjpeg62-turbo-dev
  libpcl-dev libflann-dev libnanoflann-dev
  libopenmesh-dev libvtk9-dev
  libaravis-dev aravis-tools liblo-dev
  libceres-dev libtomlplusplus-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  libopenmpi-dev openmpi-bin
  xvfb xauth
  blender
  libtinygltf-dev assimp-utils
  iproute2 util-linux
  dpkg-dev file
  python3 python3-numpy python3-matplotlib
  libopencv-videoio-dev ffmpeg
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "install-deps: done"
