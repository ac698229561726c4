// The co-simulation master: event order, microsteps, Zeno guard, state events, messages,
// periodic grids and RNG stream independence.
#include "engine/simulation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "messages.pb.h"

namespace ttsim {
namespace {

using ::testing::HasSubstr;

struct Log {
  std::vector<std::string> lines;
  void add(const std::string& s) { lines.push_back(s); }
};

// Schedules one event per listed phase at a common tick, logging "name:phase@t".
class Scheduler : public Component {
 public:
  Scheduler(std::string name, Log* log, std::vector<Phase> phases, TimeNs t)
      : Component(std::move(name)), log_(log), phases_(std::move(phases)), t_(t) {}
  void onTrialStart(EngineContext& ctx) override {
    for (Phase p : phases_) {
      ctx.scheduleAt(t_, p, [this, p](EngineContext& c) {
        log_->add(name() + ":" + std::string(phaseName(p)) + "@" + std::to_string(c.now()));
      });
    }
  }

 private:
  Log* log_;
  std::vector<Phase> phases_;
  TimeNs t_;
};

std::vector<std::string> runOnce(std::vector<std::unique_ptr<Component>> comps, Log& log,
                                 SimulationConfig cfg = {}) {
  Simulation sim(cfg);
  for (auto& c : comps) sim.add(std::move(c));
  proto::TrialRecord rec;
  sim.runTrial(0, rec);
  return log.lines;
}

TEST(EventOrder, SameTickEventsFollowPhaseThenDeclarationOrderThenSequence) {
  const TimeNs t = 1'000'000;
  const std::vector<Phase> a = {Phase::kRecord, Phase::kSense, Phase::kDecide};
  const std::vector<Phase> b = {Phase::kDecide, Phase::kPhysics, Phase::kDecide};
  const std::vector<Phase> c = {Phase::kSense, Phase::kActuate};

  Log log1;
  std::vector<std::unique_ptr<Component>> order1;
  order1.push_back(std::make_unique<Scheduler>("A", &log1, a, t));
  order1.push_back(std::make_unique<Scheduler>("B", &log1, b, t));
  order1.push_back(std::make_unique<Scheduler>("C", &log1, c, t));
  EXPECT_EQ(runOnce(std::move(order1), log1),
            (std::vector<std::string>{"B:physics@1000000", "A:sense@1000000", "C:sense@1000000",
                                      "A:decide@1000000", "B:decide@1000000", "B:decide@1000000",
                                      "C:actuate@1000000", "A:record@1000000"}));

  // Declared in the opposite order, the same events run in the same phases, with the
  // source order (declaration) reversed within each phase.
  Log log2;
  std::vector<std::unique_ptr<Component>> order2;
  order2.push_back(std::make_unique<Scheduler>("C", &log2, c, t));
  order2.push_back(std::make_unique<Scheduler>("B", &log2, b, t));
  order2.push_back(std::make_unique<Scheduler>("A", &log2, a, t));
  EXPECT_EQ(runOnce(std::move(order2), log2),
            (std::vector<std::string>{"B:physics@1000000", "C:sense@1000000", "A:sense@1000000",
                                      "B:decide@1000000", "B:decide@1000000", "A:decide@1000000",
                                      "C:actuate@1000000", "A:record@1000000"}));
}

// At 50 ms a 60 Hz and a 500 Hz source coincide; both fire on the same tick.
class Periodic : public Component {
 public:
  Periodic(std::string name, Log* log, std::uint64_t hz, Phase phase)
      : Component(std::move(name)), log_(log), hz_(hz), phase_(phase) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.schedulePeriodic(hz_, 1, 0, phase_, [this](EngineContext& c) {
      if (c.now() > 100'000'000) {
        c.endTrial();
        return;
      }
      ++count_;
      if (c.now() % 50'000'000 == 0) log_->add(name() + "@" + std::to_string(c.now()));
    });
  }
  int count_ = 0;

