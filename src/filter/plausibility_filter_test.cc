#include "filter/plausibility_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "common/error.h"
#include "support/process.h"

namespace semloc::filter {
namespace {

// A corridor 3 m wide along +x (walls at y = +-1.5 from x = 0 to 10), a
// cross wall at x = 5 from y = -1.5 to 0.8, a doorplate da1 on the north
// wall at x = 6, a second doorplate on the south wall and the single tube_6
// at (4, 0.5). The default camera: fov 1.05 rad, 0.3..8 m, fy 525 px.
map::Map Corridor() {
  map::Map m;
  m.name = "corridor";
  m.min = {-1, -3};
  m.max = {12, 3};
  m.symbols = map::DefaultSymbols();
  m.nodes = {{"n0", 1, 0}, {"n1", 4, 0}};
  m.edges = {{0, 1, 1.0}};
  m.walls = {
      {{0, 1.5}, {10, 1.5}, "w0"}, {{0, -1.5}, {10, -1.5}, "w1"}, {{5, -1.5}, {5, 0.8}, "w2"}};
  auto plate = [](const std::string& id, double x, double y, double facing) {
    map::Landmark l;
    l.id = id, l.cls = "doorplate_a", l.x = x, l.y = y, l.z = 1.5, l.facing = facing;
    l.width = 0.3, l.height = 0.15;
    return l;
  };
  m.landmarks.push_back(plate("da1", 6, 1.5, -std::numbers::pi / 2));
  m.landmarks.push_back(plate("da2", 3, -1.5, std::numbers::pi / 2));
  map::Landmark tube;
  tube.id = "t6", tube.cls = "tube_6", tube.x = 4, tube.y = 0.5, tube.z = 0.3;
  tube.has_facing = false, tube.width = 0.1, tube.height = 0.3;
  m.landmarks.push_back(tube);
  m.BuildIndex();
  return m;
}

log::Detection Det(const std::string& id, const std::string& label, double range, double bearing,
                   double score = 0.9) {
  log::Detection d;
  d.id = id, d.label = label, d.range = range, d.bearing = bearing, d.score = score;
  return d;
}

// Range and bearing of world point (x, y) from the pose (1, 0, 0).
log::Detection At(const std::string& id, const std::string& label, double x, double y) {
  return Det(id, label, std::hypot(x - 1, y), std::atan2(y, x - 1));
}

const Pose2 kPose{1, 0, 0};

class PlausibilityFilterTest : public ::testing::Test {
 protected:
  PlausibilityFilterTest() : map_(Corridor()), filter_(map_, Options()) {}

  static PlausibilityFilter::Options Options() {
    PlausibilityFilter::Options o;
    o.rules_dir = std::string(SEMLOC_SOURCE_DIR) + "/rules";
    o.provenance = true;
    return o;
  }

  // The reason `d` is rejected for in a frame of its own ("" if accepted).
  std::string ReasonFor(const log::Detection& d, std::optional<Pose2> pose = std::nullopt) {
    log::Frame f;
    f.detections = {d};
    FilterResult r = filter_.FilterWithPose(f, pose);
    EXPECT_EQ(r.accepted.size() + r.rejected.size(), 1u);
    return r.rejected.empty() ? "" : r.rejected[0].reason;
  }

