#include "localize/measurement_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>
#include <string>

#include "common/error.h"
#include "localize/synthetic.h"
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
  // Observed r~ = 2.0: p(s^r) = (0.158655, 0.841313, 3.17e-5) (eq 6 as the
  // Gaussian's mass in each threshold bin, see the context tests). Pose
  // (0,0,0) predicts near (1): E f_c = 0.158655 e^-1 + 0.841313 + 3.17e-5 e^-1
  // = 0.899691. Observed w~ = 0: p(front) = 1 / (1 + 2 e^-13.708) =
  // 0.9999978, E f_c(front) = 0.9999986. Visible: eq 9 = 1. Recognition 0.9.
  // w = z_rand + 0.9 * 1 * 0.899691 * 0.9999986 = 0.05 + 0.809721 = 0.859721.
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.859721, 1e-5);
  // Pose (1.2, 0, 0): range 0.8 predicts nearby (0): E f_c = 0.158655 +
  // 0.841313 e^-1 = 0.468158; w = 0.05 + 0.9 * 0.468158 * 0.9999986 = 0.471341.
  EXPECT_NEAR(model.Likelihood({1.2, 0, 0}), 0.471341, 1e-5);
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
  // P(right) = Phi(2.4498) = 0.992853; band sigma 0.4, masses of N(1.0,
  // 0.4^2) in the bands [0, 1.5), [1.5, 4.0), [4.0, inf): (0.894350,
  // 0.105650, ~0) -> p(right_nearby) = 0.887958, p(right_near) = 0.104895,
  // p(left_nearby) = 0.006392, p(left_near) = 0.000755. E f_c at
  // right_nearby (3) = 0.928912, at left_nearby (2) = 0.335252. Distance term
  // at r = 2.0616: E f_c(near) = 0.91553; bearing E f_c(front) at w~ =
  // 0.244979: 0.996378. From these rounded factors (to 1e-4):
  // Pose 1: (0.05 + 0.9 * 0.91553 * 0.996378 * 0.928912)^2 = 0.66037.
  // Pose 2: (0.05 + 0.9 * 0.91553 * 0.996378 * 0.335252)^2 = 0.10578.
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.660323, 1e-5);
  EXPECT_NEAR(model.Likelihood({4, 0, std::numbers::pi}), 0.105774, 1e-5);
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
  EXPECT_NEAR(model.Likelihood({0, 0, 0}), 0.859721, 1e-5);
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

// ---------------------------------------------------------------------------
// The models' hot paths (cell caches, squared and tangent tests, candidate
// grouping, per-frame tables, pair tables) against a straightforward
// evaluation of the equations: every landmark of the map, atan2 bearings,
// SymbolModel's named symbol functions, Map::Visible. Equal to 1e-12 on
// random poses, so an optimisation that changes a result fails here.

struct ReferenceDetection {
  int index = 0;  // in the frame
  std::string cls;
  double score = 1, range = 0, bearing = 0;
};

std::vector<ReferenceDetection> ReferenceMatched(const map::Map& m,
                                                 const std::vector<log::Detection>& dets) {
  std::vector<ReferenceDetection> out;
  for (const log::Detection& d : dets) {
    bool known = false;
    for (const map::Landmark& l : m.landmarks) known |= l.cls == d.label;
    if (known)
      out.push_back({static_cast<int>(out.size()), d.label, std::clamp(d.score, 0.0, 1.0), d.range,
                     d.bearing});
  }
  return out;
}

// A landmark the camera could have produced a detection of: within max
// range and inside the field of view widened by 3 sigma_omega.
bool ReferenceCandidate(const map::Map& m, const Pose2& pose, const map::Landmark& l) {
  double r = std::hypot(l.x - pose.x, l.y - pose.y);
  double cone_half = m.camera.fov / 2 + 3 * m.symbols.sigma_omega;
  return r <= m.camera.max_range &&
         (cone_half >= std::numbers::pi || std::abs(BearingTo(pose, {l.x, l.y})) <= cone_half);
}

