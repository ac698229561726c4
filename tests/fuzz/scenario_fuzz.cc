// libFuzzer target for the scenario loader: any input must either load or fail with a
// ScenarioError (bad user input). Any other exception, crash or sanitizer report is a bug.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "engine/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ttsim::ValidationEnv env;
  env.has_builtin_plugin = [](const std::string& t) { return t == "landing_map" || t == "ball_ekf"; };
  try {
    const auto sc = ttsim::loadScenarioText(text, "fuzz", env);
    // A scenario that loads must round-trip through its canonical text.
    const auto again = ttsim::loadScenarioText(sc.canonical_text, "canonical", env);
    if (again.sha256 != sc.sha256) std::abort();
  } catch (const ttsim::ScenarioError&) {
  }
  return 0;
}
