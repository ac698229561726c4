#!/usr/bin/env bash
# Sweeps end to end: --local (parallel, resumable after a kill without redoing finished runs),
# --slurm on a real single-node Slurm cluster, and byte-identical merged tables.
# Usage: sweep_test.sh TTSIM_BINARY SOURCE_DIR WORK_DIR
set -u
ttsim=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); echo "ok   $1"; else fail=$((fail + 1)); echo "FAIL $1"; fi; }

# A base study long enough (~0.4 s a run) that a kill lands between runs.
cat > "$work/base.pbtxt" <<'PB'
schema_version: 1
name: "sweep-base"
study { phase { name: "train" trials: 150 learning: true } phase { name: "test" trials: 50 } }
plugin { name: "landing_map" type: "landing_map" subscribe: "ball/contact" }
PB
cat > "$work/sweep.pbtxt" <<'PB'
schema_version: 1
name: "ci"
base_scenario: "base.pbtxt"
seeds: "1-3"
parameter { field: "world.ball.table_restitution" value: "0.86" value: "0.92" }
parameter { field: "launcher.flight_time_s.max" value: "0.7" value: "0.75" }
slurm { runs_per_task: 2 time_limit: "00:10:00" mem: "400M" }
PB

# 1. The reference: a local sweep, merged.
"$ttsim" sweep "$work/sweep.pbtxt" --local --threads 2 --out "$work/local" --quiet > /dev/null
check "local sweep ran 12 runs" '[ $(ls $work/local/runs | wc -l) -eq 12 ]'
"$ttsim" merge "$work/local" > /dev/null
check "merge wrote merged.csv with 4 settings" '[ $(cut -d, -f1 $work/local/merged.csv | sort -u | grep -vc setting) -eq 4 ]'
"$ttsim" sweep "$work/sweep.pbtxt" --local --threads 1 --out "$work/local1" --quiet > /dev/null
"$ttsim" merge "$work/local1" > /dev/null
check "merged tables of --threads 1 and 2 are byte-identical" 'cmp -s $work/local/merged.csv $work/local1/merged.csv && cmp -s $work/local/merged.json $work/local1/merged.json'

# 2. Kill a local sweep part-way; the rerun skips what finished and ends identical.
"$ttsim" sweep "$work/sweep.pbtxt" --local --out "$work/killed" --quiet > /dev/null &
pid=$!
for _ in $(seq 1 1000); do
  [ "$(ls "$work"/killed/runs/*/summary.json 2> /dev/null | wc -l)" -ge 4 ] && break
  sleep 0.01
done
kill -9 $pid 2> /dev/null; wait $pid 2> /dev/null
finished=$(ls "$work"/killed/runs/*/summary.json | wc -l)
stamp_before=$(stat -c '%n %Y %s' "$work"/killed/runs/*/summary.json | sort)
check "sweep killed part-way ($finished of 12 finished)" '[ $finished -ge 1 ] && [ $finished -lt 12 ]'
out=$("$ttsim" sweep "$work/sweep.pbtxt" --local --out "$work/killed" --quiet)
check "rerun skipped the $finished finished runs" 'echo "$out" | grep -q "$finished already done"'
stamp_after=$(stat -c '%n %Y %s' $(echo "$stamp_before" | cut -d" " -f1) | sort)
check "finished runs were not rewritten" '[ "$stamp_before" = "$stamp_after" ]'
"$ttsim" merge "$work/killed" > /dev/null
check "resumed sweep merges to the reference bytes" 'cmp -s $work/local/merged.csv $work/killed/merged.csv'

# 3. A merge refuses runs that do not match the sweep.
cp -r "$work/local" "$work/tampered"
first=$(ls "$work/tampered/runs" | head -1) second=$(ls "$work/tampered/runs" | sed -n 4p)
cp "$work/tampered/runs/$second/manifest.json" "$work/tampered/runs/$first/manifest.json"
"$ttsim" merge "$work/tampered" > /dev/null 2> "$work/tampered.err"
check "merge rejects a run whose manifest does not match" '[ $? -ne 0 ] && grep -q "does not match the sweep" $work/tampered.err'

# 4. The same sweep through a real Slurm cluster.
if ! command -v sbatch > /dev/null || ! command -v slurmctld > /dev/null; then
  if [ "${CI:-}" = true ]; then check "slurm is installed in CI" false; else echo "skip slurm (not installed)"; fi
else
  eval "$("$src/scripts/slurm_local.sh" start "$work/cluster")"
  trap '"$src/scripts/slurm_local.sh" stop "$work/cluster"' EXIT
  "$ttsim" sweep "$work/sweep.pbtxt" --slurm "$work/slurm" --submit --wait > "$work/submit.out" 2>&1
  check "sbatch job array finished" '[ $? -eq 0 ] && grep -q "#SBATCH --array=0-5" $work/slurm/slurm/sweep-0.sbatch'
  "$ttsim" merge "$work/slurm" > /dev/null
  check "slurm and local merged tables are byte-identical" 'cmp -s $work/local/merged.csv $work/slurm/merged.csv && cmp -s $work/local/merged.json $work/slurm/merged.json'
  # Re-submission runs only what is missing.
  rm -rf "$work/slurm/runs/$(ls "$work/slurm/runs" | sed -n 5p)"
  "$ttsim" sweep "$work/sweep.pbtxt" --slurm "$work/slurm" --submit --wait > "$work/resubmit.out" 2>&1
  check "re-submission holds only the missing run" 'grep -q "1 pending runs of 12" $work/resubmit.out && grep -q "#SBATCH --array=0-0" $work/slurm/slurm/sweep-1.sbatch'
  "$ttsim" merge "$work/slurm" > /dev/null
  check "merged again, still byte-identical" 'cmp -s $work/local/merged.csv $work/slurm/merged.csv'
  out=$("$ttsim" sweep "$work/sweep.pbtxt" --slurm "$work/slurm")
  check "nothing left to submit" 'echo "$out" | grep -q "nothing to submit"'
fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
