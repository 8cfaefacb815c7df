// ObservationPredictor: what the robot would observe from a hypothetical
// pose, read from the contextual map's relations in the fact store (DESIGN
// "Planner", eq 19) — `sees(Node, Heading, Landmark, Distance, Bearing)` and
// `relation(Node, Heading, A, B, Relation)` of rules/context.dl — never from a
// second geometry path. A pose is snapped to its nearest topological node and
// its nearest heading sector; the prediction is that node context.
//
// A predicted observation is the sorted multiset of (class, distance symbol,
// bearing symbol) sightings plus the o-o relation symbols of each pair, as
// the sensor reports it (landmark identities are not observable: two doorplates
// of one class look alike). Observations are interned: equal observations get
// the same id, so particles can be grouped by the id they predict.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "contextmap/contextual_map.h"
#include "map/map.h"

namespace semloc::plan {

struct PredictedSighting {
  int cls = 0;       // index into ObservationPredictor::classes()
  int distance = 0;  // distance symbol index (ordinal)
  int bearing = 0;   // bearing sector 0..7
  std::string landmark;  // map id (for display and tests; not part of equality)
};

struct PredictedObservation {
  std::vector<PredictedSighting> sightings;  // sorted by (cls, distance, bearing)
  // relation symbol of sightings[j] relative to sightings[i], for i < j.
  std::vector<int> relations;  // row-major upper triangle
};

class ObservationPredictor {
 public:
  // Reads sees/relation from `contextual_map` (which must have been built with
  // rules/context.dl). Throws Error(kInput) when those relations are missing.
  explicit ObservationPredictor(contextmap::ContextualMap& contextual_map);

  // Id of the observation predicted at `pose` (node + heading sector).
  int Predict(const Pose2& pose) const;
  int PredictAt(int node, int heading_sector) const;
  const PredictedObservation& observation(int id) const { return observations_[id]; }
  int observation_count() const { return static_cast<int>(observations_.size()); }
  const std::vector<std::string>& classes() const { return classes_; }
  const map::Map& map() const { return map_; }

 private:
  const map::Map& map_;
  std::vector<std::string> classes_;
  std::vector<PredictedObservation> observations_;
  std::vector<int> by_node_sector_;  // node * 8 + sector -> observation id
};

}  // namespace semloc::plan
