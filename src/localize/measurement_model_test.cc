#include "localize/measurement_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/error.h"
#include "support/process.h"

namespace semloc::localize {
namespace {

// A map with default symbols (nearby < 1.5 m <= near < 4 m <= far,
// references 1.0 / 2.5 / 6.0 m, sigma_r = 0.3 + 0.1 r, sigma_omega = 0.15,
// sigma_zeta = 0.2), default camera (fov 1.05 rad, 0.3..8 m), no walls.
map::Map TestMap(std::vector<std::pair<std::string, Vec2>> landmarks) {
  map::Map m;
  m.symbols = map::DefaultSymbols();
  m.min = {-10, -10};
  m.max = {10, 10};
  for (size_t i = 0; i < landmarks.size(); ++i) {
    map::Landmark l;
    l.id = "L" + std::to_string(i);
    l.cls = landmarks[i].first;
    l.x = landmarks[i].second.x;
    l.y = landmarks[i].second.y;
    l.z = m.camera.mount_height;  // level with the camera
    l.has_facing = false;
    m.landmarks.push_back(l);
  }
  m.BuildIndex();
  return m;
}

log::Detection Det(const std::string& label, double range, double bearing, double score = 0.9) {
  log::Detection d;
  d.id = "d";
  d.label = label;
  d.score = score;
  d.range = range;
  d.bearing = bearing;
  return d;
}

TEST(ContextualModelTest, SingleDetectionMatchesEq13ByHand) {
  map::Map m = TestMap({{"tube", {2, 0}}});
  ContextualModel model(m);
  std::vector<log::Detection> dets = {Det("tube", 2.0, 0.0)};
  ASSERT_EQ(model.BeginFrame(dets), 1);
  // Observed r~ = 2.0: p(s^r) = (0.182426, 0.817574, ~0) (eq 6, see the
  // context tests). Pose (0,0,0) predicts near (1): E f_c = 0.182426 e^-1 +
  // 0.817574 = 0.884685. Observed w~ = 0: p(front) = 1 / (1 + 2 e^-13.708) =
  // 0.9999978, E f_c(front) = 0.9999986. Visible: eq 9 = 1. Recognition 0.9.
  // w = z_rand + 0.9 * 1 * 0.884685 * 0.9999986 = 0.05 + 0.796215 = 0.846215.
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.846215, 1e-5);
  // Pose (1.2, 0, 0): range 0.8 predicts nearby (0): E f_c = 0.182426 +
  // 0.817574 e^-1 = 0.483194; w = 0.05 + 0.9 * 0.483194 * 0.9999986 = 0.484874.
  EXPECT_NEAR(model.Likelihood({1.2, 0, 0}), 0.484874, 1e-5);
  // Facing away: predicted rear (4), E f_c(bearing) ~ 0, not visible
  // (exp(-1)): only the outlier floor remains.
  EXPECT_NEAR(model.Likelihood({0, 0, std::numbers::pi}), 0.05, 1e-6);
}

TEST(ContextualModelTest, ObjectTermIsExpMinusOneWhenClassNotVisible) {
  // Landmark 2 m ahead but 0.9 rad off the axis of a 1.05 rad camera: the
  // bearing sector (left_front) is predicted, but eq 9 says "not visible".
  map::Map m = TestMap({{"tube", {2 * std::cos(0.9), 2 * std::sin(0.9)}}});
  ContextualModel model(m);
  std::vector<log::Detection> dets = {Det("tube", 2.0, std::numbers::pi / 4)};
  model.BeginFrame(dets);
  // Bearing 0.45 rad (in the 0.525 rad half fov) and 0.9 rad (outside):
  // both in sector 1 (0.393..1.178 rad).
  double visible_pose = model.Likelihood({0, 0, 0.45});
  double hidden_pose = model.Likelihood({0, 0, 0.0});
  // Both predict near + left_front; only eq 9 differs:
  // (w_hidden - 0.05) / (w_visible - 0.05) = exp(-1).
  EXPECT_NEAR((hidden_pose - 0.05) / (visible_pose - 0.05), std::exp(-1.0), 1e-9);
}

TEST(ContextualModelTest, WallBetweenHidesTheClassInEq9) {
  // A tube 3 m ahead; a wall across the sight line at x = 1.5 hides it. The
  // sight cache must see the wall from the pose's cell (it crosses the hull
  // of the cell and the tube) and give eq 9's exp(-1).
  map::Map open_map = TestMap({{"tube", {3, 0}}});
  map::Map walled = open_map;
  walled.walls.push_back({{1.5, -1}, {1.5, 1}});
  walled.BuildIndex();
  std::vector<log::Detection> dets = {Det("tube", 3.0, 0.0)};
  ContextualModel open_model(open_map), walled_model(walled);
  open_model.BeginFrame(dets);
  walled_model.BeginFrame(dets);
  double seen = open_model.Likelihood({0.2, 0.1, 0});
  double hidden = walled_model.Likelihood({0.2, 0.1, 0});
  EXPECT_NEAR((hidden - 0.05) / (seen - 0.05), std::exp(-1.0), 1e-9);
  // Beyond the wall (same cell size, other cell) the tube is seen again.
  EXPECT_NEAR(walled_model.Likelihood({2.0, 0.1, 0}), open_model.Likelihood({2.0, 0.1, 0}), 1e-12);
}

TEST(ContextualModelTest, SightCacheAgreesWithMapVisibleOnAMapWithWalls) {
  // The paper corridor: walls, wall-mounted doorplates with facings. The
  // cached line of sight must give exactly what Map::Visible gives for every
  // pose; the poses include some whose landmarks are hidden only by walls.
  map::Map m = map::LoadMap(semloc::testing::SourcePath("data/maps/paper_corridor.json"));
  MeasurementOptions cached, uncached;
  uncached.cache_sight = false;
  ContextualModel a(m, cached), b(m, uncached);
  std::vector<log::Detection> dets;
  for (size_t i = 0; i < m.landmarks.size(); i += 3)
    dets.push_back(Det(m.landmarks[i].cls, 1.0 + 0.5 * static_cast<double>(i % 5), 0.1 * (i % 4)));
  ASSERT_GT(a.BeginFrame(dets), 2);
  b.BeginFrame(dets);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(m.min.x, m.max.x), uy(m.min.y, m.max.y),
      ut(-std::numbers::pi, std::numbers::pi);
  int mismatches = 0, wall_hidden = 0, distinct = 0;
  double first = -1;
  for (int k = 0; k < 4000; ++k) {
    Pose2 pose{ux(rng), uy(rng), ut(rng)};
    double wa = a.Likelihood(pose), wb = b.Likelihood(pose);
    if (std::abs(wa - wb) > 1e-12 * wb) ++mismatches;
    if (first < 0) first = wa;
    if (wa != first) ++distinct;
    for (size_t i = 0; i < m.landmarks.size(); ++i) {
      const map::Landmark& l = m.landmarks[i];
      double r = std::hypot(l.x - pose.x, l.y - pose.y);
      bool in_view = r >= m.camera.min_range && r <= m.camera.max_range &&
                     std::abs(BearingTo(pose, {l.x, l.y})) <= m.camera.fov / 2;
      if (in_view && !m.LineOfSight(pose.position(), {l.x, l.y})) {
        ++wall_hidden;
        break;
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(wall_hidden, 100);  // the walls matter on this map
  EXPECT_GT(distinct, 1000);    // the likelihood varies over the poses
}

TEST(ContextualModelTest, RelationTermDistinguishesMirroredViews) {
  // A at (2, 0.5), B at (2, -0.5): from (0,0,0) B is right of A; from
  // (4,0,pi) B is left of A. Ranges (2.0616) and sectors (front) are the same
  // from both poses, so only eq 10's o-o term differs.
  map::Map m = TestMap({{"a", {2, 0.5}}, {"b", {2, -0.5}}});
  ContextualModel model(m);
  double r = std::hypot(2.0, 0.5), w = std::atan2(0.5, 2.0);  // 2.061553, 0.244979
  std::vector<log::Detection> dets = {Det("a", r, w), Det("b", r, -w)};
  ASSERT_EQ(model.BeginFrame(dets), 2);
  // Observed relation of b from a: zeta~ = -0.489957, d~ = 1.0:
  // P(right) = Phi(2.4498) = 0.992853; band sigma 0.4, refs 0.75/2.75/5.25:
  // (0.999915, 8.5e-5, 0) -> p(right_nearby) = 0.992769, p(left_nearby) =
  // 0.007146. E f_c at right_nearby (3) = 0.995429, at left_nearby (2) =
  // 0.372367. Distance term at r = 2.0616: E f_c(near) = 0.912174; bearing
  // E f_c(front) at w~ = 0.244979: 0.996378.
  // Pose 1: (0.05 + 0.9 * 0.912174 * 0.996378 * 0.995429)^2 = 0.746918.
  // Pose 2: (0.05 + 0.9 * 0.912174 * 0.996378 * 0.372367)^2 = 0.125734.
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.746918, 1e-5);
  EXPECT_NEAR(model.Likelihood({4, 0, std::numbers::pi}), 0.125734, 1e-5);
}

TEST(ContextualModelTest, UnknownLabelsAreUnmatchedAndNeutral) {
  map::Map m = TestMap({{"tube", {2, 0}}});
  ContextualModel model(m);
  std::vector<log::Detection> dets = {Det("robot", 2.0, 0.0), Det("unknown_barcode_7", 1, 0)};
  EXPECT_EQ(model.BeginFrame(dets), 0);
  EXPECT_EQ(model.Likelihood({0, 0, 0}), 1.0);
}

TEST(ContextualModelTest, LandmarkBeyondMaxRangeIsNoCandidate) {
  map::Map m = TestMap({{"tube", {9, 0}}});  // max range 8 m
  ContextualModel model(m);
  std::vector<log::Detection> dets = {Det("tube", 9.0, 0.0)};
  model.BeginFrame(dets);
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.05, 1e-12);
  EXPECT_GT(model.Likelihood({1.5, 0, 0}), 0.5);
}

TEST(MetricModelTest, RangeBearingGaussianByHand) {
  map::Map m = TestMap({{"tube", {2, 0}}});
  MetricModel model(m);
  std::vector<log::Detection> dets = {Det("tube", 2.0, 0.1)};
  model.BeginFrame(dets);
  // sigma_r = 0.3 + 0.1 * 2.0 = 0.5, sigma_w = 0.15.
  // Pose (0,0,0): r = 2, w = 0: exp(-0.5 (0 + (0.1/0.15)^2)) = e^-0.222222 =
  // 0.800737; w = 0.05 + 0.9 * 0.800737 = 0.770664.
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.770664, 1e-6);
  // Pose (0.5,0,0): r = 1.5: exp(-0.5 (1 + 0.444444)) = 0.485672;
  // w = 0.05 + 0.9 * 0.485672 = 0.487105.
  EXPECT_NEAR(model.Likelihood({0.5, 0, 0}), 0.487105, 1e-6);
}

TEST(MetricModelTest, MixtureOverSameClassLandmarks) {
  // Two landmarks of one class: the detection is explained by either.
  map::Map m = TestMap({{"tube", {2, 0}}, {"tube", {-2, 0}}});
  MetricModel model(m);
  std::vector<log::Detection> dets = {Det("tube", 2.0, 0.0)};
  model.BeginFrame(dets);
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.95, 1e-9);
  EXPECT_NEAR(model.Likelihood({0, 0, std::numbers::pi}), 0.95, 1e-9);
}

