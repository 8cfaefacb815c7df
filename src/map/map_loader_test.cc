#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "common/error.h"
#include "map/map.h"
#include "map/test_maps.h"

namespace semloc::map {
namespace {

using nlohmann::json;
using testing::ShippedMap;
using testing::SmallMapJson;

// The message ParseMap throws for `doc`, or "" when it loads.
std::string ErrorOf(const std::string& text) {
  try {
    ParseMap(text, "bad.json");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    return e.what();
  }
  return "";
}
std::string ErrorOf(const json& doc) { return ErrorOf(doc.dump(2)); }

TEST(MapLoaderTest, LoadsPaperCorridor) {
  Map m = LoadMap(ShippedMap("paper_corridor.json"));
  EXPECT_EQ(m.name, "paper_corridor");
  EXPECT_DOUBLE_EQ(m.max.x - m.min.x, 14.0);
  EXPECT_DOUBLE_EQ(m.max.y - m.min.y, 26.5);
  std::map<std::string, int> per_class;
  for (const Landmark& l : m.landmarks) ++per_class[l.cls];
  EXPECT_EQ(m.landmarks.size(), 16u);
  EXPECT_EQ(per_class["doorplate_a"], 6);
  EXPECT_EQ(per_class["doorplate_b"], 4);
  EXPECT_EQ(per_class["fire_plug"], 2);
  EXPECT_EQ(per_class["bulletin_board"], 2);
  EXPECT_EQ(per_class["panel_board"], 2);
  EXPECT_DOUBLE_EQ(m.step_length, 1.0);
  EXPECT_FALSE(m.edges.empty());
  // Nodes along the corridors are 1-2 m apart.
  for (const Edge& e : m.edges) {
    double len =
        std::hypot(m.nodes[e.to].x - m.nodes[e.from].x, m.nodes[e.to].y - m.nodes[e.from].y);
    EXPECT_GE(len, 1.0);
    EXPECT_LE(len, 2.0);
  }
  ASSERT_EQ(m.walls.size(), 12u);
  EXPECT_EQ(m.walls[3].id, "w3");
}

TEST(MapLoaderTest, LoadsMrclamMapsWithSubjectIds) {
  Map identity = LoadMap(ShippedMap("mrclam.json"));
  Map semantic = LoadMap(ShippedMap("mrclam_semantic.json"));
  ASSERT_EQ(identity.landmarks.size(), 15u);
  ASSERT_EQ(semantic.landmarks.size(), 15u);
  std::set<std::string> classes;
  std::map<std::string, int> per_class;
  for (int s = 6; s <= 20; ++s) {
    auto i = identity.FindLandmark("L" + std::to_string(s));
    ASSERT_TRUE(i.has_value()) << s;
    EXPECT_EQ(identity.landmarks[*i].cls, "tube_" + std::to_string(s));
    EXPECT_FALSE(identity.landmarks[*i].has_facing);
    auto j = semantic.FindLandmark("L" + std::to_string(s));
    ASSERT_TRUE(j.has_value());
    EXPECT_DOUBLE_EQ(semantic.landmarks[*j].x, identity.landmarks[*i].x);
    ++per_class[semantic.landmarks[*j].cls];
  }
  EXPECT_EQ(per_class.size(), 5u);
  for (const auto& [cls, n] : per_class) EXPECT_EQ(n, 3) << cls;
  // Landmark 6 of Landmark_Groundtruth.dat.
  EXPECT_NEAR(identity.landmarks[0].x, 0.58831396, 1e-6);
  EXPECT_NEAR(identity.landmarks[0].y, -4.28264845, 1e-6);
  EXPECT_NEAR(identity.camera.fov, 60 * std::numbers::pi / 180, 1e-3);
  EXPECT_GE(identity.camera.max_range, 9.3);
  EXPECT_GT(identity.nodes.size(), 10u);
}

TEST(MapLoaderTest, SmallMapLoadsWithDefaults) {
  Map m = ParseMap(SmallMapJson().dump(), "small.json");
  EXPECT_EQ(m.source_path, "small.json");
  EXPECT_EQ(m.landmarks.size(), 2u);
  EXPECT_TRUE(m.landmarks[0].has_facing);
  EXPECT_FALSE(m.landmarks[1].has_facing);
  EXPECT_EQ(m.edges[0].from, 0);
  EXPECT_EQ(m.edges[0].to, 1);
  Camera defaults;
  EXPECT_DOUBLE_EQ(m.camera.fov, defaults.fov);
  EXPECT_DOUBLE_EQ(m.camera.max_range, defaults.max_range);
  SymbolDefinitions s = DefaultSymbols();
  ASSERT_EQ(m.symbols.distance.size(), 3u);
  EXPECT_EQ(m.symbols.distance[1].name, "near");
  EXPECT_DOUBLE_EQ(m.symbols.distance[0].upper, 1.5);
  EXPECT_TRUE(std::isinf(m.symbols.distance[2].upper));
  EXPECT_EQ(m.symbols.bearing, s.bearing);
  EXPECT_EQ(m.symbols.relation.size(), 6u);
  EXPECT_EQ(m.symbols.relation_upper, s.relation_upper);
}

TEST(MapLoaderTest, PartialSymbolsKeepOtherDefaults) {
  json doc = SmallMapJson();
  doc["symbols"] = {{"noise", {{"sigma_omega", 0.3}}}};
  Map m = ParseMap(doc.dump(), "x.json");
  EXPECT_DOUBLE_EQ(m.symbols.sigma_omega, 0.3);
  EXPECT_DOUBLE_EQ(m.symbols.sigma_r0, SymbolDefinitions{}.sigma_r0);
  EXPECT_EQ(m.symbols.distance.size(), 3u);
}

TEST(MapLoaderTest, UnknownFieldSuggestsTheNearestName) {
  json doc = SmallMapJson();
  doc["landmarks"][1]["hieght"] = 0.3;
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.landmarks[1].hieght: unknown field (did you mean 'height'?)");
  doc = SmallMapJson();
  doc["camrea"] = json::object();
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.camrea: unknown field (did you mean 'camera'?)");
  doc = SmallMapJson();
  doc["camera"] = {{"intrinsics", {{"fz", 500}}}};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.camera.intrinsics.fz: unknown field (did you mean 'fx'?)");
}

TEST(MapLoaderTest, WrongTypesNameThePath) {
  json doc = SmallMapJson();
  doc["landmarks"][0]["x"] = "5";
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.landmarks[0].x: expected a number, got a string");
  doc = SmallMapJson();
  doc["nodes"] = json::object();
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.nodes: expected an array, got an object");
  doc = SmallMapJson();
  doc["walls"][1][0] = {4, 3, 1};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.walls[1][0]: expected [x, y], got 3 values");
  doc = SmallMapJson();
  doc["camera"] = {{"image_size", {{"width", 640.5}}}};
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.camera.image_size.width: expected a positive integer, got 640.5");
  EXPECT_EQ(ErrorOf(std::string("[1, 2]")), "bad.json: $: expected an object, got an array");
}

TEST(MapLoaderTest, MissingRequiredField) {
  json doc = SmallMapJson();
  doc["landmarks"][0].erase("z");
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.landmarks[0]: missing required field \"z\"");
  doc = SmallMapJson();
  doc.erase("bounds");
  EXPECT_EQ(ErrorOf(doc), "bad.json: $: missing required field \"bounds\"");
}

TEST(MapLoaderTest, DuplicateIds) {
  json doc = SmallMapJson();
  doc["landmarks"][1]["id"] = "d1";
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.landmarks[1].id: duplicate landmark id \"d1\"");
  doc = SmallMapJson();
  doc["nodes"][1]["id"] = "n1";
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.nodes[1].id: duplicate node id \"n1\"");
  doc = SmallMapJson();
  doc["landmarks"][1]["id"] = "n2";
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.landmarks[1].id: landmark id \"n2\" is also a node id");
}

