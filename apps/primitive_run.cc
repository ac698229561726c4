#include "apps/primitive_run.h"

#include <google/protobuf/util/json_util.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>

#include "engine/files.h"
#include "engine/sha256.h"
#include "plugins/learning/momp_study.h"
#include "plugins/primitives/study.h"

namespace ttsim::app {

StudyResult runPrimitiveScenario(const LoadedScenario& sc, std::uint64_t seed,
                                 const std::string& out_dir) {
  proto::PrimitiveStudy study = sc.scenario.primitive_study();
  study.set_seed(seed);
  makeDirs(out_dir);
  const auto t0 = std::chrono::steady_clock::now();
  proto::PrimitiveStudyResult result;
  try {
    // P6 (Fig. 8) needs the MoMP of plugins/learning, which builds on the primitives.
    result = study.kind() == proto::PRIMITIVE_STUDY_FIG8_MOMP ? learning::runMompVelocityStudy(study, out_dir)
                                                             : primitives::runPrimitiveStudy(study, out_dir);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError({{sc.path, 0, 0, std::string("primitive_study: ") + e.what()}});
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Sha256 h;
  h.update(std::string_view("ttsim-primitive-study-v1"));
  h.update(sc.sha256);
  h.updateU64(seed);
  std::string bytes;
  result.SerializeToString(&bytes);
  h.update(bytes);

  StudyResult r;
  r.completed = true;
  r.digest_hex = Sha256::hex(h.finish());
  auto& s = r.summary;
  s.set_scenario(sc.scenario.name().empty() ? sc.path : sc.scenario.name());
  s.set_scenario_sha256(sc.sha256);
  s.set_seed(seed);
  s.set_trials(0);
  s.set_digest(r.digest_hex);
  s.set_wall_time_s(wall);

  writeFileAtomic(out_dir + "/summary.json", toJson(s, /*print_defaults=*/true));
  const proto::Manifest m = runManifest(sc, seed);
  writeFileAtomic(out_dir + "/manifest.json", toJson(m));
  return r;
}

}  // namespace ttsim::app
