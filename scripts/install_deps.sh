#!/usr/bin/env bash
# Installs every build and test dependency of ttsim from Debian bookworm packages.
# Idempotent; needs root. Kept in one place so README, CI and developers agree.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
pkgs=(
  build-essential cmake ninja-build git
  libsundials-dev libeigen3-dev libsimbody-dev libfcl-dev
  libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libssl-dev
  clang libclang-rt-14-dev
  slurm-wlm munge
  chromium   # the report's browser tests (tests/viewer), driven by playwright-core
)
# The report viewer's npm build (viewer/): Debian's Node.js and npm, only where no node is set up.
command -v node >/dev/null 2>&1 || pkgs+=(nodejs npm)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  apt-get update
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
