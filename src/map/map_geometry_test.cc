#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>

#include "map/map.h"
#include "map/map_index.h"
#include "map/test_maps.h"

namespace semloc::map {
namespace {

using testing::SmallMapJson;

Map Small() { return ParseMap(SmallMapJson().dump(), "small.json"); }

// The same map without its spatial index: every query falls back to brute
// force, the reference the indexed answers are checked against.
Map Unindexed(Map m) {
  m.index.reset();
  return m;
}

TEST(MapGeometryTest, BearingSectorsInViewAreThoseTheFieldOfViewOverlaps) {
  Camera c;
  c.fov = 60 * std::numbers::pi / 180;  // front and the two sectors at +-45 degrees
  EXPECT_EQ(c.BearingSectorsInView(), 3);
  c.fov = std::numbers::pi / 4;  // exactly front's span: its neighbours only touch it
  EXPECT_EQ(c.BearingSectorsInView(), 1);
  c.fov = std::numbers::pi / 4 + 1e-6;
  EXPECT_EQ(c.BearingSectorsInView(), 3);
  c.fov = 2 * std::numbers::pi;
  EXPECT_EQ(c.BearingSectorsInView(), 8);
}

TEST(MapGeometryTest, LineOfSightThroughAndAroundWalls) {
  Map m = Small();  // wall stub x = 4, y in [3, 6]
  EXPECT_FALSE(m.LineOfSight({2, 4}, {6, 4}));
  EXPECT_FALSE(m.LineOfSight({2, 3}, {6, 3}));     // touching the wall's end counts
  EXPECT_TRUE(m.LineOfSight({2, 2.5}, {6, 2.5}));  // below its end
  EXPECT_TRUE(m.LineOfSight({3, 4}, {3.9, 5}));
  EXPECT_FALSE(m.LineOfSight({1, 1}, {1, -1}));  // through the outer wall y = 0
}

TEST(MapGeometryTest, NearestNode) {
  Map m = Small();
  EXPECT_EQ(m.NearestNode({0, 0}), 0);
  EXPECT_EQ(m.NearestNode({6, 5}), 1);
  EXPECT_EQ(m.nodes[m.NearestNode({4.9, 1})].id, "n1");
}

TEST(MapGeometryTest, FreeSpaceIsTheCorridors) {
  Map m = Small();  // one edge (1,1)-(9,1), width 1.5
  EXPECT_TRUE(m.InFreeSpace({5, 1}));
  EXPECT_TRUE(m.InFreeSpace({5, 1.74}));
  EXPECT_FALSE(m.InFreeSpace({5, 1.76}));
  EXPECT_TRUE(m.InFreeSpace({0.5, 1}));  // around the end node
  EXPECT_FALSE(m.InFreeSpace({5, 4}));
  Map no_edges = m;
  no_edges.edges.clear();
  no_edges.BuildIndex();
  EXPECT_TRUE(no_edges.InFreeSpace({5, 4}));
  EXPECT_FALSE(no_edges.InFreeSpace({11, 4}));
}

// The corridor axis nearest the heading, either way along the edge, within
// the tolerance; at a junction the axis of whichever corridor fits best.
TEST(MapGeometryTest, CorridorAxisIsTheEdgeDirectionNearestTheHeading) {
  constexpr double kPi = std::numbers::pi, kTol = kPi / 4;
  for (const Map& m : {Small(), Unindexed(Small())}) {  // one edge (1,1)-(9,1), width 1.5
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1.5}, 0.3, kTol), 0.0);
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1.5}, -0.7, kTol), 0.0);
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1.5}, 2.9, kTol), kPi);
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1.5}, -2.9, kTol), kPi);
    EXPECT_FALSE(m.CorridorAxis({5, 1.5}, kPi / 2, kTol));  // across the corridor
    EXPECT_FALSE(m.CorridorAxis({5, 1.5}, 0.3, 0.2));       // further off than allowed
    EXPECT_FALSE(m.CorridorAxis({5, 4}, 0.0, kTol));        // outside every corridor
  }
  Map ell = Small();  // add a corridor north from n2: (9,1)-(9,5)
  ell.nodes.push_back({"n3", 9, 5});
  ell.edges.push_back({1, 2, 1.5});
  ell.BuildIndex();
  EXPECT_DOUBLE_EQ(*ell.CorridorAxis({9, 1.2}, 1.2, kTol), kPi / 2);  // the junction
  EXPECT_DOUBLE_EQ(*ell.CorridorAxis({9, 1.2}, 0.4, kTol), 0.0);
  EXPECT_DOUBLE_EQ(*ell.CorridorAxis({9, 3}, -1.2, kTol), -kPi / 2);
  EXPECT_FALSE(ell.CorridorAxis({9, 3}, 0.0, kTol));  // only the north corridor holds it
  Map no_edges = Small();
  no_edges.edges.clear();
  no_edges.BuildIndex();
  EXPECT_FALSE(no_edges.CorridorAxis({5, 1}, 0.0, kTol));
  // An exact tie (the heading on the bisector of two corridors 90 degrees
  // apart) goes to the first edge in the map's order, indexed or not.
  Map cross = Small();
  cross.nodes.push_back({"n3", 5, -3});
  cross.nodes.push_back({"n4", 5, 5});
  cross.edges.push_back({2, 3, 1.5});  // a corridor along +y through (5, 1)
  cross.BuildIndex();
  for (const Map& m : {cross, Unindexed(cross)}) {
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1}, kPi / 4, kTol), 0.0);             // edge n1-n2
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1}, 3 * kPi / 4, kTol), kPi);         // its reverse
    EXPECT_DOUBLE_EQ(*m.CorridorAxis({5, 1}, kPi / 4 + 0.01, kTol), kPi / 2);  // nearer +y
  }
}

