#include "engine/core/sha256.h"

namespace tvsim {
namespace {

__extension__ typedef unsigned __int128 u128;

// The standard's constants are the first 32 bits of the fractional parts of the square
// roots (initial hash) and cube roots (round constants) of the first primes. They are
// computed here exactly with integer roots: floor(root(p * 2^(32 k))) mod 2^32.
u128 integer_root(u128 n, int k) {
  u128 lo = 0, hi = (u128(1) << (k == 2 ? 64 : 43));
  while (lo < hi) {  // largest x with x^k <= n
    u128 mid = lo + (hi - lo + 1) / 2;
    u128 p = mid * mid;
    if (k == 3) p *= mid;
    if (p <= n) lo = mid; else hi = mid - 1;
  }
  return lo;
}

struct Constants {
  std::uint32_t h0[8];
  std::uint32_t k[64];
  Constants() {
    int primes[64];
    int n = 0;
    for (int c = 2; n < 64; ++c) {
      bool prime = true;
      for (int d = 2; d * d <= c; ++d) if (c % d == 0) { prime = false; break; }
      if (prime) primes[n++] = c;
    }
    for (int i = 0; i < 8; ++i)
      h0[i] = std::uint32_t(integer_root(u128(primes[i]) << 64, 2));
    for (int i = 0; i < 64; ++i)
      k[i] = std::uint32_t(integer_root(u128(primes[i]) << 96, 3));
  }
};

const Constants& constants() {
  static const Constants c;
  return c;
}

inline std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

}  // namespace

Sha256::Sha256() {
  for (int i = 0; i < 8; ++i) h_[size_t(i)] = constants().h0[i];
}

void Sha256::block(const std::uint8_t* p) {
  const auto& K = constants().k;
  std::uint32_t w[64];
  for (int i = 0; i < 16; ++i)
    w[i] = std::uint32_t(p[4 * i]) << 24 | std::uint32_t(p[4 * i + 1]) << 16 |
           std::uint32_t(p[4 * i + 2]) << 8 | std::uint32_t(p[4 * i + 3]);
  for (int i = 16; i < 64; ++i) {
    std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
    std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
    w[i] = w[i - 16] + s0 + w[i - 7] + s1;
  }
  std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
  for (int i = 0; i < 64; ++i) {
    std::uint32_t S1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
    std::uint32_t ch = (e & f) ^ (~e & g);
    std::uint32_t t1 = h + S1 + ch + K[i] + w[i];
    std::uint32_t S0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
    std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
    std::uint32_t t2 = S0 + maj;
    h = g; g = f; f = e; e = d + t1; d = c; c = b; b = a; a = t1 + t2;
  }
  h_[0] += a; h_[1] += b; h_[2] += c; h_[3] += d;
  h_[4] += e; h_[5] += f; h_[6] += g; h_[7] += h;
}

void Sha256::update(std::string_view bytes) {
  length_ += bytes.size();
  for (char ch : bytes) {
    buf_[used_++] = std::uint8_t(ch);
    if (used_ == 64) { block(buf_.data()); used_ = 0; }
  }
}

std::array<std::uint8_t, 32> Sha256::digest() {
  std::uint64_t bits = length_ * 8;
  buf_[used_++] = 0x80;
  if (used_ > 56) {
    while (used_ < 64) buf_[used_++] = 0;
    block(buf_.data());
    used_ = 0;
  }
  while (used_ < 56) buf_[used_++] = 0;
  for (int i = 7; i >= 0; --i) buf_[used_++] = std::uint8_t(bits >> (8 * i));
  block(buf_.data());
  used_ = 0;
  std::array<std::uint8_t, 32> out{};
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 4; ++j) out[size_t(4 * i + j)] = std::uint8_t(h_[size_t(i)] >> (24 - 8 * j));
  return out;
}

std::string Sha256::hex_digest() {
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : digest()) { s += hex[b >> 4]; s += hex[b & 15]; }
  return s;
}

std::string sha256_hex(std::string_view bytes) {
  Sha256 h;
  h.update(bytes);
  return h.hex_digest();
}

}  // namespace tvsim
