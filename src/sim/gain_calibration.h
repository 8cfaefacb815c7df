// Gain calibration: does the planner's expected information gain (eq 17 via
// eq 19) match what the filter then takes from the frame? For a set of
// beliefs reached by a simulated robot (global start, a few random actions),
// every action is scored by plan::Planner and then executed `draws` times
// from a truth drawn from the belief itself (so that, were the planner's
// models those of the simulator and the filter, the mean realised gain would
// equal the expectation):
//  - realised_filter: a copy of the filter predicts with the frame's odometry
//    and updates with the contextual model (eq 13), resampling included;
//    gain = H(moved) - H(updated), eq 15 histograms as the closed loop
//    records them (ClosedLoopOptions, --trials-csv);
//  - realised_bayes: the planner's own moved particles (Planner::MovedPose)
//    weighted by the contextual likelihood of a frame simulated at one of
//    them, no resampling: the filter's measurement model against the
//    planner's sensor model, everything else equal.
// Deterministic for a seed. Used by `semloc sim calibrate`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "plan/observation_predictor.h"
#include "sim/closed_loop.h"

namespace semloc::sim {

struct GainCalibrationOptions {
  int beliefs = 6;     // situations, each from its own random start
  int draws = 40;      // truths drawn from each belief, per action
  int max_warmup = 3;  // random actions before a belief is scored: 1..max_warmup
  uint64_t seed = 1;
};

struct ActionCalibration {
  int belief = 0;
  std::string action;
  bool turn = false;
  double belief_entropy = 0;   // eq 15 before the action
  double expected_gain = 0;    // Planner::Rank's information_gain
  double realised_filter = 0;  // mean over draws (see the header comment)
  double realised_bayes = 0;
};

struct GainCalibration {
  std::vector<ActionCalibration> rows;  // by belief, then the planner's rank
  // Means over rows of one kind (forward moves, turns).
  struct Means {
    int actions = 0;
    double expected = 0, realised_filter = 0, realised_bayes = 0;
  } forward, turn;
};

// `options` gives the map's simulator, filter, contextual model and planner
// as the closed loop uses them (its policy, trials and max_steps are not
// used). Throws Error(kInput) for beliefs, draws or max_warmup < 1.
GainCalibration CalibrateGains(const map::Map& map, const plan::ObservationPredictor& predictor,
                               const ClosedLoopOptions& options,
                               const GainCalibrationOptions& calibration);

}  // namespace semloc::sim
