// A study: the trials of a scenario for one seed, with outputs, checkpoints and resume.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "engine/scenario.h"
#include "engine/simulation.h"
#include "log.pb.h"

namespace ttsim {

/// Adds the world models and plugins of a scenario to a simulation (supplied by the app,
/// which links models/ and plugins/; the engine does not know them).
using SimulationBuilder = std::function<void(Simulation&, const LoadedScenario&)>;

struct StudyOptions {
  std::uint64_t seed = 1;
  /// Limit the study to its first N trials (across phases); 0 = all.
  std::uint32_t max_trials = 0;
  /// Output folder (created). Empty = no files (replay, in-memory tests).
  std::string out_dir;
  /// Called after every trial with (done, total).
  std::function<void(std::uint32_t, std::uint32_t)> progress;
  /// Called with each finished trial record (tests, replay).
  std::function<void(const proto::TrialRecord&)> on_trial;
  /// Write a checkpoint after a trial when this much wall time has passed since the last
  /// one (0 = after every trial). Where checkpoints fall never changes results: a resume
  /// re-runs the trials after the last one, bit for bit.
  double checkpoint_interval_s = 0.25;
  /// Pace paced scenarios (realtime.enabled) to the wall clock; false paces nothing but keeps
  /// the pacer's events, so a replay of a paced session reproduces its digest.
  bool pace = true;
  /// Stop (as if killed) after this many trials of this process; 0 = never. For tests.
  std::uint32_t stop_after = 0;
};

struct StudyResult {
  proto::Summary summary;
  std::string digest_hex;
  bool completed = false;  ///< false if stopped early by stop_after
};

/// Run a study from its start, writing summary.json, trials.csv, log.ttlog and a
/// checkpoint after each trial into options.out_dir.
/// @throws ZenoError, std::runtime_error on run failures.
StudyResult runStudy(const LoadedScenario& scenario, const SimulationBuilder& build,
                     const StudyOptions& options);

/// Continue the study in `dir` from its last checkpoint (the scenario and seed come from
/// the log's manifest). Ends with the same digest as an uninterrupted run.
/// @throws ScenarioError if the recorded scenario no longer validates;
///         std::runtime_error if the folder has no usable checkpoint or log.
StudyResult resumeStudy(const std::string& dir, const SimulationBuilder& build,
                        const ValidationEnv& env, StudyOptions options);

/// Outcome of `ttsim replay`.
struct ReplayResult {
  bool identical = false;
  std::uint32_t trials_compared = 0;
  std::string message;  ///< human-readable: identity, or where the first divergence is
};

/// Re-run the scenario recorded in a log and compare every recorded trial.
ReplayResult replayLog(const std::string& log_path, const SimulationBuilder& build,
                       const ValidationEnv& env);

/// The trials of a study in order: (phase name, learning) per trial.
struct PlannedTrial {
  std::string phase;
  bool learning;
};
std::vector<PlannedTrial> planTrials(const proto::Scenario& s, std::uint32_t max_trials);

/// Library versions and build flags for manifests and `ttsim --version`.
std::vector<std::pair<std::string, std::string>> libraryVersions();
std::string buildFlags();
std::string ttsimVersion();

/// The manifest of a run of `scenario` with `seed`: version, scenario text and hash, build
/// flags, library versions (trial count and plugin hashes are the study's to add).
proto::Manifest runManifest(const LoadedScenario& scenario, std::uint64_t seed);

/// Simulation settings from a scenario's engine section.
SimulationConfig simulationConfig(const proto::Scenario& s, std::uint64_t seed);

}  // namespace ttsim
