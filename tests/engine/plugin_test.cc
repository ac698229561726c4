// Plugins: built-in registry and external shared libraries through the C entry point.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/plugin_registry.h"
#include "engine/scenario.h"
#include "messages.pb.h"
#include "models/world/world.h"

namespace ttsim {
namespace {

using ::testing::HasSubstr;

class EchoListener : public Component {
 public:
  EchoListener() : Component("echo_listener") {}
  void declare(Wiring& w) override {
    w.subscribe<proto::BallContact>("ext/echo", 0,
                                    [this](EngineContext& ctx, const proto::BallContact& c) {
                                      echoes.push_back({ctx.now(), c.t_s()});
                                    });
    w.subscribe<proto::BallContact>("ball/contact", 0,
                                    [this](EngineContext& ctx, const proto::BallContact&) {
                                      originals.push_back(ctx.now());
                                    });
  }
  std::vector<std::pair<TimeNs, double>> echoes;
  std::vector<TimeNs> originals;
};

proto::PluginSpec spec(const std::string& lib, const std::string& config = "rate_hz=250") {
  proto::PluginSpec s;
  s.set_name("ext");
  s.set_library(lib);
  s.set_config(config);
  s.add_subscribe("ball/contact");
  return s;
}

double metric(const proto::TrialRecord& r, const std::string& name) {
  for (const auto& m : r.metric()) {
    if (m.name() == name) return m.value();
  }
  ADD_FAILURE() << "no metric " << name;
  return -1;
}

TEST(ExternalPlugin, LoadsThroughTheCEntryPointAndUsesOnlyTheHostApi) {
  const auto sc = loadDefaultScenario();
  PluginRegistry registry;
  Simulation sim(SimulationConfig{5, 1000, 3 * kNsPerSecond, 64});
  models::addWorld(sim, sc);
  sim.add(registry.create({spec(TTSIM_COUNTER_PLUGIN), sc.scenario, ""}));
  auto& listener = sim.add(std::make_unique<EchoListener>());

  std::vector<double> rng_sums;
  for (std::uint32_t t = 0; t < 3; ++t) {
    proto::TrialRecord rec;
    const auto st = sim.runTrial(t, rec);
    // 250 Hz ticks from 0 to the trial's end inclusive of t = 0.
    const double expected_ticks = std::floor(nsToSeconds(st.end_time_ns) * 250.0 + 1e-9) + 1;
    EXPECT_EQ(metric(rec, "ext.ticks"), expected_ticks);
    EXPECT_EQ(metric(rec, "ext.messages"), rec.contacts());
    EXPECT_EQ(metric(rec, "ext.trials_so_far"), t + 1);
    rng_sums.push_back(metric(rec, "ext.rng_sum"));
  }
  // Echoes arrive 1 ms after the contact they copy, with the payload intact.
  ASSERT_FALSE(listener.echoes.empty());
  EXPECT_EQ(listener.echoes.front().first, listener.originals.front() + 1'000'000);
  // Each trial has its own RNG stream.
  EXPECT_NE(rng_sums[0], rng_sums[1]);

  // Snapshot: a fresh instance restored from the saved state continues the count.
  const std::string state = sim.find("ext")->saveState();
  auto fresh = registry.create({spec(TTSIM_COUNTER_PLUGIN), sc.scenario, ""});
  fresh->loadState(state);
  EXPECT_EQ(fresh->saveState(), state);
  EXPECT_THROW(fresh->loadState("bad"), std::runtime_error);
}

TEST(ExternalPlugin, SameSeedSameDrawsAcrossInstances) {
  const auto sc = loadDefaultScenario();
  auto run = [&] {
    PluginRegistry registry;
    Simulation sim(SimulationConfig{9, 1000, 3 * kNsPerSecond, 64});
    models::addWorld(sim, sc);
    sim.add(registry.create({spec(TTSIM_COUNTER_PLUGIN), sc.scenario, ""}));
    proto::TrialRecord rec;
    sim.runTrial(0, rec);
    return rec.digest();
  };
  EXPECT_EQ(run(), run());
}

TEST(ExternalPlugin, LoadingErrorsNameThePluginAndTheProblem) {
  const auto sc = loadDefaultScenario();
  PluginRegistry registry;
  try {
    registry.create({spec("/nonexistent/libx.so"), sc.scenario, ""});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'ext': cannot load /nonexistent/libx.so"));
  }
  try {
    registry.create({spec(TTSIM_WRONG_ABI_PLUGIN), sc.scenario, ""});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("speaks ABI version 2, this ttsim speaks 1"));
  }
  try {
    registry.create({spec(TTSIM_COUNTER_PLUGIN, "rate=3"), sc.scenario, ""});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("plugin 'ext': create failed: config 'rate=3': expected rate_hz=N"));
  }
  proto::PluginSpec unknown;
  unknown.set_name("u");
  unknown.set_type("nope");
  EXPECT_THROW(registry.create({unknown, sc.scenario, ""}), std::runtime_error);
}

TEST(PluginRegistry, BuiltinsRegisterByNameOnce) {
  PluginRegistry r;
  r.add("x", "a test plugin", [](const PluginArgs& a) {
    return std::make_unique<Component>(a.spec.name());
  });
  EXPECT_TRUE(r.has("x"));
  EXPECT_THROW(r.add("x", "again", nullptr), std::logic_error);
  ASSERT_EQ(r.list().size(), 1u);
  EXPECT_EQ(r.list()[0].second, "a test plugin");
}

}  // namespace
}  // namespace ttsim