TEST(MapGeometryTest, FreeSpaceIncludesTheCorridorsBoundary) {
  // Points exactly half a width from an edge are inside, just beyond it
  // outside, also where that distance is along the edge (beyond its ends)
  // or diagonal from an end (a faster edge test must not cut into the
  // corridor).
  Map m = Small();
  m.nodes = {{"a", 0, 0}, {"b", 10, 0}, {"c", 10, 10}};
  m.edges = {{0, 1, 2.0}, {2, 1, 0.5}};
  m.BuildIndex();
  for (Vec2 on : {Vec2{11, 0}, Vec2{-1, 0}, Vec2{5, 1}, Vec2{5, -1}, Vec2{-0.5, 0.5},
                  Vec2{-0.7, -0.7}, Vec2{10.25, 5}, Vec2{10, 10.25}})
    EXPECT_TRUE(m.InFreeSpace(on)) << on.x << "," << on.y;
  for (Vec2 off : {Vec2{11 + 1e-12 * 11, 0}, Vec2{-1 - 1e-12, 0}, Vec2{5, 1 + 1e-12},
                   Vec2{-0.8, -0.8}, Vec2{10.2501, 5}, Vec2{10, 10.2501}})
    EXPECT_FALSE(m.InFreeSpace(off)) << off.x << "," << off.y;
}

TEST(MapGeometryTest, SamplesLieInCorridorsAndAreReproducible) {
  Map m = LoadMap(testing::ShippedMap("paper_corridor.json"));
  std::mt19937_64 rng(7), again(7);
  std::vector<int> per_edge(m.edges.size());
  for (int i = 0; i < 5000; ++i) {
    Vec2 p = m.SampleFreeSpace(rng);
    Vec2 q = m.SampleFreeSpace(again);
    ASSERT_EQ(p.x, q.x);
    ASSERT_EQ(p.y, q.y);
    ASSERT_TRUE(m.InFreeSpace(p)) << p.x << "," << p.y;
    ASSERT_TRUE(p.x >= m.min.x && p.x <= m.max.x && p.y >= m.min.y && p.y <= m.max.y);
  }
  // Without edges: uniform in the bounds (mean near the centre).
  Map open = m;
  open.edges.clear();
  open.BuildIndex();
  double sx = 0, sy = 0;
  for (int i = 0; i < 4000; ++i) {
    Vec2 p = open.SampleFreeSpace(rng);
    sx += p.x, sy += p.y;
  }
  EXPECT_NEAR(sx / 4000, 7.0, 0.3);
  EXPECT_NEAR(sy / 4000, 13.25, 0.5);
}

// A big random map: 1,500 landmarks, 400 walls, 300 edges over 200 m x 150 m.
Map RandomMap(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> X(0, 200), Y(0, 150), U(-1, 1);
  Map m;
  m.name = "random";
  m.min = {0, 0};
  m.max = {200, 150};
  for (int i = 0; i < 1500; ++i) {
    Landmark l;
    l.id = "l" + std::to_string(i);
    l.cls = "tube";
    l.x = X(rng), l.y = Y(rng);
    m.landmarks.push_back(l);
  }
  for (int i = 0; i < 400; ++i) {
    Vec2 a{X(rng), Y(rng)};
    Vec2 b = a + Vec2{U(rng) * 12, U(rng) * 12};
    m.walls.push_back({a, b, "w" + std::to_string(i)});
  }
  for (int i = 0; i < 200; ++i) m.nodes.push_back({"n" + std::to_string(i), X(rng), Y(rng)});
  for (int i = 0; i < 300; ++i) m.edges.push_back({i % 200, (i * 7 + 1) % 200, 0.5 + (U(rng) + 1)});
  m.BuildIndex();
  return m;
}