 private:
  Log* log_;
  std::uint64_t hz_;
  Phase phase_;
};

TEST(EventOrder, SixtyAndFiveHundredHzSourcesMeetOnTheSameTick) {
  Log log;
  Simulation sim({});
  auto& cam = sim.add(std::make_unique<Periodic>("camera60", &log, 60, Phase::kSense));
  auto& ctl = sim.add(std::make_unique<Periodic>("control500", &log, 500, Phase::kActuate));
  proto::TrialRecord rec;
  sim.runTrial(0, rec);
  EXPECT_EQ(log.lines, (std::vector<std::string>{"camera60@0", "control500@0", "camera60@50000000",
                                                 "control500@50000000", "camera60@100000000",
                                                 "control500@100000000"}));
  EXPECT_EQ(cam.count_, 7);   // 0, 16.67, ..., 100 ms
  EXPECT_EQ(ctl.count_, 51);  // 0, 2, ..., 100 ms
}

// The handler timer (wall time of each handler, for hardware sessions) sees every handled
// event once, attributed to the component whose code ran, and changes nothing: the digest
// with it equals the digest without.
TEST(HandlerTimer, SeesEveryHandlerOfItsComponentAndLeavesTheDigestAlone) {
  auto run = [](bool timed, std::map<std::uint32_t, int>* calls) {
    Log log;
    Simulation sim({});
    sim.add(std::make_unique<Periodic>("camera60", &log, 60, Phase::kSense));
    sim.add(std::make_unique<Periodic>("control500", &log, 500, Phase::kActuate));
    if (timed) {
      sim.setHandlerTimer([calls](std::uint32_t c, std::string_view what, std::int64_t ns) {
        EXPECT_EQ(what, "periodic");
        EXPECT_GE(ns, 0);
        ++(*calls)[c];
      });
    }
    proto::TrialRecord rec;
    sim.runTrial(0, rec);
    return rec.digest();
  };
  std::map<std::uint32_t, int> calls;
  const std::string timed = run(true, &calls);
  EXPECT_EQ(timed, run(false, nullptr));
  // Components 1 and 2 (0 is the engine): 7 camera ticks and 51 control ticks counted by the
  // handlers, plus the tick at which each sees t > 100 ms and ends the trial (the camera's
  // at 116.7 ms never runs: the trial ended at 102 ms).
  EXPECT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[2], 52);
  EXPECT_EQ(calls[1], 7);
}

// A handler that schedules for "now": later phases stay in the microstep, earlier ones go to
// the next microstep.
class Cascader : public Component {
 public:
  Cascader(Log* log) : Component("X"), log_(log) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.scheduleAt(10, Phase::kDecide, [this](EngineContext& c) {
      log_->add("decide");
      c.scheduleAt(10, Phase::kPhysics, [this](EngineContext&) { log_->add("physics'"); });
      c.scheduleAt(10, Phase::kRecord, [this](EngineContext&) { log_->add("record"); });
    });
    ctx.scheduleAt(10, Phase::kActuate, [this](EngineContext&) { log_->add("actuate"); });
  }
  Log* log_;
};

TEST(EventOrder, SameInstantSchedulingUsesSuperdenseMicrosteps) {
  Log log;
  std::vector<std::unique_ptr<Component>> v;
  v.push_back(std::make_unique<Cascader>(&log));
  EXPECT_EQ(runOnce(std::move(v), log),
            (std::vector<std::string>{"decide", "actuate", "record", "physics'"}));
}

class Zeno : public Component {
 public:
  explicit Zeno(std::string name) : Component(std::move(name)) {}
  void onTrialStart(EngineContext& ctx) override { again(ctx); }
  void again(EngineContext& ctx) {
    ctx.scheduleAt(ctx.now() + (ctx.now() < 5 ? 1 : 0), Phase::kDecide,
                   [this](EngineContext& c) { again(c); });
  }
};

TEST(ZenoGuard, ARunawayCascadeFailsWithADiagnosticNamingTheSources) {
  SimulationConfig cfg;
  cfg.max_events_per_instant = 50;
  Simulation sim(cfg);
  sim.add(std::make_unique<Zeno>("ping"));
  proto::TrialRecord rec;
  try {
    sim.runTrial(0, rec);
    FAIL() << "expected ZenoError";
  } catch (const ZenoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("more than 50 events at t = 5 ns"));
    EXPECT_THAT(e.what(), HasSubstr("ping (50)"));
  }
}

// A continuous model with state events at given exact times; records what it was asked.
class Bouncer : public ContinuousModel {
 public:
  Bouncer(std::string name, std::vector<double> events, Log* log)
      : ContinuousModel(std::move(name)), events_(std::move(events)), log_(log) {}
  void onTrialStart(EngineContext&) override {
    next_ = 0;
    t_ = 0;
  }
  Advance advanceTo(TimeNs frontier) override {
    const double tf = nsToSeconds(frontier);
    frontiers.push_back(frontier);
    if (next_ < events_.size() && events_[next_] <= tf) {
      t_ = events_[next_++];
      return {true, t_, static_cast<std::uint32_t>(next_)};
    }
    t_ = std::max(t_, tf);
    return {};
  }
  void onStateEvent(EngineContext& ctx, const Advance& a) override {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s event %u at %.17g handled at %lld", name().c_str(),
                  a.event_id, a.t_event_s, static_cast<long long>(ctx.now()));
    log_->add(buf);
    proto::BallContact c;
    c.set_t_s(a.t_event_s);
    ctx.publish("contact", c, 250'000);
  }
  std::vector<TimeNs> frontiers;

 private:
  std::vector<double> events_;
  std::size_t next_ = 0;
  double t_ = 0;
  Log* log_;
};