// Negative information (eq 9 over the whole class vector). The camera's
// detection probability falls from 0.9 at 0.3 m to 0.5 at 8 m:
// p_detect(r) = 0.9 - 0.4 (r - 0.3) / 7.7; a landmark in view and not
// reported costs miss_floor + (1 - miss_floor)(1 - p_detect(r)), floor 0.05:
//   r = 3: p = 0.759740, factor 0.05 + 0.95 * 0.240260 = 0.278247;
//   r = 5: p = 0.655844, factor 0.05 + 0.95 * 0.344156 = 0.376948.
map::Map CameraKnowsPDetect(map::Map m, double near = 0.9, double far = 0.5) {
  m.camera.p_detect_near = near;
  m.camera.p_detect_far = far;
  return m;
}

TEST(NegativeInformationTest, EmptyFrameCostsEachLandmarkInViewItsMissProbability) {
  map::Map m = CameraKnowsPDetect(TestMap({{"tube", {3, 0}}, {"box", {5, 0}}}));
  ContextualModel model(m);
  EXPECT_EQ(model.BeginFrame({}), 0);
  EXPECT_TRUE(model.informative());
  // Facing +x both are in view: 0.278247 * 0.376948 = 0.104885 (per
  // landmark; a per-class factor would give the same here, two classes).
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.104885, 1e-6);
  // From x = -4 only the tube is in view, at 7 m (the box is 9 m away,
  // beyond max range): p = 0.9 - 0.4 * 6.7 / 7.7 = 0.551948, factor
  // 0.05 + 0.95 * 0.448052 = 0.475649.
  EXPECT_NEAR(model.Likelihood({-4, 0, 0}), 0.475649, 1e-6);
  // Facing away or sideways: nothing predicted, nothing missed.
  EXPECT_DOUBLE_EQ(model.Likelihood({0, 0, std::numbers::pi}), 1.0);
  EXPECT_DOUBLE_EQ(model.Likelihood({0, 0, std::numbers::pi / 2}), 1.0);
  // The metric model applies the same factor.
  MetricModel metric(m);
  metric.BeginFrame({});
  EXPECT_TRUE(metric.informative());
  EXPECT_NEAR(metric.Likelihood({0, 0, 0}), 0.104885, 1e-6);
}

