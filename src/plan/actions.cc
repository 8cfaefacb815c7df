#include "plan/actions.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "common/error.h"

namespace semloc::plan {

std::vector<Action> MakeActions(const map::Map& map, const ActionOptions& options) {
  if (options.max_forward_steps < 1 || options.max_forward_steps > kMaxForwardSteps)
    ThrowInput("planner: the number of forward actions (K) must be within 1.." +
               std::to_string(kMaxForwardSteps) + ", not " +
               std::to_string(options.max_forward_steps));
  if (!std::isfinite(options.forward_cost) || options.forward_cost < 0)
    ThrowInput("planner: the forward cost must be a finite number >= 0");
  if (!std::isfinite(options.turn_cost) || options.turn_cost < 0)
    ThrowInput("planner: the turn cost must be a finite number >= 0");
  if (map.symbols.bearing.size() != 8)
    ThrowInput("planner: the map must define 8 bearing sectors, it has " +
               std::to_string(map.symbols.bearing.size()));
  std::vector<Action> actions;
  for (int k = 1; k <= options.max_forward_steps; ++k) {
    Action a;
    a.kind = Action::Kind::kForward;
    a.steps = k;
    a.cost = options.forward_cost * k;
    a.name = "forward_" + std::to_string(k);
    a.along_corridor = options.along_corridor;
    actions.push_back(a);
  }
  for (int s = 1; s < 8; ++s) {
    Action a;
    a.kind = Action::Kind::kTurn;
    a.sector = s;
    a.cost = options.turn_cost;
    a.name = "turn_" + map.symbols.bearing[s];
    actions.push_back(a);
  }
  return actions;
}

void ForwardSamples(double step_length, int max_steps, std::vector<double>& samples,
                    std::vector<int>& step_end) {
  samples.clear();
  step_end.clear();
  double travelled = 0;
  for (int k = 1; k <= max_steps; ++k) {
    const double goal = step_length * k;
    while (travelled < goal) {
      travelled = std::min(goal, travelled + kForwardSample);
      samples.push_back(travelled);
    }
    step_end.push_back(static_cast<int>(samples.size()) - 1);
  }
}

const char* ForwardModeName(bool along_corridor) {
  return along_corridor ? "corridor" : "straight";
}

bool ParseForwardMode(const std::string& name) {
  if (name == "corridor") return true;
  if (name != "straight") ThrowInput("must be straight or corridor, got \"" + name + "\"");
  return false;
}

double ForwardHeading(const map::Map& map, const Pose2& pose, bool along_corridor) {
  if (!along_corridor) return pose.theta;
  return map.CorridorAxis(pose.position(), pose.theta, kCorridorTolerance).value_or(pose.theta);
}

void ForwardWalk(const map::Map& map, const Pose2& start_pose, int max_steps,
                 std::vector<ActionOutcome>& out, bool along_corridor) {
  out.assign(static_cast<size_t>(std::max(max_steps, 0)), ActionOutcome{start_pose, true});
  if (max_steps < 1 || !map.InFreeSpace(start_pose.position())) return;
  const Pose2 pose{start_pose.x, start_pose.y, ForwardHeading(map, start_pose, along_corridor)};
  std::vector<double> samples;
  std::vector<int> step_end;
  ForwardSamples(map.step_length, max_steps, samples, step_end);
  const Vec2 start = pose.position();
  const Vec2 dir{std::cos(pose.theta), std::sin(pose.theta)};
  Vec2 last = start;  // last free sample
  int j = 0;
  for (int k = 1; k <= max_steps; ++k) {
    for (; j <= step_end[k - 1]; ++j) {
      const Vec2 p = start + dir * samples[j];
      if (!map.InFreeSpace(p) || !map.LineOfSight(last, p)) {
        // Blocked: this and every longer move stop at `last`.
        for (int i = k; i <= max_steps; ++i) out[i - 1] = {{last.x, last.y, pose.theta}, true};
        return;
      }
      last = p;
    }
    out[k - 1] = {{last.x, last.y, pose.theta}, false};
  }
}

std::vector<ActionOutcome> ForwardWalk(const map::Map& map, const Pose2& pose, int max_steps,
                                       bool along_corridor) {
  std::vector<ActionOutcome> out;
  ForwardWalk(map, pose, max_steps, out, along_corridor);
  return out;
}

double HeadingNoiseSd(const Action& action, double step_length,
                      const localize::OdometryNoise& noise) {
  const Pose2 increment = action.kind == Action::Kind::kTurn
                              ? Pose2{0, 0, NormalizeAngle(action.sector * std::numbers::pi / 4)}
                              : Pose2{step_length * action.steps, 0, 0};
  const localize::OdometryStep step = localize::MakeOdometryStep(increment, noise);
  return std::hypot(step.sd_rot1, step.sd_rot2);
}

double TurnedHeading(double theta, int sector) {
  constexpr double kPi = std::numbers::pi;
  const double a = theta + sector * kPi / 4;
  // With theta in (-pi, pi] and sector in 0..7, a lies in (-pi, 3 pi):
  // std::remainder(a, 2 pi) is a itself up to pi and a - 2 pi beyond, a
  // subtraction that is exact (Sterbenz: a is within a factor 2 of 2 pi).
  if (theta > -kPi && theta <= kPi && sector >= 0 && sector <= 7) return a > kPi ? a - 2 * kPi : a;
  return NormalizeAngle(a);
}

ActionOutcome ApplyAction(const map::Map& map, const Pose2& pose, const Action& action) {
  if (action.kind == Action::Kind::kTurn)
    return {{pose.x, pose.y, NormalizeAngle(pose.theta + action.sector * std::numbers::pi / 4)},
            false};
  if (action.steps < 1) return {pose, false};
  return ForwardWalk(map, pose, action.steps, action.along_corridor).back();
}

}  // namespace semloc::plan

