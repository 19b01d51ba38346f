// The one random generator of mimic: xoshiro256** seeded through splitmix64.
// Every random choice in mimic draws from an Rng passed in explicitly; nothing reads a global
// generator or the clock. The same seed gives the same stream on every platform, because the
// conversions to doubles and integers below are written out rather than left to <random>.
#pragma once

#include <array>
#include <cstdint>
#include <utility>

namespace mimic {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { Seed(seed); }

  void Seed(uint64_t seed) {
    uint64_t z = seed;
    for (auto& word : s_) word = SplitMix64(z);
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double Uniform01() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  // Uniform in [lo, hi), as rcssserver's drand(): bounds given the wrong way round are swapped,
  // and the midpoint comes back (drawing nothing) when hi - lo < 1e-10.
  double Uniform(double lo, double hi) {
    if (lo > hi) std::swap(lo, hi);
    if (hi - lo < 1e-10) return 0.5 * (lo + hi);
    return lo + (hi - lo) * Uniform01();
  }

  // Uniform integer in [0, n); REQUIRES: n > 0. Lemire's multiply-shift with rejection.
  uint64_t UniformInt(uint64_t n) {
    __uint128_t m = static_cast<__uint128_t>(NextU64()) * n;
    uint64_t low = static_cast<uint64_t>(m);
    if (low < n) {
      const uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<__uint128_t>(NextU64()) * n;
        low = static_cast<uint64_t>(m);
      }
    }
    return static_cast<uint64_t>(m >> 64);
  }

  bool Bernoulli(double p) { return Uniform01() < p; }

  // Fisher-Yates shuffle of [first, first + n).
  template <typename T>
  void Shuffle(T* first, int n) {
    for (int i = n - 1; i > 0; --i) {
      const int j = static_cast<int>(UniformInt(static_cast<uint64_t>(i) + 1));
      std::swap(first[i], first[j]);
    }
  }

  // A seed for the stream number `id` derived from `base` (EnvPool's habit: one explicit seed per
  // environment, actor or evaluator, all from one base seed).
  static uint64_t DeriveSeed(uint64_t base, uint64_t id) {
    uint64_t z = base ^ (0x9E3779B97F4A7C15ULL * (id + 1));
    return SplitMix64(z);
  }

  // The generator's whole state (a checkpoint's): SetState(state()) continues the same sequence.
  // REQUIRES for SetState: not all four words zero (xoshiro's one forbidden state).
  std::array<uint64_t, 4> state() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  void SetState(const std::array<uint64_t, 4>& state) {
    for (int i = 0; i < 4; ++i) s_[i] = state[i];
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix64(uint64_t& z) {
    uint64_t r = (z += 0x9E3779B97F4A7C15ULL);
    r = (r ^ (r >> 30)) * 0xBF58476D1CE4E5B9ULL;
    r = (r ^ (r >> 27)) * 0x94D049BB133111EBULL;
    return r ^ (r >> 31);
  }

  uint64_t s_[4];
};

}  // namespace mimic