  map::Map map_;
  PlausibilityFilter filter_;
};

TEST_F(PlausibilityFilterTest, PlausibleDetectionsAreAccepted) {
  EXPECT_EQ(ReasonFor(At("a", "doorplate_a", 6, 1.5)), "");
  EXPECT_EQ(ReasonFor(At("b", "doorplate_a", 6, 1.5), kPose), "");
  EXPECT_EQ(ReasonFor(At("c", "tube_6", 4, 0.5), kPose), "");
}

TEST_F(PlausibilityFilterTest, UnknownClass) {
  std::string r = ReasonFor(Det("d1", "toaster", 3, 0));
  EXPECT_EQ(r, "unknown class: 'toaster' is not a class of the ontology");
}

TEST_F(PlausibilityFilterTest, MovingObject) {
  std::string r = ReasonFor(Det("d1", "robot", 3, 0));
  EXPECT_EQ(r, "moving object: 'robot' is a moving thing, not a landmark");
}

TEST_F(PlausibilityFilterTest, NotALandmarkAndAbsentFromMap) {
  EXPECT_EQ(ReasonFor(Det("d1", "wall", 3, 0)),
            "not a landmark: 'wall' is no kind of landmark in the ontology");
  EXPECT_EQ(ReasonFor(Det("d2", "fire_plug", 3, 0)),
            "absent from map: the map has no landmark of class 'fire_plug'");
}

TEST_F(PlausibilityFilterTest, Floating) {
  log::Detection d = At("d1", "doorplate_a", 6, 1.5);
  d.z = 3.1;
  EXPECT_EQ(ReasonFor(d), "floating: z=3.10 m outside mounting range 1.20..1.80 m of doorplate_a");
  d.z = 1.5;
  EXPECT_EQ(ReasonFor(d), "");
  d.z = 1.9;  // within the 0.2 m margin
  EXPECT_EQ(ReasonFor(d), "");
}

TEST_F(PlausibilityFilterTest, OutsideFieldOfView) {
  std::string r = ReasonFor(Det("d1", "doorplate_a", 5, 0.9));
  EXPECT_EQ(r.rfind("outside field of view: bearing 51.6 deg", 0), 0u) << r;
  EXPECT_EQ(ReasonFor(Det("d2", "doorplate_a", 5, -0.55)), "");  // within the margin
  EXPECT_NE(ReasonFor(Det("d3", "doorplate_a", 5, -3.0)), "");
}

TEST_F(PlausibilityFilterTest, RangeLimits) {
  std::string r = ReasonFor(Det("d1", "doorplate_a", 9.5, 0.1));
  EXPECT_EQ(r, "beyond maximum range: range 9.50 m > max range 8.00 m of the camera");
  EXPECT_EQ(ReasonFor(Det("d2", "doorplate_a", 7.5, 0.1)), "");
  EXPECT_EQ(ReasonFor(Det("d3", "doorplate_a", 0.1, 0.1)).rfind("below minimum range", 0), 0u);
}

TEST_F(PlausibilityFilterTest, ImpossibleSize) {
  log::Detection d = Det("d1", "doorplate_a", 5, 0.1);
  d.height_px = 60;  // 60 px at 5 m with fy 525 is 0.57 m; a doorplate is 0.15 m
  EXPECT_EQ(ReasonFor(d),
            "impossible size: 60 px at 5.00 m means 0.57 m high, but doorplate_a is 0.15 m "
            "high (tolerance x1.5)");
  d.height_px = 16;
  EXPECT_EQ(ReasonFor(d), "");
  d.height_px = 4;  // far too small
  EXPECT_NE(ReasonFor(d), "");
}

TEST_F(PlausibilityFilterTest, DuplicatesInOneFrame) {
  log::Frame f;
  f.detections = {Det("d1", "doorplate_a", 5.0, 0.29, 0.8),
                  Det("d2", "doorplate_a", 5.1, 0.30, 0.9),
                  Det("d3", "doorplate_a", 2.0, -0.3, 0.7)};
  FilterResult r = filter_.Filter(f);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].detection_id, "d1");  // the lower score goes
  EXPECT_EQ(r.rejected[0].reason.rfind("duplicate: same doorplate_a as d2", 0), 0u)
      << r.rejected[0].reason;
  ASSERT_EQ(r.accepted.size(), 2u);
  EXPECT_EQ(r.accepted[0].id, "d2");
  EXPECT_EQ(r.accepted[1].id, "d3");
}

TEST_F(PlausibilityFilterTest, EqualScoresKeepTheFirst) {
  log::Frame f;
  f.detections = {Det("x", "doorplate_a", 5.0, 0.29), Det("y", "doorplate_a", 5.0, 0.29)};
  FilterResult r = filter_.Filter(f);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].detection_id, "y");
}

