#include "common/counter_random.h"

#include <gtest/gtest.h>

#include <cmath>

namespace semloc {
namespace {

TEST(CounterRandom, MixBitsIsSplitMix64) {
  // SplitMix64 seeded with 0: its first output is the mix of the first state.
  EXPECT_EQ(MixBits(0 + kMixIncrement), 0xE220A8397B1DCDAFULL);
}

TEST(CounterRandom, StandardNormalAtIsAFunctionOfTheKey) {
  EXPECT_EQ(StandardNormalAt(42), StandardNormalAt(42));
  EXPECT_NE(StandardNormalAt(42), StandardNormalAt(43));
}

TEST(CounterRandom, StandardNormalAtHasUnitMomentsOverConsecutiveKeys) {
  const int n = 200000;
  double sum = 0, sum2 = 0, within1 = 0;
  for (int k = 0; k < n; ++k) {
    const double x = StandardNormalAt(static_cast<uint64_t>(k));
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    within1 += std::abs(x) <= 1;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0, 0.01);  // 4.5 standard errors
  EXPECT_NEAR(var, 1, 0.015);
  EXPECT_NEAR(within1 / n, 0.6827, 0.005);
}

}  // namespace
}  // namespace semloc
