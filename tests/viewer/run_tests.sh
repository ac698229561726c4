#!/usr/bin/env bash
# Browser tests of `ttsim report` (issue 9), run by ctest as viewer_report_browser.
#
# usage: run_tests.sh TTSIM LOG_DUMP RACKET_FIXTURE AGENT_FIXTURE VIEWER_DIR ARTIFACT_DIR SOURCE_DIR CHROMIUM
# Makes a default run, a three-seed two-phase run, two primitive studies and a small sweep with TTSIM,
# a learning agent's records over one seed's log (AGENT_FIXTURE), writes their reports,
# checks the CLI contract of `ttsim report` (bad folders exit 2 naming the file; the same folder
# gives the same bytes), then opens each page in headless Chromium (report_test.mjs).
# Screenshots are kept in ARTIFACT_DIR. Quiet unless something fails.
set -euo pipefail
ttsim=$1 dump=$2 fixture=$3 agent_fixture=$4 viewer=$5 art=$6 src=$7 chromium=${8:-/usr/bin/chromium}
here=$(cd "$(dirname "$0")" && pwd)
[[ -x $chromium ]] || { echo "FAIL: no Chromium at '$chromium' (scripts/install_deps.sh installs it)"; exit 1; }
[[ -d $viewer/node_modules/playwright-core ]] || { echo "FAIL: $viewer/node_modules has no playwright-core (build the viewer_npm target)"; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/ttsim-viewer-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
rm -rf "$art" && mkdir -p "$art"
fail=0
quiet() { local log=$work/cmd.log; if ! "$@" >"$log" 2>&1; then echo "FAIL: $*"; cat "$log"; return 1; fi; }

# Runs.
quiet "$ttsim" run --trials 40 --out "$work/default" --quiet --report
# The default scenario in two study phases (10 + 5 trials), so curves and the agent's
# before/after maps have more than one phase.
sed -e 's|^  phase { name: "main" trials: 100 }|  phase { name: "train" trials: 10 }\n  phase { name: "test" trials: 5 }|' \
  "$src/scenarios/default.pbtxt" > "$work/two_phase.pbtxt"
grep -q '"test" trials: 5' "$work/two_phase.pbtxt" || { echo "FAIL: could not make the two-phase scenario from default.pbtxt"; exit 1; }
quiet "$ttsim" run "$work/two_phase.pbtxt" --seeds 1-3 --out "$work/seeds" --quiet
quiet "$ttsim" report "$work/seeds"
quiet "$ttsim" run "$src/scenarios/paper/primitives_table2.pbtxt" --out "$work/table2" --quiet --report
quiet "$ttsim" run "$src/scenarios/paper/primitives_fig4.pbtxt" --out "$work/fig4" --quiet
quiet "$ttsim" report "$work/fig4"
# A synthetic racket path (a fixture) besides the default run's real one from the arm.
quiet "$fixture" "$work/default" "$work/racket"
quiet "$ttsim" report "$work/racket"
# A learning agent's per-trial records (AgentTrialRecord) over seed 1's real trials.
quiet "$agent_fixture" "$work/seeds/seed-1" "$work/agent"
quiet "$ttsim" report "$work/agent"
# A real MoMP run (plugins/momp_agent), as P5 (scenarios/paper/p5_momp_300.pbtxt) but small: a
# 30-stroke library from a 40-trial teacher run, then untrained, train and test phases.
sed -e 's/trials: 420/trials: 40/' "$src/scenarios/paper/demos_sim300.pbtxt" > "$work/demos.pbtxt"
quiet "$ttsim" run "$work/demos.pbtxt" --out "$work/demos" --quiet
quiet "$ttsim" library "$work/demos" --successful-only --max 30 --out "$work/lib.pb"
cat > "$work/momp.pbtxt" <<EOF
schema_version: 1
name: "momp_small"
seed: 1
world { ball_model { flight { drag_enabled: false magnus_enabled: false } } }
launcher { mode: PAPER_SIMULATION }
oracle {}
arm {}
study {
  phase { name: "untrained" trials: 15 }
  phase { name: "train" trials: 40 learning: true }
  phase { name: "test" trials: 15 }
}
plugin { name: "momp" type: "momp_player" config: "library: '$work/lib.pb' planner { drag_k_per_m: 0 }" }
recording { trace_rate_hz: 120 trace_max_trials: 3 }
EOF
quiet "$ttsim" run "$work/momp.pbtxt" --out "$work/momp" --quiet --report
# A real CrKR run (plugins/crkr_agent): P4 (scenarios/paper/p4_crkr.pbtxt) with 40 learning trials.
sed -e 's/trials: 1000/trials: 40/' "$src/scenarios/paper/p4_crkr.pbtxt" > "$work/crkr.pbtxt"
echo 'recording { trace_rate_hz: 120 trace_max_trials: 2 }' >> "$work/crkr.pbtxt"
quiet "$ttsim" run "$work/crkr.pbtxt" --out "$work/crkr" --quiet --report
# The example sweep, shortened to 8 trials a run (each trial serves, hits and lands).
sed -e "s|^base_scenario: .*|base_scenario: \"$src/scenarios/default.pbtxt\"|" -e 's/^trials: .*/trials: 8/' \
  "$src/scenarios/sweeps/restitution.pbtxt" > "$work/restitution.pbtxt"
quiet "$ttsim" sweep "$work/restitution.pbtxt" --local --out "$work/sweep" --quiet
quiet "$ttsim" merge "$work/sweep"
quiet "$ttsim" report "$work/sweep"

# Same folder, same bytes.
cp "$work/default/report.html" "$work/first.html"
quiet "$ttsim" report "$work/default"
cmp -s "$work/first.html" "$work/default/report.html" || { echo "FAIL: report.html differs between two reports of one run"; fail=1; }

# A bad RUN_DIR: exit 2 and a message naming the file.
expect_bad() {  # DIR PATTERN
  local rc=0
  "$ttsim" report "$1" >"$work/out" 2>"$work/err" || rc=$?
  if [[ $rc -ne 2 ]] || ! grep -q -- "$2" "$work/err"; then
    echo "FAIL: ttsim report $1: exit $rc, stderr '$(cat "$work/err")', expected 2 and '$2'"; fail=1
  fi
}
expect_bad "$work/nonexistent" "$work/nonexistent: not a folder"
mkdir -p "$work/empty"
expect_bad "$work/empty" "$work/empty/summary.json: cannot read"
mkdir -p "$work/broken" && cp "$work/default/manifest.json" "$work/default/log.ttlog" "$work/broken/"
echo '{"success_rate": "high"' > "$work/broken/summary.json"
expect_bad "$work/broken" "$work/broken/summary.json: not a valid ttsim.proto.Summary JSON file"
mkdir -p "$work/nolog" && cp "$work/default/manifest.json" "$work/default/summary.json" "$work/nolog/"
expect_bad "$work/nolog" "$work/nolog/log.ttlog: cannot read"
mkdir -p "$work/badlog" && cp "$work/default/manifest.json" "$work/default/summary.json" "$work/badlog/"
echo "not a log" > "$work/badlog/log.ttlog"
expect_bad "$work/badlog" "$work/badlog/log.ttlog: not a ttsim log"
mkdir -p "$work/nomanifest" && cp "$work/default/summary.json" "$work/default/log.ttlog" "$work/nomanifest/"
expect_bad "$work/nomanifest" "$work/nomanifest/manifest.json: cannot read"

# The page's curve arithmetic, then the pages in the browser.
node "$here/curves_test.mjs" "$src" || fail=1
"$dump" "$work/default/log.ttlog" > "$work/default.dump.json"
"$dump" "$work/seeds/seed-1/log.ttlog" > "$work/seeds.dump.json"
"$dump" "$work/racket/log.ttlog" > "$work/racket.dump.json"
"$dump" "$work/agent/log.ttlog" > "$work/agent.dump.json"
"$dump" "$work/momp/log.ttlog" > "$work/momp.dump.json"
"$dump" "$work/crkr/log.ttlog" > "$work/crkr.dump.json"
node "$here/report_test.mjs" "$viewer" "$chromium" "$art" \
  default run "$work/default" "$work/default.dump.json" \
  racket run "$work/racket" "$work/racket.dump.json" \
  agent run "$work/agent" "$work/agent.dump.json" \
  momp run "$work/momp" "$work/momp.dump.json" \
  crkr run "$work/crkr" "$work/crkr.dump.json" \
  seeds seeds "$work/seeds" "$work/seeds.dump.json" \
  table2 primitive "$work/table2" - \
  fig4 primitive "$work/fig4" - \
  sweep sweep "$work/sweep" - || fail=1
exit $fail
