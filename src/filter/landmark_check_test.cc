#include "filter/landmark_check.h"

#include <gtest/gtest.h>

#include <numbers>
#include <string>

namespace semloc::filter {
namespace {

// A corridor 20 m long (free space |y| <= 1, walls at y = +-1.5) with one
// landmark of each kind of placement: da_ok on the north wall; da_mid in
// mid-corridor (a doorplate off every wall); tube_in_wall, a free-standing
// tube on the wall line; da_high at 2.5 m (doorplates hang at 1.2-1.8 m, but
// the camera sees it from beyond 4.7 m); db_ceiling at 9 m, above every
// line of sight the vertical field of view allows.
map::Map Corridor() {
  map::Map m;
  m.name = "corridor";
  m.min = {-1, -3};
  m.max = {21, 3};
  m.symbols = map::DefaultSymbols();
  m.nodes = {{"n0", 0, 0}, {"n1", 20, 0}};
  m.edges = {{0, 1, 2.0}};
  m.walls = {{{0, 1.5}, {20, 1.5}, "w0"}, {{0, -1.5}, {20, -1.5}, "w1"}};
  auto add = [&](const std::string& id, const std::string& cls, double x, double y, double z,
                 double facing) {
    map::Landmark l;
    l.id = id, l.cls = cls, l.x = x, l.y = y, l.z = z, l.facing = facing;
    l.width = 0.3, l.height = 0.15;
    m.landmarks.push_back(l);
  };
  constexpr double kSouth = -std::numbers::pi / 2;
  add("da_ok", "doorplate_a", 4, 1.5, 1.5, kSouth);
  add("da_mid", "doorplate_a", 8, 0, 1.5, kSouth);
  add("da_high", "doorplate_a", 12, 1.5, 2.5, kSouth);
  add("db_ceiling", "doorplate_b", 16, 1.5, 9.0, kSouth);
  map::Landmark tube;
  tube.id = "tube_in_wall", tube.cls = "tube_6", tube.x = 18, tube.y = -1.5, tube.z = 0.3;
  tube.has_facing = false, tube.width = 0.1, tube.height = 0.3;
  m.landmarks.push_back(tube);
  m.BuildIndex();
  return m;
}

PlausibilityFilter::Options RulesOfTheTree() {
  PlausibilityFilter::Options o;
  o.rules_dir = std::string(SEMLOC_SOURCE_DIR) + "/rules";
  return o;
}

TEST(RejectedLandmarksTest, NamesEveryLandmarkTheRulesWouldNeverAccept) {
  map::Map m = Corridor();
  PlausibilityFilter filter(m, RulesOfTheTree());
  std::vector<LandmarkRejection> found = RejectedLandmarks(m, filter);
  ASSERT_EQ(found.size(), 4u);
  EXPECT_EQ(found[0].landmark_id, "da_mid");
  EXPECT_EQ(found[0].reason.rfind("not on a wall:", 0), 0u) << found[0].reason;
  EXPECT_EQ(found[1].landmark_id, "da_high");
  EXPECT_EQ(found[1].reason.rfind("floating:", 0), 0u) << found[1].reason;
  ASSERT_TRUE(found[1].viewpoint.has_value());
  EXPECT_GT(std::hypot(found[1].viewpoint->x - 12, found[1].viewpoint->y - 1.5), 4.7);
  EXPECT_EQ(found[2].landmark_id, "db_ceiling");
  EXPECT_FALSE(found[2].viewpoint.has_value());
  EXPECT_NE(Describe(found[2]).find("visible from no pose of the free space"), std::string::npos);
  EXPECT_EQ(found[3].landmark_id, "tube_in_wall");
  EXPECT_EQ(found[3].reason.rfind("inside a wall:", 0), 0u) << found[3].reason;
  EXPECT_NE(Describe(found[3]).find("landmark tube_in_wall (tube_6): the plausibility rules"),
            std::string::npos)
      << Describe(found[3]);
}

// The shipped maps are placed as their classes require.
TEST(RejectedLandmarksTest, TheShippedMapsHaveNone) {
  for (const char* name : {"paper_corridor.json", "office_t.json", "mrclam_semantic.json"}) {
    map::Map m = map::LoadMap(std::string(SEMLOC_SOURCE_DIR) + "/data/maps/" + name);
    PlausibilityFilter filter(m, RulesOfTheTree());
    std::vector<LandmarkRejection> found = RejectedLandmarks(m, filter);
    for (const LandmarkRejection& r : found) ADD_FAILURE() << name << ": " << Describe(r);
  }
}

}  // namespace
}  // namespace semloc::filter
