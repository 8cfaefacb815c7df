// RoutePlanner: the active policy's answer to a belief split between two
// distant hypotheses, which the greedy choice of eq 20 does not resolve.
//
// Why: on a map that is nearly symmetric (paper_corridor is close to
// point-symmetric about its centre) the filter often holds the truth and its
// twin, 10+ m apart, whose local views differ only in a symbol or two. Eq 20
// scores one action, and its entropy gain is mostly the sharpening of each
// mode, so the robot re-takes the local views (docs/simulator.md "Session
// 11"). The views that tell the twins apart may be a few actions away.
//
// What: when the second heaviest hypothesis holds at least `min_weight` of
// the weight and lies more than `min_separation` metres from the heaviest,
// `samples` particles of each (systematic draw over the particles within 1 m
// and 0.8 rad of the hypothesis' mean) are moved through every route of up to
// `depth` actions (noise-free moves; ActionModel's, equal to ApplyAction's):
// the first action any configured one (forward only the longest, and not when
// the last forward move was blocked), then the longest forward move, or after
// a forward move a turn left, rear or right (any turn as a route's last
// action). After each action, each sample predicts its view through the store
// (ObservationPredictor) and Planner::ObservationFrame makes the frame the
// camera would report; the filter's own likelihood (eq 13,
// localize::ContextualModel) of that frame at both hypotheses' samples gives
// the log-likelihood ratio the frame would add to the odds of the true
// hypothesis, each clamped to +-log(max_ratio) (the frame is noise-free; the
// camera misses, mislabels and adds clutter, so one frame is not allowed to
// promise more than that factor). A route's score is the expected ratio (over
// which hypothesis is true, by their weights) summed over its frames, per
// action; Choose returns the first action of the best route with a positive
// score, and the caller plans again after it (receding horizon). Costs of eq
// 20 are left out: every action counts one.
//
// A best route that starts with a turn to a heading already viewed from this
// spot (ViewedSectors, the views eq 20's choice may not re-take: BestAllowed)
// is no answer: Choose returns nullopt and eq 20 decides. Why: the routes are
// re-planned after every action and move without noise, and their best first
// action kept re-taking a view the robot had just had while a turn on the
// spot blurred its pose (in 39 failed trials of 200 on paper_corridor, 20 of
// their 40 decisions were routed, mostly turns on one spot). Leaving such a
// route out measured +0.02 to +0.05 success on four seeds; searching for the
// best route without those turns measured no gain (docs/simulator.md
// "Session 20").
//
// Owns a ContextualModel (per-frame state): one RoutePlanner per thread.
// Keeps a reference to the planner, which must outlive it.
#pragma once

#include <cmath>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "plan/actions.h"
#include "plan/planner.h"

namespace semloc::plan {

// Bounds of RouteOptions::depth (the search visits up to ~8^depth routes).
inline constexpr int kMinRouteDepth = 1, kMaxRouteDepth = 8;
// Bounds of RouteOptions::max_ratio that the command line and the service
// accept (the planner itself needs only > 1 and finite).
inline constexpr double kMinRouteMaxRatio = 1.01, kMaxRouteMaxRatio = 1e6;

struct RouteOptions {
  int depth = 4;                // actions per route, >= 1
  int samples = 10;             // particles drawn per hypothesis, >= 1
  double min_weight = 0.1;      // share of the second hypothesis that triggers routing
  double min_separation = 2.0;  // metres between the two hypotheses' means
  double max_ratio = 3.0;       // per-frame likelihood ratio cap, > 1
};

struct RouteChoice {
  // Copies of the planner's actions, so that a choice outlives the planner
  // (a scene's or a request's); route[0] is the one to take.
  std::vector<Action> route;
  double score = 0;                      // expected log-odds toward the truth, per action
  double hypothesis_weight[2] = {0, 0};  // shares of the two hypotheses
  Pose2 hypothesis_pose[2];              // their means
};

class RoutePlanner {
 public:
  // Throws Error(kInput) for options out of range.
  RoutePlanner(const Planner& planner, const localize::MeasurementOptions& measurement,
               RouteOptions options = {});

  // The best route for `particles` with `estimate` (ParticleFilter's, of the
  // same particles, each hypothesis' weight its share of the total weight);
  // nullopt when the belief is not split (see above) or no route tells the
  // hypotheses apart, or when the best route's first action turns to a
  // heading in `viewed` (see above). `blocked`: the last forward move was.
  std::optional<RouteChoice> Choose(std::span<const localize::Particle> particles,
                                    const localize::Estimate& estimate, bool blocked,
                                    ViewedSectors viewed = 0);
  // The same with the estimate the localizer would make of `particles`
  // (localize::EstimateOfParticles with the filter's default cell).
  std::optional<RouteChoice> Choose(std::span<const localize::Particle> particles, bool blocked,
                                    ViewedSectors viewed = 0);

  const RouteOptions& options() const { return options_; }

 private:
  using Poses = std::vector<Pose2>;
  struct Search;
  // The expected log-likelihood ratio (clamped per frame) that views taken at
  // `from` poses give for them against `other` poses, averaged over `from`.
  double Separation(const Poses& from, const Poses& other);
  // The actions a route may take as its action number `depth` (from 0; see
  // the header comment): `after_turn`, the previous one was a turn;
  // `blocked`, the last executed forward move was.
  std::vector<const Action*> NextActions(int depth, bool after_turn, bool blocked) const;
  void Extend(Search& search, const Poses& a, const Poses& b, int depth, double score,
              bool after_turn);

  const Planner& planner_;
  RouteOptions options_;
  localize::ContextualModel model_;
  ActionModel motion_;  // ApplyAction's moves, the planner's fast path
  double log_cap_;
  const Action* longest_forward_ = nullptr;
  std::vector<const Action*> turns_, leg_turns_;
};

// The route's action names joined by " > ".
std::string RouteText(const RouteChoice& choice);
// RouteText plus its score and the two hypotheses (shares, means, distance),
// for people.
std::string DescribeRoute(const RouteChoice& choice);

// The action the active policy recommends on a belief, as `semloc plan` and
// the service's POST /plan report it, and as `semloc sim`'s active policy
// chooses: the first action of the best route when `routes` is given and the
// belief is split, else BestAllowed of eq 20's `ranked` (Planner::Rank):
// after a `blocked` forward move no forward move, and no turn to a heading
// in `viewed` (RoutePlanner::Choose leaves out a route that starts with one).
struct Recommendation {
  std::string action;                // empty only when `ranked` is
  std::optional<RouteChoice> route;  // set when the route planner chose
};
Recommendation Recommend(std::span<const ActionScore> ranked, RoutePlanner* routes,
                         std::span<const localize::Particle> particles, bool blocked,
                         ViewedSectors viewed);
// Why `recommended` was chosen, for people: the route (DescribeRoute), or
// eq 20's best and why no route was needed (`routes_considered`: Recommend
// was given a RoutePlanner).
std::string WhyRecommended(const Recommendation& recommended, bool routes_considered);

}  // namespace semloc::plan
