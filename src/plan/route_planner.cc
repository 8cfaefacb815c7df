#include "plan/route_planner.h"

#include <algorithm>
#include <sstream>
#include <string>
#include <unordered_map>

#include "common/error.h"

namespace semloc::plan {

namespace {

// Systematic draw of n poses from the particles near the hypothesis' mean
// (deterministic: the offset is half a step). The mean itself when none is.
std::vector<Pose2> SampleHypothesis(std::span<const localize::Particle> particles,
                                    const localize::Hypothesis& h, int n) {
  constexpr double kRadius = 1.0, kHeading = 0.8;  // metres, radians
  std::vector<const localize::Particle*> near;
  double total = 0;
  for (const localize::Particle& p : particles) {
    if ((p.pose.position() - h.pose.position()).Norm() <= kRadius &&
        std::abs(NormalizeAngle(p.pose.theta - h.pose.theta)) < kHeading && p.weight > 0) {
      near.push_back(&p);
      total += p.weight;
    }
  }
  if (near.empty()) return {h.pose};
  std::vector<Pose2> out;
  out.reserve(n);
  const double step = total / n;
  double target = step / 2, below = 0;  // below: weight of near[0 .. k)
  size_t k = 0;
  for (int i = 0; i < n; ++i, target += step) {
    while (k + 1 < near.size() && below + near[k]->weight < target) below += near[k++]->weight;
    out.push_back(near[k]->pose);
  }
  return out;
}

// A frame of the route search is weighed at 2 x samples poses only: the
// model's per-cell sight cache (built per frame) would cost more than the
// Map::Visible tests it saves, and its answers are the same.
localize::MeasurementOptions FewPoses(localize::MeasurementOptions o) {
  o.cache_sight = false;
  return o;
}

}  // namespace

struct RoutePlanner::Search {
  std::vector<const Action*> path, best_path;
  double best = 0;
  double weight_a = 0, weight_b = 0;  // shares of the two hypotheses, summing to 1
  bool blocked = false;               // the last executed forward move was
};

RoutePlanner::RoutePlanner(const Planner& planner, const localize::MeasurementOptions& measurement,
                           RouteOptions options)
    : planner_(planner),
      options_(options),
      model_(planner.predictor().map(), FewPoses(measurement)),
      motion_(planner.predictor().map(), planner.options().actions.max_forward_steps,
              planner.options().actions.along_corridor),
      log_cap_(std::log(options.max_ratio)) {
  if (options_.depth < kMinRouteDepth || options_.depth > kMaxRouteDepth)
    ThrowInput("route planner: depth must be " + std::to_string(kMinRouteDepth) + ".." +
               std::to_string(kMaxRouteDepth));
  if (options_.samples < 1 || options_.samples > 1000)
    ThrowInput("route planner: samples must be 1..1000");
  if (!(options_.min_weight > 0 && options_.min_weight <= 0.5))
    ThrowInput("route planner: min_weight must be in (0, 0.5]");
  if (!(options_.min_separation >= 0) || !std::isfinite(options_.min_separation))
    ThrowInput("route planner: min_separation must be finite and >= 0");
  if (!(options_.max_ratio > 1) || !std::isfinite(options_.max_ratio))
    ThrowInput("route planner: max_ratio must be finite and > 1");
  for (const Action& a : planner_.actions()) {
    if (a.kind == Action::Kind::kForward) {
      if (!longest_forward_ || a.steps > longest_forward_->steps) longest_forward_ = &a;
    } else {
      turns_.push_back(&a);
      // The legs of a route turn onto another corridor (left, right) or back.
      if (a.sector == 2 || a.sector == 4 || a.sector == 6) leg_turns_.push_back(&a);
    }
  }
}

double RoutePlanner::Separation(const Poses& from, const Poses& other) {
  const ObservationPredictor& predictor = planner_.predictor();
  auto mean_likelihood = [this](const Poses& poses) {
    double sum = 0;
    for (const Pose2& q : poses) sum += model_.Likelihood(q);
    return sum / static_cast<double>(poses.size());
  };
  std::unordered_map<int, double> by_view;  // the samples of `from` share few views
  double sum = 0;
  for (const Pose2& x : from) {
    const int view = predictor.Predict(x);
    auto it = by_view.find(view);
    if (it == by_view.end()) {
      model_.BeginFrame(planner_.ObservationFrame(view));
      constexpr double kTiny = 1e-300;
      const double ratio = std::log(std::max(mean_likelihood(from), kTiny) /
                                    std::max(mean_likelihood(other), kTiny));
      it = by_view.emplace(view, std::clamp(ratio, -log_cap_, log_cap_)).first;
    }
    sum += it->second;
  }
  return sum / static_cast<double>(from.size());
}

std::vector<const Action*> RoutePlanner::NextActions(int depth, bool after_turn,
                                                     bool blocked) const {
  std::vector<const Action*> next;
  if (depth == 0) {  // any turn, or the longest forward move unless it was just blocked
    if (longest_forward_ && !blocked) next.push_back(longest_forward_);
    next.insert(next.end(), turns_.begin(), turns_.end());
    return next;
  }
  if (longest_forward_) next.push_back(longest_forward_);
  if (!after_turn) {
    const std::vector<const Action*>& turns = depth + 1 == options_.depth ? turns_ : leg_turns_;
    next.insert(next.end(), turns.begin(), turns.end());
  }
  return next;
}

void RoutePlanner::Extend(Search& search, const Poses& a, const Poses& b, int depth, double score,
                          bool after_turn) {
  Poses a2(a.size()), b2(b.size());
  for (const Action* action : NextActions(depth, after_turn, search.blocked)) {
    for (size_t i = 0; i < a.size(); ++i) a2[i] = motion_.Apply(a[i], *action).pose;
    for (size_t i = 0; i < b.size(); ++i) b2[i] = motion_.Apply(b[i], *action).pose;
    // Expected log-odds the new frame adds toward whichever hypothesis is true.
    const double s =
        score + search.weight_a * Separation(a2, b2) + search.weight_b * Separation(b2, a2);
    search.path.push_back(action);
    const double per_action = s / (depth + 1);
    if (per_action > search.best) {
      search.best = per_action;
      search.best_path = search.path;
    }
    if (depth + 1 < options_.depth)
      Extend(search, a2, b2, depth + 1, s, action->kind == Action::Kind::kTurn);
    search.path.pop_back();
  }
}

std::optional<RouteChoice> RoutePlanner::Choose(std::span<const localize::Particle> particles,
                                                const localize::Estimate& estimate, bool blocked,
                                                ViewedSectors viewed) {
  if (estimate.hypotheses.size() < 2) return std::nullopt;
  const localize::Hypothesis& h0 = estimate.hypotheses[0];
  const localize::Hypothesis& h1 = estimate.hypotheses[1];
  if (!(h1.weight >= options_.min_weight)) return std::nullopt;
  if ((h0.pose.position() - h1.pose.position()).Norm() <= options_.min_separation)
    return std::nullopt;
  Search search;
  search.weight_a = h0.weight / (h0.weight + h1.weight);
  search.weight_b = 1 - search.weight_a;
  search.blocked = blocked;
  const Poses a = SampleHypothesis(particles, h0, options_.samples);
  const Poses b = SampleHypothesis(particles, h1, options_.samples);
  Extend(search, a, b, 0, 0.0, false);
  if (search.best_path.empty()) return std::nullopt;
  if (TurnsToViewed(*search.best_path.front(), viewed)) return std::nullopt;
  RouteChoice choice;
  for (const Action* action : search.best_path) choice.route.push_back(*action);
  choice.score = search.best;
  choice.hypothesis_weight[0] = h0.weight;
  choice.hypothesis_weight[1] = h1.weight;
  choice.hypothesis_pose[0] = h0.pose;
  choice.hypothesis_pose[1] = h1.pose;
  return choice;
}

std::optional<RouteChoice> RoutePlanner::Choose(std::span<const localize::Particle> particles,
                                                bool blocked, ViewedSectors viewed) {
  localize::Estimate estimate =
      localize::EstimateOfParticles(particles, localize::ParticleFilterOptions{}.bin_xy);
  double total = 0;
  for (const localize::Particle& p : particles) total += p.weight;
  if (!(total > 0)) return std::nullopt;
  for (localize::Hypothesis& h : estimate.hypotheses) h.weight /= total;
  return Choose(particles, estimate, blocked, viewed);
}

std::string RouteText(const RouteChoice& choice) {
  std::string text;
  for (const Action& a : choice.route) text += (text.empty() ? "" : " > ") + a.name;
  return text;
}

std::string DescribeRoute(const RouteChoice& choice) {
  std::ostringstream out;
  out.precision(3);
  out << RouteText(choice) << ", " << choice.score << " nats a step of evidence between "
      << choice.hypothesis_weight[0] << " at (" << choice.hypothesis_pose[0].x << ", "
      << choice.hypothesis_pose[0].y << ") and " << choice.hypothesis_weight[1] << " at ("
      << choice.hypothesis_pose[1].x << ", " << choice.hypothesis_pose[1].y << "), "
      << (choice.hypothesis_pose[0].position() - choice.hypothesis_pose[1].position()).Norm()
      << " m apart";
  return out.str();
}

Recommendation Recommend(std::span<const ActionScore> ranked, RoutePlanner* routes,
                         std::span<const localize::Particle> particles, bool blocked,
                         ViewedSectors viewed) {
  Recommendation r;
  if (routes) r.route = routes->Choose(particles, blocked, viewed);
  if (r.route)
    r.action = r.route->route.front().name;
  else if (const ActionScore* best = BestAllowed(ranked, blocked, viewed))
    r.action = best->action.name;
  return r;
}

std::string WhyRecommended(const Recommendation& recommended, bool routes_considered) {
  if (recommended.route)
    return "the first action of the route for a split belief: " + DescribeRoute(*recommended.route);
  return routes_considered ? "eq 20's best; the belief is not split between two distant hypotheses"
                           : "eq 20's best";
}

}  // namespace semloc::plan
