#include "plan/sensor_confusion.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>

#include "common/error.h"

namespace semloc::plan {

ConfusionModel::ConfusionModel(const ObservationPredictor& predictor, SensorConfusion confusion)
    : predictor_(predictor), confusion_(confusion) {
  auto probability = [](double p) { return std::isfinite(p) && p >= 0 && p <= 1; };
  if ((confusion.p_detect && !probability(*confusion.p_detect)) ||
      !probability(confusion.p_symbol_correct))
    ThrowInput("planner: p_detect and p_symbol_correct must be probabilities in [0, 1]");
  const map::Map& map = predictor.map();
  false_positive_source_ = confusion.p_false_positive            ? "set"
                           : map.camera.KnowsFalsePositiveRate() ? "map"
                                                                 : "default";
  false_positive_rate_ = confusion.p_false_positive            ? *confusion.p_false_positive
                         : map.camera.KnowsFalsePositiveRate() ? map.camera.false_positive_rate
                                                               : kDefaultFalsePositiveRate;
  if (!std::isfinite(false_positive_rate_) || false_positive_rate_ < 0)
    ThrowInput("planner: the false-positive rate must be a finite number >= 0");
  const double classes = std::max<size_t>(1, predictor.classes().size());
  const double distances = std::max<size_t>(1, map.symbols.distance.size());
  clutter_density_ = 1.0 / (classes * distances * map.camera.BearingSectorsInView());
  const bool known = map.camera.KnowsDetectionProbability();
  empty_informs_ = known && confusion.negative_information;
  detect_source_ = confusion.p_detect ? "set" : known ? "map" : "default";
  for (const map::DistanceSymbol& d : map.symbols.distance)
    detect_.push_back(confusion.p_detect ? *confusion.p_detect
                      : known            ? map.camera.DetectionProbability(d.reference)
                                         : kDefaultPDetect);
  if (detect_.empty()) detect_.push_back(confusion.p_detect.value_or(kDefaultPDetect));
}

double ConfusionModel::SymbolProbability(int reported, int truth, int count, bool circular) const {
  if (truth < 0 || reported < 0) return 1;  // the store has no symbol for the pair
  const double p = confusion_.p_symbol_correct;
  if (count <= 1) return reported == truth ? 1 : 0;
  if (reported == truth) return p;
  int d = std::abs(reported - truth);
  if (circular) d = std::min(d, count - d);
  if (d != 1) return 0;
  int neighbours = circular ? (count == 2 ? 1 : 2) : ((truth == 0 || truth == count - 1) ? 1 : 2);
  return (1 - p) / neighbours;
}

double ConfusionModel::Likelihood(int observed_id, int predicted_id) const {
  const PredictedObservation& o = predictor_.observation(observed_id);
  const PredictedObservation& t = predictor_.observation(predicted_id);
  const map::Map& map = predictor_.map();
  const int n = static_cast<int>(o.sightings.size());
  const int m = static_cast<int>(t.sightings.size());
  const int distances = static_cast<int>(map.symbols.distance.size());
  const int relations = static_cast<int>(map.symbols.relation.size());
  const double lambda = false_positive_rate_;
  const double clutter = lambda * clutter_density_;
  const double uniform_relation = relations > 0 ? 1.0 / relations : 1.0;

  // Per-sighting match factors p_detect * p(distance) * p(bearing), and the
  // miss factor 1 - p_detect of each predicted sighting.
  std::vector<double> match(static_cast<size_t>(n * m), 0.0);
  std::vector<double> detect(m), miss(m);
  for (int j = 0; j < m; ++j) {
    detect[j] = detect_[t.sightings[j].distance];
    miss[j] = 1 - detect[j];
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const PredictedSighting& a = o.sightings[i];
      const PredictedSighting& b = t.sightings[j];
      if (a.cls != b.cls) continue;
      match[i * m + j] = detect[j] * SymbolProbability(a.distance, b.distance, distances, false) *
                         SymbolProbability(a.bearing, b.bearing, 8, true);
    }
  // Relation of t's sighting j2 relative to j1 (mirrored when j1 > j2).
  auto predicted_relation = [&](int j1, int j2) {
    if (j1 < j2) return t.relations[PredictedObservation::PairIndex(j1, j2, m)];
    int r = t.relations[PredictedObservation::PairIndex(j2, j1, m)];
    return r < 0 ? r : relations - 1 - r;
  };

  std::vector<int> assigned(n, -1);  // observed i -> predicted j, or -1 (false positive)
  std::vector<char> used(m, 0);
  long leaves = 0;
  double total = 0;
  // The factor of observed sighting i's relations to the sightings before
  // it, given their assignments: taken as soon as i is assigned, so that a
  // branch whose relations are impossible (a symbol two or more steps off,
  // e.g. two alike landmarks swapped) is cut at once instead of at each of
  // its leaves.
  auto relations_to = [&](int i) {
    double f = 1;
    for (int a = 0; a < i && f > 0; ++a) {
      if (assigned[a] < 0 || assigned[i] < 0) {
        f *= uniform_relation;
      } else {
        f *= SymbolProbability(o.relations[PredictedObservation::PairIndex(a, i, n)],
                               predicted_relation(assigned[a], assigned[i]), relations, false);
      }
    }
    return f;
  };
  auto visit = [&](auto&& self, int i, double factor) -> void {
    if (leaves >= kMaxAssignments || factor == 0) return;
    if (i == n) {
      ++leaves;
      double f = factor;
      for (int j = 0; j < m; ++j)
        if (!used[j]) f *= miss[j];
      total += f;
      return;
    }
    assigned[i] = -1;
    self(self, i + 1, factor * clutter * relations_to(i));
    for (int j = 0; j < m; ++j) {
      if (used[j] || match[i * m + j] == 0) continue;
      used[j] = 1;
      assigned[i] = j;
      self(self, i + 1, factor * match[i * m + j] * relations_to(i));
      used[j] = 0;
      assigned[i] = -1;
    }
  };
  visit(visit, 0, 1.0);
  return std::exp(-lambda) * total / o.automorphisms;
}

}  // namespace semloc::plan