TEST_F(PlausibilityFilterTest, SingleLandmarkClassSeenTwice) {
  log::Frame f;
  f.detections = {Det("d1", "tube_6", 3.0, 0.2, 0.6), Det("d2", "tube_6", 6.0, -0.3, 0.9)};
  FilterResult r = filter_.Filter(f);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].detection_id, "d1");
  EXPECT_EQ(r.rejected[0].reason,
            "duplicate: the map has a single tube_6, already detected as d2 in this frame");
  // An implausible detection does not make a plausible one its duplicate.
  f.detections = {Det("d1", "tube_6", 3.0, 0.2, 0.6), Det("d2", "tube_6", 6.0, 2.0, 0.9)};
  r = filter_.Filter(f);
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].detection_id, "d2");
}

TEST_F(PlausibilityFilterTest, InsideAWallNeedsAPose) {
  log::Detection d = At("d1", "tube_6", 4, 1.5);  // on the north wall
  EXPECT_EQ(ReasonFor(d), "");                    // no pose: cannot tell
  std::string r = ReasonFor(d, kPose);
  EXPECT_EQ(r.rfind("inside a wall: estimated position (4.00, 1.50)", 0), 0u) << r;
  // A wall-mounted class on a wall is where it belongs.
  EXPECT_EQ(ReasonFor(At("d2", "doorplate_a", 4, 1.5), kPose), "");
}

TEST_F(PlausibilityFilterTest, BehindAWall) {
  log::Detection d = Det("d1", "tube_6", 6, 0);  // (7, 0), behind the cross wall at x = 5
  EXPECT_EQ(ReasonFor(d), "");
  std::string r = ReasonFor(d, kPose);
  EXPECT_EQ(r,
            "behind a wall: the line of sight from the robot at (1.00, 0.00) to (7.00, 0.00) "
            "crosses a wall");
  // A range slightly too long for a landmark on the wall is tolerated.
  log::Detection plate = At("d2", "doorplate_a", 6, 1.5);
  plate.range += 0.3;
  EXPECT_EQ(ReasonFor(plate, kPose), "");
}

TEST_F(PlausibilityFilterTest, NotOnAWall) {
  std::string r = ReasonFor(At("d1", "doorplate_a", 4, 0), kPose);
  // The nearest wall is the cross wall at x = 5.
  EXPECT_EQ(r,
            "not on a wall: doorplate_a is wall-mounted but the nearest wall is 1.00 m from "
            "its estimated position (4.00, 0.00)");
}

TEST_F(PlausibilityFilterTest, SeveralReasonsAreSortedAndJoined) {
  log::Detection d = Det("d1", "doorplate_a", 9.5, 0.9);
  d.z = 3.1;
  std::string r = ReasonFor(d);
  EXPECT_EQ(r.rfind("beyond maximum range", 0), 0u) << r;
  EXPECT_NE(r.find("; floating: "), std::string::npos) << r;
  EXPECT_NE(r.find("; outside field of view: "), std::string::npos) << r;
}

TEST_F(PlausibilityFilterTest, FramesDoNotLeak) {
  log::Frame bad;
  bad.detections = {Det("d1", "robot", 3, 0)};
  log::Frame good;
  good.detections = {Det("d1", "doorplate_a", 5.0, 0.29)};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(filter_.Filter(bad).rejected.size(), 1u);
    FilterResult r = filter_.Filter(good);
    EXPECT_TRUE(r.rejected.empty());
    EXPECT_EQ(r.accepted.size(), 1u);
  }
}

TEST_F(PlausibilityFilterTest, PoseFromTruth) {
  PlausibilityFilter::Options o = Options();
  o.pose_from_truth = true;
  PlausibilityFilter with_truth(map_, o);
  log::Frame f;
  f.detections = {Det("d1", "tube_6", 6, 0)};
  EXPECT_EQ(with_truth.Filter(f).rejected.size(), 0u);  // no truth: no pose
  f.truth = kPose;
  EXPECT_EQ(with_truth.Filter(f).rejected.size(), 1u);
  EXPECT_EQ(filter_.Filter(f).rejected.size(), 0u);  // pose_from_truth off
}

