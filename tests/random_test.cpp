// Tests for unirelo/random.hpp: SplitMix64 / xoshiro256** reference values, the uniform variate's
// range and grid, state round trip and the all-zero-state check.
#include "unirelo/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace {

using unirelo::Xoshiro256ss;

template <typename T>
class RandomTest : public ::testing::Test {};
using RandomScalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(RandomTest, RandomScalars);

TEST(Random, SplitMixAndXoshiroReferenceValues) {
  // SplitMix64(0) first output; xoshiro256** from state {1,2,3,4} (first two outputs are derivable
  // by hand: rotl(2·5, 7)·9 = 11520, then s1 becomes 0), values cross-checked with a Python model.
  unirelo::SplitMix64 sm(0);
  EXPECT_EQ(sm.next(), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(sm.next(), 0x6E789E6AA1B965F4ull);
  Xoshiro256ss x(0);
  x.set_state({1, 2, 3, 4});
  EXPECT_EQ(x.next(), 11520ull);
  EXPECT_EQ(x.next(), 0ull);
  EXPECT_EQ(x.next(), 1509978240ull);
  EXPECT_EQ(x.next(), 1215971899390074240ull);
  Xoshiro256ss y(42);
  EXPECT_EQ(y.next(), 0x15780B2E0C2EC716ull);
  EXPECT_EQ(y.next(), 0x6104D9866D113A7Eull);
  EXPECT_EQ(y.next(), 0xAE17533239E499A1ull);
  EXPECT_THROW(x.set_state({0, 0, 0, 0}), std::invalid_argument);
}

// The free mixer functions against published SplitMix64 outputs: seed 1234567 gives
// 6457827717110365317, 3203168211198807973, 9817491932198370423, ... (the reference values of
// Vigna's splitmix64.c, reproduced by an independent big-integer model).
TEST(Random, SplitMix64FunctionsMatchReferenceOutputs) {
  constexpr std::uint64_t kRef[] = {6457827717110365317ull, 3203168211198807973ull, 9817491932198370423ull,
                                    4593380528125082431ull, 16408922859458223821ull};
  unirelo::SplitMix64 sm(1234567);
  std::uint64_t state = 1234567;
  for (std::uint64_t k = 0; k < 5; ++k) {
    EXPECT_EQ(sm.next(), kRef[k]) << k;
    EXPECT_EQ(unirelo::splitmix64(state), kRef[k]) << k;  // one step from the running state
    EXPECT_EQ(unirelo::splitmix64_mix(1234567 + (k + 1) * unirelo::kSplitMix64Gamma), kRef[k]) << k;
    state += unirelo::kSplitMix64Gamma;
  }
  static_assert(unirelo::splitmix64(1234567) == 6457827717110365317ull, "constexpr");
  static_assert(unirelo::kSplitMix64Gamma % 2 == 1, "a Weyl increment must be odd");
  // The mix fixes zero (a bijection with mix(0) = 0) and splitmix64(0) is SplitMix64(0)'s first output.
  EXPECT_EQ(unirelo::splitmix64_mix(0), 0u);
  EXPECT_EQ(unirelo::splitmix64_mix(1), 0x5692161D100B05E5ull);
  EXPECT_EQ(unirelo::splitmix64(0), 0xE220A8397B1DCDAFull);
}

TYPED_TEST(RandomTest, UniformVariateRangeAndGrid) {
  using S = TypeParam;
  Xoshiro256ss r(3);
  const S grid = static_cast<S>(std::ldexp(1.0, std::numeric_limits<S>::digits));
  for (int i = 0; i < 100000; ++i) {
    const S u = r.uniform01<S>();
    ASSERT_GE(u, S(0));
    ASSERT_LT(u, S(1));
    ASSERT_EQ(std::floor(u * grid), u * grid);  // exactly k · 2^-digits
  }
}

TEST(Random, StateRoundTripContinuesTheStream) {
  Xoshiro256ss a(7);
  for (int i = 0; i < 5; ++i) (void)a.next();
  Xoshiro256ss b(123);
  EXPECT_NE(a, b);
  b.set_state(a.state());
  EXPECT_EQ(a, b);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.next(), b.next()) << i;
}

TYPED_TEST(RandomTest, UniformVariateMeanIsOneHalf) {
  using S = TypeParam;
  Xoshiro256ss r(11);
  double sum = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) sum += static_cast<double>(r.template uniform01<S>());
  // Standard error of the mean of U(0, 1) is sqrt(1/12 / N) ≈ 6.5e-4; 5 sigma.
  EXPECT_NEAR(sum / kN, 0.5, 5 * std::sqrt(1.0 / 12.0 / kN));
}

}  // namespace
