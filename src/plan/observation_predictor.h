// ObservationPredictor: what the robot would observe from a hypothetical
// pose, read from the contextual map's relations in the fact store (DESIGN
// "Planner", eq 19) — `sees(Node, Heading, Landmark, Distance, Bearing)` and
// `relation(Node, Heading, A, B, Relation)` of rules/context.dl — never from a
// second geometry path. A pose is snapped to its nearest topological node and
// its nearest heading sector; the prediction is that node context.
//
// Resolution (see docs/planner.md): the snap is exact only on a node and a
// sector centre. A particle between nodes (about 0.75 m from the nearest on
// paper_corridor, whose nodes are ~1.5 m apart) or up to 22.5 degrees off a
// sector centre predicts the context of the snapped pose; the planner's
// sensor confusion (missed detections, symbol noise) is what keeps such
// differences from being treated as certain.
//
// A predicted observation is the sorted multiset of (class, distance symbol,
// bearing symbol) sightings plus the o-o relation symbols of each pair, as
// the sensor reports it (landmark identities are not observable: two doorplates
// of one class look alike). Sightings that tie on (class, distance, bearing)
// are put in the order whose relation vector is lexicographically smallest,
// so that the form is canonical. Observations are interned: equal
// observations get the same id (the empty observation is id 0), so particles
// can be grouped by the id they predict.
//
// Immutable after construction; Predict is safe to call from many threads.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "contextmap/contextual_map.h"
#include "map/map.h"
#include "plan/candidate_grid.h"

namespace semloc::plan {

struct PredictedSighting {
  int cls = 0;       // index into ObservationPredictor::classes()
  int distance = 0;  // distance symbol index (ordinal)
  int bearing = 0;   // bearing sector 0..7
  // Map id (for display and tests; not part of equality). In observation(id)
  // it is the landmark of the first view interned with that id; ViewAt gives
  // each view's own landmarks.
  std::string landmark;
};

struct PredictedObservation {
  std::vector<PredictedSighting> sightings;  // sorted by (cls, distance, bearing)
  // relation symbol of sightings[j] relative to sightings[i], for i < j
  // (-1 where the store has no relation row for the pair).
  std::vector<int> relations;  // row-major upper triangle
  // Orderings of the sightings that give this same observation (ties of
  // equal sightings with symmetric relations); 1 when all differ.
  int automorphisms = 1;

  // relations[] index of the pair (i, j), i < j, among n sightings.
  static int PairIndex(int i, int j, int n) { return i * n - i * (i + 1) / 2 + (j - i - 1); }
};

class ObservationPredictor {
 public:
  // Reads sees/relation from `contextual_map` (which must have been built with
  // rules/context.dl). Throws Error(kInput) when those relations are missing,
  // the map has no nodes, or a row names a node, landmark or symbol the map
  // does not define.
  explicit ObservationPredictor(contextmap::ContextualMap& contextual_map);

  // Id of the observation predicted at `pose` (node + heading sector).
  int Predict(const Pose2& pose) const;
  int PredictAt(int node, int heading_sector) const;
  // The view (node, heading_sector) with its own landmark ids: equal to
  // observation(PredictAt(node, heading_sector)) but for the `landmark`
  // fields (and, among tied sightings, which landmark comes first).
  const PredictedObservation& ViewAt(int node, int heading_sector) const;
  // The snap: nearest node index (Map::NearestNode's answer, ties to the
  // lower index, from a raster of candidate nodes) and nearest heading sector.
  int NearestNode(const Pose2& pose) const;
  static int NearestSector(double theta);

  const PredictedObservation& observation(int id) const { return observations_[id]; }
  int observation_count() const { return static_cast<int>(observations_.size()); }
  const std::vector<std::string>& classes() const { return classes_; }
  const map::Map& map() const { return map_; }
  // "doorplate_a near front, fire_plug far left_front; rel(0,1)=left_near".
  std::string Describe(int id) const;

 private:
  const map::Map& map_;
  std::vector<std::string> classes_;
  std::vector<PredictedObservation> observations_;
  std::vector<int> by_node_sector_;          // node * 8 + sector -> observation id
  std::vector<PredictedObservation> views_;  // node * 8 + sector -> that view
  CandidateGrid node_grid_;  // cells -> nodes that can be nearest to a point of the cell
};

}  // namespace semloc::plan
