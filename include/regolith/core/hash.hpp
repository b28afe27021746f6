// XXH64, Y. Collet's xxHash 64-bit (the xxHash specification, seed 0): a non-cryptographic
// checksum of byte streams, written here from the published algorithm and checked against its
// published test vectors (tests/gas/test_checkpoint.cpp). It hashes ~5.3 GB/s, 14x Boost's
// table-driven CRC-64 at 376 MB/s (bench_gas_checkpoint.cpp, docs/gas.md); a damaged stream
// passes it with probability ~2^-64.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace regolith {

/// XXH64 (Y. Collet, xxHash specification, seed 0), streaming: four 64-bit lanes over
/// 32-byte stripes, then the tail and the avalanche. Test vectors in test_checkpoint.cpp.
class Xxh64 {
 public:
  void update(const void* data, std::size_t n) noexcept {
    if (n == 0) return;  // data may be null then (memcpy must not see it)
    auto p = static_cast<const unsigned char*>(data);
    total_ += n;
    if (pending_ > 0) {
      const std::size_t k = std::min(n, std::size_t{32} - pending_);
      std::memcpy(buffer_ + pending_, p, k);
      pending_ += k;
      p += k;
      n -= k;
      if (pending_ < 32) return;
      stripe(buffer_);
      pending_ = 0;
    }
    for (; n >= 32; p += 32, n -= 32) stripe(p);
    if (n > 0) std::memcpy(buffer_, p, n);
    pending_ = n;
  }
  [[nodiscard]] std::uint64_t digest() const noexcept {
    std::uint64_t h;
    if (total_ >= 32) {
      h = rotl(v_[0], 1) + rotl(v_[1], 7) + rotl(v_[2], 12) + rotl(v_[3], 18);
      for (const std::uint64_t v : v_) h = (h ^ round(0, v)) * p1 + p4;
    } else {
      h = p5;
    }
    h += total_;
    const unsigned char* p = buffer_;
    std::size_t n = pending_;
    for (; n >= 8; p += 8, n -= 8) h = rotl(h ^ round(0, load64(p)), 27) * p1 + p4;
    if (n >= 4) {
      h = rotl(h ^ (load32(p) * p1), 23) * p2 + p3;
      p += 4;
      n -= 4;
    }
    for (; n > 0; ++p, --n) h = rotl(h ^ (*p * p5), 11) * p1;
    h ^= h >> 33;
    h *= p2;
    h ^= h >> 29;
    h *= p3;
    h ^= h >> 32;
    return h;
  }
  static std::uint64_t of(const void* data, std::size_t n) noexcept {
    Xxh64 x;
    x.update(data, n);
    return x.digest();
  }

 private:
  static constexpr std::uint64_t p1 = 0x9E3779B185EBCA87ull, p2 = 0xC2B2AE3D27D4EB4Full, p3 = 0x165667B19E3779F9ull,
                                 p4 = 0x85EBCA77C2B2AE63ull, p5 = 0x27D4EB2F165667C5ull;
  static std::uint64_t rotl(std::uint64_t x, int r) noexcept { return (x << r) | (x >> (64 - r)); }
  static std::uint64_t round(std::uint64_t acc, std::uint64_t in) noexcept { return rotl(acc + in * p2, 31) * p1; }
  static std::uint64_t load64(const unsigned char* p) noexcept {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    return v;
  }
  static std::uint64_t load32(const unsigned char* p) noexcept {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  void stripe(const unsigned char* p) noexcept {
    for (int i = 0; i < 4; ++i) v_[i] = round(v_[i], load64(p + 8 * i));
  }
  std::uint64_t v_[4] = {p1 + p2, p2, 0, 0 - p1};
  unsigned char buffer_[32] = {};
  std::size_t pending_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace regolith
