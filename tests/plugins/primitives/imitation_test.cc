// learning.md §6 check 5 (imitation), derivative choice, and the stroke segmentation of §3.3.2.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "plugins/primitives/imitation.h"
#include "plugins/primitives/segmentation.h"
#include "plugins/primitives/stroke_library.h"
#include "plugins/primitives/stroke_synthesis.h"
#include "test_util.h"

namespace ttsim::primitives {
namespace {

TEST(Differentiate, ExactForQuadraticsAndSecondOrderOtherwise) {
  const int K = 50;
  const double h = 0.01;
  Eigen::MatrixXd p(1, K), v(1, K), a(1, K);
  for (int k = 0; k < K; ++k) {
    const double t = k * h;
    p(0, k) = 1.0 - 2.0 * t + 3.0 * t * t;
  }
  differentiate(p, h, v, a);
  for (int k = 0; k < K; ++k) {
    EXPECT_NEAR(v(0, k), -2.0 + 6.0 * k * h, 1e-10);
    EXPECT_NEAR(a(0, k), 6.0, 1e-7);
  }
  auto maxError = [](double step) {
    const int n = static_cast<int>(std::lround(1.0 / step)) + 1;
    Eigen::MatrixXd q(1, n), dq(1, n), ddq(1, n);
    for (int k = 0; k < n; ++k) q(0, k) = std::sin(3.0 * k * step);
    differentiate(q, step, dq, ddq);
    double e = 0.0;
    for (int k = 0; k < n; ++k) e = std::max(e, std::abs(dq(0, k) - 3.0 * std::cos(3.0 * k * step)));
    return e;
  };
  const double ratio = maxError(0.01) / maxError(0.005);
  EXPECT_GT(ratio, 3.5);
  EXPECT_LT(ratio, 4.5);
  Eigen::MatrixXd small(1, 3), out(1, 3);
  EXPECT_THROW(differentiate(small, h, out, out), std::invalid_argument);
}

// Check 5: a demonstration that IS a quintic (with exact derivatives) needs no forcing term.
TEST(Imitation, PureQuinticDemonstrationGivesZeroForcing) {
  QuinticTarget q;
  q.plan(0.0, 0.3, {0.2, 0.5, -1.0}, {1.1, 2.0, 0.0});
  const int K = 151;
  Demonstration demo;
  demo.sample_period_s = 0.002;
  demo.position.resize(1, K);
  demo.velocity.resize(1, K);
  demo.acceleration.resize(1, K);
  for (int k = 0; k < K; ++k) {
    const TargetState s = q.evaluate(k * 0.002);
    demo.position(0, k) = s.position;
    demo.velocity(0, k) = s.velocity;
    demo.acceleration(0, k) = s.acceleration;
  }
  const PrimitiveParameters exact = imitate(demo, ImitationOptions{});
  EXPECT_LT(exact.weights.cwiseAbs().maxCoeff(), 1e-9);
  // With finite-difference derivatives (O(h²) errors, largest at the one-sided ends) the forcing
  // term f(z) = z Σwψ/Σψ stays below 1 % of τ² max|θ̈| (weights near z = 0.01 are amplified by
  // 1/z, so the weights themselves are not the right measure).
  const double scale = 0.09 * demo.acceleration.cwiseAbs().maxCoeff();
  demo.velocity.resize(0, 0);
  demo.acceleration.resize(0, 0);
  const PrimitiveParameters fd = imitate(demo, ImitationOptions{});
  Eigen::VectorXd psi(fd.basis.size());
  double f_max = 0.0;
  for (int k = 0; k <= 1000; ++k) {
    const double z = std::exp(-fd.alpha_z * k / 1000.0);
    fd.basis.normalisedActivations(z, psi);
    f_max = std::max(f_max, std::abs(z * fd.weights.row(0).dot(psi)));
  }
  EXPECT_LT(f_max, 0.01 * scale);
  EXPECT_LT(reproductionRmse(fd, demo)(0), 1e-5);
}

// Check 5: reproduction of the synthetic hit segment; start/end position and velocity.
TEST(Imitation, ReproducesTheSyntheticHittingMovement) {
  const Demonstration hit = testing::hitSegment();
  for (Formulation f : {Formulation::kKober2010, Formulation::kMuelling2013}) {
    ImitationOptions o;
    o.formulation = f;
    const PrimitiveParameters p = imitate(hit, o);
    EXPECT_EQ(p.dofs(), kWamDofs);
    EXPECT_NEAR(p.duration_s, (hit.position.cols() - 1) * hit.sample_period_s, 1e-15);
    const Eigen::VectorXd rmse = reproductionRmse(p, hit);
    EXPECT_LT(rmse.maxCoeff(), 2e-3) << formulationName(f);
    Primitive prim(p);
    prim.startAsDemonstrated();
    EXPECT_LT((prim.position() - hit.position.col(0)).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((prim.velocity() - hit.velocity.col(0)).cwiseAbs().maxCoeff(), 1e-14);
    const int steps = static_cast<int>(hit.position.cols()) - 1;
    for (int k = 0; k < steps; ++k) prim.step(hit.sample_period_s);
    EXPECT_LT((prim.position() - hit.position.col(steps)).cwiseAbs().maxCoeff(), 1e-3);
    EXPECT_LT((prim.velocity() - hit.velocity.col(steps)).cwiseAbs().maxCoeff(), 0.05);
  }
  // Ijspeert's system also imitates the shape, but is meant to end at rest (checked in study_test).
  ImitationOptions o;
  o.formulation = Formulation::kIjspeert2002;
  EXPECT_LT(reproductionRmse(imitate(hit, o), hit).maxCoeff(), 1e-2);
}

TEST(Imitation, RecordsProvenanceAndRejectsBadInput) {
  const Demonstration hit = testing::hitSegment();
  const PrimitiveParameters p = imitate(hit, ImitationOptions{});
  EXPECT_EQ(p.provenance.sample_count(), static_cast<uint32_t>(hit.position.cols()));
  EXPECT_EQ(p.provenance.first_sample(), static_cast<uint32_t>(hit.first_sample));
  EXPECT_EQ(p.goal_acceleration, Eigen::VectorXd::Zero(kWamDofs));  // g̈_f = 0 (documented)
  EXPECT_EQ(p.amplitude, p.goal_position - p.start_position);
  Demonstration bad = hit;
  bad.velocity.resize(3, 3);
  try {
    imitate(bad, ImitationOptions{});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("demonstration velocity: expected 7x"), std::string::npos) << e.what();
  }
  ImitationOptions o;
  o.basis_count = 1;
  EXPECT_THROW(imitate(hit, o), std::invalid_argument);
}

// §3.3.2: four submovements split at the direction change, ball contact and zero velocity.
TEST(Segmentation, SplitsASyntheticStrokeIntoFourSubmovements) {
  const SyntheticStroke stroke = synthesizeStroke(3, 0, StrokeOptions{});
  Eigen::MatrixXd v(stroke.recording.position.rows(), stroke.recording.position.cols()), a = v;
  differentiate(stroke.recording.position, stroke.recording.sample_period_s, v, a);
  const StrokeSegments seg = segmentStroke(v, stroke.contact_index);
  const StrokeSegments truth = segmentStroke(stroke.true_velocity, stroke.contact_index);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(std::abs(seg.segment[i].first - truth.segment[i].first), 1) << i;
    EXPECT_LE(std::abs(seg.segment[i].last - truth.segment[i].last), 1) << i;
    EXPECT_LT(seg.segment[i].first, seg.segment[i].last) << i;
    if (i > 0) {
      EXPECT_EQ(seg.segment[i].first, seg.segment[i - 1].last) << i;
    }
  }
  EXPECT_EQ(seg[Submovement::kHit].last, stroke.contact_index);
  // Direction: the projected velocity is backward in prepare, forward in hit/follow-through.
  const Eigen::VectorXd u = stroke.true_velocity.col(stroke.contact_index).normalized();
  const Eigen::VectorXd s = stroke.true_velocity.transpose() * u;
  const int mid_prepare = (seg[Submovement::kPrepare].first + seg[Submovement::kPrepare].last) / 2;
  const int mid_ft = (seg[Submovement::kFollowThrough].first + seg[Submovement::kFollowThrough].last) / 2;
  const int mid_return = (seg[Submovement::kReturn].first + seg[Submovement::kReturn].last) / 2;
  EXPECT_LT(s(mid_prepare), 0.0);
  EXPECT_GT(s(mid_ft), 0.0);
  EXPECT_LT(s(mid_return), 0.0);
  // Follow-through ends where the arm stops (zero velocity).
  EXPECT_LT(stroke.true_velocity.col(seg[Submovement::kFollowThrough].last).norm(),
            0.05 * stroke.true_velocity.col(stroke.contact_index).norm());
  EXPECT_STREQ(submovementName(Submovement::kFollowThrough), "follow_through");
}

TEST(Segmentation, RobustToEncoderNoiseAndRejectsBadContact) {
  StrokeOptions noisy;
  noisy.noise_std_rad = 1e-5;
  const SyntheticStroke clean = synthesizeStroke(5, 0, StrokeOptions{});
  const SyntheticStroke stroke = synthesizeStroke(5, 0, noisy);
  EXPECT_NE(stroke.recording.position, clean.recording.position);
  Eigen::MatrixXd v(stroke.recording.position.rows(), stroke.recording.position.cols()), a = v;
  differentiate(stroke.recording.position, stroke.recording.sample_period_s, v, a);
  const StrokeSegments seg = segmentStroke(v, stroke.contact_index);
  const StrokeSegments truth = segmentStroke(stroke.true_velocity, stroke.contact_index);
  EXPECT_LE(std::abs(seg[Submovement::kHit].first - truth[Submovement::kHit].first), 3);
  // The stop is flat (minimum-jerk: velocity ∝ (t_end − t)²), so velocity noise of ~4e-3 rad/s
  // moves its zero crossing by a few samples more than the fast direction change.
  EXPECT_LE(std::abs(seg[Submovement::kFollowThrough].last - truth[Submovement::kFollowThrough].last), 10);
  EXPECT_THROW(segmentStroke(v, 0), std::invalid_argument);
  EXPECT_THROW(segmentStroke(v, static_cast<int>(v.cols()) - 1), std::invalid_argument);
  EXPECT_THROW(segmentStroke(Eigen::MatrixXd::Zero(7, 100), 50), std::invalid_argument);
}

// A follow-through that stops (speed down to 1e-3 of its peak) and a return that sets off in
// the same projected direction, as the analytic player's recorded strokes can: the projected
// velocity never reverses, and the stop is the local minimum of the speed at sample 200.
TEST(Segmentation, StopWithoutReversalIsTheSpeedMinimum) {
  const double pi = std::acos(-1.0);
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(1, 400);
  for (int k = 0; k < 100; ++k) v(0, k) = -std::sin(pi * k / 100.0);
  for (int k = 100; k < 200; ++k) v(0, k) = 1e-3 + std::sin(pi * (k - 100) / 100.0);
  for (int k = 200; k < 300; ++k) v(0, k) = 1e-3 + 0.5 * std::sin(pi * (k - 200) / 100.0);
  for (int k = 300; k < 400; ++k) v(0, k) = 1e-3;  // creeping on, never reversing
  const StrokeSegments seg = segmentStroke(v, 150);
  EXPECT_EQ(seg[Submovement::kHit].first, 100);
  EXPECT_EQ(seg[Submovement::kFollowThrough].first, 150);
  EXPECT_EQ(seg[Submovement::kFollowThrough].last, 200);
  EXPECT_EQ(seg[Submovement::kReturn].first, 200);
  // Without a stop (speed never below 2 % of the peak after contact) it is still an error.
  for (int k = 200; k < 400; ++k) v(0, k) = 0.5;
  EXPECT_THROW(segmentStroke(v, 150), std::invalid_argument);
}

TEST(StrokeSynthesis, DeterministicPerSeedAndIndex) {
  const SyntheticStroke a = synthesizeStroke(11, 2, StrokeOptions{});
  const SyntheticStroke b = synthesizeStroke(11, 2, StrokeOptions{});
  const SyntheticStroke c = synthesizeStroke(11, 3, StrokeOptions{});
  EXPECT_EQ(a.recording.position, b.recording.position);
  EXPECT_NE(a.recording.position, c.recording.position);
  // Analytic derivatives are consistent with the positions (central differences, O(h²)).
  Eigen::MatrixXd v(a.recording.position.rows(), a.recording.position.cols()), acc = v;
  differentiate(a.recording.position, a.recording.sample_period_s, v, acc);
  EXPECT_LT((v - a.true_velocity).cwiseAbs().maxCoeff(), 1e-3);
  // Counter-based generator: the same (seed, stream, k) always gives the same draw.
  const CounterRng r1(1, 2), r2(1, 2), r3(1, 3);
  EXPECT_EQ(r1.bits(5), r2.bits(5));
  EXPECT_NE(r1.bits(5), r3.bits(5));
  double mean = 0.0, var = 0.0;
  for (int k = 0; k < 20000; ++k) mean += r1.normal(static_cast<uint64_t>(k));
  mean /= 20000.0;
  for (int k = 0; k < 20000; ++k) var += std::pow(r1.normal(static_cast<uint64_t>(k)) - mean, 2);
  var /= 19999.0;
  EXPECT_NEAR(mean, 0.0, 0.03);
  EXPECT_NEAR(var, 1.0, 0.04);
}

}  // namespace
}  // namespace ttsim::primitives

