// The sensor model the planner's expectation (eq 19) integrates over:
// p(o | o'), the probability that the camera reports observation o when the
// noise-free observation at the pose is o' (both ObservationPredictor ids).
//
// Generative model (one frame):
//  - each predicted sighting is detected with probability p_detect, else
//    missed;
//  - a detected sighting keeps its class; its distance symbol, its bearing
//    sector and the o-o relation symbol of each detected pair are right with
//    probability p_symbol_correct, else one of the neighbouring symbols
//    (ordinal neighbours for distance and relation, circular for bearing;
//    the paper's symbol noise is Gaussian in the metric value, eqs 6-8);
//  - false positives: a Poisson number with mean p_false_positive, each of a
//    uniform class, distance symbol and bearing sector within the camera's
//    field of view; relations involving a false positive are uniform.
// p(o | o') sums over every assignment of o's sightings to o' sightings of
// the same class or to false positives, divided by o's automorphisms (the
// orderings that describe the same multiset), so that it is a distribution
// over canonical observations. The enumeration stops after kMaxAssignments
// leaves (observations of many alike landmarks), a slight underestimate.
#pragma once

#include <vector>

#include "plan/observation_predictor.h"

namespace semloc::plan {

struct SensorConfusion {
  double p_detect = 0.9;           // a predicted sighting is reported
  double p_symbol_correct = 0.8;   // its distance / bearing / relation symbol is right
  double p_false_positive = 0.05;  // expected extra sightings per frame
};

class ConfusionModel {
 public:
  static constexpr long kMaxAssignments = 200000;

  // Throws Error(kInput) for probabilities outside [0, 1] or a negative or
  // non-finite false-positive rate. `predictor` must outlive the model.
  ConfusionModel(const ObservationPredictor& predictor, SensorConfusion confusion);

  // p(observed | predicted), see the header comment.
  double Likelihood(int observed, int predicted) const;
  const SensorConfusion& confusion() const { return confusion_; }

 private:
  // p(reported symbol | true symbol) for a set of `count` symbols.
  double SymbolProbability(int reported, int truth, int count, bool circular) const;

  const ObservationPredictor& predictor_;
  SensorConfusion confusion_;
  double clutter_density_ = 1;  // p of one false positive's (class, distance, bearing)
};

}  // namespace semloc::plan
