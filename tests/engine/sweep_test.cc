// Sweep expansion, validation with locations, stable ids, Student-t, deterministic merging.
#include "engine/sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/builder.h"

namespace ttsim {
namespace {

using ::testing::HasSubstr;

// One folder per test: ctest runs each test in its own process, two at a time, and several
// tests write the same file names (sw_base.pbtxt), which must not race.
std::string dir() {
  const std::string d = testing::TempDir() + "/sweep_test_" +
                        testing::UnitTest::GetInstance()->current_test_info()->name();
  std::filesystem::create_directories(d);
  return d;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p) << text;
  return p;
}

const char* kBase =
    "schema_version: 1\nname: \"b\"\nstudy { phase { name: \"main\" trials: 4 } }\n"
    "plugin { name: \"map\" type: \"landing_map\" subscribe: \"ball/contact\" }\n";

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SeedList, FormsAndErrors) {
  EXPECT_EQ(parseSeedList("1-3,7,9..10"), (std::vector<std::uint64_t>{1, 2, 3, 7, 9, 10}));
  EXPECT_THROW(parseSeedList("3-1"), std::invalid_argument);
  EXPECT_THROW(parseSeedList("x"), std::invalid_argument);
  EXPECT_THROW(parseSeedList("1-2x"), std::invalid_argument);
  EXPECT_THROW(parseSeedList(""), std::invalid_argument);
}

TEST(Sweep, GridExpandsFirstParameterSlowestWithStableIds) {
  write("sw_base.pbtxt", kBase);
  const auto a = loadSweepFile(
      write("sw_grid.pbtxt",
            "schema_version: 1\nbase_scenario: \"sw_base.pbtxt\"\nseeds: \"1-2\"\n"
            "parameter { field: \"world.ball.table_restitution\" value: \"0.8\" value: \"0.9\" }\n"
            "parameter { field: \"plugin[map].latency_s\" value: \"0\" value: \"0.01\" value: \"0.02\" }\n"),
      app::validationEnv());
  ASSERT_EQ(a.settings.size(), 6u);
  EXPECT_EQ(a.plan.run_size(), 12);
  EXPECT_EQ(a.settings[1].assignment,
            (std::vector<std::string>{"world.ball.table_restitution=0.8", "plugin[map].latency_s=0.01"}));
  EXPECT_EQ(a.settings[3].scenario.scenario.world().ball().table_restitution(), 0.9);
  EXPECT_EQ(a.settings[3].scenario.scenario.plugin(0).latency_s(), 0.0);
  EXPECT_EQ(a.plan.run(3).id(), a.settings[1].id + "-s2");
  // The same setting in a reordered sweep keeps its id (the id is the scenario's hash).
  const auto b = loadSweepFile(
      write("sw_grid2.pbtxt",
            "schema_version: 1\nbase_scenario: \"sw_base.pbtxt\"\nseeds: \"2\"\n"
            "parameter { field: \"world.ball.table_restitution\" value: \"0.9\" }\n"
            "parameter { field: \"plugin[0].latency_s\" value: \"0.0\" }\n"),
      app::validationEnv());
  EXPECT_EQ(b.settings[0].id, a.settings[3].id);
}

TEST(Sweep, ListModePairsValues) {
  write("sw_base.pbtxt", kBase);
  const auto s = loadSweepFile(
      write("sw_list.pbtxt",
            "schema_version: 1\nbase_scenario: \"sw_base.pbtxt\"\nmode: LIST\n"
            "parameter { field: \"launcher.flight_time_s.min\" value: \"0.5\" value: \"0.6\" }\n"
            "parameter { field: \"launcher.flight_time_s.max\" value: \"0.6\" value: \"0.7\" }\n"),
      app::validationEnv());
  ASSERT_EQ(s.settings.size(), 2u);
  EXPECT_EQ(s.plan.run_size(), 2);  // no seeds: the base scenario's seed
  EXPECT_EQ(s.settings[1].scenario.scenario.launcher().flight_time_s().min(), 0.6);
}

std::string sweepError(const std::string& name, const std::string& text) {
  write("sw_base.pbtxt", kBase);
  const std::string p = write(name, text);
  try {
    loadSweepFile(p, app::validationEnv());
  } catch (const ScenarioError& e) {
    return e.diagnostics().front().str().substr(dir().size() + 1);
  }
  return "no error";
}

