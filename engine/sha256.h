// Streaming SHA-256 (OpenSSL EVP), used for run digests, RNG keys and scenario hashes.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace ttsim {

class Sha256 {
 public:
  using Digest = std::array<std::uint8_t, 32>;
  Sha256();
  ~Sha256();
  Sha256(const Sha256& other);
  Sha256& operator=(const Sha256& other);

  void update(const void* data, std::size_t n);
  void update(std::string_view s) { update(s.data(), s.size()); }
  /// Little-endian, fixed width: the digest does not depend on the host's byte order.
  void updateU64(std::uint64_t v);
  void updateI64(std::int64_t v) { updateU64(static_cast<std::uint64_t>(v)); }
  /// The exact bits of a double.
  void updateDouble(double v);
  /// The digest so far; the hasher can keep going (finish works on a copy).
  Digest peek() const;
  Digest finish();

  static Digest of(std::string_view s);
  static std::string hex(const Digest& d);
  static std::string hex(std::string_view bytes);

 private:
  void* ctx_;  // EVP_MD_CTX*
};

}  // namespace ttsim
