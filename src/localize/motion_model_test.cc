#include "localize/motion_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace semloc::localize {
namespace {

TEST(MotionModelTest, NoiselessModelAppliesTheIncrement) {
  std::mt19937_64 rng(1);
  OdometryNoise none{0, 0, 0, 0};
  // From (1, 2, pi/2), forward 1 m and left 0 m then turn 0.3:
  // rot1 = 0, trans = 1, rot2 = 0.3 -> (1, 3, pi/2 + 0.3).
  Pose2 p = SampleOdometry({1, 2, std::numbers::pi / 2}, {1, 0, 0.3}, none, rng);
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 3.0, 1e-12);
  EXPECT_NEAR(p.theta, std::numbers::pi / 2 + 0.3, 1e-12);
  // A sideways increment: rot1 = pi/2, trans 2, rot2 = -pi/2.
  p = SampleOdometry({0, 0, 0}, {0, 2, 0}, none, rng);
  EXPECT_NEAR(p.x, 0.0, 1e-12);
  EXPECT_NEAR(p.y, 2.0, 1e-12);
  EXPECT_NEAR(p.theta, 0.0, 1e-12);
}

TEST(MotionModelTest, NoiseSpreadFollowsAlphas) {
  std::mt19937_64 rng(3);
  OdometryNoise noise{0.0, 0.0, 0.04, 0.0};  // translation only: sd = 0.2 * trans
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    Pose2 p = SampleOdometry({0, 0, 0}, {1, 0, 0}, noise, rng);
    ASSERT_NEAR(p.y, 0.0, 1e-12);
    sum += p.x;
    sum2 += p.x * p.x;
  }
  double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(sd, 0.2, 0.01);
}

TEST(MotionModelTest, BackwardMotionIsNotAHalfTurnOfNoise) {
  std::mt19937_64 rng(4);
  OdometryNoise noise{0.1, 0.0, 0.0, 0.0};
  // Reversing 0.5 m: rot1 = pi but the noise uses min(|rot|, pi - |rot|) = 0,
  // so the sample is exact.
  Pose2 p = SampleOdometry({0, 0, 0}, {-0.5, 0, 0}, noise, rng);
  EXPECT_NEAR(p.x, -0.5, 1e-9);
  EXPECT_NEAR(std::abs(p.y), 0.0, 1e-9);
  EXPECT_NEAR(NormalizeAngle(p.theta), 0.0, 1e-9);
}

// A turn on the spot gets rotation noise in proportion to its size (sd =
// sqrt(alpha1) |angle|): the fold that keeps reversing exact made a half turn
// exact and a 135-degree turn as noisy as a 45-degree one.
TEST(MotionModelTest, TurnsOnTheSpotAreNoisyInProportionToTheirSize) {
  OdometryNoise noise{0.04, 0.0, 0.0, 0.0};  // sd = 0.2 x the angle
  for (double angle :
       {std::numbers::pi / 4, std::numbers::pi / 2, 3 * std::numbers::pi / 4, std::numbers::pi}) {
    OdometryStep step = MakeOdometryStep({0, 0, angle}, noise);
    EXPECT_NEAR(step.sd_rot1 * step.sd_rot1 + step.sd_rot2 * step.sd_rot2, 0.04 * angle * angle,
                1e-12)
        << angle;
    std::mt19937_64 rng(5);
    double sum2 = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      double e = AngleDiff(SampleOdometry({0, 0, 0}, {0, 0, angle}, noise, rng).theta, angle);
      sum2 += e * e;
    }
    EXPECT_NEAR(std::sqrt(sum2 / n), 0.2 * angle, 0.02 * angle) << angle;
  }
}

}  // namespace
}  // namespace semloc::localize
