// The per-tick path (step, changeGoal, changeDuration, rollout into caller storage) performs no
// heap allocation: Eigen's
// runtime check (EIGEN_RUNTIME_NO_MALLOC, defined for this target and the primitive sources it
// compiles) plus a count of global operator new calls.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "plugins/primitives/primitive.h"

namespace {
std::atomic<long> g_news{0};
}  // namespace

void* operator new(std::size_t n) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace ttsim::primitives {
namespace {

PrimitiveParameters sevenDof(Formulation f) {
  PrimitiveParameters p;
  p.formulation = f;
  p.duration_s = 0.5;
  p.basis = GaussianBasis(30, p.alpha_z, 0.5);
  p.weights = Eigen::MatrixXd::Constant(7, 30, 3.0);
  p.start_position = Eigen::VectorXd::LinSpaced(7, -0.5, 0.5);
  p.start_velocity = Eigen::VectorXd::Constant(7, 0.1);
  p.start_acceleration = Eigen::VectorXd::Zero(7);
  p.goal_position = p.start_position.array() + 0.4;
  p.goal_velocity = Eigen::VectorXd::Constant(7, 1.5);
  p.goal_acceleration = Eigen::VectorXd::Zero(7);
  p.amplitude = p.goal_position - p.start_position;
  p.substeps = 2;
  return p;
}

TEST(PrimitiveNoMalloc, StepAndOnlineChangesDoNotAllocate) {
  for (Formulation f : {Formulation::kIjspeert2002, Formulation::kKober2010, Formulation::kMuelling2013}) {
    Primitive prim(sevenDof(f));
    const Eigen::VectorXd goal = Eigen::VectorXd::Constant(7, 0.7);
    const Eigen::VectorXd goal_vel = Eigen::VectorXd::Constant(7, 2.0);
    prim.startAsDemonstrated();
    const long before = g_news.load();
    Eigen::internal::set_is_malloc_allowed(false);
    for (int k = 0; k < 100; ++k) prim.step(0.002);
    prim.changeGoal(goal, goal_vel);
    for (int k = 0; k < 50; ++k) prim.step(0.002);
    prim.changeDuration(0.45);
    for (int k = 0; k < 20; ++k) prim.step(0.002);
    prim.changeGoal(goal, goal_vel, ReplanMode::kFromStart);
    for (int k = 0; k < 20; ++k) prim.step(0.002);
    Eigen::internal::set_is_malloc_allowed(true);
    // Batch roll-out into caller storage (allocated before the check).
    Eigen::MatrixXd y(7, 61), yd(7, 61), ydd(7, 61);
    const long before_rollout = g_news.load();
    Eigen::internal::set_is_malloc_allowed(false);
    prim.rollout(0.002, 60, y, yd, ydd);
    Eigen::internal::set_is_malloc_allowed(true);
    EXPECT_EQ(g_news.load(), before_rollout) << formulationName(f);
    EXPECT_EQ(g_news.load(), before) << formulationName(f);
    EXPECT_TRUE(prim.position().allFinite());
  }
}

}  // namespace
}  // namespace ttsim::primitives
