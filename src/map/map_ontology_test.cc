// The shipped maps against the shipped ontology, through rules/ontology.dl:
// every class a map names is a landmark class the ontology knows, every
// landmark sits inside its class's mounting range, and the hierarchy
// answers the questions rule authors ask (instance_of(X, "landmark")).
#include <gtest/gtest.h>

#include <algorithm>

#include "common/text.h"
#include "map/map.h"
#include "map/map_facts.h"
#include "map/test_maps.h"
#include "ontology/turtle_loader.h"
#include "rules/analysis.h"
#include "rules/engine.h"

namespace semloc::map {
namespace {

std::string Source(const std::string& rel) { return std::string(SEMLOC_SOURCE_DIR) + "/" + rel; }

// Rows of `name` rendered as "a|b|c".
std::vector<std::string> Rows(const kb::Database& db, const std::string& name) {
  std::vector<std::string> out;
  for (const std::vector<std::string>& cells : db.FormattedRows(name))
    out.push_back(JoinStrings(cells, "|"));
  return out;
}

bool Has(const kb::Database& db, const std::string& rel, const std::string& row) {
  auto rows = Rows(db, rel);
  return std::find(rows.begin(), rows.end(), row) != rows.end();
}

class MapOntologyTest : public ::testing::TestWithParam<std::string> {
 protected:
  void Reason(const Map& m) {
    ontology::LoadTurtle(Source("ontology/semloc.ttl"), db_);
    AddMapFacts(m, db_);
    std::string warnings;
    rules::AnalyzedProgram program = rules::LoadProgram(Source("rules/ontology.dl"), &warnings);
    rules::Engine engine(program, db_);
    engine.Run();
  }
  kb::Database db_;
};

TEST_P(MapOntologyTest, EveryMapClassIsAKnownLandmarkClassAtAPlausibleHeight) {
  Map m = LoadMap(testing::ShippedMap(GetParam()));
  Reason(m);
  EXPECT_TRUE(Rows(db_, "inconsistent").empty())
      << ::testing::PrintToString(Rows(db_, "inconsistent"));
  const kb::Relation* range = db_.Find("mounting_range");
  ASSERT_NE(range, nullptr);
  for (const Landmark& l : m.landmarks) {
    EXPECT_TRUE(Has(db_, "known_class", l.cls)) << l.cls;
    EXPECT_TRUE(Has(db_, "is_landmark_class", l.cls)) << l.cls;
    EXPECT_TRUE(Has(db_, "is_static", l.cls)) << l.cls;
    EXPECT_TRUE(Has(db_, "instance_of", l.id + "|landmark")) << l.id;
    bool inside = false;
    for (uint32_t r = 0; r < range->size(); ++r) {
      auto row = range->Row(r);
      if (db_.symbols().Text(kb::ToSymbol(row[0])) != l.cls) continue;
      inside = inside || (kb::ToFloat(row[1]) <= l.z && l.z <= kb::ToFloat(row[2]));
    }
    EXPECT_TRUE(inside) << l.id << " (" << l.cls << ") at z = " << l.z;
  }
  for (const Node& n : m.nodes) EXPECT_TRUE(Has(db_, "instance_of", n.id + "|node")) << n.id;
  // Edges make their nodes adjacent both ways (adjacentTo is symmetric).
  const Edge& e = m.edges.front();
  std::string a = m.nodes[e.from].id, b = m.nodes[e.to].id;
  EXPECT_TRUE(Has(db_, "holds", b + "|semloc:adjacentTo|" + a));
}

INSTANTIATE_TEST_SUITE_P(ShippedMaps, MapOntologyTest,
                         ::testing::Values("paper_corridor.json", "mrclam.json",
                                           "mrclam_semantic.json"),
                         [](const auto& info) {
                           std::string name = info.param.substr(0, info.param.find('.'));
                           return name;
                         });

TEST_F(MapOntologyTest, HierarchyAndPhysicalKnowledge) {
  Reason(LoadMap(testing::ShippedMap("paper_corridor.json")));
  // Through DoorplateTypeA < Doorplate < WallMountedLandmark < Landmark.
  EXPECT_TRUE(Has(db_, "instance_of", "da1|doorplate_a"));
  EXPECT_TRUE(Has(db_, "instance_of", "da1|doorplate"));
  EXPECT_TRUE(Has(db_, "instance_of", "da1|wall_mounted_landmark"));
  EXPECT_FALSE(Has(db_, "instance_of", "da1|doorplate_b"));
  EXPECT_TRUE(Has(db_, "subclass_of", "doorplate_a|landmark"));
  EXPECT_TRUE(Has(db_, "subclass_of", "tube_7|barcode_tube"));
  EXPECT_TRUE(Has(db_, "subclass_of", "landmark|landmark"));
  EXPECT_FALSE(Has(db_, "subclass_of", "landmark|doorplate_a"));
  // Values stated on Doorplate are inherited by both types.
  EXPECT_TRUE(Has(db_, "mounting_range", "doorplate_a|1.2|1.8"));
  EXPECT_TRUE(Has(db_, "class_size", "doorplate_b|0.3|0.15"));
  EXPECT_TRUE(Has(db_, "mounting_range", "fire_plug|0.4|1.2"));
  EXPECT_TRUE(Has(db_, "size_tolerance", "fire_plug|1.5"));
  EXPECT_TRUE(Has(db_, "is_moving", "robot"));
  EXPECT_FALSE(Has(db_, "is_static", "robot"));
  EXPECT_FALSE(Has(db_, "is_landmark_class", "robot"));
  EXPECT_TRUE(Has(db_, "is_wall_mounted", "panel_board"));
  EXPECT_TRUE(Has(db_, "is_free_standing", "tube_red"));
  EXPECT_TRUE(Has(db_, "disjoint_class", "semloc:Robot|semloc:DoorplateTypeA"));
  // Inverse properties: sees / seenFrom.
  EXPECT_TRUE(Has(db_, "inverse", "semloc:seenFrom|semloc:sees"));
  EXPECT_TRUE(Has(db_, "ontology_symbol", "distance_symbol|near|1"));
  EXPECT_TRUE(Has(db_, "ontology_symbol", "bearing_symbol|right_front|7"));
  EXPECT_TRUE(Has(db_, "ontology_symbol_upper", "nearby|1.5"));
}

}  // namespace
}  // namespace semloc::map
