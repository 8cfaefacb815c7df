// The sensor model the planner's expectation (eq 19) integrates over:
// p(o | o'), the probability that the camera reports observation o when the
// noise-free observation at the pose is o' (both ObservationPredictor ids).
//
// Generative model (one frame):
//  - each predicted sighting is detected with probability p_detect(d), else
//    missed, d its distance symbol;
//  - a detected sighting keeps its class; its distance symbol, its bearing
//    sector and the o-o relation symbol of each detected pair are right with
//    probability p_symbol_correct, else one of the neighbouring symbols
//    (ordinal neighbours for distance and relation, circular for bearing;
//    the paper's symbol noise is Gaussian in the metric value, eqs 6-8);
//  - false positives: a Poisson number with mean p_false_positive (unset:
//    the map camera's false_positive_rate when it states one, else
//    kDefaultFalsePositiveRate; FalsePositiveRate() is the one used), each of a
//    uniform class, distance symbol and bearing sector within the camera's
//    field of view; relations involving a false positive are uniform.
// p(o | o') sums over every assignment of o's sightings to o' sightings of
// the same class or to false positives, divided by o's automorphisms (the
// orderings that describe the same multiset), so that it is a distribution
// over canonical observations. The enumeration takes each relation factor as
// soon as both sightings are assigned, cutting impossible branches early, and
// stops after kMaxAssignments leaves of non-zero probability (observations
// of many alike landmarks), a slight underestimate.
//
// p_detect (SensorConfusion::p_detect unset, the default): when the map's
// camera knows its detection probability (map::Camera::
// KnowsDetectionProbability, p_detect_near/far), p_detect(d) is
// Camera::DetectionProbability at distance symbol d's reference distance (r^s
// of eq 6, the range the symbol stands for: the store's node contexts keep
// the symbol, not the range; within one symbol's band the filter's
// p_detect(range) differs from it by at most the band's share of
// [min_range, max_range] times p_detect_near - p_detect_far, see
// docs/planner.md); otherwise the constant kDefaultPDetect. A set p_detect (--p-detect) is used for
// every symbol.
//
// Negative information: when the map knows p_detect (and
// negative_information is on) the localizer weights a pose that predicts a
// visible landmark the frame did not report by (1 - p_detect(range)), an
// empty frame included (localize/measurement_model.h), so every outcome's
// posterior, "nothing seen" included, is the Bayes update with this model.
// Otherwise the filter ignores an empty frame and the planner must too:
// EmptyObservationInforms() tells the planner which (planner.h).
#pragma once

#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "plan/observation_predictor.h"

namespace semloc::plan {

inline constexpr double kDefaultPDetect = 0.9;             // when neither set nor known to the map
inline constexpr double kDefaultFalsePositiveRate = 0.05;  // likewise

struct SensorConfusion {
  // A predicted sighting is reported; unset: from the map (see above).
  std::optional<double> p_detect;
  double p_symbol_correct = 0.8;           // its distance / bearing / relation symbol is right
  std::optional<double> p_false_positive;  // expected extra sightings per frame
  // Mirrors localize::MeasurementOptions::negative_information: false plans
  // for a filter that ignores missed sightings even on a map that knows p_detect.
  bool negative_information = true;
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
  // p_detect of a sighting with distance symbol `distance` (index).
  double DetectProbability(int distance) const { return detect_[distance]; }
  // Where p_detect came from: "set", "map" or "default".
  const char* DetectSource() const { return detect_source_; }
  // The false-positive rate used (see above) and where it came from: "set",
  // "map" or "default".
  double FalsePositiveRate() const { return false_positive_rate_; }
  const char* FalsePositiveSource() const { return false_positive_source_; }
  // p of one false positive's (class, distance symbol, bearing sector).
  double clutter_density() const { return clutter_density_; }
  // True when the filter treats an empty frame as evidence (missed
  // sightings down-weight the poses that predict them): the map knows
  // p_detect and negative_information is on.
  bool EmptyObservationInforms() const { return empty_informs_; }

 private:
  // p(reported symbol | true symbol) for a set of `count` symbols.
  double SymbolProbability(int reported, int truth, int count, bool circular) const;

  const ObservationPredictor& predictor_;
  SensorConfusion confusion_;
  double clutter_density_ = 1;  // p of one false positive's (class, distance, bearing)
  std::vector<double> detect_;  // p_detect by distance symbol
  const char* detect_source_ = "default";
  double false_positive_rate_ = kDefaultFalsePositiveRate;
  const char* false_positive_source_ = "default";
  bool empty_informs_ = false;
};

}  // namespace semloc::plan
