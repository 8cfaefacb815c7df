#include "plan/actions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "common/error.h"

namespace semloc::plan {

std::vector<Action> MakeActions(const map::Map& map, const ActionOptions& options) {
  if (options.max_forward_steps < 1 || options.max_forward_steps > 100)
    ThrowInput("planner: the number of forward actions (K) must be within 1..100, not " +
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

void ForwardWalk(const map::Map& map, const Pose2& pose, int max_steps,
                 std::vector<ActionOutcome>& out) {
  out.assign(static_cast<size_t>(std::max(max_steps, 0)), ActionOutcome{pose, true});
  if (max_steps < 1 || !map.InFreeSpace(pose.position())) return;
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

std::vector<ActionOutcome> ForwardWalk(const map::Map& map, const Pose2& pose, int max_steps) {
  std::vector<ActionOutcome> out;
  ForwardWalk(map, pose, max_steps, out);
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
  return ForwardWalk(map, pose, action.steps).back();
}

}  // namespace semloc::plan

namespace semloc::plan {

ActionModel::ActionModel(const map::Map& map, int max_forward_steps)
    : map_(map), max_steps_(std::max(0, max_forward_steps)) {
  ForwardSamples(map.step_length, max_steps_, samples_, step_end_);
  if (map.edges.empty()) return;
  for (const map::Edge& e : map.edges)
    segments_.push_back({{map.nodes[e.from].x, map.nodes[e.from].y},
                         {map.nodes[e.to].x, map.nodes[e.to].y},
                         e.width / 2,
                         (e.width / 2) * (e.width / 2)});
  // The raster covers every corridor: outside it nothing is free.
  Vec2 lo{map.nodes.empty() ? 0 : map.nodes[0].x, map.nodes.empty() ? 0 : map.nodes[0].y};
  Vec2 hi = lo;
  for (const map::Edge& e : map.edges)
    for (int n : {e.from, e.to}) {
      lo = {std::min(lo.x, map.nodes[n].x - e.width), std::min(lo.y, map.nodes[n].y - e.width)};
      hi = {std::max(hi.x, map.nodes[n].x + e.width), std::max(hi.y, map.nodes[n].y + e.width)};
    }
  corridors_ = CandidateGrid(
      lo, hi, 0.5, static_cast<double>(map.edges.size()),
      [&map](Vec2 centre, double half_diagonal, std::vector<int>& out) {
        for (size_t i = 0; i < map.edges.size(); ++i) {
          const map::Edge& e = map.edges[i];
          Vec2 a{map.nodes[e.from].x, map.nodes[e.from].y}, b{map.nodes[e.to].x, map.nodes[e.to].y};
          if (PointSegmentDistance(centre, a, b) <= e.width / 2 + half_diagonal + 1e-9)
            out.push_back(static_cast<int>(i));
        }
      });
}

bool ActionModel::InFreeSpace(Vec2 p, double* clearance) const {
  return FreeReach(p, nullptr, clearance);
}

namespace {

// The last t >= 0 at which p + t u (u a unit vector) is within r of the
// segment [a, b] (p within it), or -1 when the ray misses it: the capsule is
// the union of the swept rectangle and the two end disks, so its exit is the
// largest of their exits.
double CapsuleExit(Vec2 p, Vec2 u, Vec2 a, Vec2 b, double r) {
  double exit = -1;
  auto disk = [&](Vec2 c) {
    const Vec2 w = p - c;
    const double wu = w.Dot(u);
    const double disc = wu * wu - (w.Dot(w) - r * r);
    if (disc >= 0) exit = std::max(exit, -wu + std::sqrt(disc));
  };
  disk(a);
  disk(b);
  const Vec2 ab = b - a;
  const double length = std::sqrt(ab.Dot(ab));
  if (length > 0) {
    const Vec2 e{ab.x / length, ab.y / length}, normal{-e.y, e.x};
    // [lo, hi]: the ray's t with 0 <= along <= length and |across| <= r.
    double lo = 0, hi = std::numeric_limits<double>::infinity();
    auto slab = [&](double start, double rate, double min, double max) {
      if (rate == 0) {
        if (start < min || start > max) hi = -1;
        return;
      }
      double t0 = (min - start) / rate, t1 = (max - start) / rate;
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    };
    slab((p - a).Dot(e), u.Dot(e), 0, length);
    slab((p - a).Dot(normal), u.Dot(normal), -r, r);
    if (lo <= hi && std::isfinite(hi)) exit = std::max(exit, hi);
  }
  return exit;
}

}  // namespace

bool ActionModel::FreeReach(Vec2 p, const Vec2* dir, double* reach) const {
  *reach = 0;
  if (map_.edges.empty()) {
    if (!(p.x >= map_.min.x && p.x <= map_.max.x && p.y >= map_.min.y && p.y <= map_.max.y))
      return false;
    *reach = std::min({p.x - map_.min.x, map_.max.x - p.x, p.y - map_.min.y, map_.max.y - p.y});
    return true;
  }
  if (!corridors_.Contains(p)) return false;
  bool inside = false;
  for (int i : corridors_.At(p)) {
    const Segment& e = segments_[i];
    // Map::InFreeSpace's test (distance <= width / 2) on the squared
    // distance, with the std::hypot distance it uses, term for term, only
    // where the two could disagree (within 1e-12 of the corridor's edge).
    const Vec2 ab = e.b - e.a;
    const double len2 = ab.Dot(ab);
    const double t = len2 > 0 ? std::clamp((p - e.a).Dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec2 off = p - (e.a + ab * t);
    const double d2 = off.Dot(off);
    double d;
    if (d2 > e.half2 * (1 + 1e-12)) {
      continue;
    } else if (d2 < e.half2 * (1 - 1e-12)) {
      d = std::sqrt(d2);  // a clearance estimate only: ForwardWalk keeps a margin
    } else {
      d = PointSegmentDistance(p, e.a, e.b);
      if (!(d <= e.half)) continue;
    }
    inside = true;
    *reach = std::max(*reach, e.half - d);
    constexpr double kReachMargin = 1e-9;
    if (dir != nullptr && d < e.half - 2 * kReachMargin) {
      // Along the heading the corridor reaches to its capsule's exit; taken
      // for a capsule kReachMargin narrower and kReachMargin short of the
      // exit, so that every point before it is inside by that margin
      // whatever the rounding (near a grazing exit the distance to the
      // centre line changes only quadratically along the ray). p is inside
      // that capsule, which is convex: the ray stays inside up to the exit.
      const double exit = CapsuleExit(p, *dir, e.a, e.b, e.half - kReachMargin);
      *reach = std::max(*reach, exit - kReachMargin);
    }
  }
  return inside;
}

void ActionModel::ForwardWalk(const Pose2& pose, std::vector<ActionOutcome>& out) const {
  out.assign(static_cast<size_t>(max_steps_), ActionOutcome{pose, true});
  const Vec2 start = pose.position();
  const Vec2 dir{std::cos(pose.theta), std::sin(pose.theta)};
  double clearance = 0;
  if (max_steps_ < 1 || !FreeReach(start, &dir, &clearance)) return;
  const int n = static_cast<int>(samples_.size());
  // First sample outside the free space (n: none), skipping samples within
  // the reach of the last tested point (its clearance, or further along the
  // heading inside its corridor: FreeReach).
  constexpr double kSafety = 1e-9;
  int first_bad = n;
  double safe_until = clearance - kSafety;
  for (int j = 0; j < n; ++j) {
    if (samples_[j] <= safe_until) continue;
    if (!FreeReach(start + dir * samples_[j], &dir, &clearance)) {
      first_bad = j;
      break;
    }
    safe_until = samples_[j] + clearance - kSafety;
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
  if (action.kind == Action::Kind::kTurn || action.steps < 1 || action.steps > max_steps_)
    return ApplyAction(map_, pose, action);
  std::vector<ActionOutcome> out;
  ForwardWalk(pose, out);
  return out[action.steps - 1];
}

}  // namespace semloc::plan