namespace semloc::plan {

ActionModel::ActionModel(const map::Map& map, int max_forward_steps, bool along_corridor)
    : map_(map), max_steps_(std::max(0, max_forward_steps)), along_corridor_(along_corridor) {
  ForwardSamples(map.step_length, max_steps_, samples_, step_end_);
}

void ActionModel::ForwardWalk(const Pose2& start_pose, std::vector<ActionOutcome>& out) const {
  out.assign(static_cast<size_t>(max_steps_), ActionOutcome{start_pose, true});
  if (max_steps_ < 1) return;
  const Pose2 pose{start_pose.x, start_pose.y, ForwardHeading(map_, start_pose, along_corridor_)};
  const Vec2 start = pose.position();
  const Vec2 dir{std::cos(pose.theta), std::sin(pose.theta)};
  std::optional<double> reach = map_.FreeReach(start, &dir);
  if (!reach) return;
  const int n = static_cast<int>(samples_.size());
  // First sample outside the free space (n: none), skipping samples within
  // the reach of the last tested point (its clearance, or further along the
  // heading inside its corridor: Map::FreeReach).
  constexpr double kSafety = 1e-9;
  int first_bad = n;
  double safe_until = *reach - kSafety;
  for (int j = 0; j < n; ++j) {
    if (samples_[j] <= safe_until) continue;
    reach = map_.FreeReach(start + dir * samples_[j], &dir);
    if (!reach) {
      first_bad = j;
      break;
    }
    safe_until = samples_[j] + *reach - kSafety;
  }
  // First sample whose segment from the start crosses a wall (monotone in j).
  if (first_bad > 0 && !map_.LineOfSight(start, start + dir * samples_[first_bad - 1])) {
    int lo = 0, hi = first_bad - 1;  // the answer is in [lo, hi]
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (map_.LineOfSight(start, start + dir * samples_[mid]))
        lo = mid + 1;
      else
        hi = mid;
    }
    first_bad = lo;
  }
  const Vec2 stop = first_bad == 0 ? start : start + dir * samples_[first_bad - 1];
  for (int k = 1; k <= max_steps_; ++k) {
    const int end = step_end_[k - 1];
    if (end < first_bad) {
      const Vec2 p = start + dir * samples_[end];
      out[k - 1] = {{p.x, p.y, pose.theta}, false};
    } else {
      out[k - 1] = {{stop.x, stop.y, pose.theta}, true};
    }
  }
}

ActionOutcome ActionModel::Apply(const Pose2& pose, const Action& action) const {
  if (action.kind == Action::Kind::kTurn || action.steps < 1 || action.steps > max_steps_ ||
      action.along_corridor != along_corridor_)
    return ApplyAction(map_, pose, action);
  std::vector<ActionOutcome> out;
  ForwardWalk(pose, out);
  return out[action.steps - 1];
}

}  // namespace semloc::plan