TEST(MapGeometryTest, IndexedQueriesMatchBruteForce) {
  Map m = RandomMap(1);
  Map brute = Unindexed(m);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> X(-5, 205), Y(-5, 155), R(0, 15), U(-1, 1);
  for (int q = 0; q < 800; ++q) {
    Vec2 p{X(rng), Y(rng)};
    double radius = R(rng);
    ASSERT_EQ(m.LandmarksNear(p, radius), brute.LandmarksNear(p, radius));
    Vec2 b = p + Vec2{U(rng) * 20, U(rng) * 20};
    ASSERT_EQ(m.LineOfSight(p, b), brute.LineOfSight(p, b)) << q;
    ASSERT_EQ(m.InFreeSpace(p), brute.InFreeSpace(p)) << q;
    ASSERT_DOUBLE_EQ(m.DistanceToNearestWall(p), brute.DistanceToNearestWall(p)) << q;
    ASSERT_EQ(m.NearestNode(p), brute.NearestNode(p)) << q;
    Pose2 pose{p.x, p.y, U(rng) * 3.14};
    ASSERT_EQ(m.VisibleLandmarks(pose).size(), [&] {
      size_t n = 0;
      for (size_t i = 0; i < brute.landmarks.size(); ++i) n += brute.Visible(pose, int(i));
      return n;
    }());
  }
}

// InFreeSpace's shortcut for corridor cells wholly inside a corridor
// (map_index.h) gives the distance test's answer everywhere: at random
// points, at points a hair inside and outside each corridor's border, on
// cell sides and corners, and outside the grid (clamped into border cells);
// and the shortcut is taken for a good share of the shipped map's corridors.
TEST(MapGeometryTest, FreeSpaceShortcutMatchesTheDistanceTest) {
  for (Map m : {LoadMap(testing::ShippedMap("paper_corridor.json")),
                LoadMap(testing::ShippedMap("mrclam_semantic.json")), RandomMap(3)}) {
    m.BuildIndex();
    Map brute = Unindexed(m);
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> X(m.min.x - 3, m.max.x + 3), Y(m.min.y - 3, m.max.y + 3),
        T(0, 1), A(-3.15, 3.15);
    for (int q = 0; q < 20000; ++q) {
      Vec2 p{X(rng), Y(rng)};
      ASSERT_EQ(m.InFreeSpace(p), brute.InFreeSpace(p)) << m.name << " " << p.x << "," << p.y;
    }
    for (const Edge& e : m.edges) {
      Vec2 a{m.nodes[e.from].x, m.nodes[e.from].y}, b{m.nodes[e.to].x, m.nodes[e.to].y};
      Vec2 d = b - a;
      double len = d.Norm();
      if (len == 0) continue;
      Vec2 normal{-d.y / len, d.x / len};
      for (int k = 0; k < 20; ++k) {
        Vec2 on = a + d * T(rng);
        for (double off : {-1e-9, -1e-12, 0.0, 1e-12, 1e-9})
          for (double side : {-1.0, 1.0}) {
            Vec2 p = on + normal * (side * (e.width / 2 + off));
            ASSERT_EQ(m.InFreeSpace(p), brute.InFreeSpace(p)) << m.name << " " << p.x << "," << p.y;
          }
      }
    }
    const SpatialGrid& grid = m.index->corridors();
    int inside = 0, with_edges = 0;
    for (size_t c = 0; c < static_cast<size_t>(grid.cols()) * grid.rows(); ++c) {
      Vec2 lo, hi;
      grid.CellBounds(c, lo, hi);
      for (Vec2 p : {lo, hi, Vec2{lo.x, hi.y}, (lo + hi) * 0.5, Vec2{lo.x, (lo.y + hi.y) / 2}})
        ASSERT_EQ(m.InFreeSpace(p), brute.InFreeSpace(p)) << m.name << " " << p.x << "," << p.y;
      inside += m.index->CorridorCellInside(c);
      with_edges += !grid.Cell(c).empty();
    }
    if (m.name == "paper_corridor") {
      EXPECT_GT(inside, with_edges / 5) << inside << "/" << with_edges;
    }
  }
}

