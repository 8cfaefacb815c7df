#include "contextmap/contextual_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "support/process.h"

namespace semloc::contextmap {
namespace {

std::string RulesDir() { return std::string(SEMLOC_SOURCE_DIR) + "/rules"; }

map::Landmark Tube(const std::string& id, double x, double y, double z) {
  map::Landmark l;
  l.id = id;
  l.cls = "barcode_tube";
  l.x = x, l.y = y, l.z = z;
  l.width = 0.1, l.height = 0.3;
  l.has_facing = false;
  return l;
}

// The hand map of docs/filter.md ("context.dl by hand"): two nodes 4 m apart,
// a wall hiding t3 from n0, a doorplate p4 on a wall facing south, t5 out of
// range, t6 too high for the vertical field of view.
map::Map HandMap() {
  map::Map m;
  m.name = "hand";
  m.min = {-5, -5};
  m.max = {12, 5};
  m.camera.fov = 1.6;
  m.camera.max_range = 5;
  m.camera.min_range = 0.3;
  m.camera.mount_height = 0.5;
  m.camera.vertical_fov = 1.2;
  m.symbols = map::DefaultSymbols();
  m.nodes = {{"n0", 0, 0}, {"n1", 4, 0}};
  m.edges = {{0, 1, 1.0}};
  m.walls = {{{-1.5, -1}, {-1.5, 1}, "w0"}, {{3, 2}, {5, 2}, "w1"}};
  m.landmarks.push_back(Tube("t1", 2, 0, 0.5));
  m.landmarks.push_back(Tube("t2", 0, 3.2, 0.5));
  m.landmarks.push_back(Tube("t3", -3, 0, 0.5));
  map::Landmark p4;
  p4.id = "p4";
  p4.cls = "doorplate_a";
  p4.x = 4, p4.y = 2, p4.z = 1.0;
  p4.facing = -std::numbers::pi / 2;
  p4.width = 0.3, p4.height = 0.15;
  m.landmarks.push_back(p4);
  m.landmarks.push_back(Tube("t5", 10, 0, 0.5));
  m.landmarks.push_back(Tube("t6", 4, -2, 4.0));
  m.BuildIndex();
  return m;
}

using Row = std::vector<std::string>;

std::set<Row> AsSet(const std::vector<Row>& rows) { return {rows.begin(), rows.end()}; }

TEST(ContextualMapTest, SeesMatchesTheHandComputation) {
  map::Map m = HandMap();
  auto cm = ContextualMap::Build(m, RulesDir());
  std::set<Row> expected = {
      {"n0", "front", "t1", "near", "front"},
      {"n0", "front", "p4", "far", "left_front"},
      {"n0", "left_front", "t1", "near", "right_front"},
      {"n0", "left_front", "t2", "near", "left_front"},
      {"n0", "left_front", "p4", "far", "front"},
      {"n0", "left", "t2", "near", "front"},
      {"n0", "left_rear", "t2", "near", "right_front"},
      {"n0", "right_front", "t1", "near", "left_front"},
      {"n1", "left_front", "p4", "near", "left_front"},
      {"n1", "left", "p4", "near", "front"},
      {"n1", "left_rear", "p4", "near", "right_front"},
      {"n1", "left_rear", "t1", "near", "left_front"},
      {"n1", "rear", "t1", "near", "front"},
      {"n1", "right_rear", "t1", "near", "right_front"},
  };
  EXPECT_EQ(AsSet(cm->Rows("sees")), expected);
}

TEST(ContextualMapTest, RelationsMatchTheHandComputation) {
  map::Map m = HandMap();
  auto cm = ContextualMap::Build(m, RulesDir());
  std::set<Row> expected = {
      {"n0", "front", "t1", "p4", "left_near"},      {"n0", "front", "p4", "t1", "right_near"},
      {"n0", "left_front", "t1", "t2", "left_near"}, {"n0", "left_front", "t2", "t1", "right_near"},
      {"n0", "left_front", "t1", "p4", "left_near"}, {"n0", "left_front", "p4", "t1", "right_near"},
      {"n0", "left_front", "t2", "p4", "right_far"}, {"n0", "left_front", "p4", "t2", "left_far"},
      {"n1", "left_rear", "p4", "t1", "left_near"},  {"n1", "left_rear", "t1", "p4", "right_near"},
  };
  EXPECT_EQ(AsSet(cm->Rows("relation")), expected);
}

// The rules' visibility and map::Map::Visible are two statements of one
// camera model: they must agree on every node and heading.
TEST(ContextualMapTest, VisibilityAgreesWithMapVisible) {
  map::Map m = HandMap();
  auto cm = ContextualMap::Build(m, RulesDir());
  std::set<std::tuple<std::string, std::string, std::string>> from_rules, from_map;
  for (const Row& r : cm->Rows("sees_metric")) from_rules.insert({r[0], r[1], r[2]});
  for (const map::Node& n : m.nodes) {
    for (size_t k = 0; k < m.symbols.bearing.size(); ++k) {
      Pose2 pose{n.x, n.y, static_cast<double>(k) * std::numbers::pi / 4};
      for (int i : m.VisibleLandmarks(pose))
        from_map.insert({n.id, m.symbols.bearing[k], m.landmarks[i].id});
    }
  }
  EXPECT_EQ(from_rules, from_map);
  EXPECT_EQ(from_rules.size(), 14u);
}

TEST(ContextualMapTest, OntologyAndMapFactsAreInTheStore) {
  map::Map m = HandMap();
  auto cm = ContextualMap::Build(m, RulesDir());
  std::set<Row> intrinsics = AsSet(cm->Rows("camera_intrinsics"));
  EXPECT_EQ(intrinsics.size(), 1u);
  // The doorplate is a landmark through the class hierarchy.
  EXPECT_TRUE(AsSet(cm->Rows("instance_of")).count({"p4", "landmark"}));
  EXPECT_TRUE(AsSet(cm->Rows("is_wall_mounted")).count({"doorplate_a"}));
}

TEST(ContextualMapTest, MissingRulesFolderOrProgramIsAnInputError) {
  map::Map m = HandMap();
  try {
    ContextualMap::Build(m, "/nonexistent/rules");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rules"), std::string::npos);
  }
  BuildOptions options;
  options.programs = {"no_such_program.dl"};
  EXPECT_THROW(ContextualMap::Build(m, RulesDir(), options), Error);
}

// The planner reads sees/5 and relation/5 of context.dl: a rule set that
// drops or reshapes one is refused at the declaration (or the program), with
// what is needed, instead of a map check that passes and a planner that fails.
TEST(ContextualMapTest, ARuleSetWithoutTheNodeContextsIsRefused) {
  map::Map m = HandMap();
  auto message = [&](const std::string& from, const std::string& to) {
    try {
      ContextualMap::Build(m, testing::EditedRules("context.dl", from, to));
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput);
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string reshaped =
      message("",
              ".include \"contextual_map.dl\"\n"
              ".decl sees(node: symbol, heading: symbol, landmark: symbol, distance: symbol)\n"
              ".decl relation(node: symbol, heading: symbol, a: symbol, b: symbol, r: symbol)\n");
  EXPECT_NE(reshaped.find("rules/context.dl:2:7: relation 'sees' is declared (symbol, symbol, "
                          "symbol, symbol); the contextual map (the planner's predictions) needs "
                          "sees(symbol, symbol, symbol, symbol, symbol)"),
            std::string::npos)
      << reshaped;
  std::string missing = message("", ".include \"contextual_map.dl\"\n");
  EXPECT_NE(missing.find("rules/context.dl: the rules declare no relation 'sees'"),
            std::string::npos)
      << missing;
}

}  // namespace
}  // namespace semloc::contextmap
