// Counter-based random streams keyed by (seed, source name, purpose, trial).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace ttsim {

/// One random stream: Philox4x32-10 (Salmon et al., SC'11) in counter mode. The stream is a
/// pure function of its 128-bit key/counter base and the draw index, so a stream's state is
/// a single integer and snapshots are trivial. Keys are SHA-256 of the stream's identity, so
/// adding a consumer (a new source or purpose) never shifts any other stream's draws.
///
/// The distributions are the project's own transforms, identical on every standard library:
/// uniform from the top 53 bits; normal by the Marsaglia polar method (two uniforms and
/// log/sqrt per pair, the second value cached and part of the state).
class RngStream {
 public:
  /// A stream for (seed, source, purpose, trial).
  RngStream(std::uint64_t seed, std::string_view source, std::string_view purpose,
            std::uint64_t trial);

  std::uint64_t nextU64();
  /// Uniform on [0, 1).
  double uniform();
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal N(0, 1).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  /// Uniform integer in [0, n) without modulo bias (n > 0).
  std::uint64_t below(std::uint64_t n);

  /// The draw counter and the cached normal: everything needed to restore the stream.
  struct State {
    std::uint64_t counter = 0;
    bool has_spare = false;
    double spare = 0.0;
  };
  State state() const { return {counter_, has_spare_, spare_}; }
  void setState(const State& s) {
    counter_ = s.counter;
    has_spare_ = s.has_spare;
    spare_ = s.spare;
    buffered_ = 0;
  }

  /// The raw Philox4x32-10 block function (exposed for the known-answer test).
  static std::array<std::uint32_t, 4> philox(std::array<std::uint32_t, 4> ctr,
                                             std::array<std::uint32_t, 2> key);

 private:
  std::array<std::uint32_t, 2> key_{};
  std::uint64_t ctr_hi_ = 0;   // fixed upper half of the counter, from the identity hash
  std::uint64_t counter_ = 0;  // number of 64-bit values drawn
  std::uint64_t block_[2] = {0, 0};
  std::uint64_t block_index_ = ~0ull;
  int buffered_ = 0;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace ttsim
