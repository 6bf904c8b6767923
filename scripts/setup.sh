#!/usr/bin/env bash
# Installs exactly the Debian 12 packages loadkit needs that are missing. Idempotent:
# runs apt-get update only when something must be installed. Run as root (or with sudo).
set -euo pipefail

packages=(
  cmake make g++ pkg-config git      # toolchain
  libeigen3-dev                      # nets: tensors and GEMM
  libfcl-dev libccd-dev              # engine: collision queries
  libgtest-dev libgmock-dev          # tests
  libbenchmark-dev                   # bench
  libcli11-dev                       # cli: option parsing
  nlohmann-json3-dev                 # JSON output (engine/json.h)
  libpng-dev                         # PNG output (frames, plots)
  chromium                           # tests: `loadkit view` pages in a real headless browser
  slurm-wlm munge                    # sweeps on Slurm; the slurm ctest starts a one-node cluster
  clang-14 libclang-rt-14-dev        # libFuzzer targets and sanitizers
  clang-format-14                    # style.clang_format test (.clang-format)
  valgrind                           # memcheck pass of scripts/test.sh
  python3 python3-torch python3-sklearn python3-numpy  # cross-checks against peers
  python3-dev pybind11-dev python3-pytest            # the Python package (python/) and its tests
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
