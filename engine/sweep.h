// Sweeps: a base scenario × seeds × parameter values → independent runs, run locally or as a
// Slurm job array, merged into one deterministic table per parameter setting.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/scenario.h"
#include "engine/study.h"
#include "sweep.pb.h"

namespace ttsim {

/// "1,2,5", "1-4", "1..4" or a mix ("1-3,7"), in the order written.
/// @throws std::invalid_argument naming the bad part.
std::vector<std::uint64_t> parseSeedList(const std::string& text);

/// One parameter setting of a sweep: its expanded, validated scenario.
struct SweepSettingX {
  std::uint32_t index = 0;
  std::string id;                        ///< 12 hex digits of the scenario's SHA-256
  std::vector<std::string> assignment;   ///< "field=value"
  LoadedScenario scenario;
};

struct LoadedSweep {
  proto::Sweep sweep;
  std::string path;        ///< the sweep file
  std::string sha256;      ///< of its canonical text
  std::vector<SweepSettingX> settings;
  proto::SweepPlan plan;   ///< settings and runs (ids, seeds), as written to sweep.json
  const SweepSettingX& settingOf(const proto::SweepRun& r) const { return settings[r.setting()]; }
};

/// Parse, validate and expand a sweep file. Errors name the sweep file (or the base scenario)
/// with line and column.
/// @throws ScenarioError on any problem.
LoadedSweep loadSweepFile(const std::string& path, const ValidationEnv& env);

/// Where a run's outputs live inside a sweep folder.
std::string runDir(const std::string& out_dir, const std::string& run_id);

enum class RunState { kMissing, kPartial, kDone, kFailed };
/// kDone: summary.json present and manifest.json matching the sweep's scenario and seed.
RunState runState(const LoadedSweep& sw, const proto::SweepRun& run, const std::string& out_dir);

struct SweepProgress {
  std::uint32_t ran = 0, skipped = 0, failed = 0;
};

/// Run the given runs (ids) that are not done, `threads` at a time; a partial run (killed
/// mid-study) resumes from its checkpoint. Writes sweep.json. Failures are recorded in the
/// run's FAILED file and counted, not thrown.
SweepProgress runSweepRuns(const LoadedSweep& sw, const std::vector<std::string>& run_ids,
                           const std::string& out_dir, unsigned threads,
                           const SimulationBuilder& build, const ValidationEnv& env,
                           const std::function<void(std::uint32_t, std::uint32_t)>& progress = {},
                           bool write_plan = true);

/// Every run id of the plan, in plan order.
std::vector<std::string> allRunIds(const LoadedSweep& sw);
/// Run ids that are not done (missing, partial or failed), in plan order.
std::vector<std::string> pendingRunIds(const LoadedSweep& sw, const std::string& out_dir);

/// Write a Slurm job-array script for the pending runs into OUT/slurm/ and return its path
/// (empty if nothing is pending). Each array task runs `runs_per_task` runs through
/// `ttsim sweep SWEEP --task I --task-list LIST --out OUT`.
std::string writeSlurmScript(const LoadedSweep& sw, const std::string& out_dir,
                             const std::string& ttsim_binary);

/// The run ids of array task `task` in a task list written by writeSlurmScript.
/// @throws std::runtime_error if the list or the line is missing.
std::vector<std::string> taskRunIds(const std::string& task_list, std::uint32_t task);

/// Aggregate the runs of a sweep folder: one row per setting and metric, mean and 95 % CI
/// over seeds, per-seed values; written to OUT/merged.csv and OUT/merged.json. The bytes do
/// not depend on the order in which runs finished.
/// @throws std::runtime_error if a run is missing or its manifest does not match the sweep.
proto::MergedTable mergeSweep(const std::string& out_dir, const ValidationEnv& env);

/// Two-sided 95 % Student-t quantile for `dof` degrees of freedom (dof >= 1).
double studentT975(unsigned dof);

}  // namespace ttsim
