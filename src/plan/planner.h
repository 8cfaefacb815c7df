// Planner: greedy information-gain action selection (paper section III,
// eqs 15-20). For each action a, every particle is moved by ApplyAction and
// predicts an observation id (ObservationPredictor); particles are grouped by
// that id, so the cost is O(particles + groups^2) per action instead of the
// 3^N x 8^N x 6^N outcomes. The expected posterior entropy (eq 19) sums over
// the outcomes o the probability of o, sum_i w_i p(o | o_i), times the
// entropy (eq 15, the particle filter's histogram) of the posterior
// w_i p(o | o_i); p(o | o') is the sensor's confusion between predicted
// observations (missed detections, symbol noise, false positives), so an
// outcome that a particle cannot produce exactly still has some weight.
// Information gain eq 16-17: H(now) - E[H(after)]; choice eq 20: the action of
// largest alpha * gain - cost.
#pragma once

#include <span>
#include <vector>

#include "localize/particle_filter.h"
#include "plan/actions.h"
#include "plan/observation_predictor.h"

namespace semloc::plan {

struct SensorConfusion {
  double p_detect = 0.9;         // a predicted sighting is reported
  double p_symbol_correct = 0.8; // its distance / bearing / relation symbol is right
  double p_false_positive = 0.05;  // an extra sighting per frame
};

struct PlannerOptions {
  ActionOptions actions;
  SensorConfusion confusion;
  double alpha = 1.0;  // eq 20 weight of the information gain
  // Histogram of the entropy (eq 15); same meaning as the filter's bins.
  double bin_xy = 0.5, bin_theta = 10.0 * 3.14159265358979 / 180;
};

struct ActionScore {
  Action action;
  double expected_entropy = 0;  // eq 19, nats
  double information_gain = 0;  // eq 17
  double utility = 0;           // alpha * gain - cost (eq 20)
  int outcomes = 0;             // distinct predicted observations
};

class Planner {
 public:
  Planner(const ObservationPredictor& predictor, PlannerOptions options = {});
  // Every action scored, best (highest utility) first; ties keep action order.
  // Particles need not be normalised. Deterministic.
  std::vector<ActionScore> Rank(std::span<const localize::Particle> particles) const;
  double Entropy(std::span<const localize::Particle> particles) const;  // eq 15
  const std::vector<Action>& actions() const { return actions_; }

 private:
  const ObservationPredictor& predictor_;
  PlannerOptions options_;
  std::vector<Action> actions_;
};

}  // namespace semloc::plan
