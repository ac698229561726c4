// Snapshot state: a policy and a CrKR model restored from their saved bytes continue exactly
// like the originals (same bytes, same draws, same weights), which is what makes a killed study
// resume to the same digest.
#include "plugins/learning/agent_state.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "learning_test_util.h"

namespace ttsim::learning {
namespace {

namespace tp = ttsim::primitives;
using testing::randomLibrary;
using testing::uniformVector;

MompConfig mompConfig() {
  MompConfig c;
  c.gating.length_scale = Eigen::VectorXd::Constant(6, 0.5);
  // An aggressive pruning rule, so that the snapshot also carries pruned primitives.
  c.gating.prune_min_observations = 10;
  c.gating.prune_decay = 0.0;
  c.gating.prune_ratio = 0.5;
  // Non-default exploration settings, so that the round trip carries them.
  c.gating.exploration = GatingExploration::kThompson;
  c.gating.exploration_scale = 3.0;
  return c;
}

// One trial: CrKR draws δ for a random state, MoMP moves and both learn from a reward.
void trial(MompPolicy& momp, Crkr& crkr, std::uint32_t k) {
  RngStream world(11, "world", "serve", k), explore(11, "agent", "crkr", k);
  const Eigen::VectorXd s = uniformVector(world, 6, -1.0, 1.0);
  Eigen::VectorXd delta(15);
  crkr.sample(s, explore, delta);
  const tp::PrimitiveParameters& p0 = momp.library().front();
  momp.startMovement(s, p0.start_position, p0.start_velocity, p0.start_acceleration,
                     p0.goal_position + 0.05 * delta.head(7),
                     p0.goal_velocity + 0.05 * delta.segment(7, 7),
                     0.4 + 0.01 * std::tanh(delta(14)));
  for (int t = 0; t < 50; ++t) momp.step(0.002);
  const double reward = std::exp(-momp.movement().position().cwiseAbs().sum());
  crkr.add(s, delta, 1.0 / std::max(reward, 1e-3));
  momp.learn(reward);
}

TEST(AgentState, RestoredAgentContinuesBitForBit) {
  MompPolicy momp(randomLibrary(8, 1), mompConfig());
  CrkrConfig cc;
  cc.length_scale = Eigen::VectorXd::Constant(6, 0.6);
  Crkr crkr(cc);
  for (std::uint32_t k = 0; k < 30; ++k) trial(momp, crkr, k);
  proto::LearningAgentState saved;
  *saved.mutable_momp() = toProto(momp);
  *saved.mutable_crkr() = toProto(crkr);
  const std::string bytes = serialize(saved);

  proto::LearningAgentState loaded;
  parse(bytes, loaded, "agent");
  MompPolicy momp2 = mompFromProto(loaded.momp());
  Crkr crkr2 = crkrFromProto(loaded.crkr());
  EXPECT_EQ(crkr2.factor(), crkr.factor());
  EXPECT_EQ(serialize(toProto(momp2)), serialize(toProto(momp)));
  EXPECT_EQ(momp2.gating().config().exploration, GatingExploration::kThompson);
  EXPECT_EQ(momp2.gating().config().exploration_scale, 3.0);
  for (std::uint32_t k = 30; k < 60; ++k) {
    trial(momp, crkr, k);
    trial(momp2, crkr2, k);
    ASSERT_EQ(momp2.movement().position(), momp.movement().position()) << "trial " << k;
  }
  EXPECT_GT(momp.gating().size() - momp.gating().activeCount(), 0);  // pruning state survived too
  proto::LearningAgentState a, b;
  *a.mutable_momp() = toProto(momp);
  *a.mutable_crkr() = toProto(crkr);
  *b.mutable_momp() = toProto(momp2);
  *b.mutable_crkr() = toProto(crkr2);
  EXPECT_EQ(serialize(a), serialize(b));
}

TEST(AgentState, MalformedStateIsARuntimeError) {
  proto::LearningAgentState s;
  EXPECT_THROW(parse("\xff\xff\xff", s, "agent"), std::runtime_error);
  proto::GatingState g;
  g.set_dim(2);
  g.add_centre(1.0);
  EXPECT_THROW(gatingFromProto(g), std::runtime_error);
  proto::CrkrState c;
  c.mutable_config()->set_state_dim(2);
  EXPECT_THROW(crkrFromProto(c), std::runtime_error);
}

}  // namespace
}  // namespace ttsim::learning
