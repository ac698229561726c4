#!/usr/bin/env bash
# End-to-end checks of the ttsim CLI contract (DESIGN.md): determinism across runs and
# threads, exit codes and messages for bad input, SIGKILL + --resume, replay of a
# truncated log. Usage: cli_test.sh TTSIM_BINARY SOURCE_DIR WORK_DIR
set -u
ttsim=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "ok   $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
digest_of() { grep -o '"digest": "[0-9a-f]*"' "$1/summary.json" | cut -d'"' -f4; }

cat > "$work/long.pbtxt" <<'PB'
schema_version: 1
name: "long"
study { phase { name: "main" trials: 2000 } }
plugin { name: "landing_map" type: "landing_map" subscribe: "ball/contact" }
PB

# 1. Same seed, same digest; another seed, another digest.
"$ttsim" run --seed 7 --trials 30 --out "$work/s7a" --quiet > /dev/null
"$ttsim" run --seed 7 --trials 30 --out "$work/s7b" --quiet > /dev/null
"$ttsim" run --seed 8 --trials 30 --out "$work/s8" --quiet > /dev/null
check "seed 7 twice gives one digest" '[ "$(digest_of $work/s7a)" = "$(digest_of $work/s7b)" ]'
check "seed 8 gives another digest" '[ "$(digest_of $work/s7a)" != "$(digest_of $work/s8)" ]'
check "identical trials.csv for the same seed" 'cmp -s $work/s7a/trials.csv $work/s7b/trials.csv'

# 2. --threads 1 and --threads 2 over 4 seeds: identical per-seed digests.
"$ttsim" run --seeds 1-4 --threads 1 --trials 25 --out "$work/t1" --quiet > /dev/null
"$ttsim" run --seeds 1-4 --threads 2 --trials 25 --out "$work/t2" --quiet > /dev/null
check "threads 1 vs 2: identical runs.csv" 'cmp -s $work/t1/runs.csv $work/t2/runs.csv'
check "runs.csv has 4 seeds" '[ $(tail -n +2 $work/t1/runs.csv | wc -l) -eq 4 ]'
check "seed 7 run equals --seeds 7" \
  '"$ttsim" run --seeds 7 --trials 30 --out $work/s7c --quiet >/dev/null && [ "$(digest_of $work/s7c/seed-7)" = "$(digest_of $work/s7a)" ]'

check "two scenarios x two seeds, one folder each" \
  '"$ttsim" run "$src/scenarios/default.pbtxt" "$work/long.pbtxt" --seeds 1-2 --threads 2 --trials 5 --out $work/multi --quiet >/dev/null && [ -f $work/multi/default/seed-2/summary.json ] && [ -f $work/multi/long/seed-1/summary.json ] && [ $(tail -n +2 $work/multi/runs.csv | wc -l) -eq 4 ]'