namespace ttsim::primitives {
namespace {

TEST(StrokeLibrary, FourChainedSubmovementPrimitives) {
  const SyntheticStroke stroke = synthesizeStroke(2, 0, StrokeOptions{});
  const StrokePrimitives lib = imitateStroke(stroke.recording, stroke.contact_index, ImitationOptions{});
  const double dt = stroke.recording.sample_period_s;
  for (int i = 0; i < 4; ++i) {
    const PrimitiveParameters& p = lib.primitive[static_cast<size_t>(i)];
    const SampleRange r = lib.segments.segment[static_cast<size_t>(i)];
    EXPECT_EQ(p.provenance.segment(), submovementName(static_cast<Submovement>(i)));
    EXPECT_NEAR(p.duration_s, (r.last - r.first) * dt, 1e-12);
    EXPECT_EQ(p.start_position, Eigen::VectorXd(stroke.recording.position.col(r.first)));
    if (i > 0) {
      EXPECT_EQ(p.start_position, lib.primitive[static_cast<size_t>(i - 1)].goal_position);
      EXPECT_EQ(p.start_velocity, lib.primitive[static_cast<size_t>(i - 1)].goal_velocity);
    }
    Demonstration seg;
    seg.sample_period_s = dt;
    seg.position = stroke.recording.position.middleCols(r.first, r.last - r.first + 1);
    EXPECT_LT(reproductionRmse(p, seg).maxCoeff(), 2e-3) << submovementName(static_cast<Submovement>(i));
  }
  // The hit ends at contact with the arm moving; the follow-through ends (almost) at rest.
  EXPECT_GT(lib.primitive[1].goal_velocity.norm(), 1.0);
  EXPECT_LT(lib.primitive[2].goal_velocity.norm(), 0.05 * lib.primitive[1].goal_velocity.norm());
}

}  // namespace
}  // namespace ttsim::primitives
