// `ttsim run` on a scenario with a primitive_study block (paper Fig. 4, Fig. 5, Table 2).
#pragma once

#include "engine/study.h"

namespace ttsim::app {

/// Run the scenario's primitive study with `seed` into `out_dir`: the study's tables, plots
/// and result.json, plus summary.json and manifest.json as for any run. The digest covers
/// the canonical scenario, the seed and the study's result.
/// @throws ScenarioError (bad study configuration), std::runtime_error (I/O).
StudyResult runPrimitiveScenario(const LoadedScenario& sc, std::uint64_t seed,
                                 const std::string& out_dir);

}  // namespace ttsim::app