# 3. Every bad scenario: exit 2 and its expected message on stderr.
for f in "$src"/tests/engine/bad_scenarios/*.pbtxt; do
  want="$f:$(grep '^# expect: ' "$f" | sed 's/^# expect: //')"
  got=$("$ttsim" validate "$f" 2>&1 >/dev/null | head -1); rc=$?
  "$ttsim" validate "$f" > /dev/null 2>&1; rc=$?
  check "validate $(basename "$f"): exit 2 + message" '[ $rc -eq 2 ] && [ "$got" = "$want" ]'
  "$ttsim" run "$f" --out "$work/bad" --quiet > /dev/null 2>&1; rc=$?
  check "run $(basename "$f"): exit 2" '[ $rc -eq 2 ]'
done
"$ttsim" validate "$src/scenarios/default.pbtxt" > /dev/null; check "default scenario validates" '[ $? -eq 0 ]'
# Every scenario the repository ships (the paper's studies, the analytic player's 1,000-serve
# tables, the hardware sessions) validates: a renamed field cannot silently break a study.
for f in "$src"/scenarios/paper/*.pbtxt "$src"/scenarios/analytic/*.pbtxt "$src"/scenarios/hil/*.pbtxt; do
  "$ttsim" validate "$f" > /dev/null 2>&1; check "validate shipped $(basename "$f")" '[ $? -eq 0 ]'
done
"$ttsim" run --bogus > /dev/null 2>&1; check "unknown flag: exit 2" '[ $? -eq 2 ]'
"$ttsim" run /nonexistent.pbtxt > /dev/null 2>&1; check "missing scenario: exit 2" '[ $? -eq 2 ]'
"$ttsim" run --seeds 5-2 > /dev/null 2>&1; check "bad seed range: exit 2" '[ $? -eq 2 ]'
"$ttsim" --help > /dev/null; check "--help: exit 0" '[ $? -eq 0 ]'
check "--version names the libraries" '"$ttsim" --version | grep -q "sundials 6.4" && "$ttsim" --version | grep -q simbody'

# 4. SIGKILL mid-study, then --resume: the digest of an uninterrupted run.
"$ttsim" run "$work/long.pbtxt" --out "$work/full" --quiet > /dev/null
"$ttsim" run "$work/long.pbtxt" --out "$work/killed" --quiet > /dev/null &
pid=$!
for _ in $(seq 1 2000); do
  [ -f "$work/killed/trials.csv" ] && [ "$(wc -l < "$work/killed/trials.csv")" -gt 400 ] && break
  sleep 0.01
done
kill -9 $pid 2> /dev/null; wait $pid 2> /dev/null
lines=$(wc -l < "$work/killed/trials.csv")
check "study was killed part-way ($lines lines)" '[ $lines -gt 100 ] && [ $lines -lt 2001 ] && [ ! -f $work/killed/summary.json ]'
"$ttsim" run --resume "$work/killed" --quiet > /dev/null; rc=$?
check "resume exits 0" '[ $rc -eq 0 ]'
check "resumed digest equals uninterrupted digest" '[ "$(digest_of $work/killed)" = "$(digest_of $work/full)" ]'
check "resumed trials.csv equals uninterrupted" 'cmp -s $work/killed/trials.csv $work/full/trials.csv'
check "resumed log equals uninterrupted" 'cmp -s $work/killed/log.ttlog $work/full/log.ttlog'

# 5. An external plugin from a scenario file, by a path relative to the scenario; the manifest
#    records the library's SHA-256, and the run replays.
lib="$(dirname "$ttsim")/../lib/libtest_counter_plugin.so"
if [ -f "$lib" ]; then
  mkdir -p "$work/ext" && cp "$lib" "$work/ext/libcounter.so"
  cat > "$work/ext/ext.pbtxt" <<'PB'
schema_version: 1
name: "ext"
study { phase { name: "main" trials: 5 } }
plugin { name: "counter" library: "libcounter.so" config: "rate_hz=100" subscribe: "ball/contact" }
PB
  "$ttsim" run "$work/ext/ext.pbtxt" --out "$work/ext/out" --quiet > /dev/null; rc=$?
  want="counter=$(sha256sum "$lib" | cut -d' ' -f1)"
  check "external plugin runs from a scenario file" '[ $rc -eq 0 ] && grep -q "\"trials\": 5" $work/ext/out/summary.json'
  check "manifest records the plugin library hash" 'grep -q "$want" $work/ext/out/manifest.json'
  "$ttsim" replay "$work/ext/out/log.ttlog" > /dev/null; check "external-plugin run replays identically" '[ $? -eq 0 ]'
else
  check "test plugin library is built beside ttsim" false
fi

# 6. Replay: identical log → 0; truncated log → only its last incomplete record lost.
"$ttsim" replay "$work/s7a/log.ttlog" > /dev/null; check "replay of a run: exit 0" '[ $? -eq 0 ]'
cp "$work/s7a/log.ttlog" "$work/trunc.ttlog"
truncate -s -7 "$work/trunc.ttlog"
out=$("$ttsim" replay "$work/trunc.ttlog"); rc=$?
check "truncated log replays its 29 complete trials" '[ $rc -eq 0 ] && echo "$out" | grep -q "29 trials replayed" && echo "$out" | grep -q "file ends inside a record"'

# 7. Movement libraries: a short teacher run → library; same run, same bytes; bad input → 2.
"$ttsim" run "$src/scenarios/paper/demos_real25.pbtxt" --trials 6 --out "$work/teach" --quiet > /dev/null
out=$("$ttsim" library "$work/teach" --successful-only --out "$work/teach/a.pb" --text); rc=$?
check "library from a teacher run: exit 0, 4 primitives per stroke" \
  '[ $rc -eq 0 ] && n=$(echo "$out" | sed -E "s/.*: ([0-9]+) strokes of [1-6] demonstrations.*/\1/") && [ "$n" -ge 1 ] && echo "$out" | grep -q ", $((4 * n)) primitives;" && [ -s $work/teach/a.pbtxt ]'
"$ttsim" library "$work/teach" --successful-only --out "$work/teach/b.pb" > /dev/null
check "library twice: identical bytes" 'cmp -s $work/teach/a.pb $work/teach/b.pb'
"$ttsim" library "$work/teach" --successful-only --out "$work/teach/new/folder/c.pb" > /dev/null
check "library into a folder that does not exist yet: made, same bytes" \
  'cmp -s $work/teach/a.pb $work/teach/new/folder/c.pb'
"$ttsim" library "$work/nonexistent" --out "$work/x.pb" > /dev/null 2>&1; rc=$?
check "library of a missing run dir: exit 2" '[ $rc -eq 2 ]'
msg=$("$ttsim" library "$work/s7a" --out "$work/x.pb" 2>&1 >/dev/null); rc=$?
check "library of a run without demonstrations: exit 2, named" \
  '[ $rc -eq 2 ] && echo "$msg" | grep -q "no trial record carries a demonstration"'

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
