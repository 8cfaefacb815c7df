#include "contextmap/geometry_functors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include "kb/symbol_table.h"
#include "kb/value.h"
#include "rules/functors.h"

namespace semloc::contextmap {
namespace {

// A 4 m x 4 m room with a wall segment across its middle, x = 2, y in [1, 3].
map::Map Room() {
  map::Map m;
  m.min = {0, 0};
  m.max = {4, 4};
  m.walls.push_back({{2, 1}, {2, 3}, "w0"});
  return m;
}

TEST(GeometryFunctorsTest, CrossesWallFollowsLineOfSight) {
  map::Map m = Room();
  GeometryFunctors g(m);
  EXPECT_EQ(g.CrossesWall(1, 2, 3, 2), 1);      // straight through the wall
  EXPECT_EQ(g.CrossesWall(1, 0.5, 3, 0.5), 0);  // passes below its end
  EXPECT_EQ(g.CrossesWall(1, 2, 1.9, 2), 0);    // stops short of it
  EXPECT_EQ(g.CrossesWall(1, 2, 2, 2), 1);      // touching counts
}

TEST(GeometryFunctorsTest, InsideWallAndWallDistance) {
  map::Map m = Room();
  GeometryFunctors g(m);
  EXPECT_DOUBLE_EQ(g.WallDistance(2.5, 2), 0.5);
  EXPECT_DOUBLE_EQ(g.WallDistance(2, 0), 1.0);  // nearest point is the end (2, 1)
  EXPECT_EQ(g.InsideWall(2.04, 2, 0.05), 1);
  EXPECT_EQ(g.InsideWall(2.06, 2, 0.05), 0);
  map::Map empty;
  EXPECT_EQ(GeometryFunctors(empty).WallDistance(1, 1), GeometryFunctors::kNoWall);
  EXPECT_EQ(GeometryFunctors(empty).InsideWall(1, 1, 10), 0);
}

TEST(GeometryFunctorsTest, DistAngleDiffFixed) {
  EXPECT_DOUBLE_EQ(GeometryFunctors::Dist(0, 0, 3, 4), 5.0);
  EXPECT_NEAR(GeometryFunctors::AngleDiff(3.0, -3.0), 6.0 - 2 * std::numbers::pi, 1e-12);
  EXPECT_NEAR(GeometryFunctors::AngleDiff(0.1, 0.3), -0.2, 1e-12);
  EXPECT_EQ(GeometryFunctors::Fixed(3.14159, 2), "3.14");
  EXPECT_EQ(GeometryFunctors::Fixed(2.0, 0), "2");
  EXPECT_EQ(GeometryFunctors::Fixed(-0.001, 2), "0.00");
  EXPECT_EQ(GeometryFunctors::Fixed(-1.5, 1), "-1.5");
  EXPECT_EQ(GeometryFunctors::Fixed(INFINITY, 2), "inf");
}

TEST(GeometryFunctorsTest, RegistersEveryFunctorWithItsSignature) {
  map::Map m = Room();
  GeometryFunctors g(m);
  rules::FunctorRegistry registry;
  g.Register(registry);
  using kb::ColumnType;
  const auto* crosses = registry.Find("crosses_wall");
  ASSERT_NE(crosses, nullptr);
  EXPECT_EQ(crosses->result, ColumnType::kNumber);
  EXPECT_EQ(crosses->parameters.size(), 4u);
  kb::SymbolTable symbols;
  std::vector<kb::Word> args = {kb::FromFloat(1), kb::FromFloat(2), kb::FromFloat(3),
                                kb::FromFloat(2)};
  std::optional<kb::Word> r = crosses->function(args, symbols);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(kb::ToNumber(*r), 1);

  const auto* fixed = registry.Find("fixed");
  ASSERT_NE(fixed, nullptr);
  EXPECT_EQ(fixed->result, ColumnType::kSymbol);
  std::vector<kb::Word> fargs = {kb::FromFloat(3.104), kb::FromNumber(2)};
  r = fixed->function(fargs, symbols);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(symbols.Text(kb::ToSymbol(*r)), "3.10");

  for (const char* name : {"inside_wall", "wall_distance", "dist", "angle_diff"})
    EXPECT_NE(registry.Find(name), nullptr) << name;
  const auto* dist = registry.Find("dist");
  std::vector<kb::Word> dargs = {kb::FromFloat(0), kb::FromFloat(0), kb::FromFloat(3),
                                 kb::FromFloat(4)};
  EXPECT_DOUBLE_EQ(kb::ToFloat(*dist->function(dargs, symbols)), 5.0);
}

}  // namespace
}  // namespace semloc::contextmap
