#include "plugins/primitives/stroke_synthesis.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace ttsim::primitives {

namespace {

uint64_t splitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Minimum-jerk profile m(s) and its first two derivatives with respect to s.
void minJerk(double s, double& m, double& dm, double& ddm) {
  if (s <= 0.0) { m = 0.0; dm = 0.0; ddm = 0.0; return; }
  if (s >= 1.0) { m = 1.0; dm = 0.0; ddm = 0.0; return; }
  const double s2 = s * s;
  m = s2 * s * (10.0 - 15.0 * s + 6.0 * s2);
  dm = 30.0 * s2 * (1.0 - s) * (1.0 - s);
  ddm = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
}

constexpr double kPi = 3.14159265358979323846;
// Rest posture and nominal per-joint amplitudes [rad] (hanging WAM, forehand stroke).
constexpr double kRest[kWamDofs] = {0.0, 0.65, 0.0, 1.55, 0.0, 0.25, 0.0};
constexpr double kBack[kWamDofs] = {0.55, 0.25, 0.40, 0.35, 0.30, 0.20, 0.12};
constexpr double kOver[kWamDofs] = {0.45, 0.20, 0.30, 0.30, 0.20, 0.15, 0.06};
constexpr double kSign[kWamDofs] = {1.0, -1.0, 1.0, 1.0, -1.0, 1.0, -1.0};

}  // namespace

CounterRng::CounterRng(uint64_t seed, uint64_t stream)
    : key_(splitMix64(seed ^ splitMix64(stream + 0x632BE59BD9B4E019ULL))) {}

uint64_t CounterRng::bits(uint64_t k) const { return splitMix64(key_ + splitMix64(k)); }

double CounterRng::uniform(uint64_t k) const {
  return static_cast<double>(bits(k) >> 11) * (1.0 / 9007199254740992.0);
}

double CounterRng::uniform(uint64_t k, double lo, double hi) const {
  return lo + (hi - lo) * uniform(k);
}

double CounterRng::normal(uint64_t k) const {
  const double u1 = 1.0 - uniform(2 * k);  // (0, 1]
  const double u2 = uniform(2 * k + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

SyntheticStroke synthesizeStroke(uint64_t seed, int index, const StrokeOptions& options) {
  if (!(options.sample_period_s > 0.0)) {
    throw std::invalid_argument("sample_period_s: expected > 0, got " + std::to_string(options.sample_period_s));
  }
  if (!(options.jitter >= 0.0 && options.jitter <= 0.5)) {
    throw std::invalid_argument("jitter: expected in [0, 0.5], got " + std::to_string(options.jitter));
  }
  if (!(options.noise_std_rad >= 0.0)) {
    throw std::invalid_argument("noise_std_rad: expected >= 0, got " + std::to_string(options.noise_std_rad));
  }
  const CounterRng rng(seed, 0x5354524F4B45ULL + static_cast<uint64_t>(index));  // "STROKE"
  const double j = options.jitter;
  auto vary = [&](uint64_t k, double scale) { return 1.0 + scale * j * (2.0 * rng.uniform(k) - 1.0); };
  // Shared timing (seconds).
  const double t_b = 0.15 * vary(1, 0.3), D_b = 0.40 * vary(2, 0.3);
  const double t_f = 0.45 * vary(3, 0.3), D_f = 0.50 * vary(4, 0.3);
  const double t_r = t_f + D_f + 0.10, D_r = 0.65 * vary(5, 0.3);
  const double t_c = t_f + 0.6 * D_f;
  const double t_end = t_r + D_r + 6.0 * 0.012 + 0.25;
  const int K = static_cast<int>(std::floor(t_end / options.sample_period_s)) + 1;

  SyntheticStroke out;
  out.recording.sample_period_s = options.sample_period_s;
  out.recording.position.resize(kWamDofs, K);
  out.true_velocity.resize(kWamDofs, K);
  out.true_acceleration.resize(kWamDofs, K);
  for (int d = 0; d < kWamDofs; ++d) out.recording.dof_names.push_back("wam_j" + std::to_string(d + 1));
  out.recording.source = "synthetic-stroke seed=" + std::to_string(seed) + " index=" + std::to_string(index);
  for (int d = 0; d < kWamDofs; ++d) {
    const auto ud = static_cast<uint64_t>(d);
    const double B = -kSign[d] * kBack[d] * vary(100 + ud, 1.0);
    const double F = kSign[d] * (kBack[d] + kOver[d]) * vary(200 + ud, 1.0);
    const double R = -(B + F);
    const double delay = 0.012 * d;
    for (int k = 0; k < K; ++k) {
      const double t = k * options.sample_period_s;
      double mb, dmb, ddmb, mf, dmf, ddmf, mr, dmr, ddmr;
      minJerk((t - t_b) / D_b, mb, dmb, ddmb);
      minJerk((t - t_f - delay) / D_f, mf, dmf, ddmf);
      minJerk((t - t_r - delay) / D_r, mr, dmr, ddmr);
      out.recording.position(d, k) = kRest[d] + B * mb + F * mf + R * mr;
      out.true_velocity(d, k) = B * dmb / D_b + F * dmf / D_f + R * dmr / D_r;
      out.true_acceleration(d, k) = B * ddmb / (D_b * D_b) + F * ddmf / (D_f * D_f) + R * ddmr / (D_r * D_r);
    }
  }
  if (options.noise_std_rad > 0.0) {
    const CounterRng noise(seed, 0x4E4F495345ULL + static_cast<uint64_t>(index));  // "NOISE"
    for (int d = 0; d < kWamDofs; ++d) {
      for (int k = 0; k < K; ++k) {
        out.recording.position(d, k) += options.noise_std_rad * noise.normal(static_cast<uint64_t>(d) * K + k);
      }
    }
  }
  out.contact_index = static_cast<int>(std::lround(t_c / options.sample_period_s));
  out.contact_time_s = out.contact_index * options.sample_period_s;
  return out;
}

}  // namespace ttsim::primitives
