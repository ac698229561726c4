#include "engine/rng.h"

#include <cmath>
#include <string>

#include "engine/sha256.h"

namespace ttsim {

std::array<std::uint32_t, 4> RngStream::philox(std::array<std::uint32_t, 4> ctr,
                                               std::array<std::uint32_t, 2> key) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    const std::uint64_t p0 = static_cast<std::uint64_t>(kM0) * ctr[0];
    const std::uint64_t p1 = static_cast<std::uint64_t>(kM1) * ctr[2];
    ctr = {static_cast<std::uint32_t>(p1 >> 32) ^ ctr[1] ^ key[0], static_cast<std::uint32_t>(p1),
           static_cast<std::uint32_t>(p0 >> 32) ^ ctr[3] ^ key[1], static_cast<std::uint32_t>(p0)};
    key[0] += kW0;
    key[1] += kW1;
  }
  return ctr;
}

RngStream::RngStream(std::uint64_t seed, std::string_view source, std::string_view purpose,
                     std::uint64_t trial) {
  // Identity → 256 bits. Fields are length-prefixed so ("ab","c") and ("a","bc") differ.
  Sha256 h;
  h.update(std::string_view("ttsim-rng-v1"));
  h.updateU64(seed);
  h.updateU64(source.size());
  h.update(source);
  h.updateU64(purpose.size());
  h.update(purpose);
  h.updateU64(trial);
  const auto d = h.finish();
  auto word = [&](int i) {
    std::uint64_t w = 0;
    for (int b = 0; b < 8; ++b) w = (w << 8) | d[8 * i + b];
    return w;
  };
  const std::uint64_t k = word(0);
  key_ = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(k >> 32)};
  ctr_hi_ = word(1);
}

std::uint64_t RngStream::nextU64() {
  // Each Philox block yields two 64-bit values; block b covers draws 2b and 2b+1.
  const std::uint64_t b = counter_ >> 1;
  if (b != block_index_ || buffered_ == 0) {
    const auto r = philox({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(b >> 32),
                           static_cast<std::uint32_t>(ctr_hi_),
                           static_cast<std::uint32_t>(ctr_hi_ >> 32)},
                          key_);
    block_[0] = (static_cast<std::uint64_t>(r[0]) << 32) | r[1];
    block_[1] = (static_cast<std::uint64_t>(r[2]) << 32) | r[3];
    block_index_ = b;
    buffered_ = 1;
  }
  return block_[counter_++ & 1];
}

double RngStream::uniform() {
  return static_cast<double>(nextU64() >> 11) * 0x1.0p-53;
}

double RngStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

std::uint64_t RngStream::below(std::uint64_t n) {
  // Lemire's rejection on the 128-bit product.
  std::uint64_t x = nextU64();
  unsigned __int128 m = static_cast<unsigned __int128>(x) * n;
  std::uint64_t low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;
    while (low < threshold) {
      x = nextU64();
      m = static_cast<unsigned __int128>(x) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

}  // namespace ttsim
