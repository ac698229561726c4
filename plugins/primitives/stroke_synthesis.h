// Synthetic kinesthetic-teach-in strokes for the primitive studies (no recorded WAM data ships
// with the project).
//
// Model (Flash & Hogan's superposition of minimum-jerk submovements, the classic model of human
// reaching/striking): per joint d, with m(s) = 10s³ − 15s⁴ + 6s⁵ clamped to [0, 1],
//   q_d(t) = q_rest,d + B_d m((t − t_b)/D_b) + F_d m((t − t_f − δ_d)/D_f) − (B_d + F_d) m((t − t_r − δ_d)/D_r)
// a backswing B (against the hitting direction), an overlapping forward swing F that passes the
// rest posture (so the change of direction is smooth and the joint still moves when the racket
// turns), and a return to rest. δ_d = 12 ms · d delays distal joints (proximal-to-distal
// sequencing), so the per-joint zero crossings differ. Ball contact is at t_c = t_f + 0.3 s, in
// the decelerating half of the forward swing, where the joints are fast. Amplitudes and timings
// vary by ±jitter (relative) per demonstration, drawn from a counter-based generator (SplitMix64
// of seed, index, joint, purpose), so a stroke depends only on (seed, index). Optional additive
// Gaussian encoder noise uses our own Box–Muller transform (never std::normal_distribution).
// 7 joints, radians, sampled at sample_period_s from t = 0 to t_r + D_r + 0.25 s.
#pragma once

#include <cstdint>

#include "plugins/primitives/imitation.h"

namespace ttsim::primitives {

// Counter-based generator: value k of stream (seed, stream) is SplitMix64(seed ⊕ f(stream, k)).
class CounterRng {
 public:
  CounterRng(uint64_t seed, uint64_t stream);
  uint64_t bits(uint64_t k) const;
  double uniform(uint64_t k) const;                      // [0, 1), 53 bits
  double uniform(uint64_t k, double lo, double hi) const;  // [lo, hi)
  double normal(uint64_t k) const;                       // Box–Muller of draws 2k, 2k+1

 private:
  uint64_t key_;
};

struct StrokeOptions {
  double sample_period_s = 0.002;
  double jitter = 0.15;
  double noise_std_rad = 0.0;
};

struct SyntheticStroke {
  Demonstration recording;   // 7 × K positions; velocity/acceleration left empty
  Eigen::MatrixXd true_velocity;      // analytic q̇ (for tests), 7 × K
  Eigen::MatrixXd true_acceleration;  // analytic q̈
  int contact_index = 0;     // sample of ball contact
  double contact_time_s = 0.0;
};

inline constexpr int kWamDofs = 7;

// \throws std::invalid_argument if sample_period_s <= 0, jitter not in [0, 0.5] or noise < 0.
SyntheticStroke synthesizeStroke(uint64_t seed, int index, const StrokeOptions& options);

}  // namespace ttsim::primitives