TEST(NegativeInformationTest, OnlyLandmarksOfUnreportedClassesCount) {
  // The tube is reported; the box in view is not; a second tube in view is
  // not penalised (association is a mixture: which tube was seen is open).
  map::Map m = CameraKnowsPDetect(TestMap({{"tube", {3, 0}}, {"box", {5, 0}}, {"tube", {5, 1}}}));
  std::vector<log::Detection> dets = {Det("tube", 3.0, 0.0)};
  MeasurementOptions off;
  off.negative_information = false;
  for (const char* name : {"contextual", "metric"}) {
    auto with = MakeMeasurementModel(name, m);
    auto without = MakeMeasurementModel(name, m, off);
    ASSERT_EQ(with->BeginFrame(dets), 1);
    without->BeginFrame(dets);
    LikelihoodTerms t = with->Terms({0, 0, 0});
    EXPECT_NEAR(t.negative, 0.376948, 1e-6) << name;
    EXPECT_DOUBLE_EQ(t.detections, without->Likelihood({0, 0, 0})) << name;
    EXPECT_DOUBLE_EQ(with->Likelihood({0, 0, 0}), t.detections * t.negative) << name;
    EXPECT_DOUBLE_EQ(without->Terms({0, 0, 0}).negative, 1.0) << name;
  }
}

