#!/usr/bin/env bash
# A paced hardware-in-the-loop session against wam_emulator on loopback (issue 8):
#   1. start build/bin/wam_emulator (Simbody WAM at 500 Hz) on an ephemeral port,
#   2. ttsim run SCENARIO (its arm.bridge reads the port file), paced by the robot's ticks,
#   3. print the cycle statistics (OUT/hil_stats.json) and the emulator's report; the robot
#      side's loop figures (wam_emulator's cycles, overruns, missed release points, work and
#      wake-up lateness) and the worst joint-limit excess over all trials are added to
#      OUT/hil_stats.json, so the session's figures come from this one command,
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
# The robot side's loop line: "N cycles, O overruns, M missed release points; work us
# min/mean/p99/max a/b/c/d; wake-up lateness us min/mean/p99/max e/f/g/h".
re='([0-9]+) cycles, ([0-9]+) overruns, ([0-9]+) missed release points; work us min/mean/p99/max ([0-9.]+)/([0-9.]+)/([0-9.]+)/([0-9.]+); wake-up lateness us min/mean/p99/max ([0-9.]+)/([0-9.]+)/([0-9.]+)/([0-9.]+)'
line="$(grep -E "$re" "$out/wam_emulator.txt" | head -1 || true)"
# The worst measured joint-limit excess of any trial (negative: inside the limits).
excess="$(awk -F, 'NR > 1 { if (match($0, /max_joint_limit_excess_rad=[-0-9.e+]+/)) {
  v = substr($0, RSTART + 27, RLENGTH - 27) + 0; if (n == 0 || v > m) m = v; n++ } }
  END { if (n) printf "%.6f", m; else printf "null" }' "$out/trials.csv")"
if [[ -f "$out/hil_stats.json" && "$line" =~ $re ]]; then
  r=("${BASH_REMATCH[@]}")
  robot="\"robot_loop\": {\"cycles\": ${r[1]}, \"overruns\": ${r[2]}, \"missed_releases\": ${r[3]}, \"work_us\": {\"p99\": ${r[6]}, \"max\": ${r[7]}}, \"wakeup_lateness_us\": {\"p99\": ${r[10]}, \"max\": ${r[11]}}},"
  sed -i "0,/^{/s//{\n  $robot\n  \"max_joint_limit_excess_rad\": $excess,/" "$out/hil_stats.json"
fi
echo "--- replay"
"$bin/ttsim" replay "$out/log.ttlog"