// Negative information: landmarks of unreported classes that are candidates
// and Map::Visible.
double ReferenceMissFactor(const map::Map& m, const std::vector<ReferenceDetection>& dets,
                           const Pose2& pose, const MeasurementOptions& o) {
  if (!o.negative_information || !m.camera.KnowsDetectionProbability()) return 1;
  double factor = 1;
  for (size_t i = 0; i < m.landmarks.size(); ++i) {
    const map::Landmark& l = m.landmarks[i];
    bool reported = false;
    for (const ReferenceDetection& d : dets) reported |= d.cls == l.cls;
    if (reported || !ReferenceCandidate(m, pose, l) || !m.Visible(pose, static_cast<int>(i)))
      continue;
    double p = m.camera.DetectionProbability(std::hypot(l.x - pose.x, l.y - pose.y));
    factor *= o.miss_floor + (1 - o.miss_floor) * (1 - p);
  }
  return factor;
}

// Eq 13 with eqs 5-10 as the ContextualModel header states them.
// The outlier floors as the header states them, written out independently:
// the options' z_rand, else from the camera's false_positive_rate lambda
// spread over (class, distance symbol, bearing sector in view), else 0.05.
double ReferenceClasses(const map::Map& m) {
  std::set<std::string> classes;
  for (const map::Landmark& l : m.landmarks) classes.insert(l.cls);
  return static_cast<double>(classes.size());
}
// sum_s exp(-(s - p)^2) over `symbols` ordinal symbols, averaged over p.
double ReferenceOrdinalNormaliser(int symbols) {
  double z = 0;
  for (int p = 0; p < symbols; ++p)
    for (int s = 0; s < symbols; ++s) z += std::exp(-(s - p) * (s - p)) / symbols;
  return z;
}
// The floor of each of a frame's `matched` detections.
double ReferenceContextualFloor(const map::Map& m, const MeasurementOptions& o, int matched = 1) {
  if (o.z_rand) return *o.z_rand;
  if (!m.camera.KnowsFalsePositiveRate()) return 0.05;
  const int nd = static_cast<int>(m.symbols.distance.size());
  const double z_d = ReferenceOrdinalNormaliser(nd);
  double z_b = 0;  // the circular sum over the 8 sectors
  for (int k = 0; k < 8; ++k) {
    int d = std::min(k, 8 - k);
    z_b += std::exp(-d * d);
  }
  int sectors = 0;  // sectors whose pi/4 span meets [-fov/2, fov/2]
  for (int k = -3; k <= 4; ++k)
    if (std::abs(k) * std::numbers::pi / 4 - std::numbers::pi / 8 < m.camera.fov / 2) ++sectors;
  const double single = std::min(
      1.0, m.camera.false_positive_rate / ReferenceClasses(m) * z_d * z_b / (nd * sectors));
  // Uniform relations (6 symbols) to each of the other detections.
  return std::min(1.0, single * std::pow(ReferenceOrdinalNormaliser(6) / 6, matched - 1));
}
double ReferenceMetricFloor(const map::Map& m, const MeasurementOptions& o, double range) {
  if (o.z_rand) return *o.z_rand;
  if (!m.camera.KnowsFalsePositiveRate()) return 0.05;
  double sigma_r = m.symbols.sigma_r0 + m.symbols.sigma_r_per_m * range;
  double clutter_density = m.camera.false_positive_rate / ReferenceClasses(m) /
                           ((m.camera.max_range - m.camera.min_range) * m.camera.fov);
  return std::min(1.0, clutter_density * 2 * std::numbers::pi * sigma_r * m.symbols.sigma_omega);
}