// "robot" is the robot's own symbol in the frame facts (near(d3, robot)): a
// landmark or node of that id would be the robot in every rule. Other ids,
// capitalised ones too (the MRCLAM maps' L6..L20), are symbols like any.
TEST(MapLoaderTest, TheRobotsSymbolIsNoId) {
  json doc = SmallMapJson();
  doc["landmarks"][1]["id"] = "robot";
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.landmarks[1].id: id \"robot\" is reserved: the frame facts name the robot "
            "itself so, as in near(d3, robot)");
  doc = SmallMapJson();
  doc["nodes"][0]["id"] = "robot";
  doc["edges"][0]["from"] = "robot";
  EXPECT_NE(ErrorOf(doc).find("bad.json: $.nodes[0].id: id \"robot\" is reserved"),
            std::string::npos)
      << ErrorOf(doc);
  doc = SmallMapJson();
  doc["landmarks"][1]["id"] = "Robot";
  EXPECT_EQ(ErrorOf(doc), "");
}

TEST(MapLoaderTest, EdgesMustReferToNodes) {
  json doc = SmallMapJson();
  doc["edges"][0]["to"] = "n3";
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.edges[0].to: unknown node \"n3\" (did you mean 'n1'?)");
  doc = SmallMapJson();
  doc["edges"][0]["to"] = "n1";
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.edges[0].to: an edge must join two different nodes");
  doc = SmallMapJson();
  doc["edges"].push_back({{"from", "n2"}, {"to", "n1"}, {"width", 1}});
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.edges[1]: duplicate edge between \"n2\" and \"n1\"");
  doc = SmallMapJson();
  doc["edges"][0]["width"] = 0;
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.edges[0].width: must be positive, got 0");
  doc = SmallMapJson();
  doc["walls"].push_back({{5, 0.5}, {5, 2}});
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.edges[0]: edge \"n1\" - \"n2\" crosses a wall");
}

