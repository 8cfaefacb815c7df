#include "plan/sensor_confusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "contextmap/contextual_map.h"
#include "map/map.h"

namespace semloc::plan {
namespace {

std::string Source(const std::string& relative) {
  return std::string(SEMLOC_SOURCE_DIR) + "/" + relative;
}

// p(o | t) by the plain enumeration the model is defined by (the header
// comment): every assignment of o's sightings to t's sightings of the same
// class or to false positives, each leaf's relation and miss factors taken
// at the leaf. The model prunes branches early; the sums must agree. Returns
// -1 beyond kReferenceCap leaves (kept small so the test stays fast; below
// the model's own cap, so both sum the same assignments).
constexpr long kReferenceCap = 20000;

double Reference(const ObservationPredictor& pred, const ConfusionModel& model, int observed,
                 int predicted) {
  const PredictedObservation& o = pred.observation(observed);
  const PredictedObservation& t = pred.observation(predicted);
  const map::Map& map = pred.map();
  const int n = static_cast<int>(o.sightings.size()), m = static_cast<int>(t.sightings.size());
  const int distances = static_cast<int>(map.symbols.distance.size());
  const int relations = static_cast<int>(map.symbols.relation.size());
  const double p = model.confusion().p_symbol_correct, lambda = model.FalsePositiveRate();
  auto symbol = [&](int reported, int truth, int count, bool circular) -> double {
    if (truth < 0 || reported < 0) return 1;
    if (reported == truth) return p;
    int d = std::abs(reported - truth);
    if (circular) d = std::min(d, count - d);
    if (d != 1) return 0;
    return (1 - p) / (circular ? 2 : (truth == 0 || truth == count - 1) ? 1 : 2);
  };
  auto predicted_relation = [&](int j1, int j2) {
    if (j1 < j2) return t.relations[PredictedObservation::PairIndex(j1, j2, m)];
    int r = t.relations[PredictedObservation::PairIndex(j2, j1, m)];
    return r < 0 ? r : relations - 1 - r;
  };
  std::vector<int> assigned(n, -1);
  std::vector<char> used(m, 0);
  long leaves = 0;
  double total = 0;
  auto visit = [&](auto&& self, int i) -> void {
    if (i == n) {
      ++leaves;
      double f = 1;
      for (int a = 0; a < n; ++a) {
        if (assigned[a] < 0) {
          f *= model.FalsePositiveRate() * model.clutter_density();
          continue;
        }
        const PredictedSighting& x = o.sightings[a];
        const PredictedSighting& y = t.sightings[assigned[a]];
        f *= model.DetectProbability(y.distance) *
             symbol(x.distance, y.distance, distances, false) *
             symbol(x.bearing, y.bearing, 8, true);
      }
      for (int j = 0; j < m; ++j)
        if (!used[j]) f *= 1 - model.DetectProbability(t.sightings[j].distance);
      for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
          f *= assigned[a] < 0 || assigned[b] < 0
                   ? 1.0 / relations
                   : symbol(o.relations[PredictedObservation::PairIndex(a, b, n)],
                            predicted_relation(assigned[a], assigned[b]), relations, false);
      total += f;
      return;
    }
    if (leaves > kReferenceCap) return;
    assigned[i] = -1;
    self(self, i + 1);
    for (int j = 0; j < m; ++j) {
      if (used[j] || o.sightings[i].cls != t.sightings[j].cls) continue;
      used[j] = 1, assigned[i] = j;
      self(self, i + 1);
      used[j] = 0, assigned[i] = -1;
    }
  };
  visit(visit, 0);
  if (leaves > kReferenceCap) return -1;
  return std::exp(-lambda) * total / o.automorphisms;
}

void ExpectAgreesWithTheReference(const std::string& map_file, double p_near, double p_far,
                                  int max_pairs) {
  map::Map m = map::LoadMap(Source(map_file));
  m.camera.p_detect_near = p_near;
  m.camera.p_detect_far = p_far;
  auto cm = contextmap::ContextualMap::Build(m, Source("rules"));
  ObservationPredictor pred(*cm);
  ConfusionModel model(pred, {});
  const int count = pred.observation_count();
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> any(0, count - 1);
  int compared = 0, nonzero = 0;
  for (int k = 0; k < max_pairs; ++k) {
    // Every pair when there are few, else a random sample (and each o | o).
    const bool all = static_cast<long>(count) * count <= max_pairs;
    const int o = all ? k / count : (k % 4 == 0 ? k / 4 % count : any(rng));
    const int g = all ? k % count : (k % 4 == 0 ? o : any(rng));
    if (all && k >= count * count) break;
    const double expected = Reference(pred, model, o, g);
    if (expected < 0) continue;  // beyond the cap
    const double got = model.Likelihood(o, g);
    EXPECT_NEAR(got, expected, 1e-12 * std::max(1.0, expected)) << map_file << " " << o << " " << g;
    if (expected > 0) {
      EXPECT_NEAR(got / expected, 1.0, 1e-12) << map_file << " " << o << " " << g;
    }
    ++compared;
    nonzero += expected > 0;
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(nonzero, 50);
}

TEST(SensorConfusionTest, PrunedEnumerationEqualsThePlainOne) {
  ExpectAgreesWithTheReference("data/maps/paper_corridor.json", 0, 0, 40000);
  ExpectAgreesWithTheReference("data/maps/paper_corridor.json", 0.95, 0.5, 4000);
  // Many alike tubes in view: the early cuts matter most here.
  ExpectAgreesWithTheReference("data/maps/mrclam_semantic.json", 0.9, 0.6, 600);
}

}  // namespace
}  // namespace semloc::plan