LikelihoodTerms ReferenceContextual(const map::Map& m, const std::vector<log::Detection>& frame,
                                    const Pose2& pose, const MeasurementOptions& o) {
  context::SymbolModel symbols(m.symbols);
  std::vector<ReferenceDetection> dets = ReferenceMatched(m, frame);
  LikelihoodTerms t;
  t.negative = ReferenceMissFactor(m, dets, pose, o);
  if (dets.empty()) return t;
  auto candidates_of = [&](const std::string& cls) {
    std::vector<int> out;
    for (size_t i = 0; i < m.landmarks.size(); ++i)
      if (m.landmarks[i].cls == cls && ReferenceCandidate(m, pose, m.landmarks[i]))
        out.push_back(static_cast<int>(i));
    return out;
  };
  auto bearing_of = [&](int i) { return BearingTo(pose, {m.landmarks[i].x, m.landmarks[i].y}); };
  for (const ReferenceDetection& d : dets) {
    std::vector<double> pr = symbols.DistanceLikelihood(d.range);
    auto pw = symbols.BearingLikelihood(d.bearing);
    double context = 0;
    bool visible = false;
    for (int a : candidates_of(d.cls)) {
      const map::Landmark& la = m.landmarks[a];
      visible |= m.Visible(pose, a);
      double term = context::ExpectedOrdinalAgreement(
                        pr, symbols.DistanceSymbol(std::hypot(la.x - pose.x, la.y - pose.y))) *
                    context::ExpectedCircularAgreement(
                        pw, context::SymbolModel::BearingSector(bearing_of(a)));
      for (const ReferenceDetection& e : dets) {
        if (e.index == d.index) continue;
        auto pz = symbols.RelationLikelihood(
            e.bearing - d.bearing,
            context::DetectionDistance(d.range, d.bearing, e.range, e.bearing));
        double best = -1;
        for (int b : candidates_of(e.cls)) {
          if (b == a) continue;
          const map::Landmark& lb = m.landmarks[b];
          int s = symbols.RelationSymbol(bearing_of(b) - bearing_of(a),
                                         std::hypot(la.x - lb.x, la.y - lb.y));
          best = std::max(best, context::ExpectedOrdinalAgreement(pz, s));
        }
        if (best >= 0) term *= best;
      }
      context += term;
    }
    double object = visible ? 1.0 : std::exp(-1.0);
    t.detections *= ReferenceContextualFloor(m, o, static_cast<int>(dets.size())) +
                    d.score * object * std::min(context, 1.0);
  }
  return t;
}

// The metric baseline as its header states it.
LikelihoodTerms ReferenceMetric(const map::Map& m, const std::vector<log::Detection>& frame,
                                const Pose2& pose, const MeasurementOptions& o) {
  std::vector<ReferenceDetection> dets = ReferenceMatched(m, frame);
  LikelihoodTerms t;
  t.negative = ReferenceMissFactor(m, dets, pose, o);
  for (const ReferenceDetection& d : dets) {
    double sigma_r = m.symbols.sigma_r0 + m.symbols.sigma_r_per_m * d.range;
    double sum = 0;
    for (const map::Landmark& l : m.landmarks) {
      if (l.cls != d.cls || !ReferenceCandidate(m, pose, l)) continue;
      double er = (d.range - std::hypot(l.x - pose.x, l.y - pose.y)) / sigma_r;
      double ew = AngleDiff(d.bearing, BearingTo(pose, {l.x, l.y})) / m.symbols.sigma_omega;
      sum += std::exp(-0.5 * (er * er + ew * ew));
    }
    t.detections *= ReferenceMetricFloor(m, o, d.range) + d.score * std::min(sum, 1.0);
  }
  return t;
}

// A frame as a robot at `truth` would see it: every landmark Map::Visible,
// with noisy range and bearing, plus one label the map does not know.
std::vector<log::Detection> FrameFrom(const map::Map& m, const Pose2& truth, std::mt19937_64& rng,
                                      size_t max_detections) {
  std::normal_distribution<double> range_noise(0, 0.2), bearing_noise(0, 0.05);
  std::uniform_real_distribution<double> score(0.5, 1.0);
  std::vector<log::Detection> dets;
  for (int i : m.VisibleLandmarks(truth)) {
    if (dets.size() >= max_detections) break;
    const map::Landmark& l = m.landmarks[i];
    dets.push_back(Det(l.cls, std::hypot(l.x - truth.x, l.y - truth.y) + range_noise(rng),
                       BearingTo(truth, {l.x, l.y}) + bearing_noise(rng), score(rng)));
  }
  dets.push_back(Det("not_in_the_map", 2.0, 0.1));
  return dets;
}