TEST_F(PlausibilityFilterTest, ExplainPrintsTheProof) {
  log::Frame f;
  log::Detection d = At("d1", "doorplate_a", 6, 1.5);
  d.z = 3.1;
  f.detections = {d, Det("d2", "doorplate_a", 5.0, -0.29)};
  std::string proof = filter_.Explain(f, std::nullopt, "d1");
  EXPECT_NE(proof.find("rejected"), std::string::npos) << proof;
  EXPECT_NE(proof.find("floating"), std::string::npos) << proof;
  EXPECT_NE(proof.find("mounting_range"), std::string::npos) << proof;
  EXPECT_NE(proof.find("det_z"), std::string::npos) << proof;
  EXPECT_EQ(filter_.Explain(f, std::nullopt, "d2"), "");
  EXPECT_THROW(filter_.Explain(f, std::nullopt, "nope"), Error);
}

// The filter reads rejected(symbol, symbol) and fills the det relations: a
// rule set that declares them otherwise is refused at the declaration (it
// was read with the wrong layout: a crash, or other rows' text as reasons).
TEST(PlausibilityFilterRuleSet, ReshapedRelationsTheFilterReadsAreRefused) {
  map::Map m = Corridor();
  auto message = [&](const std::string& from, const std::string& to) {
    PlausibilityFilter::Options o;
    o.rules_dir = testing::EditedRules("plausibility.dl", from, to);
    try {
      PlausibilityFilter filter(m, o);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A whole rule set of its own, consistent, but with rejected's reason a
  // number; then one whose det has a number score.
  const std::string frame =
      ".include \"contextual_map.dl\"\n"
      ".decl det(id: symbol, label: symbol, score: SCORE, range: float, bearing: float)\n"
      ".decl det_seq(id: symbol, n: number)\n.decl det_z(id: symbol, z: float)\n"
      ".decl det_height_px(id: symbol, h: float)\n"
      ".decl robot_pose(x: float, y: float, theta: float)\n.decl accepted(id: symbol)\n";
  auto with = [&](const std::string& score, const std::string& rest) {
    std::string text = frame;
    text.replace(text.find("SCORE"), 5, score);
    return text + rest;
  };
  std::string reason = message("", with("float",
                                        ".decl rejected(id: symbol, reason: number)\n"
                                        "rejected(D, 7) :- det(D, _, _, _, _).\n"
                                        "accepted(D) :- det(D, _, _, _, _), !rejected(D, _).\n"));
  EXPECT_NE(reason.find("rules/plausibility.dl:8:7: relation 'rejected' is declared (symbol, "
                        "number); the plausibility filter needs rejected(symbol, symbol)"),
            std::string::npos)
      << reason;
  std::string det = message("", with("number",
                                     ".decl rejected(id: symbol, reason: symbol)\n"
                                     "accepted(D) :- det(D, _, _, _, _), !rejected(D, _).\n"));
  EXPECT_NE(det.find("plausibility.dl:2:7: relation 'det' is declared (symbol, symbol, number, "
                     "float, float); the plausibility filter needs det(symbol, symbol, float, "
                     "float, float)"),
            std::string::npos)
      << det;
}

// accepted(Det) is read, not assumed to be "not rejected": a rule set that
// tightens it drops what it leaves out, with a reason.
TEST(PlausibilityFilterRuleSet, WhatAcceptedLeavesOutIsNotPassedOn) {
  map::Map m = Corridor();
  PlausibilityFilter::Options o;
  o.rules_dir = testing::EditedRules(
      "plausibility.dl", "accepted(D) :- det(D, _, _, _, _), !has_rejection(D).",
      "accepted(D) :- det(D, _, _, _, _), !has_rejection(D), D != \"d2\".");
  PlausibilityFilter filter(m, o);
  log::Frame f;
  f.detections = {At("d1", "doorplate_a", 6, 1.5), At("d2", "tube_6", 4, 0.5)};
  FilterResult r = filter.Filter(f);
  ASSERT_EQ(r.accepted.size(), 1u);
  EXPECT_EQ(r.accepted[0].id, "d1");
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].detection_id, "d2");
  EXPECT_EQ(r.rejected[0].reason, kNotAcceptedReason);
}

}  // namespace
}  // namespace semloc::filter
