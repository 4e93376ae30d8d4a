// unirelo/random.hpp — the library's portable seeded random generators: SplitMix64 (seed expansion)
// and xoshiro256** (the stream the TPP sampler of Sec. III-D draws from, and whose state it saves).
// Integer arithmetic only, so a seed gives the same stream everywhere; needs core.hpp for its check.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "unirelo/core.hpp"

namespace unirelo {

/// SplitMix64's Weyl increment γ = ⌊2⁶⁴/φ⌋ made odd (φ the golden ratio). The one place the
/// constant is written: every seed mixer of the library and the examples goes through it.
inline constexpr std::uint64_t kSplitMix64Gamma = 0x9E3779B97F4A7C15ull;

/// SplitMix64's output function, a bijection of 64-bit words (Stafford's variant 13):
///   z ← (z ⊕ (z ≫ 30)) · 0xBF58476D1CE4E5B9,  z ← (z ⊕ (z ≫ 27)) · 0x94D049BB133111EB,  return z ⊕ (z ≫ 31).
[[nodiscard]] constexpr std::uint64_t splitmix64_mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// One SplitMix64 step as a hash of a word: splitmix64(x) = mix(x + γ), the first output of
/// SplitMix64(x). The examples derive their per-env, per-rank and per-trial seeds with it.
[[nodiscard]] constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  return splitmix64_mix(x + kSplitMix64Gamma);
}

/// SplitMix64 (Steele, Lea, Flood 2014): one 64-bit state word, used here only to expand a user
/// seed into the four state words of Xoshiro256ss. The k-th `next()` (k = 1, 2, ...) returns
/// mix(seed + k·γ) (kSplitMix64Gamma, splitmix64_mix), a bijective mix of the advanced state.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) noexcept : state_(seed) {}
  constexpr std::uint64_t next() noexcept { return splitmix64_mix(state_ += kSplitMix64Gamma); }

 private:
  std::uint64_t state_;
};

/// xoshiro256** 1.0 (Blackman & Vigna 2018), period 2^256 − 1. Its output depends only on integer
/// arithmetic, so a seed gives the same stream with every compiler and standard library (unlike the
/// std:: distributions). Seeding: the four state words are four SplitMix64(seed) outputs (never all
/// zero, since SplitMix64 is a bijection of distinct counters).
class Xoshiro256ss {
 public:
  using State = std::array<std::uint64_t, 4>;

  explicit Xoshiro256ss(std::uint64_t seed = 0) noexcept {
    SplitMix64 sm(seed);
    for (auto& w : s_) w = sm.next();
  }

  [[nodiscard]] std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5u, 7) * 9u;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform variate in [0, 1) with the full mantissa of `Scalar` (top 53 bits for double, top 24
  /// for float), i.e. exactly k · 2^-53 (resp. k · 2^-24) for an integer k.
  template <typename Scalar>
  [[nodiscard]] Scalar uniform01() noexcept {
    static_assert(std::is_floating_point_v<Scalar>, "uniform01 needs a floating-point type");
    constexpr int kBits = std::numeric_limits<Scalar>::digits;  // 24 or 53 (64 for long double)
    constexpr int kUse = kBits < 64 ? kBits : 63;
    const std::uint64_t k = next() >> (64 - kUse);
    return static_cast<Scalar>(k) * static_cast<Scalar>(std::ldexp(1.0L, -kUse));
  }

  [[nodiscard]] const State& state() const noexcept { return s_; }
  /// @throws std::invalid_argument if all four words are zero (the generator's one fixed point).
  void set_state(const State& s) {
    UNIRELO_THROW_UNLESS(s[0] != 0 || s[1] != 0 || s[2] != 0 || s[3] != 0, "all-zero xoshiro state");
    s_ = s;
  }

  friend bool operator==(const Xoshiro256ss& a, const Xoshiro256ss& b) noexcept { return a.s_ == b.s_; }
  friend bool operator!=(const Xoshiro256ss& a, const Xoshiro256ss& b) noexcept { return !(a == b); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) noexcept {
    return (x << k) | (x >> (64 - k));
  }
  State s_{};
};

}  // namespace unirelo
