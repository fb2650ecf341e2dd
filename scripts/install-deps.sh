#!/usr/bin/env bash
# Installs every Debian package luxfield builds, tests or benchmarks with.
# Idempotent: when everything is present it prints nothing and touches nothing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libembree-dev          # Embree 3: ray tracing
  libeigen3-dev          # Eigen 3: linear algebra
  libopenexr-dev         # OpenEXR 3: HDR images
  libpng-dev zlib1g-dev  # PNG (8/16 bit)
  libtiff-dev            # TIFF (8/16 bit, float): camera images of real captures
  libtbb-dev             # oneTBB: parallel loops
  libcli11-dev           # CLI11: command line
  nlohmann-json3-dev     # JSON
  libtinyobjloader-dev   # OBJ/MTL scenes
  libfmt-dev             # formatting
  libgtest-dev           # GoogleTest
  libbenchmark-dev       # Google Benchmark
  libnanoflann-dev       # nanoflann: only to benchmark our photon kd-tree against it
  libcairo2-dev          # plots with axes and labels, as SVG and PNG
  fonts-dejavu-core      # the font the plots' text is set in
  chromium               # headless check that out/report.html loads with every image (label report)
  pybind11-dev python3-dev  # the Python module (import luxfield), against Debian's /usr/bin/python3
  python3-numpy python3-pytest python3-matplotlib  # its arrays, its tests, its examples' plots
  clang-format           # make format, and the default suite's check that the tree is formatted
)

# `install-deps.sh --fuzz` (make fuzz): also clang with libFuzzer and the sanitizer runtimes.
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