TEST(MapGeometryTest, LineOfSightIsExactOnGridBoundaries) {
  // Walls and rays along cell boundaries and through cell corners.
  Map m;
  m.min = {0, 0};
  m.max = {20, 20};
  for (int i = 0; i <= 20; i += 2) m.walls.push_back({{double(i), 0}, {double(i), 20}, ""});
  m.walls.push_back({{0, 10}, {20, 10}, ""});
  m.BuildIndex();
  Map brute = Unindexed(m);
  for (double y0 = 0; y0 <= 20; y0 += 0.5) {
    for (double x0 = 0; x0 <= 20; x0 += 0.5) {
      Vec2 a{x0, y0}, b{20 - x0, 20 - y0 * 0.5};
      ASSERT_EQ(m.LineOfSight(a, b), brute.LineOfSight(a, b)) << x0 << "," << y0;
    }
  }
}

TEST(MapGeometryTest, FarAwayAndNonFiniteQueriesAreSafe) {
  Map m = Small();
  Map brute = Unindexed(m);
  // A sight line thousands of kilometres long samples only the grid's part.
  EXPECT_EQ(m.LineOfSight({-1e9, 4}, {1e9, 4}), brute.LineOfSight({-1e9, 4}, {1e9, 4}));
  EXPECT_FALSE(m.LineOfSight({-1e9, 4}, {1e9, 4}));
  EXPECT_TRUE(m.LineOfSight({-1e9, 100}, {1e9, 100}));
  double nan = std::nan("");
  EXPECT_TRUE(m.LandmarksNear({nan, 1}, 5).empty());
  EXPECT_FALSE(m.InFreeSpace({nan, nan}));
  EXPECT_EQ(m.LandmarksNear({1e12, 1e12}, 1e13).size(), 2u);
  EXPECT_EQ(m.NearestNode({1e12, 1}), 1);
  // Coordinates too large for a grid: one cell, still exact.
  Map huge;
  huge.min = {-1e308, -1e308};
  huge.max = {1e308, 1e308};
  huge.walls.push_back({{0, -1}, {0, 1}, "w0"});
  huge.BuildIndex();
  EXPECT_FALSE(huge.LineOfSight({-1, 0}, {1, 0}));
  EXPECT_TRUE(huge.LineOfSight({-1, 2}, {1, 2}));
}

TEST(MapGeometryTest, StaleIndexFallsBackToBruteForce) {
  Map m = Small();
  Landmark l;
  l.id = "new";
  l.x = 2, l.y = 2;
  m.landmarks.push_back(l);  // index built before: sizes differ now
  EXPECT_EQ(m.LandmarksNear({2, 2}, 0.1), std::vector<int>{2});
  m.walls.push_back({{1.5, 0}, {1.5, 6}, "w9"});
  EXPECT_FALSE(m.LineOfSight({1, 1}, {2, 1}));
}

TEST(MapGeometryTest, VisibilityUsesFieldOfViewRangeFacingAndWalls) {
  Map m = Small();
  // d1 at (5, 6) on the top wall line, facing down (-y), z 1.5; camera
  // default: fov 1.05, range 0.3..8, mount 0.5, vertical fov 0.8.
  const int d1 = 0, t1 = 1;
  EXPECT_TRUE(m.Visible({5, 2, std::numbers::pi / 2}, d1));   // below it, looking up
  EXPECT_FALSE(m.Visible({5, 2, 0}, d1));                     // looking away
  EXPECT_FALSE(m.Visible({5, 5, std::numbers::pi / 2}, d1));  // too steep (elevation)
  EXPECT_FALSE(m.Visible({2, 4, 0.6}, d1));                   // behind the stub wall
  EXPECT_TRUE(m.Visible({8, 1, std::numbers::pi / 2}, t1));   // tube: any side
  EXPECT_TRUE(m.Visible({8, 5, -std::numbers::pi / 2}, t1));
  m.camera.min_range = 2.5;  // t1 is 2 m away
  EXPECT_FALSE(m.Visible({8, 1, std::numbers::pi / 2}, t1));
  m.camera.min_range = 0.3;
  m.camera.max_range = 1.0;
  EXPECT_FALSE(m.Visible({8, 1, std::numbers::pi / 2}, t1));
  // Seen from behind (the wall side) a wall-mounted plate is invisible.
  Map behind = Small();
  behind.landmarks[d1].facing = std::numbers::pi / 2;
  EXPECT_FALSE(behind.Visible({5, 2, std::numbers::pi / 2}, d1));
  EXPECT_EQ(m.VisibleLandmarks({5, 2, std::numbers::pi / 2}), std::vector<int>{});
}

