#include "localize/topology.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace semloc::localize {
namespace {

// An L: n0 (0,0) -- n1 (4,0) -- n2 (4,3).
map::Map LMap() {
  map::Map m;
  m.nodes = {{"n0", 0, 0}, {"n1", 4, 0}, {"n2", 4, 3}};
  m.edges = {{0, 1, 1.0}, {1, 2, 1.0}};
  m.min = {-1, -1};
  m.max = {5, 4};
  return m;
}

TEST(TopologyTest, ProjectsOntoNearestEdge) {
  map::Map m = LMap();
  TopoLocation t = ProjectToGraph(m, {1.0, 0.3, 0.2});
  EXPECT_EQ(t.edge, 0);
  EXPECT_NEAR(t.rho, 1.0, 1e-12);
  EXPECT_EQ(t.node, 0);  // nearer end of edge 0
  EXPECT_DOUBLE_EQ(t.theta, 0.2);
  t = ProjectToGraph(m, {4.2, 2.5, 0});
  EXPECT_EQ(t.edge, 1);
  EXPECT_NEAR(t.rho, 2.5, 1e-12);
  EXPECT_EQ(t.node, 2);
  Pose2 p = PoseOnGraph(m, t);
  EXPECT_NEAR(p.x, 4.0, 1e-12);
  EXPECT_NEAR(p.y, 2.5, 1e-12);
}

TEST(TopologyTest, Eq11MovesAlongTheEdgeByTheProjectedStep) {
  map::Map m = LMap();
  std::mt19937_64 rng(1);
  GraphMotionNoise none{0, 0};
  // Heading 0.5 rad on edge 0 (direction 0), turn 0.1: rho' = 1 + 2 cos(0.6).
  TopoLocation t = MoveOnGraph(m, {0, 0, 1.0, 0.5}, 2.0, 0.1, none, rng);
  EXPECT_EQ(t.edge, 0);
  EXPECT_NEAR(t.rho, 1.0 + 2.0 * std::cos(0.6), 1e-12);
  EXPECT_NEAR(t.theta, 0.6, 1e-12);
}

TEST(TopologyTest, LeavingAnEdgeContinuesOnTheNextOne) {
  map::Map m = LMap();
  std::mt19937_64 rng(1);
  GraphMotionNoise none{0, 0};
  // At rho 3 on edge 0, heading pi/2 after the turn... first move straight
  // (heading 0) by 2 m: 1 m beyond n1, onto edge 1 (the only continuation).
  TopoLocation t = MoveOnGraph(m, {0, 0, 3.0, 0.0}, 2.0, 0.0, none, rng);
  EXPECT_EQ(t.edge, 1);
  EXPECT_NEAR(t.rho, 1.0, 1e-12);
  // Backwards past n0: a dead end stops at the node.
  t = MoveOnGraph(m, {0, 0, 0.5, 0.0}, -2.0, 0.0, none, rng);
  EXPECT_EQ(t.edge, 0);
  EXPECT_NEAR(t.rho, 0.0, 1e-12);
  EXPECT_EQ(t.node, 0);
}

TEST(TopologyTest, NoiseIsZeroMeanAndSeeded) {
  map::Map m = LMap();
  GraphMotionNoise noise{0.1, 0.05};
  std::mt19937_64 a(5), b(5);
  double sum = 0;
  for (int i = 0; i < 2000; ++i) {
    TopoLocation ta = MoveOnGraph(m, {0, 0, 1.0, 0.0}, 1.0, 0.0, noise, a);
    TopoLocation tb = MoveOnGraph(m, {0, 0, 1.0, 0.0}, 1.0, 0.0, noise, b);
    ASSERT_EQ(ta.rho, tb.rho);
    sum += ta.rho;
  }
  EXPECT_NEAR(sum / 2000, 2.0, 0.01);
}

}  // namespace
}  // namespace semloc::localize