TEST(Sweep, ErrorsNameTheFileLineFieldAndWhatWasExpected) {
  const std::string head = "schema_version: 1\nbase_scenario: \"sw_base.pbtxt\"\n";
  EXPECT_EQ(sweepError("e1.pbtxt", head + "parameter { field: \"world.tabel.distance_m\" value: \"1\" }\n"),
            "e1.pbtxt:3:13: parameter[0].field = \"world.tabel.distance_m\": expected a field of "
            "ttsim.proto.World (there is no 'tabel')");
  EXPECT_EQ(sweepError("e2.pbtxt", head + "parameter {\n field: \"world.gravity_mps2\"\n value: \"9.8\" value: \"fast\" }\n"),
            "e2.pbtxt:5:15: parameter[0].value[1] = \"fast\": expected a value of type double for "
            "'world.gravity_mps2'");
  EXPECT_EQ(sweepError("e3.pbtxt", head + "mode: LIST\nparameter { field: \"world.gravity_mps2\" value: \"9\" }\n"
                                          "parameter { field: \"seed\" value: \"1\" value: \"2\" }\n"),
            "e3.pbtxt:5:13: parameter[1]: expected 1 values (mode LIST pairs the i-th values), got 2");
  EXPECT_THAT(sweepError("e4.pbtxt", head + "parameter { field: \"world.table.length_m\" value: \"-1\" }\n"),
              HasSubstr("e4.pbtxt:3:1: setting 0 (world.table.length_m=-1): world.table.length_m = -1: "
                        "expected a length in m in (0, 10]"));
  EXPECT_EQ(sweepError("e5.pbtxt", "schema_version: 1\nbase_scenario: \"missing.pbtxt\"\n"),
            "missing.pbtxt: cannot open scenario file");
  EXPECT_EQ(sweepError("e6.pbtxt", head + "seeds: \"4-1\"\n"),
            "e6.pbtxt:3:1: seeds = \"4-1\": expected seeds such as 1-10: '4-1': expected N, A-B or "
            "A..B with A <= B");
  EXPECT_EQ(sweepError("e7.pbtxt", head + "parameter { field: \"plugin[nope].latency_s\" value: \"0\" }\n"),
            "e7.pbtxt:3:13: parameter[0].field = \"plugin[nope].latency_s\": expected an existing "
            "element of 'plugin' (no element [nope] in the base scenario)");
  EXPECT_THAT(sweepError("e8.pbtxt", head + "parameter { field: \"seed\" value: \"1\" value: \"1\" }\n"),
              HasSubstr("expands to the same scenario as setting 0"));
}

TEST(Sweep, StudentTQuantiles) {
  EXPECT_NEAR(studentT975(1), 12.7062, 1e-4);
  EXPECT_NEAR(studentT975(9), 2.2622, 1e-4);
  EXPECT_NEAR(studentT975(60), 2.0003, 2e-4);
  EXPECT_NEAR(studentT975(1000), 1.9623, 2e-4);
}

TEST(Sweep, MergedBytesDoNotDependOnRunOrder) {
  write("sw_base.pbtxt", kBase);
  const auto s = loadSweepFile(
      write("sw_m.pbtxt", "schema_version: 1\nbase_scenario: \"sw_base.pbtxt\"\nseeds: \"1-3\"\n"
                          "parameter { field: \"world.ball.table_restitution\" value: \"0.8\" value: \"0.9\" }\n"),
      app::validationEnv());
  auto ids = allRunIds(s);
  const auto b = app::simulationBuilder();
  std::filesystem::remove_all(dir() + "/merge_fwd");
  std::filesystem::remove_all(dir() + "/merge_rev");
  runSweepRuns(s, ids, dir() + "/merge_fwd", 1, b, app::validationEnv());
  std::reverse(ids.begin(), ids.end());
  runSweepRuns(s, ids, dir() + "/merge_rev", 2, b, app::validationEnv());
  const auto t = mergeSweep(dir() + "/merge_fwd", app::validationEnv());
  mergeSweep(dir() + "/merge_rev", app::validationEnv());
  EXPECT_EQ(slurp(dir() + "/merge_fwd/merged.csv"), slurp(dir() + "/merge_rev/merged.csv"));
  EXPECT_EQ(slurp(dir() + "/merge_fwd/merged.json"), slurp(dir() + "/merge_rev/merged.json"));
  ASSERT_EQ(t.setting_size(), 2);
  EXPECT_EQ(t.setting(0).runs(), 3u);
  const auto& m = t.setting(0).metric(0);
  EXPECT_EQ(m.name(), "success_rate");
  EXPECT_EQ(m.seed_size(), 3);
  // A missing run makes the merge fail with its id.
  std::remove((runDir(dir() + "/merge_rev", s.plan.run(0).id()) + "/summary.json").c_str());
  try {
    mergeSweep(dir() + "/merge_rev", app::validationEnv());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(s.plan.run(0).id()));
  }
  EXPECT_EQ(pendingRunIds(s, dir() + "/merge_rev"), std::vector<std::string>{s.plan.run(0).id()});
}

TEST(Sweep, MeanAndConfidenceIntervalOverSeeds) {
  // Merge arithmetic on a hand-made folder: values 1, 2, 6 → mean 3, s = 2.6458,
  // half-width t(2)·s/√3 = 4.3027·1.5275 = 6.5724.
  const std::string d = dir() + "/merge_ci";
  std::filesystem::remove_all(d);
  write("sw_base.pbtxt", kBase);
  const auto s = loadSweepFile(write("sw_ci.pbtxt", "schema_version: 1\nbase_scenario: \"sw_base.pbtxt\"\nseeds: \"1-3\"\n"),
                               app::validationEnv());
  runSweepRuns(s, allRunIds(s), d, 1, app::simulationBuilder(), app::validationEnv());
  const double vals[] = {1, 2, 6};
  for (int i = 0; i < 3; ++i) {
    const std::string p = runDir(d, s.plan.run(i).id()) + "/summary.json";
    std::string j = slurp(p);
    const auto at = j.find("\"success_rate\": 0");
    ASSERT_NE(at, std::string::npos);
    j.replace(at, 17, "\"success_rate\": " + std::to_string(static_cast<int>(vals[i])));
    std::ofstream(p, std::ios::trunc) << j;
  }
  const auto t = mergeSweep(d, app::validationEnv());
  const auto& m = t.setting(0).metric(0);
  EXPECT_DOUBLE_EQ(m.mean(), 3.0);
  EXPECT_NEAR(m.ci95_high() - m.mean(), 4.3027 * std::sqrt(7.0 / 3.0), 1e-3);
  EXPECT_NEAR(m.mean() - m.ci95_low(), m.ci95_high() - m.mean(), 1e-12);
}

}  // namespace
}  // namespace ttsim
