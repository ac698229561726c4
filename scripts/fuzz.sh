#!/usr/bin/env bash
# Fuzz the scenario loader with libFuzzer (clang, ASan + UBSan) for SECONDS (default 300).
# Seeds: the shipped scenarios and the bad-scenario corpus. A crash leaves crash-* here.
set -euo pipefail
seconds=${1:-300}
cd "$(dirname "$0")/.."
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTTSIM_BUILD_FUZZ=ON -DTTSIM_BUILD_TESTS=OFF -DTTSIM_BUILD_BENCH=OFF > /dev/null
cmake --build build-fuzz -j"${TTSIM_JOBS:-2}" --target scenario_fuzz
corpus=build-fuzz/corpus
mkdir -p "$corpus"
cp scenarios/*.pbtxt tests/engine/bad_scenarios/*.pbtxt "$corpus"/
./build-fuzz/bin/scenario_fuzz "$corpus" -max_total_time="$seconds" -max_len=4096 \
  -print_final_stats=1 -artifact_prefix=build-fuzz/ 2>&1 | tail -4
echo "fuzz: no crash in ${seconds} s"
