#!/usr/bin/env bash
# Installs the Debian 12 packages panoair needs, only those that are missing. Safe to re-run:
# on a machine that already has everything it does nothing and asks no server.
set -euo pipefail

packages=(
  ca-certificates cmake g++ make pkg-config git
  libeigen3-dev libceres-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev
  nlohmann-json3-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libopencv-features2d-dev libopencv-dnn-dev libopencv-calib3d-dev libopencv-flann-dev
  libdeflate-dev  # io: PNG images inflated in one go, 2.5-3x faster than libpng (png_decoder.h)
  # Single-threaded OpenBLAS takes over libblas.so.3 from the generic ATLAS that Ceres pulls
  # in: the final VI BA (CHOLMOD's supernodal factorisation) takes 24 % less time
  # (BM_ViFullBASolve, docs/BENCHMARKS.md); single-threaded keeps --sequential reproducible.
  libopenblas0-serial
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "error: missing packages (${missing[*]}) and not root, no sudo" >&2; exit 1
  fi
fi
echo "installing: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
# A fresh machine has no package lists; refresh them once, before the install.
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
