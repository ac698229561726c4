#include "engine/sha256.h"

#include <openssl/evp.h>

#include <cstring>
#include <stdexcept>

namespace ttsim {
namespace {
EVP_MD_CTX* c(void* p) { return static_cast<EVP_MD_CTX*>(p); }
}  // namespace

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  if (!ctx_ || EVP_DigestInit_ex(c(ctx_), EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("OpenSSL: cannot initialise SHA-256");
  }
}
Sha256::~Sha256() { EVP_MD_CTX_free(c(ctx_)); }
Sha256::Sha256(const Sha256& other) : ctx_(EVP_MD_CTX_new()) {
  if (!ctx_ || EVP_MD_CTX_copy_ex(c(ctx_), c(other.ctx_)) != 1) {
    throw std::runtime_error("OpenSSL: cannot copy SHA-256 state");
  }
}
Sha256& Sha256::operator=(const Sha256& other) {
  if (this != &other && EVP_MD_CTX_copy_ex(c(ctx_), c(other.ctx_)) != 1) {
    throw std::runtime_error("OpenSSL: cannot copy SHA-256 state");
  }
  return *this;
}

void Sha256::update(const void* data, std::size_t n) { EVP_DigestUpdate(c(ctx_), data, n); }

void Sha256::updateU64(std::uint64_t v) {
  std::uint8_t b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(v >> (8 * i));
  update(b, 8);
}

void Sha256::updateDouble(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  updateU64(bits);
}

Sha256::Digest Sha256::peek() const {
  Sha256 copy(*this);
  return copy.finish();
}

Sha256::Digest Sha256::finish() {
  Digest d{};
  unsigned int n = 0;
  EVP_DigestFinal_ex(c(ctx_), d.data(), &n);
  EVP_DigestInit_ex(c(ctx_), EVP_sha256(), nullptr);
  return d;
}

Sha256::Digest Sha256::of(std::string_view s) {
  Sha256 h;
  h.update(s);
  return h.finish();
}

std::string Sha256::hex(const Digest& d) {
  return hex(std::string_view(reinterpret_cast<const char*>(d.data()), d.size()));
}

std::string Sha256::hex(std::string_view bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  s.reserve(bytes.size() * 2);
  for (unsigned char ch : bytes) {
    s.push_back(kDigits[ch >> 4]);
    s.push_back(kDigits[ch & 15]);
  }
  return s;
}

}  // namespace ttsim