TEST(NegativeInformationTest, PoseThatPredictsAnUnreportedLandmarkLosesWeight) {
  // Two poses explain the tube detection equally well (3 m straight ahead);
  // only the first also has the box in view, which the frame lacks.
  map::Map m = CameraKnowsPDetect(TestMap({{"tube", {3, 0}}, {"box", {5, 0}}, {"tube", {3, 6}}}));
  ContextualModel model(m);
  std::vector<log::Detection> dets = {Det("tube", 3.0, 0.0)};
  model.BeginFrame(dets);
  double sees_box = model.Likelihood({0, 0, 0});
  double no_box = model.Likelihood({0, 6, 0});
  EXPECT_NEAR(sees_box / no_box, 0.376948, 1e-6);
}

TEST(NegativeInformationTest, FloorBoundsTheFactorOfACertainDetector) {
  // p_detect = 1 everywhere: a missed landmark is impossible unless hidden
  // by something unmapped, so the factor is exactly the floor, never 0.
  map::Map m = CameraKnowsPDetect(TestMap({{"tube", {3, 0}}}), 1.0, 1.0);
  ContextualModel model(m);
  model.BeginFrame({});
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.05, 1e-12);
  MeasurementOptions o;
  o.miss_floor = 0.2;
  ContextualModel floored(m, o);
  floored.BeginFrame({});
  EXPECT_NEAR(floored.Likelihood({0, 0, 0}), 0.2, 1e-12);
  o.miss_floor = 0;
  EXPECT_THROW(ContextualModel(m, o), Error);
  o.miss_floor = 1.5;
  EXPECT_THROW(ContextualModel(m, o), Error);
}