// Compares both models with the references on `frames` frames of `m`, 400
// poses each: half around the frame's true pose (where the terms are large),
// half uniform over the map. Returns how many poses had a context term
// above the outlier floor, so a caller can check the comparison had teeth.
int CompareWithReference(const map::Map& m, int frames, uint64_t seed,
                         const MeasurementOptions& o = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(m.min.x, m.max.x), uy(m.min.y, m.max.y),
      ut(-std::numbers::pi, std::numbers::pi);
  std::normal_distribution<double> near_xy(0, 0.6), near_theta(0, 0.3);
  ContextualModel contextual(m, o);
  MetricModel metric(m, o);
  int informative = 0;
  for (int f = 0; f < frames; ++f) {
    Pose2 truth{ux(rng), uy(rng), ut(rng)};
    std::vector<log::Detection> dets = FrameFrom(m, truth, rng, 3 + f % 8);
    contextual.BeginFrame(dets);
    metric.BeginFrame(dets);
    for (int k = 0; k < 400; ++k) {
      Pose2 pose = k % 2 ? Pose2{ux(rng), uy(rng), ut(rng)}
                         : Pose2{truth.x + near_xy(rng), truth.y + near_xy(rng),
                                 NormalizeAngle(truth.theta + near_theta(rng))};
      for (bool is_contextual : {true, false}) {
        LikelihoodTerms want = is_contextual ? ReferenceContextual(m, dets, pose, o)
                                             : ReferenceMetric(m, dets, pose, o);
        LandmarkModel& model = is_contextual ? static_cast<LandmarkModel&>(contextual) : metric;
        LikelihoodTerms got = model.Terms(pose);
        const char* name = is_contextual ? "contextual" : "metric";
        EXPECT_NEAR(got.detections, want.detections, 1e-12 * want.detections)
            << name << " frame " << f << " pose " << k << " (" << pose.x << ", " << pose.y << ", "
            << pose.theta << ")";
        EXPECT_NEAR(got.negative, want.negative, 1e-12 * want.negative) << name << " frame " << f;
        EXPECT_EQ(model.Likelihood(pose), got.detections * got.negative) << name;
        // The frame's last detection is unmatched: the floor is z_rand^matched.
        const int matched = static_cast<int>(dets.size()) - 1;  // the last is unmatched
        if (is_contextual &&
            want.detections > 2 * std::pow(ReferenceContextualFloor(m, o, matched), matched))
          ++informative;
      }
    }
  }
  return informative;
}

TEST(ReferenceComparisonTest, ModelsEqualTheEquationsOnTheCorridorMapWithWalls) {
  map::Map m = map::LoadMap(semloc::testing::SourcePath("data/maps/paper_corridor.json"));
  ASSERT_FALSE(m.walls.empty());
  EXPECT_GT(CompareWithReference(m, 12, 1), 200);
  EXPECT_GT(CompareWithReference(CameraKnowsPDetect(m, 0.95, 0.6), 12, 2), 200);
}

map::Map CameraKnowsFalsePositiveRate(map::Map m, double rate) {
  m.camera.false_positive_rate = rate;
  return m;
}

TEST(ReferenceComparisonTest, ModelsEqualTheEquationsWithTheFloorTheCameraImplies) {
  map::Map m = map::LoadMap(semloc::testing::SourcePath("data/maps/paper_corridor.json"));
  for (double rate : {0.02, 0.3}) {
    map::Map clutter = CameraKnowsFalsePositiveRate(m, rate);
    EXPECT_GT(CompareWithReference(clutter, 12, 1), 200) << rate;
    EXPECT_GT(CompareWithReference(CameraKnowsPDetect(clutter, 0.9, 0.5), 12, 2), 200) << rate;
  }
  map::Map mrclam = map::LoadMap(semloc::testing::SourcePath("data/maps/mrclam.json"));
  EXPECT_GT(CompareWithReference(CameraKnowsFalsePositiveRate(mrclam, 0.1), 8, 7), 200);
}

