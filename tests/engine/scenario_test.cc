// Scenario loading: the bad-scenario corpus, the defaults layer, canonical form.
#include "engine/scenario.h"

#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <dirent.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace ttsim {
namespace {

std::string readFile(const std::string& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ValidationEnv env() {
  ValidationEnv e;
  e.has_builtin_plugin = [](const std::string& t) { return t == "landing_map" || t == "ball_ekf" || t == "analytic_player"; };
  return e;
}

// Every file in tests/engine/bad_scenarios/ ends with "# expect: LINE:COL: MESSAGE"; loading
// it must fail with exactly that first diagnostic, prefixed by the file's path.
TEST(ScenarioCorpus, EveryBadScenarioGivesItsExpectedDiagnostic) {
  const std::string dir = TTSIM_BAD_SCENARIOS_DIR;
  std::vector<std::string> files;
  DIR* d = opendir(dir.c_str());
  ASSERT_NE(d, nullptr) << dir;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n.size() > 6 && n.substr(n.size() - 6) == ".pbtxt") files.push_back(dir + "/" + n);
  }
  closedir(d);
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 20u);
  for (const auto& f : files) {
    const std::string text = readFile(f);
    const auto pos = text.rfind("# expect: ");
    ASSERT_NE(pos, std::string::npos) << f << " has no '# expect:' line";
    std::string expect = text.substr(pos + 10);
    expect = expect.substr(0, expect.find('\n'));
    try {
      loadScenarioFile(f, env());
      ADD_FAILURE() << f << " loaded without error";
    } catch (const ScenarioError& e) {
      ASSERT_FALSE(e.diagnostics().empty());
      EXPECT_EQ(e.diagnostics().front().str(), f + ":" + expect);
    }
  }
}

TEST(Scenario, MissingFileIsABadInputError) {
  try {
    loadScenarioFile("/nonexistent/x.pbtxt");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.pbtxt: cannot open scenario file");
  }
}

TEST(Scenario, EmbeddedDefaultEqualsTheFileAndValidates) {
  EXPECT_EQ(std::string(defaultScenarioText()), readFile(TTSIM_DEFAULT_SCENARIO_FILE));
  const auto sc = loadDefaultScenario(env());
  EXPECT_EQ(sc.scenario.schema_version(), kSchemaVersion);
  EXPECT_EQ(sc.scenario.study().phase(0).trials(), 100u);
  EXPECT_EQ(sc.scenario.world().table().length_m(), 2.74);  // from the defaults layer
  EXPECT_EQ(sc.sha256.size(), 64u);
}

TEST(Scenario, DefaultsLayerYieldsToExplicitValuesIncludingZeroAndFalse) {
  const auto sc = loadScenarioText(
      "schema_version: 1\nworld { ball { rest_speed_mps: 0 } }\nrealtime { enabled: false }\n",
      "inline", env());
  EXPECT_TRUE(sc.scenario.world().ball().has_rest_speed_mps());
  EXPECT_EQ(sc.scenario.world().ball().rest_speed_mps(), 0.0);
  EXPECT_EQ(sc.scenario.world().ball().radius_m(), 0.02);  // untouched sibling from defaults
  EXPECT_EQ(sc.scenario.study().phase_size(), 1);          // no study: one phase "main"
  EXPECT_EQ(sc.scenario.study().phase(0).name(), "main");
}

TEST(Scenario, CanonicalTextRoundTripsAndIdentifiesTheRun) {
  const auto a = loadDefaultScenario(env());
  const auto b = loadScenarioText(a.canonical_text, "canonical", env());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(a.scenario, b.scenario));
  EXPECT_EQ(a.canonical_text, b.canonical_text);
  EXPECT_EQ(a.sha256, b.sha256);
  // Formatting and comments do not change the identity; values do.
  const auto c = loadScenarioText("# comment\nschema_version:1 name:'x'", "c", env());
  const auto d = loadScenarioText("schema_version: 1\n\n  name: \"x\"\n", "d", env());
  const auto e = loadScenarioText("schema_version: 1 name: \"y\"", "e", env());
  EXPECT_EQ(c.sha256, d.sha256);
  EXPECT_NE(c.sha256, e.sha256);
}

TEST(Scenario, AllErrorsAreReportedNotJustTheFirst) {
  try {
    loadScenarioText("schema_version: 1\nworld { gravity_mps2: -1 ball { mass_kg: 0 } }\n"
                     "study { phase { name: \"a\" trials: 0 } }\n",
                     "multi", env());
    FAIL();
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.diagnostics().size(), 3u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].str(), "multi:3:27: study.phase[0].trials = 0: expected a trial count in [1, 10000000]");
    EXPECT_EQ(e.diagnostics()[1].line, 2);
  }
}

}  // namespace
}  // namespace ttsim