TEST(NegativeInformationTest, FollowsMapVisibleWallsAndFacing) {
  map::Map open_map = CameraKnowsPDetect(TestMap({{"tube", {3, 0}}}));
  map::Map walled = open_map;
  walled.walls.push_back({{1.5, -1}, {1.5, 1}});
  walled.BuildIndex();
  ContextualModel open_model(open_map), walled_model(walled);
  open_model.BeginFrame({});
  walled_model.BeginFrame({});
  // r = |(2.8, -0.1)| = 2.801785: factor 0.268465.
  EXPECT_NEAR(open_model.Likelihood({0.2, 0.1, 0}), 0.268465, 1e-6);
  EXPECT_DOUBLE_EQ(walled_model.Likelihood({0.2, 0.1, 0}), 1.0);
  // A plate facing +x is seen from its front only.
  map::Map plate = open_map;
  plate.landmarks[0].has_facing = true;
  plate.landmarks[0].facing = 0;
  ContextualModel plate_model(plate);
  plate_model.BeginFrame({});
  EXPECT_DOUBLE_EQ(plate_model.Likelihood({0, 0, 0}), 1.0);  // sees its back
  EXPECT_NEAR(plate_model.Likelihood({6, 0, std::numbers::pi}), 0.278247, 1e-6);
}

TEST(NegativeInformationTest, UnknownDetectionProbabilityChangesNothing) {
  // Without p_detect in the map the box in view costs nothing: the value is
  // SingleDetectionMatchesEq13ByHand's, and an empty frame is uninformative.
  map::Map m = TestMap({{"tube", {2, 0}}, {"box", {3, 0}}});
  ASSERT_FALSE(m.camera.KnowsDetectionProbability());
  ContextualModel model(m);
  EXPECT_FALSE(model.negative_information());
  std::vector<log::Detection> dets = {Det("tube", 2.0, 0.0)};
  model.BeginFrame(dets);
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.846215, 1e-5);
  EXPECT_DOUBLE_EQ(model.Terms({0, 0, 0}).negative, 1.0);
  model.BeginFrame({});
  EXPECT_FALSE(model.informative());
  EXPECT_DOUBLE_EQ(model.Likelihood({0, 0, 0}), 1.0);
}

TEST(MeasurementModelTest, FactoryNamesModels) {
  map::Map m = TestMap({{"tube", {2, 0}}});
  EXPECT_NE(dynamic_cast<ContextualModel*>(MakeMeasurementModel("contextual", m).get()), nullptr);
  EXPECT_NE(dynamic_cast<MetricModel*>(MakeMeasurementModel("metric", m).get()), nullptr);
  EXPECT_THROW(MakeMeasurementModel("laser", m), Error);
}

}  // namespace
}  // namespace semloc::localize
