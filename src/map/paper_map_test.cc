// The paper map's defining property (paper figs 5 and 6): seen from its node,
// every Type A doorplate looks the same — same class, distance symbol and
// bearing sector, nothing else in view — so the doorplates alone leave six
// places; a turn from one of them brings a fire plug into view, which tells
// that place apart from the other five.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <tuple>

#include "map/map.h"
#include "map/test_maps.h"

namespace semloc::map {
namespace {

using Observation = std::set<std::tuple<std::string, int, int>>;  // class, band, sector

int DistanceBand(const Map& m, double range) {
  for (size_t i = 0; i < m.symbols.distance.size(); ++i)
    if (range < m.symbols.distance[i].upper) return static_cast<int>(i);
  return static_cast<int>(m.symbols.distance.size()) - 1;
}

int Sector(double bearing) {
  // Sectors are centred on k * pi/4, counter-clockwise from front.
  int k = static_cast<int>(std::lround(bearing / (std::numbers::pi / 4)));
  return ((k % 8) + 8) % 8;
}

Observation Observe(const Map& m, const Pose2& pose) {
  Observation out;
  for (int i : m.VisibleLandmarks(pose)) {
    const Landmark& l = m.landmarks[i];
    Vec2 d = Vec2{l.x, l.y} - pose.position();
    out.insert({l.cls, DistanceBand(m, d.Norm()), Sector(BearingTo(pose, {l.x, l.y}))});
  }
  return out;
}

TEST(PaperMapTest, TypeADoorplatesAloneLeaveSixPlaces) {
  Map m = LoadMap(testing::ShippedMap("paper_corridor.json"));
  std::vector<Pose2> places;
  for (const Landmark& l : m.landmarks) {
    if (l.cls != "doorplate_a") continue;
    const Node& n = m.nodes[m.NearestNode({l.x, l.y})];
    places.push_back({n.x, n.y, std::atan2(l.y - n.y, l.x - n.x)});
  }
  ASSERT_EQ(places.size(), 6u);
  std::set<std::pair<double, double>> distinct;
  for (const Pose2& p : places) distinct.insert({p.x, p.y});
  EXPECT_EQ(distinct.size(), 6u) << "each Type A doorplate has its own node";

  Observation first = Observe(m, places[0]);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(std::get<0>(*first.begin()), "doorplate_a");
  for (const Pose2& p : places) EXPECT_EQ(Observe(m, p), first) << p.x << "," << p.y;

  // Turning to each of the 7 other sectors: at least one place sees a fire
  // plug after some turn, and what it then sees differs from what every
  // other place sees after the same turn.
  int disambiguating = 0;
  for (int turn = 1; turn < 8; ++turn) {
    std::vector<Observation> after;
    for (const Pose2& p : places)
      after.push_back(Observe(m, {p.x, p.y, p.theta + turn * std::numbers::pi / 4}));
    for (size_t i = 0; i < places.size(); ++i) {
      bool plug = false;
      for (const auto& [cls, band, sector] : after[i]) plug = plug || cls == "fire_plug";
      if (!plug) continue;
      bool unique = true;
      for (size_t j = 0; j < places.size(); ++j)
        unique = unique && (j == i || after[j] != after[i]);
      if (unique) ++disambiguating;
    }
  }
  EXPECT_GE(disambiguating, 1);

  // Fig 6: the first place (node 1 of the figure) sees the plug after a left turn.
  const Pose2& p = places[0];
  Observation left = Observe(m, {p.x, p.y, p.theta + std::numbers::pi / 2});
  bool plug = false;
  for (const auto& [cls, band, sector] : left) plug = plug || cls == "fire_plug";
  EXPECT_TRUE(plug);
}

TEST(PaperMapTest, MountingHeightsAreRealistic) {
  Map m = LoadMap(testing::ShippedMap("paper_corridor.json"));
  for (const Landmark& l : m.landmarks) {
    double lo = 0, hi = 3;
    if (l.cls == "doorplate_a" || l.cls == "doorplate_b") lo = 1.3, hi = 1.7;
    if (l.cls == "fire_plug") lo = 0.5, hi = 1.0;
    if (l.cls == "bulletin_board") lo = 1.4, hi = 1.8;
    if (l.cls == "panel_board") lo = 1.2, hi = 1.6;
    EXPECT_TRUE(l.z >= lo && l.z <= hi) << l.id << " at " << l.z;
    // Every landmark can be seen from some node of the map.
    bool seen = false;
    for (const Node& n : m.nodes)
      for (int h = 0; h < 16 && !seen; ++h)
        seen = m.Visible({n.x, n.y, h * std::numbers::pi / 8}, int(&l - m.landmarks.data()));
    EXPECT_TRUE(seen) << l.id;
  }
}

}  // namespace
}  // namespace semloc::map