TEST(MapGeometryTest, DistanceToNearestWall) {
  Map m = Small();
  EXPECT_DOUBLE_EQ(m.DistanceToNearestWall({2, 1}), 1.0);
  EXPECT_DOUBLE_EQ(m.DistanceToNearestWall({4.5, 4}), 0.5);
  Map none;
  EXPECT_TRUE(std::isinf(none.DistanceToNearestWall({0, 0})));
}

// FreeReach says "free" exactly where InFreeSpace does (indexed and not), at
// random points and a hair either side of each corridor's border; every
// point within the reach around a free point is free, and so is every point
// along the heading up to the directional reach.
TEST(MapGeometryTest, FreeReachIsInFreeSpaceWithADistanceThatHolds) {
  Map no_edges = Small();
  no_edges.edges.clear();
  no_edges.BuildIndex();
  for (Map m : {LoadMap(testing::ShippedMap("paper_corridor.json")),
                LoadMap(testing::ShippedMap("mrclam_semantic.json")), RandomMap(5), no_edges}) {
    m.BuildIndex();
    const Map brute = Unindexed(m);
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<double> X(m.min.x - 3, m.max.x + 3), Y(m.min.y - 3, m.max.y + 3),
        T(0, 1), A(-3.15, 3.15);
    int free = 0, along = 0;
    for (int q = 0; q < 5000; ++q) {
      const Vec2 p{X(rng), Y(rng)};
      const double a = A(rng);
      const Vec2 dir{std::cos(a), std::sin(a)};
      const std::optional<double> reach = m.FreeReach(p), ahead = m.FreeReach(p, &dir);
      ASSERT_EQ(reach.has_value(), m.InFreeSpace(p)) << m.name << " " << p.x << "," << p.y;
      ASSERT_EQ(brute.FreeReach(p, &dir), ahead) << m.name << " " << p.x << "," << p.y;
      if (!reach) {
        ASSERT_FALSE(ahead.has_value());
        continue;
      }
      ++free;
      ASSERT_GE(*reach, 0.0);
      ASSERT_GE(*ahead, *reach);
      const double b = A(rng);
      const Vec2 around = p + Vec2{std::cos(b), std::sin(b)} * (*reach * T(rng));
      ASSERT_TRUE(m.InFreeSpace(around)) << m.name << " " << around.x << "," << around.y;
      const Vec2 forward = p + dir * (*ahead * T(rng));
      ASSERT_TRUE(m.InFreeSpace(forward)) << m.name << " " << forward.x << "," << forward.y;
      // The ends themselves (what ForwardWalk's skipping relies on).
      const Vec2 rim = p + Vec2{std::cos(b), std::sin(b)} * *reach, end = p + dir * *ahead;
      ASSERT_TRUE(m.InFreeSpace(rim)) << m.name << " " << rim.x << "," << rim.y;
      ASSERT_TRUE(m.InFreeSpace(end)) << m.name << " " << end.x << "," << end.y;
      along += *ahead > *reach + 0.5;
    }
    EXPECT_GT(free, 100) << m.name;
    if (!m.edges.empty()) {
      EXPECT_GT(along, free / 10) << m.name << ": the heading reaches further";
    }
    for (const Edge& e : m.edges) {
      const Vec2 a{m.nodes[e.from].x, m.nodes[e.from].y}, b{m.nodes[e.to].x, m.nodes[e.to].y};
      const Vec2 d = b - a;
      const double len = d.Norm();
      if (len == 0) continue;
      const Vec2 normal{-d.y / len, d.x / len};
      const Vec2 on = a + d * T(rng);
      for (double off : {-1e-9, -1e-12, -1e-13, 0.0, 1e-13, 1e-12, 1e-9}) {
        const Vec2 p = on + normal * (e.width / 2 + off);
        ASSERT_EQ(m.FreeReach(p).has_value(), brute.InFreeSpace(p)) << m.name;
      }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Vec2 nan_dir{nan, nan},
        inside = m.edges.empty() ? (m.min + m.max) * 0.5
                                 : Vec2{m.nodes[m.edges[0].from].x, m.nodes[m.edges[0].from].y};
    EXPECT_FALSE(m.FreeReach({nan, 1.0}).has_value()) << m.name;
    EXPECT_FALSE(brute.FreeReach({1.0, nan}).has_value()) << m.name;
    const std::optional<double> nan_heading = m.FreeReach(inside, &nan_dir);
    ASSERT_TRUE(nan_heading.has_value()) << m.name;
    EXPECT_EQ(*nan_heading, *m.FreeReach(inside)) << m.name << ": a NaN heading adds no reach";
  }
}

}  // namespace
}  // namespace semloc::map
