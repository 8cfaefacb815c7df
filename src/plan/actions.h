// Actions of the active planner (paper section III): "move forward k steps"
// for k = 1..K (the step length comes from the map's step_length) and "turn
// to" each of the 7 bearing sectors other than front (left_front, left,
// left_rear, rear, right_rear, right, right_front), each with a cost.
//
// ApplyAction is the deterministic (noise-free) pose transition the planner
// predicts with: a turn rotates by sector * pi/4 in place; a forward move
// advances step_length * k along the heading and stops short (at the last
// free point, sampled every 0.1 m) where it would leave the map's free space
// or cross a wall, reporting `blocked`.
#pragma once

#include <string>
#include <vector>

#include "common/geometry.h"
#include "map/map.h"

namespace semloc::plan {

struct Action {
  enum class Kind { kForward, kTurn };
  Kind kind = Kind::kForward;
  int steps = 0;   // kForward: 1..K
  int sector = 0;  // kTurn: 1..7 (bearing sector index, counter-clockwise)
  double cost = 0;
  std::string name;  // "forward_2", "turn_left_front", ...
};

struct ActionOptions {
  int max_forward_steps = 3;    // K
  double forward_cost = 0.1;    // per step
  double turn_cost = 0.05;      // per turn action
};

// Forward 1..K then the 7 turns, in that order. Sector names come from the
// map's bearing symbols. Throws Error(kInput) for K < 1 or negative costs.
std::vector<Action> MakeActions(const map::Map& map, const ActionOptions& options = {});

struct ActionOutcome {
  Pose2 pose;
  bool blocked = false;  // a forward move stopped early
};
ActionOutcome ApplyAction(const map::Map& map, const Pose2& pose, const Action& action);

}  // namespace semloc::plan
