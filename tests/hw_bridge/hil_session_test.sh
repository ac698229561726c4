#!/usr/bin/env bash
# A short paced session through the CLI: wam_emulator on loopback, `ttsim run` of
# scenarios/hil/emulator_short.pbtxt paced by the emulated robot, the cycle statistics in
# OUT/hil_stats.json, and `ttsim replay` of the log bit for bit without the robot.
# Also: a bad arm.bridge section exits 2 naming file, field, value and expectation.
set -euo pipefail
bin="$1"; src="$2"; tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
export TTSIM_HWB_PORT_FILE="$tmp/port"
TTSIM_BIN="$bin" "$src/scripts/hil_session.sh" "$src/scenarios/hil/emulator_short.pbtxt" "$tmp/out" >"$tmp/log.txt" 2>&1 || {
  cat "$tmp/log.txt"; exit 1; }
grep -q '"samples"' "$tmp/out/hil_stats.json" || { echo "no hil_stats.json"; cat "$tmp/log.txt"; exit 1; }
grep -q "identical" "$tmp/log.txt" || { echo "replay not identical"; cat "$tmp/log.txt"; exit 1; }
# The robot side's loop figures and the arm inside its joint limits, in the same file.
grep -q '"robot_loop": {"cycles": [1-9]' "$tmp/out/hil_stats.json" || {
  echo "no robot_loop in hil_stats.json"; cat "$tmp/out/hil_stats.json"; exit 1; }
grep -q '"max_joint_limit_excess_rad": -[0-9]' "$tmp/out/hil_stats.json" || {
  echo "the arm left its joint limits"; cat "$tmp/out/hil_stats.json"; exit 1; }
# The replay needs no robot: run it again with the emulator gone.
"$bin/ttsim" replay "$tmp/out/log.ttlog" >/dev/null
# Bad input: a port out of range.
sed 's/control_port_file: .*/control_port: 70000/' "$src/scenarios/hil/emulator_short.pbtxt" >"$tmp/bad.pbtxt"
set +e
"$bin/ttsim" validate "$tmp/bad.pbtxt" >"$tmp/bad.txt" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] || { echo "expected exit 2, got $rc"; cat "$tmp/bad.txt"; exit 1; }
grep -q 'bad.pbtxt:[0-9]*:[0-9]*: arm.bridge.control_port = 70000: expected a TCP port' "$tmp/bad.txt" || {
  cat "$tmp/bad.txt"; exit 1; }
echo "hil session test ok"
