#include "map/map_facts.h"

#include <gtest/gtest.h>

#include <cmath>

#include "map/test_maps.h"

namespace semloc::map {
namespace {

using kb::Word;

// The rows of `name` rendered as text, "a,b,c" each.
std::vector<std::string> Rows(const kb::Database& db, const std::string& name) {
  const kb::Relation* rel = db.Find(name);
  EXPECT_NE(rel, nullptr) << name;
  std::vector<std::string> out;
  if (!rel) return out;
  for (uint32_t r = 0; r < rel->size(); ++r) {
    std::string row;
    auto cells = rel->Row(r);
    for (size_t c = 0; c < cells.size(); ++c)
      row += (c ? "," : "") + db.Format(cells[c], rel->types()[c]);
    out.push_back(row);
  }
  return out;
}

TEST(MapFactsTest, SmallMapFacts) {
  Map m = ParseMap(testing::SmallMapJson().dump(), "small.json");
  kb::Database db;
  AddMapFacts(m, db);
  EXPECT_EQ(Rows(db, "landmark"),
            (std::vector<std::string>{"d1,doorplate_a,5,6,1.5", "t1,barcode_tube,8,3,0.3"}));
  EXPECT_EQ(Rows(db, "landmark_facing"), std::vector<std::string>{"d1,-1.5708"});
  EXPECT_EQ(Rows(db, "landmark_size"), (std::vector<std::string>{"d1,0.3,0.15", "t1,0.1,0.3"}));
  EXPECT_EQ(Rows(db, "wall"), (std::vector<std::string>{"w0,0,0,10,0", "w1,4,3,4,6"}));
  EXPECT_EQ(Rows(db, "node"), (std::vector<std::string>{"n1,1,1", "n2,9,1"}));
  EXPECT_EQ(Rows(db, "edge"), std::vector<std::string>{"n1,n2,1.5"});
  EXPECT_EQ(Rows(db, "camera").size(), 1u);
  EXPECT_EQ(Rows(db, "bearing_symbol").size(), 8u);
  EXPECT_EQ(Rows(db, "bearing_symbol")[2], "left,2");
  EXPECT_EQ(Rows(db, "relation_symbol").front(), "left_far,0");
  EXPECT_EQ(Rows(db, "relation_symbol").back(), "right_far,5");
  EXPECT_EQ(Rows(db, "relation_band"), (std::vector<std::string>{"0,1.5", "1,4"}));
  auto dist = Rows(db, "distance_symbol");
  ASSERT_EQ(dist.size(), 3u);
  EXPECT_EQ(dist[0], "nearby,0,1.5,1");
  EXPECT_EQ(dist[1], "near,1,4,2.5");
  const kb::Relation* d = db.Find("distance_symbol");
  EXPECT_TRUE(std::isinf(kb::ToFloat(d->Row(2)[2])));
  EXPECT_EQ(Rows(db, "map_bounds"), std::vector<std::string>{"0,0,10,6"});
  EXPECT_EQ(Rows(db, "map_info"), std::vector<std::string>{"small,1"});
  EXPECT_EQ(db.Find("landmark")->attribute_names()[1], "cls");
  EXPECT_EQ(db.Find("landmark")->types()[2], kb::ColumnType::kFloat);
  EXPECT_EQ(db.Find("bearing_symbol")->types()[1], kb::ColumnType::kNumber);
}

TEST(MapFactsTest, AddingTwiceChangesNothing) {
  Map m = LoadMap(testing::ShippedMap("paper_corridor.json"));
  kb::Database db;
  AddMapFacts(m, db);
  size_t landmarks = db.Find("landmark")->size(), edges = db.Find("edge")->size();
  AddMapFacts(m, db);
  EXPECT_EQ(db.Find("landmark")->size(), landmarks);
  EXPECT_EQ(db.Find("edge")->size(), edges);
  EXPECT_EQ(landmarks, 16u);
  EXPECT_EQ(edges, m.edges.size());
  EXPECT_EQ(db.Find("landmark_facing")->size(), 16u);
}

}  // namespace
}  // namespace semloc::map
