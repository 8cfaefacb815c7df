#include "plan/observation_predictor.h"

#include <gtest/gtest.h>

#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "common/error.h"
#include "map/map.h"

namespace semloc::plan {
namespace {

std::string Source(const std::string& relative) {
  return std::string(SEMLOC_SOURCE_DIR) + "/" + relative;
}

struct Paper {
  map::Map map = map::LoadMap(Source("data/maps/paper_corridor.json"));
  std::unique_ptr<contextmap::ContextualMap> cm =
      contextmap::ContextualMap::Build(map, Source("rules"));
};

using Sighting = std::tuple<std::string, std::string, std::string, std::string>;

// sees rows of the store per (node, heading): (class, distance, bearing, landmark).
std::map<std::pair<std::string, std::string>, std::multiset<Sighting>> SeesByContext(Paper& p) {
  std::map<std::pair<std::string, std::string>, std::multiset<Sighting>> out;
  for (const auto& r : p.cm->Rows("sees")) {
    const map::Landmark& l = p.map.landmarks[*p.map.FindLandmark(r[2])];
    out[{r[0], r[1]}].insert({l.cls, r[3], r[4], r[2]});
  }
  return out;
}

std::multiset<Sighting> AsSightings(const ObservationPredictor& pred, const map::Map& m,
                                    const PredictedObservation& o) {
  std::multiset<Sighting> out;
  for (const PredictedSighting& s : o.sightings)
    out.insert({pred.classes()[s.cls], m.symbols.distance[s.distance].name,
                m.symbols.bearing[s.bearing], s.landmark});
  return out;
}

TEST(ObservationPredictorTest, EachNodeContextPredictsExactlyItsSeesRows) {
  Paper p;
  ObservationPredictor pred(*p.cm);
  auto sees = SeesByContext(p);
  ASSERT_FALSE(sees.empty());
  int nonempty = 0;
  for (size_t n = 0; n < p.map.nodes.size(); ++n)
    for (int k = 0; k < 8; ++k) {
      std::multiset<Sighting> expected = sees[{p.map.nodes[n].id, p.map.symbols.bearing[k]}];
      const int id = pred.PredictAt(static_cast<int>(n), k);
      const PredictedObservation& view = pred.ViewAt(static_cast<int>(n), k);
      EXPECT_EQ(AsSightings(pred, p.map, view), expected) << p.map.nodes[n].id << " " << k;
      // The interned observation: the same symbols and relations.
      const PredictedObservation& interned = pred.observation(id);
      ASSERT_EQ(interned.sightings.size(), view.sightings.size());
      for (size_t i = 0; i < view.sightings.size(); ++i) {
        EXPECT_EQ(interned.sightings[i].cls, view.sightings[i].cls);
        EXPECT_EQ(interned.sightings[i].distance, view.sightings[i].distance);
        EXPECT_EQ(interned.sightings[i].bearing, view.sightings[i].bearing);
      }
      EXPECT_EQ(interned.relations, view.relations);
      nonempty += expected.empty() ? 0 : 1;
      // A pose on the node, a little off the sector centre, snaps to it.
      Pose2 pose{p.map.nodes[n].x, p.map.nodes[n].y, k * std::numbers::pi / 4 + 0.3};
      EXPECT_EQ(pred.Predict(pose), id);
      pose.theta = k * std::numbers::pi / 4 - 0.3;
      EXPECT_EQ(pred.Predict(pose), id);
    }
  EXPECT_GT(nonempty, 50);
  EXPECT_EQ(pred.observation(0).sightings.size(), 0u);
}

TEST(ObservationPredictorTest, RelationsAreTheStoresRelationRows) {
  Paper p;
  ObservationPredictor pred(*p.cm);
  std::map<std::tuple<std::string, std::string, std::string, std::string>, std::string> rel;
  for (const auto& r : p.cm->Rows("relation")) rel[{r[0], r[1], r[2], r[3]}] = r[4];
  int pairs = 0;
  for (size_t n = 0; n < p.map.nodes.size(); ++n)
    for (int k = 0; k < 8; ++k) {
      const PredictedObservation& o = pred.ViewAt(static_cast<int>(n), k);
      const int count = static_cast<int>(o.sightings.size());
      ASSERT_EQ(o.relations.size(), static_cast<size_t>(count * (count - 1) / 2));
      for (int i = 0; i < count; ++i)
        for (int j = i + 1; j < count; ++j) {
          auto it = rel.find({p.map.nodes[n].id, p.map.symbols.bearing[k], o.sightings[i].landmark,
                              o.sightings[j].landmark});
          ASSERT_NE(it, rel.end());
          int r = o.relations[PredictedObservation::PairIndex(i, j, count)];
          ASSERT_GE(r, 0);
          EXPECT_EQ(p.map.symbols.relation[r], it->second);
          ++pairs;
        }
    }
  EXPECT_GT(pairs, 0);
}

// The landmark-free form of an observation: what the sensor can tell apart.
std::multiset<std::tuple<std::string, std::string, std::string>> Symbols(
    const ObservationPredictor& pred, const map::Map& m, int id) {
  std::multiset<std::tuple<std::string, std::string, std::string>> out;
  for (const PredictedSighting& s : pred.observation(id).sightings)
    out.insert(
        {pred.classes()[s.cls], m.symbols.distance[s.distance].name, m.symbols.bearing[s.bearing]});
  return out;
}

TEST(ObservationPredictorTest, EqualObservationsGetEqualIds) {
  Paper p;
  ObservationPredictor pred(*p.cm);
  std::map<std::multiset<std::tuple<std::string, std::string, std::string>>, std::set<int>>
      ids_of_single;
  int shared = 0;
  for (size_t n = 0; n < p.map.nodes.size(); ++n)
    for (int k = 0; k < 8; ++k) {
      const int id = pred.PredictAt(static_cast<int>(n), k);
      auto symbols = Symbols(pred, p.map, id);
      if (symbols.size() == 1) ids_of_single[symbols].insert(id);
    }
  // Contexts of one sighting: equal symbols <=> equal id.
  std::set<int> all;
  for (const auto& [symbols, ids] : ids_of_single) {
    EXPECT_EQ(ids.size(), 1u);
    all.insert(ids.begin(), ids.end());
  }
  EXPECT_EQ(all.size(), ids_of_single.size());
  // And the paper's point: different nodes share an observation (Type A doorplates).
  std::map<int, std::set<int>> nodes_of;
  for (size_t n = 0; n < p.map.nodes.size(); ++n)
    for (int k = 0; k < 8; ++k)
      nodes_of[pred.PredictAt(static_cast<int>(n), k)].insert(static_cast<int>(n));
  for (const auto& [id, nodes] : nodes_of)
    if (id != 0 && nodes.size() > 1) ++shared;
  EXPECT_GT(shared, 0);
  EXPECT_LT(pred.observation_count(), static_cast<int>(p.map.nodes.size()) * 8);
}

// Two doorplates seen alike from two mirrored nodes, and a tie between two
// alike sightings in one view: one id, whatever the landmarks' order.
TEST(ObservationPredictorTest, MirroredContextsAndTiesAreCanonical) {
  map::Map m;
  m.name = "mirror";
  m.min = {-10, -5};
  m.max = {10, 5};
  m.symbols = map::DefaultSymbols();
  m.camera.fov = 1.6;
  m.camera.max_range = 6;
  m.camera.mount_height = 1.0;
  m.camera.vertical_fov = 1.2;
  m.nodes = {{"w", -5, 0}, {"e", 5, 0}};
  m.edges = {{0, 1, 2.0}};
  auto plate = [](const std::string& id, double x, double y, double facing) {
    map::Landmark l;
    l.id = id;
    l.cls = "doorplate_a";
    l.x = x, l.y = y, l.z = 1.2, l.facing = facing;
    l.width = 0.3, l.height = 0.15;
    return l;
  };
  // From "e" facing east: two plates 2.5 m ahead, 1 m either side.
  m.landmarks = {plate("z2", 7.5, 1, std::numbers::pi), plate("a1", 7.5, -1, std::numbers::pi),
                 // From "w" facing west: the mirror image (ids in the other order).
                 plate("b1", -7.5, 1, 0), plate("y2", -7.5, -1, 0)};
  m.BuildIndex();
  auto cm = contextmap::ContextualMap::Build(m, Source("rules"));
  ObservationPredictor pred(*cm);
  const int east = pred.PredictAt(1, 0), west = pred.PredictAt(0, 4);
  ASSERT_EQ(pred.observation(east).sightings.size(), 2u);
  EXPECT_EQ(east, west);
  EXPECT_NE(east, pred.PredictAt(1, 4));
  const PredictedObservation& o = pred.observation(east);
  ASSERT_EQ(o.relations.size(), 1u);
  // left_* vs right_* of the canonical order: the smaller index first.
  EXPECT_LT(o.relations[0], static_cast<int>(m.symbols.relation.size()) / 2);
}

TEST(ObservationPredictorTest, NearestNodeIsTheMapsNearestNode) {
  Paper p;
  ObservationPredictor pred(*p.cm);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(p.map.min.x - 3, p.map.max.x + 3),
      y(p.map.min.y - 3, p.map.max.y + 3);
  for (int i = 0; i < 20000; ++i) {
    Vec2 q{x(rng), y(rng)};
    ASSERT_EQ(pred.NearestNode({q.x, q.y, 0}), p.map.NearestNode(q)) << q.x << "," << q.y;
  }
  // Exactly between two nodes: the lower index, as the map answers.
  const map::Node &a = p.map.nodes[3], &b = p.map.nodes[4];
  Vec2 mid{(a.x + b.x) / 2, (a.y + b.y) / 2};
  EXPECT_EQ(pred.NearestNode({mid.x, mid.y, 0}), p.map.NearestNode(mid));
}

TEST(ObservationPredictorTest, AContextualMapWithoutNodeContextsIsAnInputError) {
  Paper p;
  contextmap::BuildOptions options;
  options.programs = {"contextual_map.dl"};
  auto bare = contextmap::ContextualMap::Build(p.map, Source("rules"), options);
  try {
    ObservationPredictor pred(*bare);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("sees"), std::string::npos);
  }
}

}  // namespace
}  // namespace semloc::plan
