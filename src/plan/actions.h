// Actions of the active planner (paper section III): "move forward k steps"
// for k = 1..K (the step length comes from the map's step_length) and "turn
// to" each of the 7 bearing sectors other than front (left_front, left,
// left_rear, rear, right_rear, right, right_front), each with a cost.
//
// ApplyAction is the deterministic (noise-free) pose transition the planner
// predicts with: a turn rotates by sector * pi/4 in place (counter-clockwise,
// heading normalised to (-pi, pi]); a forward move advances step_length * k
// along the heading (in corridor mode first turned onto the corridor's axis:
// ForwardHeading) and stops short (at the last free point, sampled every
// kForwardSample metres) where it would leave the map's free space or cross a
// wall, reporting `blocked`. A pose that starts outside the free space does
// not move (blocked). ForwardWalk gives the outcomes of forward 1..K from one
// walk (the planner's fast path; same results as ApplyAction for each k).
#pragma once

#include <numbers>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "localize/motion_model.h"
#include "map/map.h"

namespace semloc::plan {

struct Action {
  enum class Kind { kForward, kTurn };
  Kind kind = Kind::kForward;
  int steps = 0;   // kForward: 1..K
  int sector = 0;  // kTurn: 1..7 (bearing sector index, counter-clockwise)
  // kForward: drive along the corridor (ForwardHeading), not the heading.
  bool along_corridor = false;
  double cost = 0;
  std::string name;  // "forward_2", "turn_left_front", ...
};

// The most forward actions (K) MakeActions accepts.
inline constexpr int kMaxForwardSteps = 100;

struct ActionOptions {
  int max_forward_steps = 3;  // K, 1..kMaxForwardSteps
  double forward_cost = 0.1;  // per step
  double turn_cost = 0.05;    // per turn action
  // Forward moves drive along the corridor the robot stands in (see
  // ForwardHeading) instead of straight along its heading.
  bool along_corridor = false;
};

// Forward 1..K then the 7 turns, in that order. Sector names come from the
// map's bearing symbols. Throws Error(kInput) for K < 1 (or K > 100), negative
// or non-finite costs, or a map without 8 bearing symbols.
std::vector<Action> MakeActions(const map::Map& map, const ActionOptions& options = {});

struct ActionOutcome {
  Pose2 pose;
  bool blocked = false;  // a forward move stopped early
};

// Spacing of the free-space / wall checks along a forward move, metres.
inline constexpr double kForwardSample = 0.1;

ActionOutcome ApplyAction(const map::Map& map, const Pose2& pose, const Action& action);

// The heading a forward move from `pose` drives along. Straight (the
// default): pose.theta. Along the corridor: of the map's edge corridors
// holding the position, the axis direction nearest the heading, when it is
// within kCorridorTolerance (Map::CorridorAxis), so a robot a few degrees off
// the corridor's direction turns onto it first and then drives, as a robot
// that keeps to its corridor does; otherwise pose.theta. The rest of the
// move (samples, blocking) is the straight move's from the turned pose; an
// outcome's heading is the one driven along, blocked or not (a pose outside
// the free space does not move or turn). The tolerance is 40 degrees, below
// the 45 of a half-sector turn: after turn_left_front on a corridor's axis
// the robot faces the diagonal, and whether it then snaps to either axis
// must not be decided by rounding; it drives the diagonal.
inline constexpr double kCorridorTolerance = 2 * std::numbers::pi / 9;
double ForwardHeading(const map::Map& map, const Pose2& pose, bool along_corridor);

// The names of the two forward modes ("straight", "corridor") for options,
// requests and echoes; ParseForwardMode throws Error(kInput) for any other
// name (the message names neither the option nor the field: callers add it).
const char* ForwardModeName(bool along_corridor);
bool ParseForwardMode(const std::string& name);

// The standard deviation of the heading after `action` under the odometry
// motion model the filter predicts with (localize/motion_model.h): the rot1
// and rot2 noise of the commanded increment (a turn: (0, 0, sector pi/4); a
// forward move: (step_length k, 0, 0)), sqrt(sd_rot1^2 + sd_rot2^2). It is
// the part of the motion noise that decides which sector the camera faces
// after the move, hence which landmarks the next frame can hold. In corridor
// mode it is still the straight move's: the turn onto the axis (a particle's
// own, unknown until the move) adds rotation noise this leaves out.
double HeadingNoiseSd(const Action& action, double step_length,
                      const localize::OdometryNoise& noise);

// The heading after turn `sector`: NormalizeAngle(theta + sector * pi/4),
// bit for bit, without std::remainder when theta is already in (-pi, pi]
// (then one exact subtraction normalises the sum).
double TurnedHeading(double theta, int sector);

// Outcomes of forward 1..max_steps from `pose` (out[k - 1] is forward k).
std::vector<ActionOutcome> ForwardWalk(const map::Map& map, const Pose2& pose, int max_steps,
                                       bool along_corridor = false);
// The same into `out` (resized), without allocating when it has the capacity.
void ForwardWalk(const map::Map& map, const Pose2& pose, int max_steps,
                 std::vector<ActionOutcome>& out, bool along_corridor = false);

// The distances along the heading at which a forward move of 1..max_steps
// is checked (every kForwardSample metres and each step's end), and the
// index in `samples` of each step's end.
void ForwardSamples(double step_length, int max_steps, std::vector<double>& samples,
                    std::vector<int>& step_end);

// ActionModel: ApplyAction and ForwardWalk for many poses on one map (the
// planner moves every particle by every action), with the same results.
// Free space is tested with Map::FreeReach (InFreeSpace's answer, with the
// distance a point's corridor reaches along the heading); samples within
// that reach of a tested point are free too and are skipped. The wall test
// is one line-of-sight query from the start to the last free sample (and a
// bisection when that is blocked), which covers every sample-to-sample
// segment on the line. `along_corridor` is the mode of ForwardWalk; Apply
// takes each action's own mode (an action of the other mode goes through
// ApplyAction).
// Immutable; the map must outlive it.
class ActionModel {
 public:
  ActionModel(const map::Map& map, int max_forward_steps, bool along_corridor = false);

  ActionOutcome Apply(const Pose2& pose, const Action& action) const;
  // Forward 1..max_forward_steps (out[k - 1] is forward k).
  void ForwardWalk(const Pose2& pose, std::vector<ActionOutcome>& out) const;
  int max_forward_steps() const { return max_steps_; }

 private:
  const map::Map& map_;
  int max_steps_;
  bool along_corridor_;
  std::vector<double> samples_;
  std::vector<int> step_end_;
};

}  // namespace semloc::plan