TEST(MapLoaderTest, NumbersMustBeFinite) {
  json doc = SmallMapJson();
  std::string text = doc.dump();
  // JSON has no NaN: it is a syntax error, located.
  std::string nan_text = "{\n  \"name\": \"x\",\n  \"step_length\": NaN\n}";
  std::string e = ErrorOf(nan_text);
  EXPECT_EQ(e.rfind("bad.json:3:18: error: invalid JSON: ", 0), 0u) << e;
  EXPECT_NE(e.find(" 3 |   \"step_length\": NaN"), std::string::npos) << e;
  // A number too large for a double is located too.
  std::string inf_text = "{\"name\": \"x\",\n \"step_length\": 1e999}";
  e = ErrorOf(inf_text);
  EXPECT_EQ(e.rfind("bad.json:2:", 0), 0u) << e;
  EXPECT_NE(e.find("number overflow parsing '1e999'"), std::string::npos) << e;
}

// Found by tools/fuzz (fuzz_map): a corridor far wider than the map made the
// spatial index's cell reach overflow an int (undefined behaviour). Such a
// corridor covers the whole map, and the index says so.
TEST(MapLoaderTest, ACorridorWiderThanTheMapCoversAllOfIt) {
  json doc = SmallMapJson();
  doc["edges"][0]["width"] = 1.1e9;
  Map m = ParseMap(doc.dump(), "wide.json");
  for (Vec2 p : {Vec2{0.1, 0.1}, Vec2{5, 5.9}, Vec2{9.9, 3}}) EXPECT_TRUE(m.InFreeSpace(p));
  ASSERT_TRUE(m.FreeReach({5, 3}).has_value());
}

TEST(MapLoaderTest, SyntaxErrorsCarryLineAndColumn) {
  std::string text = "{\n  \"name\": \"x\",\n  oops: 1\n}\n";
  std::string e = ErrorOf(text);
  EXPECT_EQ(e.rfind("bad.json:3:3: error: invalid JSON: ", 0), 0u) << e;
  EXPECT_NE(e.find("   |   ^"), std::string::npos) << e;
  e = ErrorOf(std::string("{\"name\": \"x\",\n"));
  EXPECT_EQ(e.rfind("bad.json:2:1: error: invalid JSON", 0), 0u) << e;
}