class Listener : public Component {
 public:
  Listener(Log* log, TimeNs latency) : Component("listener"), log_(log), latency_(latency) {}
  void declare(Wiring& w) override {
    w.subscribe<proto::BallContact>("contact", latency_,
                                    [this](EngineContext& ctx, const proto::BallContact& c) {
                                      char buf[96];
                                      std::snprintf(buf, sizeof buf, "got %.17g at %lld", c.t_s(),
                                                    static_cast<long long>(ctx.now()));
                                      log_->add(buf);
                                    });
  }
  void onTrialStart(EngineContext& ctx) override {
    ctx.scheduleAt(3'000'000, Phase::kRecord, [](EngineContext& c) { c.endTrial(); });
  }

 private:
  Log* log_;
  TimeNs latency_;
};

TEST(Master, StateEventsKeepTheirExactTimeAndAreHandledAtTheirCeilingTick) {
  Log log;
  Simulation sim({});
  auto& first = sim.add(std::make_unique<Bouncer>("first", std::vector<double>{0.0012345678912}, &log));
  auto& second = sim.add(std::make_unique<Bouncer>("second", std::vector<double>{}, &log));
  sim.add(std::make_unique<Listener>(&log, 500'000));
  proto::TrialRecord rec;
  const auto st = sim.runTrial(0, rec);
  ASSERT_EQ(log.lines.size(), 2u);
  EXPECT_EQ(log.lines[0], "first event 1 at 0.0012345678912000001 handled at 1234568");
  // Published at the event tick with 0.25 ms latency + 0.5 ms subscription latency.
  EXPECT_EQ(log.lines[1], "got 0.0012345678912000001 at 1984568");
  EXPECT_EQ(st.state_events, 1u);
  EXPECT_EQ(st.deliveries, 1u);
  // The model after the one that stopped early advanced only to the event tick.
  EXPECT_NE(std::find(second.frontiers.begin(), second.frontiers.end(), 1'234'568),
            second.frontiers.end());
  EXPECT_EQ(first.frontiers.front(), 3'000'000);  // first frontier: the next queued event (end timer)
}

TEST(Master, PublishingAnotherTypeOnATypedTopicIsALogicError) {
  class Bad : public Component {
   public:
    Bad() : Component("bad") {}
    void declare(Wiring& w) override {
      w.subscribe<proto::BallContact>("contact", 0, [](EngineContext&, const proto::BallContact&) {});
    }
    void onTrialStart(EngineContext& ctx) override { ctx.publish("contact", proto::BallServe()); }
  };
  Simulation sim({});
  sim.add(std::make_unique<Bad>());
  proto::TrialRecord rec;
  EXPECT_THROW(sim.runTrial(0, rec), std::logic_error);
}

// Draws a few numbers at one instant per trial and logs them.
class Drawer : public Component {
 public:
  Drawer(std::string name, std::vector<double>* out) : Component(std::move(name)), out_(out) {}
  void onTrialStart(EngineContext& ctx) override {
    ctx.scheduleAt(0, Phase::kPhysics, [this](EngineContext& c) {
      for (int i = 0; i < 3; ++i) out_->push_back(c.rng("serve").normal());
      out_->push_back(c.rng("noise").uniform());
    });
  }
  std::vector<double>* out_;
};

TEST(Randomness, AddingAConsumerDoesNotChangeAnyOtherStream) {
  std::vector<double> alone, with_other, other;
  {
    SimulationConfig cfg;
    cfg.seed = 11;
    cfg.trial_timeout_ns = 1000;
    Simulation sim(cfg);
    sim.add(std::make_unique<Drawer>("launcher", &alone));
    proto::TrialRecord r;
    for (std::uint32_t t = 0; t < 3; ++t) sim.runTrial(t, r);
  }
  {
    SimulationConfig cfg;
    cfg.seed = 11;
    cfg.trial_timeout_ns = 1000;
    Simulation sim(cfg);
    sim.add(std::make_unique<Drawer>("new_plugin", &other));  // declared first, draws first
    sim.add(std::make_unique<Drawer>("launcher", &with_other));
    proto::TrialRecord r;
    for (std::uint32_t t = 0; t < 3; ++t) sim.runTrial(t, r);
  }
  EXPECT_EQ(alone, with_other);
  EXPECT_NE(alone, other);
  // Trials get different streams.
  EXPECT_NE(std::vector<double>(alone.begin(), alone.begin() + 4),
            std::vector<double>(alone.begin() + 4, alone.begin() + 8));
}

TEST(Digest, SameRunSameDigestAndEventOrderMatters) {
  auto digest = [](bool swap) {
    Log log;
    Simulation sim({});
    const std::vector<Phase> a = {Phase::kSense}, b = {Phase::kDecide};
    sim.add(std::make_unique<Scheduler>(swap ? "B" : "A", &log, swap ? b : a, 5));
    sim.add(std::make_unique<Scheduler>(swap ? "A" : "B", &log, swap ? a : b, 5));
    proto::TrialRecord rec;
    sim.runTrial(0, rec);
    return rec.digest();
  };
  EXPECT_EQ(digest(false), digest(false));
  EXPECT_NE(digest(false), digest(true));
}

}  // namespace
}  // namespace ttsim
