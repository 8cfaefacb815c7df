#include "plan/route_planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"
#include "contextmap/contextual_map.h"
#include "map/map.h"

namespace semloc::plan {
namespace {

constexpr double kPi = std::numbers::pi;

std::string Source(const std::string& relative) {
  return std::string(SEMLOC_SOURCE_DIR) + "/" + relative;
}

struct Paper {
  Paper()
      : map(map::LoadMap(Source("data/maps/paper_corridor.json"))),
        cm(contextmap::ContextualMap::Build(map, Source("rules"))),
        predictor(*cm),
        planner(predictor) {}
  map::Map map;
  std::unique_ptr<contextmap::ContextualMap> cm;
  ObservationPredictor predictor;
  Planner planner;
};

// Two hypotheses of one particle each, and the estimate the filter would give.
struct TwoModes {
  TwoModes(const Pose2& a, double wa, const Pose2& b, double wb) {
    particles = {{a, wa}, {b, wb}};
    estimate.pose = a;
    estimate.hypotheses = {{a, wa, 1}, {b, wb, 1}};
  }
  std::vector<localize::Particle> particles;
  localize::Estimate estimate;
};

// West corridor by fire plug 1, facing north, and its point-symmetric twin in
// the east corridor (docs/simulator.md "Session 11": (14 - x, 26.5 - y)).
const Pose2 kWest{1.0, 7.0, kPi / 2};
const Pose2 kTwin{13.0, 19.5, -kPi / 2};

// The clamped log-likelihood ratio a noise-free view from `from` gives for it
// against `other`: the filter's contextual likelihood of the frame at both.
double LogRatio(Paper& p, localize::ContextualModel& model, const Pose2& from, const Pose2& other,
                double cap) {
  model.BeginFrame(p.planner.ObservationFrame(p.predictor.Predict(from)));
  const double r = std::log(std::max(model.Likelihood(from), 1e-300) /
                            std::max(model.Likelihood(other), 1e-300));
  return std::clamp(r, -cap, cap);
}

TEST(RoutePlannerTest, OneActionRoutesScoreTheExpectedLogOddsOfTheFiltersLikelihood) {
  Paper p;
  RouteOptions o;
  o.depth = 1;
  o.samples = 1;
  RoutePlanner routes(p.planner, {}, o);
  const TwoModes belief(kWest, 0.7, kTwin, 0.3);
  const std::optional<RouteChoice> choice =
      routes.Choose(belief.particles, belief.estimate, /*blocked=*/false);
  ASSERT_TRUE(choice);
  ASSERT_EQ(choice->route.size(), 1u);
  EXPECT_NEAR(choice->hypothesis_weight[0], 0.7, 1e-12);
  EXPECT_NEAR(choice->hypothesis_weight[1], 0.3, 1e-12);

  // By hand: every candidate first action (the longest forward move, every turn).
  localize::ContextualModel model(p.map, {});
  const double cap = std::log(o.max_ratio);
  double best = 0;
  std::string best_name;
  int longest = 0;
  for (const Action& a : p.planner.actions())
    if (a.kind == Action::Kind::kForward) longest = std::max(longest, a.steps);
  for (const Action& a : p.planner.actions()) {
    if (a.kind == Action::Kind::kForward && a.steps != longest) continue;
    const Pose2 wa = ApplyAction(p.map, kWest, a).pose, wb = ApplyAction(p.map, kTwin, a).pose;
    const double s = 0.7 * LogRatio(p, model, wa, wb, cap) + 0.3 * LogRatio(p, model, wb, wa, cap);
    if (s > best) {
      best = s;
      best_name = a.name;
    }
  }
  ASSERT_GT(best, 0);
  EXPECT_EQ(choice->route.front().name, best_name);
  EXPECT_NEAR(choice->score, best, 1e-9);
}

TEST(RoutePlannerTest, LongerRoutesNeverScoreBelowTheBestSingleAction) {
  Paper p;
  const TwoModes belief(kWest, 0.5, kTwin, 0.5);
  RouteOptions one;
  one.depth = 1;
  RouteOptions four;  // the default depth
  const std::optional<RouteChoice> a =
      RoutePlanner(p.planner, {}, one).Choose(belief.particles, belief.estimate, false);
  const std::optional<RouteChoice> b =
      RoutePlanner(p.planner, {}, four).Choose(belief.particles, belief.estimate, false);
  ASSERT_TRUE(a);
  ASSERT_TRUE(b);
  EXPECT_GE(b->score, a->score - 1e-12);
  EXPECT_LE(b->route.size(), 4u);
  // A frame may move the odds by at most the cap.
  EXPECT_LE(b->score, std::log(four.max_ratio) + 1e-12);
}

TEST(RoutePlannerTest, RoutesOnlyABeliefSplitBetweenTwoDistantHypotheses) {
  Paper p;
  RoutePlanner routes(p.planner, {});
  const TwoModes close(kWest, 0.5, {1.0, 8.5, kPi / 2}, 0.5);  // 1.5 m apart
  EXPECT_FALSE(routes.Choose(close.particles, close.estimate, false));
  const TwoModes light(kWest, 0.95, kTwin, 0.05);  // second below min_weight 0.1
  EXPECT_FALSE(routes.Choose(light.particles, light.estimate, false));
  TwoModes one(kWest, 1.0, kTwin, 0.0);
  one.estimate.hypotheses.pop_back();
  EXPECT_FALSE(routes.Choose(one.particles, one.estimate, false));
  const TwoModes split(kWest, 0.5, kTwin, 0.5);
  EXPECT_TRUE(routes.Choose(split.particles, split.estimate, false));
}

TEST(RoutePlannerTest, ABlockedRobotsRouteStartsWithATurn) {
  Paper p;
  RoutePlanner routes(p.planner, {});
  const TwoModes belief(kWest, 0.5, kTwin, 0.5);
  const std::optional<RouteChoice> choice = routes.Choose(belief.particles, belief.estimate, true);
  ASSERT_TRUE(choice);
  EXPECT_EQ(choice->route.front().kind, Action::Kind::kTurn);
  // Two turns never follow each other (a route turns, then drives).
  for (size_t i = 1; i < choice->route.size(); ++i)
    EXPECT_FALSE(choice->route[i - 1].kind == Action::Kind::kTurn &&
                 choice->route[i].kind == Action::Kind::kTurn);
}

TEST(RoutePlannerTest, ARouteThatStartsByReTakingAViewIsNoAnswer) {
  Paper p;
  RoutePlanner routes(p.planner, {});
  const TwoModes belief(kWest, 0.5, kTwin, 0.5);
  // Blocked: the route starts with a turn (see above).
  const std::optional<RouteChoice> fresh = routes.Choose(belief.particles, belief.estimate, true);
  ASSERT_TRUE(fresh);
  const Action& turn = fresh->route.front();
  ASSERT_EQ(turn.kind, Action::Kind::kTurn);
  const ViewedSectors that_view = 1u << turn.sector;
  const ViewedSectors other_views = 0xFEu & ~that_view;
  // That heading viewed from this spot: no route, whatever else was viewed.
  EXPECT_FALSE(routes.Choose(belief.particles, belief.estimate, true, that_view));
  EXPECT_FALSE(routes.Choose(belief.particles, true, that_view | other_views));
  // Other headings viewed: the same route.
  const std::optional<RouteChoice> same =
      routes.Choose(belief.particles, belief.estimate, true, other_views);
  ASSERT_TRUE(same);
  EXPECT_EQ(RouteText(*same), RouteText(*fresh));
  // Recommend falls back to eq 20's choice under the same rule.
  const std::vector<ActionScore> ranked = p.planner.Rank(belief.particles);
  const Recommendation r = Recommend(ranked, &routes, belief.particles, true, that_view);
  EXPECT_FALSE(r.route);
  const ActionScore* best = BestAllowed(ranked, true, that_view);
  ASSERT_NE(best, nullptr);
  EXPECT_EQ(r.action, best->action.name);
  EXPECT_NE(r.action, turn.name);
}

TEST(RoutePlannerTest, ClustersTheParticlesItselfAsTheFilterWould) {
  Paper p;
  RoutePlanner routes(p.planner, {});
  // Weights that do not sum to 1: the overload takes shares of the total.
  const TwoModes belief(kWest, 1.0, kTwin, 1.0);
  TwoModes shares(kWest, 0.5, kTwin, 0.5);
  const std::optional<RouteChoice> own = routes.Choose(belief.particles, false);
  const std::optional<RouteChoice> given = routes.Choose(shares.particles, shares.estimate, false);
  ASSERT_TRUE(own);
  ASSERT_TRUE(given);
  EXPECT_EQ(RouteText(*own), RouteText(*given));
  EXPECT_NEAR(own->score, given->score, 1e-12);
  EXPECT_NEAR(own->hypothesis_weight[0] + own->hypothesis_weight[1], 1.0, 1e-12);
  EXPECT_NEAR((own->hypothesis_pose[0].position() - own->hypothesis_pose[1].position()).Norm(),
              (kWest.position() - kTwin.position()).Norm(), 1e-9);
}

TEST(RoutePlannerTest, RecommendsTheRoutesFirstActionOnlyForASplitBelief) {
  Paper p;
  RoutePlanner routes(p.planner, {});
  const TwoModes split(kWest, 0.5, kTwin, 0.5);
  const std::vector<ActionScore> ranked = p.planner.Rank(split.particles);
  ASSERT_FALSE(ranked.empty());
  const Recommendation by_route = Recommend(ranked, &routes, split.particles, false, 0);
  ASSERT_TRUE(by_route.route);
  EXPECT_EQ(by_route.action, by_route.route->route.front().name);
  EXPECT_EQ(RouteText(*by_route.route).substr(0, by_route.action.size()), by_route.action);
  EXPECT_NE(DescribeRoute(*by_route.route).find(" m apart"), std::string::npos);

  // Without a route planner, or for a belief that is not split: eq 20's best.
  const Recommendation greedy = Recommend(ranked, nullptr, split.particles, false, 0);
  EXPECT_FALSE(greedy.route);
  EXPECT_EQ(greedy.action, ranked.front().action.name);
  const TwoModes one_place(kWest, 0.5, {1.0, 7.5, kPi / 2}, 0.5);
  const std::vector<ActionScore> ranked_one = p.planner.Rank(one_place.particles);
  const Recommendation local = Recommend(ranked_one, &routes, one_place.particles, false, 0);
  EXPECT_FALSE(local.route);
  EXPECT_EQ(local.action, ranked_one.front().action.name);
  EXPECT_TRUE(Recommend({}, nullptr, split.particles, false, 0).action.empty());
}

TEST(RoutePlannerTest, RefusesOptionsOutOfRange) {
  Paper p;
  auto make = [&p](RouteOptions o) { RoutePlanner r(p.planner, {}, o); };
  RouteOptions o;
  o.depth = 0;
  EXPECT_THROW(make(o), Error);
  o = {};
  o.samples = 0;
  EXPECT_THROW(make(o), Error);
  o = {};
  o.min_weight = 0;
  EXPECT_THROW(make(o), Error);
  o = {};
  o.max_ratio = 1;
  EXPECT_THROW(make(o), Error);
  o = {};
  o.min_separation = std::nan("");
  EXPECT_THROW(make(o), Error);
  EXPECT_NO_THROW(make(RouteOptions{}));
}

}  // namespace
}  // namespace semloc::plan
