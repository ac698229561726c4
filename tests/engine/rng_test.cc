#include "engine/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace ttsim {
namespace {

// Known-answer vectors of Philox4x32-10 from Random123 (kat_vectors).
TEST(Philox, KnownAnswers) {
  using A4 = std::array<std::uint32_t, 4>;
  using A2 = std::array<std::uint32_t, 2>;
  EXPECT_EQ(RngStream::philox(A4{0, 0, 0, 0}, A2{0, 0}),
            (A4{0x6627e8d5u, 0xe169c58du, 0xbc57ac4cu, 0x9b00dbd8u}));
  EXPECT_EQ(RngStream::philox(A4{0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu},
                              A2{0xffffffffu, 0xffffffffu}),
            (A4{0x408f276du, 0x41c83b0eu, 0xa20bc7c6u, 0x6d5451fdu}));
  EXPECT_EQ(RngStream::philox(A4{0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u},
                              A2{0xa4093822u, 0x299f31d0u}),
            (A4{0xd16cfe09u, 0x94fdccebu, 0x5001e420u, 0x24126ea1u}));
}

TEST(RngStream, SameKeySameDrawsDifferentKeyDifferentDraws) {
  RngStream a(7, "launcher", "serve", 3), b(7, "launcher", "serve", 3);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.nextU64(), b.nextU64());
  const std::vector<RngStream> others = {
      RngStream(8, "launcher", "serve", 3), RngStream(7, "launcherx", "serve", 3),
      RngStream(7, "launcher", "noise", 3), RngStream(7, "launcher", "serve", 4),
      RngStream(7, "launche", "rserve", 3)};  // length-prefixed identity: no concatenation clash
  RngStream ref(7, "launcher", "serve", 3);
  const std::uint64_t first = ref.nextU64();
  for (auto s : others) EXPECT_NE(s.nextU64(), first);
}

TEST(RngStream, StateRoundTripResumesTheSequence) {
  RngStream a(1, "x", "y", 0);
  for (int i = 0; i < 7; ++i) a.normal();
  const auto st = a.state();
  std::vector<double> want;
  for (int i = 0; i < 20; ++i) want.push_back(i % 2 ? a.normal() : a.uniform());
  RngStream b(1, "x", "y", 0);
  b.setState(st);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(i % 2 ? b.normal() : b.uniform(), want[i]);
}

TEST(RngStream, DistributionsHaveTheirMoments) {
  RngStream r(42, "test", "moments", 0);
  const int n = 200000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0, sn4 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    su2 += u * u;
    const double z = r.normal();
    sn += z;
    sn2 += z * z;
    sn4 += z * z * z * z;
  }
  // Tolerances: ~5 standard errors.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(su2 / n - std::pow(su / n, 2), 1.0 / 12, 0.002);
  EXPECT_NEAR(sn / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sn2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sn4 / n, 3.0, 5 * std::sqrt(96.0 / n));
}

TEST(RngStream, BelowIsUniformAndInRange) {
  RngStream r(3, "test", "below", 0);
  std::vector<int> counts(7, 0);
  const int n = 70000;
  for (int i = 0; i < n; ++i) {
    const auto k = r.below(7);
    ASSERT_LT(k, 7u);
    ++counts[k];
  }
  double chi2 = 0;
  for (int c : counts) chi2 += std::pow(c - n / 7.0, 2) / (n / 7.0);
  EXPECT_LT(chi2, 22.46);  // chi-square, 6 dof, p = 0.001
}

}  // namespace
}  // namespace ttsim