TEST(MapLoaderTest, GeometryAndSymbolChecks) {
  json doc = SmallMapJson();
  doc["landmarks"][1]["x"] = 11;
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.landmarks[1]: (11, 3) lies outside the bounds [0, 10] x [0, 6]");
  doc = SmallMapJson();
  doc["bounds"]["max"] = {0, 6};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.bounds.max: must be above min in both x and y");
  doc = SmallMapJson();
  doc["bounds"]["max"] = {1e300, 6};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.bounds: coordinates must lie within +-1e+07 m");
  doc = SmallMapJson();
  doc["landmarks"][0]["class"] = "DoorplateA";
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.landmarks[0].class: class label \"DoorplateA\" must be "
            "lower_snake_case, as in the ontology");
  doc = SmallMapJson();
  doc["symbols"] = {{"distance",
                     {{{"name", "nearby"}, {"upper", 2}, {"reference", 1}},
                      {{"name", "near"}, {"upper", 1.5}, {"reference", 1.8}},
                      {{"name", "far"}, {"reference", 6}}}}};
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.symbols.distance[1].upper: upper bounds must increase: 1.5 is not "
            "above 2");
  doc["symbols"]["distance"][1]["upper"] = 4;
  doc["symbols"]["distance"][1]["reference"] = 3;
  doc["symbols"]["distance"][2]["upper"] = 9;
  EXPECT_NE(ErrorOf(doc).find("$.symbols.distance[2].upper: the last distance symbol has no "
                              "upper bound"),
            std::string::npos);
  doc = SmallMapJson();
  doc["symbols"] = {{"bearing", {"front", "left"}}};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.symbols.bearing: expected 8 names, got 2");
  doc = SmallMapJson();
  doc["symbols"] = {{"relation_upper", {1.0, 2.0, 3.0}}};
  EXPECT_EQ(ErrorOf(doc),
            "bad.json: $.symbols.relation_upper: 3 band bounds need 8 relation symbols; give "
            "\"relation\" as well");
  doc = SmallMapJson();
  doc["camera"] = {{"min_range", 9}};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.camera.min_range: must be below max_range (8)");
  doc = SmallMapJson();
  doc["walls"][1] = {{4, 3}, {4, 3}};
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.walls[1]: wall has zero length");
}

TEST(MapLoaderTest, DetectionProbabilityFallsLinearlyWithRange) {
  json doc = SmallMapJson();
  EXPECT_FALSE(ParseMap(doc.dump(), "m.json").camera.KnowsDetectionProbability());
  doc["camera"] = {
      {"min_range", 1}, {"max_range", 5}, {"p_detect_near", 0.9}, {"p_detect_far", 0.5}};
  Camera c = ParseMap(doc.dump(), "m.json").camera;
  EXPECT_TRUE(c.KnowsDetectionProbability());
  EXPECT_DOUBLE_EQ(c.DetectionProbability(0.2), 0.9);  // clamped below min_range
  EXPECT_DOUBLE_EQ(c.DetectionProbability(3), 0.7);
  EXPECT_DOUBLE_EQ(c.DetectionProbability(7), 0.5);  // clamped beyond max_range
  doc["camera"]["p_detect_far"] = 1.5;
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.camera.p_detect_far: must be a probability in [0, 1]");
}

TEST(MapLoaderTest, FalsePositiveRateIsOptionalAndPositive) {
  json doc = SmallMapJson();
  EXPECT_FALSE(ParseMap(doc.dump(), "m.json").camera.KnowsFalsePositiveRate());
  doc["camera"] = {{"false_positive_rate", 0.25}};
  EXPECT_TRUE(ParseMap(doc.dump(), "m.json").camera.KnowsFalsePositiveRate());
  EXPECT_DOUBLE_EQ(ParseMap(doc.dump(), "m.json").camera.false_positive_rate, 0.25);
  doc["camera"]["false_positive_rate"] = 101;
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.camera.false_positive_rate: must be at most 100 a frame");
  doc["camera"]["false_positive_rate"] = 0;
  EXPECT_EQ(ErrorOf(doc), "bad.json: $.camera.false_positive_rate: must be positive, got 0");
}

TEST(MapLoaderTest, KeysGivenTwiceAreRejected) {
  std::string text = R"({"name": "x", "bounds": {"min": [0, 0], "max": [1, 1], "min": [2, 2]}})";
  EXPECT_EQ(ErrorOf(text), "bad.json: $.bounds.min: key given twice in one object");
}

TEST(MapLoaderTest, MissingFileIsAnInputError) {
  try {
    LoadMap("/nonexistent/map.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/map.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace semloc::map
