#include "common/geometry.h"

#include <gtest/gtest.h>

namespace semloc {
namespace {

TEST(Geometry, NormalizeAngle) {
  EXPECT_NEAR(NormalizeAngle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(AngleDiff(0.1, -0.1), 0.2, 1e-12);
  EXPECT_NEAR(AngleDiff(3.1, -3.1), 6.2 - 2 * std::numbers::pi, 1e-12);
}

TEST(Geometry, BearingIsLeftPositive) {
  Pose2 pose{0, 0, std::numbers::pi / 2};  // facing +y
  EXPECT_NEAR(BearingTo(pose, {-1, 1}), std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(BearingTo(pose, {1, 1}), -std::numbers::pi / 4, 1e-12);
}

TEST(Geometry, SegmentsIntersect) {
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_FALSE(SegmentsIntersect({0, 0}, {1, 1}, {2, 0}, {3, -1}));
  EXPECT_TRUE(SegmentsIntersect({0, 0}, {2, 0}, {1, 0}, {1, 5}));   // touching
  EXPECT_FALSE(SegmentsIntersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));  // collinear apart
}

TEST(Geometry, PointSegmentDistance) {
  EXPECT_NEAR(PointSegmentDistance({1, 1}, {0, 0}, {2, 0}), 1.0, 1e-12);
  EXPECT_NEAR(PointSegmentDistance({3, 0}, {0, 0}, {2, 0}), 1.0, 1e-12);
}

}  // namespace
}  // namespace semloc
