// CrkrSupervisor: the propose → report/discard protocol, its errors, the snapshot, and that
// CrKR used through it learns a 1-D task by reward alone: the best δ is δ*(s) = sin(3s) and the
// cost is 1/r with r = exp(−½ ((δ − δ*(s)) / 0.1)²) — the supervisor never sees δ*, only costs.
#include "plugins/crkr_agent/crkr_supervisor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace ttsim::crkr_agent {
namespace {

learning::CrkrConfig toyConfig() {
  learning::CrkrConfig c;
  c.state_dim = 1;
  c.output_dim = 1;
  c.ridge = 0.25;
  c.length_scale = Eigen::VectorXd::Constant(1, 0.15);
  c.exploration_scale = Eigen::VectorXd::Constant(1, 0.2);
  return c;
}

double target(double s) { return std::sin(3.0 * s); }
double cost(double s, double d) {
  const double u = (d - target(s)) / 0.1;
  return std::exp(std::min(0.5 * u * u, 300.0));
}

// Mean |δ̄(s) − δ*(s)| over a grid of s in [0, 1].
double greedyError(const CrkrSupervisor& sup) {
  Eigen::VectorXd d(1);
  double e = 0.0;
  for (int i = 0; i <= 20; ++i) {
    const double s = i / 20.0;
    sup.greedy(Eigen::VectorXd::Constant(1, s), d);
    e += std::abs(d(0) - target(s)) / 21.0;
  }
  return e;
}

TEST(CrkrSupervisor, ProposeThenReportAppendsExactlyThatSample) {
  CrkrSupervisor sup(toyConfig());
  RngStream rng(1, "crkr", "explore", 0);
  Eigen::VectorXd d(1);
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(1, 0.3);
  const double var = sup.propose(s, rng, d);
  EXPECT_DOUBLE_EQ(var, 1.0 + 0.25);  // no data yet: k(s, s) + λ
  EXPECT_TRUE(sup.pending());
  EXPECT_EQ(sup.crkr().size(), 0);
  EXPECT_THROW(sup.propose(s, rng, d), std::logic_error);
  EXPECT_THROW(sup.report(-1.0), std::invalid_argument);
  EXPECT_TRUE(sup.pending());  // a rejected cost changes nothing
  sup.report(2.0);
  EXPECT_FALSE(sup.pending());
  ASSERT_EQ(sup.crkr().size(), 1);
  EXPECT_EQ(sup.crkr().states()(0, 0), 0.3);
  EXPECT_EQ(sup.crkr().deltas()(0, 0), d(0));
  EXPECT_EQ(sup.crkr().costs()(0), 2.0);
  EXPECT_THROW(sup.report(1.0), std::logic_error);
  sup.propose(s, rng, d);
  sup.discard();
  EXPECT_FALSE(sup.pending());
  EXPECT_EQ(sup.crkr().size(), 1);
}

TEST(CrkrSupervisor, LearnsFromCostsAlone) {
  CrkrSupervisor sup(toyConfig());
  RngStream serve(2, "toy", "state", 0), explore(2, "toy", "explore", 0);
  Eigen::VectorXd d(1);
  const double before = greedyError(sup);
  int early_hits = 0, late_hits = 0;
  for (int k = 0; k < 600; ++k) {
    const double s = serve.uniform(0.0, 1.0);
    sup.propose(Eigen::VectorXd::Constant(1, s), explore, d);
    const bool hit = std::abs(d(0) - target(s)) < 0.1;
    if (k < 100) early_hits += hit;
    if (k >= 500) late_hits += hit;
    sup.report(cost(s, d(0)));
  }
  const double after = greedyError(sup);
  std::printf("toy: greedy error %.3f -> %.3f, hits %d -> %d of 100\n", before, after,
              early_hits, late_hits);
  // The greedy policy converges; the on-policy hit rate rises towards the exploration floor's
  // bound: near good data σ² → λ, so draws scatter by √λ e = 0.1 around δ̄ and at most
  // P(|N(0, 0.1²)| < 0.1) ≈ 68 % of them land within the tolerance.
  EXPECT_LT(after, 0.25 * before);
  EXPECT_GT(late_hits, early_hits + 20);
  EXPECT_LE(late_hits, 80);
}

TEST(CrkrSupervisor, RestoredSupervisorContinuesBitForBit) {
  CrkrSupervisor a(toyConfig());
  RngStream rng(3, "toy", "explore", 0);
  Eigen::VectorXd d(1), e(1);
  for (int k = 0; k < 30; ++k) {
    const double s = k / 30.0;
    a.propose(Eigen::VectorXd::Constant(1, s), rng, d);
    a.report(cost(s, d(0)));
  }
  CrkrSupervisor b(toyConfig());
  b.restore(a.state());
  EXPECT_EQ(b.crkr().factor(), a.crkr().factor());
  RngStream r1(4, "toy", "explore", 0), r2(4, "toy", "explore", 0);
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(1, 0.42);
  EXPECT_EQ(a.propose(s, r1, d), b.propose(s, r2, e));
  EXPECT_EQ(d, e);
}

}  // namespace
}  // namespace ttsim::crkr_agent
