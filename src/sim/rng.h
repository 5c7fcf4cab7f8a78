#pragma once
// Fast seeded randomness for per-pixel noise (internal to sim).
#include <cstdint>

namespace breathcam::sim {

/// splitmix64: tiny, fast, good enough for sensor noise; also mixes seeds.
inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

inline uint64_t mix_seed(uint64_t a, uint64_t b, uint64_t c = 0) {
  uint64_t s = a * 0x100000001B3ull ^ (b + 0x632BE59BD9B4E019ull) * 0x9E3779B97F4A7C15ull ^ c;
  splitmix64(s);
  return splitmix64(s);
}

/// Standard normal and uniform samples. normal() interpolates a 4097-entry
/// inverse-CDF table (16 KB, stays in L1) with 16 random bits: variance within
/// 0.2 % of 1, tails beyond ±4.4σ cut; ~1 ns a sample.
class FastRng {
 public:
  explicit FastRng(uint64_t seed) : state_(seed) {}
  uint64_t next() { return splitmix64(state_); }
  double uniform() { return (next() >> 11) * 0x1.0p-53; }
  /// The inverse-CDF table (4097 floats); fetch once outside hot loops.
  static const float* normal_table() { return table(); }
  /// Standard normal from 16 random bits, with t = normal_table().
  static float normal_from_bits(const float* t, uint16_t bits) {
    const int i = bits >> 4;
    const float f = ((bits & 15) + 0.5f) * (1.0f / 16);
    return t[i] + f * (t[i + 1] - t[i]);
  }
  float normal() {
    if (left_ == 0) {
      bits_ = next();
      left_ = 4;
    }
    const uint16_t b = static_cast<uint16_t>(bits_);
    bits_ >>= 16;
    --left_;
    return normal_from_bits(table(), b);
  }

 private:
  static const float* table();
  uint64_t state_;
  uint64_t bits_ = 0;
  int left_ = 0;
};

}  // namespace breathcam::sim
