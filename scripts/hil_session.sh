#!/usr/bin/env bash
# A paced hardware-in-the-loop session against wam_emulator on loopback (issue 8):
#   1. start build/bin/wam_emulator (Simbody WAM at 500 Hz) on an ephemeral port,
#   2. ttsim run SCENARIO (its arm.bridge reads the port file), paced by the robot's ticks,
#   3. print the cycle statistics (OUT/hil_stats.json) and the emulator's report,
#   4. ttsim replay OUT/log.ttlog: the session replays offline, bit for bit.
# Usage: scripts/hil_session.sh [SCENARIO] [OUT] [extra wam_emulator flags...]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${TTSIM_BIN:-$root/build/bin}"
scenario="${1:-$root/scenarios/hil/emulator_60s.pbtxt}"
out="${2:-$root/out/hil_session}"
shift $(( $# > 2 ? 2 : $# )) || true
port_file="${TTSIM_HWB_PORT_FILE:-$(mktemp -u /tmp/ttsim_wam_emulator.XXXXXX)}"
export TTSIM_HWB_PORT_FILE="$port_file"   # read by arm.bridge instead of its control_port_file
rm -f "$port_file"
mkdir -p "$out"
# Real-time priority where allowed (both loops are paced; a loaded machine otherwise
# preempts them for milliseconds): SCHED_FIFO 80, as a WAM control loop would run.
rt=()
if chrt -f 80 true 2>/dev/null; then rt=(chrt -f 80); fi
"$bin/wam_emulator" --plant simbody --rt-priority 80 --port-file "$port_file" "$@" >"$out/wam_emulator.txt" 2>&1 &
emu=$!
trap 'kill "$emu" 2>/dev/null || true' EXIT
for _ in $(seq 100); do [ -s "$port_file" ] && break; sleep 0.05; done
[ -s "$port_file" ] || { echo "wam_emulator did not start:"; cat "$out/wam_emulator.txt"; exit 1; }
rc=0
"${rt[@]}" "$bin/ttsim" run "$scenario" --out "$out" || rc=$?
kill -TERM "$emu"; wait "$emu" || true
trap - EXIT
echo "--- wam_emulator"; cat "$out/wam_emulator.txt"
[ "$rc" = 0 ] || exit "$rc"
echo "--- replay"
"$bin/ttsim" replay "$out/log.ttlog"
