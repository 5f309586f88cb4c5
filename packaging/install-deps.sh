#!/usr/bin/env bash
# Installs the Debian 12 packages unscatter builds against. Idempotent: packages that are
# already installed are skipped, and apt is not touched at all when nothing is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libopenvdb-dev libboost-iostreams-dev   # OpenVDB's CMake module needs boost iostreams
  libembree-dev                           # Embree 3
  libopenimageio-dev openimageio-tools libopencv-core-dev  # OIIO's CMake config needs both
  libpng-dev zlib1g-dev
  libtinygltf-dev libstb-dev              # tinygltf includes <stb_image.h> from /usr/include/stb
  libglm-dev
  libgtest-dev libgmock-dev
  libtbb-dev
  nlohmann-json3-dev libcli11-dev libtinyobjloader-dev
  libzip-dev                              # the .gcvf output (a zip of PNG slices)
  lib3mf-dev                              # 3MF models
  help2man dpkg-dev                       # man page from --help; .deb packages
  chromium                                # headless browser: the report page test opens report.html
  clang libclang-rt-14-dev                # the fuzz targets (libFuzzer, sanitizers): tests/fuzz
  libopenmpi-dev openmpi-bin              # scale-out: the optional MPI plug-in, mpirun in tests
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
