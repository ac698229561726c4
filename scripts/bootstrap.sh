#!/usr/bin/env bash
# One command from a fresh Debian bookworm machine (as root) to a built ttsim, then:
#   bootstrap.sh run    runs `ttsim run` on the embedded default scenario (outputs in out/)
#   bootstrap.sh test   runs the whole test suite (ctest, the CLI contract, a fuzz smoke run)
set -euo pipefail
mode=${1:-run}
cd "$(dirname "$0")/.."

./scripts/install_deps.sh

jobs=${TTSIM_JOBS:-2}
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build -j"$jobs"

case "$mode" in
  run)
    ./build/bin/ttsim run --out out
    ;;
  test)
    ctest --test-dir build -j"$jobs" --output-on-failure --timeout 900
    # The scenario loader under libFuzzer + ASan/UBSan for a short, fixed budget.
    ./scripts/fuzz.sh 45
    ;;
  *)
    echo "usage: $0 run|test" >&2
    exit 2
    ;;
esac