TEST(OutlierFloorTest, PaperCorridorsCameraGivesTheDocumentedFloor) {
  // docs/localizer.md: lambda 0.048, 5 classes, 3 distance symbols, 3 sectors.
  map::Map m = map::LoadMap(semloc::testing::SourcePath("data/maps/paper_corridor.json"));
  OutlierFloor floor = DescribeOutlierFloor("contextual", m, {});
  EXPECT_STREQ(floor.source, "map");
  EXPECT_NEAR(floor.z_rand, 0.00284, 0.000005);
  // A rate so high that clutter explains anything: the floor stops at 1.
  EXPECT_EQ(DescribeOutlierFloor("contextual", CameraKnowsFalsePositiveRate(m, 50), {}).z_rand, 1);
}

TEST(OutlierFloorTest, TheOptionOverridesTheCameraWhoseRateOverridesTheDefault) {
  map::Map m = map::LoadMap(semloc::testing::SourcePath("data/maps/paper_corridor.json"));
  m.camera.false_positive_rate = -1;
  OutlierFloor plain = DescribeOutlierFloor("contextual", m, {});
  EXPECT_EQ(plain.z_rand, kDefaultZRand);
  EXPECT_STREQ(plain.source, "default");
  map::Map clutter = CameraKnowsFalsePositiveRate(m, 0.06);
  OutlierFloor from_map = DescribeOutlierFloor("contextual", clutter, {});
  EXPECT_STREQ(from_map.source, "map");
  EXPECT_DOUBLE_EQ(from_map.z_rand, ReferenceContextualFloor(clutter, {}));
  // Proportional to the rate: twice the clutter, twice the floor.
  EXPECT_DOUBLE_EQ(
      DescribeOutlierFloor("contextual", CameraKnowsFalsePositiveRate(m, 0.12), {}).z_rand,
      2 * from_map.z_rand);
  MeasurementOptions set;
  set.z_rand = 0.2;
  OutlierFloor option = DescribeOutlierFloor("contextual", clutter, set);
  EXPECT_EQ(option.z_rand, 0.2);
  EXPECT_STREQ(option.source, "option");
  // The metric floor depends on the detection's range: no single value.
  OutlierFloor metric = DescribeOutlierFloor("metric", clutter, {});
  EXPECT_TRUE(std::isnan(metric.z_rand));
  EXPECT_STREQ(metric.source, "map");
  EXPECT_EQ(DescribeOutlierFloor("metric", clutter, set).z_rand, 0.2);
  set.z_rand = 0.0;
  EXPECT_THROW(ContextualModel(clutter, set), Error);
}

TEST(ReferenceComparisonTest, ModelsEqualTheEquationsOnSemanticAndIdentityMrclamMaps) {
  for (const char* file : {"data/maps/mrclam_semantic.json", "data/maps/mrclam.json"}) {
    map::Map m = map::LoadMap(semloc::testing::SourcePath(file));
    EXPECT_GT(CompareWithReference(m, 10, 3), 200) << file;
    EXPECT_GT(CompareWithReference(CameraKnowsPDetect(m, 0.95, 0.6), 10, 4), 200) << file;
  }
}

TEST(ReferenceComparisonTest, ModelsEqualTheEquationsOnADenseArenaOfLookAlikes) {
  // 60 landmarks of 4 classes in 10 x 8 m: many same-class candidates per
  // detection (eq 10's sum over a and max over b), a wide camera.
  ArenaSpec spec;
  spec.landmarks = 60;
  spec.classes = 4;
  map::Map m = MakeArena(spec);
  m.camera.fov = 2.0;
  EXPECT_GT(CompareWithReference(m, 10, 5), 200);
  MeasurementOptions uncached;
  uncached.cache_sight = false;
  uncached.cache_cell = 0.37;
  EXPECT_GT(CompareWithReference(CameraKnowsPDetect(m), 10, 6, uncached), 200);
}

}  // namespace
}  // namespace semloc::localize
