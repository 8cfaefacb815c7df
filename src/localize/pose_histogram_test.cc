#include "localize/pose_histogram.h"

#include <gtest/gtest.h>

#include <cmath>

#include "localize/particle_filter.h"

namespace semloc::localize {
namespace {

TEST(PoseHistogram, KeysSeparatePositionAndHeadingBins) {
  PoseBins bins;  // 0.5 m, 10 degrees
  EXPECT_EQ(PoseBinKey({0.1, 0.1, 0.0}, bins), PoseBinKey({0.4, 0.2, 0.05}, bins));
  EXPECT_NE(PoseBinKey({0.1, 0.1, 0.0}, bins), PoseBinKey({0.6, 0.1, 0.0}, bins));
  EXPECT_NE(PoseBinKey({0.1, 0.1, 0.0}, bins), PoseBinKey({0.1, 0.1, 0.2}, bins));
  // The xy part of a key is shared by every heading at that position.
  EXPECT_EQ(PoseBinKey({0.1, 0.1, 1.0}, bins) & ~PoseThetaKey(1.0, bins),
            PoseXYKey({0.1, 0.1}, bins));
}

TEST(PoseHistogram, EntropyOfBinWeights) {
  PoseBins bins;
  // Two particles in one bin, two in another: p = 0.5 / 0.5 -> log 2.
  std::vector<Particle> ps = {
      {{0.1, 0.1, 0}, 0.25}, {{0.2, 0.2, 0}, 0.25}, {{3.1, 0.1, 0}, 0.25}, {{3.2, 0.2, 0}, 0.25}};
  EXPECT_NEAR(HistogramEntropy(ps, bins), std::log(2.0), 1e-15);
  // Weights need not sum to 1: the same shares give the same entropy.
  for (Particle& p : ps) p.weight *= 8;
  EXPECT_NEAR(HistogramEntropy(ps, bins), std::log(2.0), 1e-15);
  // One bin: no uncertainty; an empty or all-zero set: 0.
  ps.resize(2);
  EXPECT_DOUBLE_EQ(HistogramEntropy(ps, bins), 0.0);
  for (Particle& p : ps) p.weight = 0;
  EXPECT_DOUBLE_EQ(HistogramEntropy(ps, bins), 0.0);
  EXPECT_DOUBLE_EQ(HistogramEntropy(std::span<const Particle>{}, bins), 0.0);
}

}  // namespace
}  // namespace semloc::localize
