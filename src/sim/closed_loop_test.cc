#include "sim/closed_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include "common/error.h"
#include "contextmap/contextual_map.h"
#include "map/map.h"
#include "plan/observation_predictor.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

using testing::MakeTempDir;
using testing::SourcePath;
using testing::WriteFile;

class ClosedLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    map_ = map::LoadMap(SourcePath("data/maps/paper_corridor.json"));
    cm_ = contextmap::ContextualMap::Build(map_, SourcePath("rules"));
    predictor_ = std::make_unique<plan::ObservationPredictor>(*cm_);
  }
  ClosedLoopOptions Small(Policy policy) {
    ClosedLoopOptions o;
    o.policy = policy;
    o.trials = 4;
    o.max_steps = 15;
    o.seed = 3;
    o.plausibility_filter = false;
    o.rules_dir = SourcePath("rules");
    o.filter.particles = o.filter.max_particles = 400;
    o.filter.min_particles = 100;
    return o;
  }
  map::Map map_;
  std::unique_ptr<contextmap::ContextualMap> cm_;
  std::unique_ptr<plan::ObservationPredictor> predictor_;
};

void ExpectSameResults(const ClosedLoopSummary& a, const ClosedLoopSummary& b) {
  ASSERT_EQ(a.results.size(), b.results.size());
  for (size_t i = 0; i < a.results.size(); ++i) {
    EXPECT_EQ(a.results[i].success, b.results[i].success) << i;
    EXPECT_EQ(a.results[i].steps, b.results[i].steps) << i;
    EXPECT_DOUBLE_EQ(a.results[i].final_error, b.results[i].final_error) << i;
    EXPECT_DOUBLE_EQ(a.results[i].start.x, b.results[i].start.x) << i;
  }
  EXPECT_DOUBLE_EQ(a.success_rate, b.success_rate);
  EXPECT_DOUBLE_EQ(a.mean_steps, b.mean_steps);
}

TEST_F(ClosedLoopTest, ResultsDoNotDependOnTheThreadCount) {
  ClosedLoopOptions o = Small(Policy::kActive);
  o.threads = 1;
  ClosedLoopSummary one = RunClosedLoop(map_, predictor_.get(), o);
  o.threads = 2;
  ClosedLoopSummary two = RunClosedLoop(map_, predictor_.get(), o);
  ExpectSameResults(one, two);
  EXPECT_GT(one.mean_plan_ms, 0);
}

TEST_F(ClosedLoopTest, SummaryIsConsistentWithTheTrials) {
  ClosedLoopOptions o = Small(Policy::kRandom);
  ClosedLoopSummary s = RunClosedLoop(map_, nullptr, o);
  ASSERT_EQ(s.results.size(), 4u);
  int successes = 0;
  double sum = 0;
  for (const TrialResult& r : s.results) {
    EXPECT_GE(r.steps, 0);
    EXPECT_LE(r.steps, o.max_steps);
    if (r.success) {
      ++successes;
      // Success needs `consecutive` good frames after the counted step.
      EXPECT_LE(r.steps + o.success.consecutive - 1, r.steps_run);
    } else {
      EXPECT_EQ(r.steps, o.max_steps);
      EXPECT_EQ(r.steps_run, o.max_steps);
    }
    sum += r.steps;
  }
  EXPECT_EQ(s.successes, successes);
  EXPECT_DOUBLE_EQ(s.success_rate, successes / 4.0);
  EXPECT_DOUBLE_EQ(s.mean_steps, sum / 4);
  EXPECT_EQ(s.mean_plan_ms >= 0, true);
}

TEST_F(ClosedLoopTest, OtherSeedOtherStarts) {
  ClosedLoopOptions o = Small(Policy::kForward);
  o.trials = 2;
  ClosedLoopSummary a = RunClosedLoop(map_, nullptr, o);
  o.seed = 4;
  ClosedLoopSummary b = RunClosedLoop(map_, nullptr, o);
  EXPECT_NE(a.results[0].start.x, b.results[0].start.x);
}

TEST_F(ClosedLoopTest, NoiseFreeActiveSucceedsAndSuccessMeansLocalized) {
  // With exact motion and detections the active policy localizes some random
  // starts; a trial that stops as a success ends with the estimate within the
  // success radius of the truth.
  ClosedLoopOptions o = Small(Policy::kActive);
  o.simulator = SimulatorOptions::NoiseFree();
  o.max_steps = 25;
  ClosedLoopSummary s = RunClosedLoop(map_, predictor_.get(), o);
  EXPECT_GE(s.successes, 1);
  for (const TrialResult& r : s.results)
    if (r.success) {
      EXPECT_LE(r.final_error, o.success.radius) << r.trial;
    }
}

TEST_F(ClosedLoopTest, RecordRunGivesALogWithTruthForEveryStep) {
  ClosedLoopOptions o = Small(Policy::kForward);
  o.max_steps = 12;
  TrialResult r;
  std::vector<log::Frame> frames = RecordRun(map_, nullptr, o, &r);
  ASSERT_EQ(frames.size(), 13u);
  EXPECT_EQ(frames[0].odom.kind, log::Odometry::Kind::kNone);
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].odom.kind, log::Odometry::Kind::kIncrement);
    EXPECT_GT(frames[i].t, frames[i - 1].t);
    ASSERT_TRUE(frames[i].truth.has_value());
  }
  EXPECT_EQ(r.steps_run, 12);
}

// The trace has one entry per frame and agrees with the frames, the trial's
// outcome and the success test: a localized entry is one whose heaviest
// cluster holds >= 80% within 1 m, the trial's steps are the first of three
// localized entries in a row, and the weight near the truth is a share.
TEST_F(ClosedLoopTest, RecordRunTracesTheBeliefOfEveryFrame) {
  for (Policy policy : {Policy::kActive, Policy::kRandom}) {
    ClosedLoopOptions o = Small(policy);
    o.plausibility_filter = true;
    o.max_steps = 20;
    TrialResult r;
    std::vector<BeliefTrace> trace;
    std::vector<log::Frame> frames = RecordRun(map_, predictor_.get(), o, &r, 2, &trace);
    ASSERT_EQ(trace.size(), frames.size());
    int run = 0, first = -1;
    for (size_t i = 0; i < trace.size(); ++i) {
      const BeliefTrace& t = trace[i];
      EXPECT_EQ(t.step, static_cast<int>(i));
      EXPECT_EQ(t.action.empty(), i == 0) << i;
      EXPECT_DOUBLE_EQ(t.truth.x, frames[i].truth->x) << i;
      EXPECT_EQ(t.detections, static_cast<int>(frames[i].detections.size())) << i;
      EXPECT_LE(t.rejected, t.detections) << i;
      EXPECT_GE(t.weight_near_truth, 0);
      EXPECT_LE(t.weight_near_truth, 1 + 1e-12);
      ASSERT_FALSE(t.clusters.empty()) << i;
      ASSERT_LE(t.clusters.size(), 3u);
      double sum = 0;
      for (size_t c = 0; c < t.clusters.size(); ++c) {
        sum += t.clusters[c].weight;
        if (c > 0) {
          EXPECT_GE(t.clusters[c - 1].weight, t.clusters[c].weight);
        }
        EXPECT_NEAR(t.clusters[c].error,
                    (t.clusters[c].pose.position() - t.truth.position()).Norm(), 1e-12);
      }
      EXPECT_LE(sum, 1 + 1e-9);
      EXPECT_EQ(t.localized, t.clusters[0].weight >= o.success.cluster_weight &&
                                 t.clusters[0].error <= o.success.radius)
          << i;
      run = t.localized ? run + 1 : 0;
      if (run == o.success.consecutive && first < 0)
        first = static_cast<int>(i) - o.success.consecutive + 1;
      if (i > 0 && frames[i].odom.dx == 0 && frames[i].odom.dtheta != 0) {
        EXPECT_EQ(t.action.rfind("turn_", 0), 0u) << i << " " << t.action;
      }
    }
    EXPECT_EQ(r.success, first >= 0);
    if (r.success) {
      EXPECT_EQ(r.steps, first);
    }
    // The last entry is the trial's final belief.
    EXPECT_NEAR(trace.back().clusters[0].error, r.final_belief.top_error, 1e-12);
    // Tracing changes nothing of the run.
    TrialResult untraced;
    std::vector<log::Frame> again = RecordRun(map_, predictor_.get(), o, &untraced, 2);
    ASSERT_EQ(again.size(), frames.size());
    EXPECT_DOUBLE_EQ(untraced.final_error, r.final_error);
    EXPECT_DOUBLE_EQ(again.back().truth->x, frames.back().truth->x);
  }
}

// RecordRun(trial i) replays trial i of RunClosedLoop: the same start, the
// same actions and so the same outcome (a failing trial can be looked at).
TEST_F(ClosedLoopTest, RecordRunOfTrialIReplaysTrialIOfTheClosedLoop) {
  ClosedLoopOptions o = Small(Policy::kRandom);
  ClosedLoopSummary s = RunClosedLoop(map_, nullptr, o);
  for (int i : {1, 3}) {
    TrialResult r;
    std::vector<log::Frame> frames = RecordRun(map_, nullptr, o, &r, i);
    ASSERT_TRUE(frames[0].truth.has_value());
    EXPECT_EQ(frames[0].truth->x, s.results[i].start.x) << i;
    EXPECT_EQ(frames[0].truth->y, s.results[i].start.y) << i;
    EXPECT_EQ(r.success, s.results[i].success) << i;
    EXPECT_GE(r.detections, s.results[i].detections) << i;  // it may have stopped early
  }
  EXPECT_NE(RecordRun(map_, nullptr, o, nullptr, 1)[0].truth->x,
            RecordRun(map_, nullptr, o, nullptr, 3)[0].truth->x);
  EXPECT_THROW(RecordRun(map_, nullptr, o, nullptr, -1), Error);
}

// The heading sectors (relative to the spot's first heading) that the active
// policy's recorded run views from each spot it stands at: a frame's odometry
// is the command scaled by the part of it the robot made (a turn's dtheta is
// sector x pi/4; an unblocked forward move drives a whole number of steps,
// straight or after turning onto its corridor, and starts a new spot; a
// blocked one in corridor mode turns by dtheta, which rounds to a sector).
// Returns how many views repeated one already taken from the same spot while
// another sector was still unseen.
int RepeatedViews(const std::vector<log::Frame>& frames, double step_length) {
  std::array<bool, 8> viewed{};
  viewed[0] = true;
  int heading = 0, repeats = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    const log::Odometry& odom = frames[i].odom;
    const double steps = std::hypot(odom.dx, odom.dy) / step_length;
    if (steps > 0.5 && std::abs(steps - std::round(steps)) < 1e-9) {
      viewed.fill(false);
      heading = 0;
    } else if (odom.dtheta != 0) {
      const bool unseen_left = std::find(viewed.begin(), viewed.end(), false) != viewed.end();
      const int sector = static_cast<int>(std::lround(odom.dtheta / (std::numbers::pi / 4)));
      heading = ((heading + sector) % 8 + 8) % 8;
      if (sector != 0 && viewed[heading] && unseen_left) ++repeats;
    }
    viewed[heading] = true;
  }
  return repeats;
}

// The active policy does not turn back to a view it already took from the
// spot it stands at (ClosedLoopOptions::revisit_views false); allowed to, the
// greedy planner does so (the behaviour the option removes: the gain of
// re-looking kept beating a move).
TEST_F(ClosedLoopTest, ActivePolicyTakesEachViewOfASpotOnce) {
  ClosedLoopOptions o = Small(Policy::kActive);
  o.max_steps = 30;
  o.routes.reset();  // a route's actions are the route planner's, not the view rule's
  int repeats_allowed = 0;
  for (uint64_t seed : {1, 2, 3}) {
    o.seed = seed;
    o.revisit_views = false;
    EXPECT_EQ(RepeatedViews(RecordRun(map_, predictor_.get(), o), map_.step_length), 0) << seed;
    o.revisit_views = true;
    repeats_allowed += RepeatedViews(RecordRun(map_, predictor_.get(), o), map_.step_length);
  }
  EXPECT_GT(repeats_allowed, 0);
  // Corridor mode: forward moves turn onto the axis first, blocked or not.
  o.revisit_views = false;
  o.planner.actions.along_corridor = true;
  for (uint64_t seed : {1, 2, 3}) {
    o.seed = seed;
    EXPECT_EQ(RepeatedViews(RecordRun(map_, predictor_.get(), o), map_.step_length), 0) << seed;
  }
}

// Failure kinds from the belief after the last frame (closed_loop.h).
TEST(ClassifyFailureTest, KindsFollowTheBeliefAgainstTheTruth) {
  SuccessCriterion c;  // 0.8 of the weight within 1 m
  EXPECT_EQ(ClassifyFailure(true, {}, c), FailureKind::kNone);
  EXPECT_EQ(ClassifyFailure(false, {0.9, 12.0, 3.0, 2}, c), FailureKind::kTruthLost);
  EXPECT_EQ(ClassifyFailure(false, {0.9, 12.0, 0.2, 2}, c), FailureKind::kWrongPlace);
  EXPECT_EQ(ClassifyFailure(false, {0.5, 12.0, 0.2, 4}, c), FailureKind::kMultimodal);
  EXPECT_EQ(ClassifyFailure(false, {0.6, 0.4, 0.1, 3}, c), FailureKind::kPrecision);
  EXPECT_EQ(ClassifyFailure(false, {0.95, 1.5, 0.1, 1}, c), FailureKind::kPrecision);
  EXPECT_STREQ(FailureKindName(FailureKind::kWrongPlace), "wrong_place");
}

// Every executed action of an active trial is recorded with the planner's
// expected gain and the gain the filter realised; other policies record none.
TEST_F(ClosedLoopTest, ActiveTrialsRecordExpectedAndRealisedGains) {
  ClosedLoopOptions o = Small(Policy::kActive);
  // With routes on, a routed decision has no eq 17 gain and is not recorded.
  ClosedLoopSummary routed = RunClosedLoop(map_, predictor_.get(), o);
  int routed_decisions = 0;
  for (const TrialResult& r : routed.results) {
    EXPECT_EQ(r.turn_gains.actions + r.forward_gains.actions + r.routed, r.steps_run) << r.trial;
    routed_decisions += r.routed;
  }
  EXPECT_GT(routed_decisions, 0);
  o.routes.reset();
  ClosedLoopSummary s = RunClosedLoop(map_, predictor_.get(), o);
  for (const TrialResult& r : s.results) {
    EXPECT_EQ(r.routed, 0) << r.trial;
    EXPECT_EQ(r.turn_gains.actions + r.forward_gains.actions, r.steps_run) << r.trial;
    EXPECT_EQ(r.forward_gains.actions, r.forward_moves) << r.trial;
    EXPECT_GE(r.turn_gains.expected + r.forward_gains.expected, 0) << r.trial;
    EXPECT_NE(r.failure == FailureKind::kNone, !r.success) << r.trial;
  }
  ClosedLoopSummary random = RunClosedLoop(map_, nullptr, Small(Policy::kRandom));
  for (const TrialResult& r : random.results)
    EXPECT_EQ(r.turn_gains.actions + r.forward_gains.actions, 0);
}

// The oracle knows the truth: on the same starts it localizes at least as
// often as the random policy, and sooner; its trials are deterministic and
// do not depend on the thread count (its outcomes come from the trial's own
// seed stream).
TEST_F(ClosedLoopTest, TheOracleIsACeilingForThePassivePolicies) {
  ClosedLoopOptions o = Small(Policy::kOracle);
  o.trials = 8;
  o.max_steps = 20;
  o.filter.particles = o.filter.max_particles = 1000;
  o.oracle_samples = 2;
  o.threads = 2;
  ClosedLoopSummary oracle = RunClosedLoop(map_, nullptr, o);
  ClosedLoopOptions r = o;
  r.policy = Policy::kRandom;
  ClosedLoopSummary random = RunClosedLoop(map_, nullptr, r);
  for (size_t i = 0; i < oracle.results.size(); ++i)
    EXPECT_EQ(oracle.results[i].start.x, random.results[i].start.x) << i;
  EXPECT_GT(oracle.successes, random.successes);  // 7 against 3 of 8 when written
  EXPECT_LT(oracle.mean_steps, random.mean_steps);
  o.threads = 1;
  ExpectSameResults(oracle, RunClosedLoop(map_, nullptr, o));
}

TEST_F(ClosedLoopTest, BadOptionsAreInputErrors) {
  ClosedLoopOptions o = Small(Policy::kActive);
  EXPECT_THROW(RunClosedLoop(map_, nullptr, o), Error);  // active needs the predictor
  o.policy = Policy::kRandom;
  o.trials = 0;
  EXPECT_THROW(RunClosedLoop(map_, nullptr, o), Error);
  EXPECT_THROW(ParsePolicy("greedy"), Error);
  EXPECT_EQ(ParsePolicy("forward"), Policy::kForward);
  EXPECT_EQ(ParsePolicy(PolicyName(Policy::kOracle)), Policy::kOracle);
  o = Small(Policy::kOracle);
  o.oracle_samples = 0;
  EXPECT_THROW(RunClosedLoop(map_, nullptr, o), Error);
  EXPECT_THROW(RecordRun(map_, nullptr, o, nullptr), Error);
}

TEST(PlannerForTest, ThePlannerExpectsWhatTheFilterDoesWithAnEmptyView) {
  plan::PlannerOptions planner;
  planner.alpha = 2.5;
  localize::MeasurementOptions off;
  off.negative_information = false;
  EXPECT_FALSE(PlannerFor(planner, off, std::nullopt).confusion.negative_information);
  EXPECT_TRUE(PlannerFor(planner, {}, std::nullopt).confusion.negative_information);
  EXPECT_EQ(PlannerFor(planner, off, std::nullopt).alpha, 2.5);  // the rest is kept
}

TEST(PlannerForTest, TheClosedLoopPlannerMovesWithTheFiltersOdometryNoise) {
  ClosedLoopOptions o;
  o.simulator.odometry = {0.05, 0.02, 0.005, 0.02};
  ASSERT_TRUE(ClosedLoopPlanner(o).motion_noise.has_value());
  const localize::OdometryNoise n = *ClosedLoopPlanner(o).motion_noise;
  const localize::OdometryNoise f = ClosedLoopFilterOdometry(o);
  EXPECT_EQ(n.alpha1, 0.05);
  EXPECT_EQ(n.alpha3, kMinFilterOdometryNoise);  // the filter's floor, not the robot's 0.005
  EXPECT_EQ(n.alpha3, f.alpha3);
  o.filter_knows_odometry_noise = false;
  o.filter.odometry = {0.3, 0.3, 0.3, 0.3};
  EXPECT_EQ(ClosedLoopPlanner(o).motion_noise->alpha2, 0.3);
  o.planner_knows_motion_noise = false;
  EXPECT_FALSE(ClosedLoopPlanner(o).motion_noise.has_value());
  EXPECT_FALSE(ClosedLoopPlanner(o).filter_posterior.has_value());
  o.planner_filter_posterior = true;
  o.measurement.z_rand = 0.2;
  ASSERT_TRUE(ClosedLoopPlanner(o).filter_posterior.has_value());
  EXPECT_EQ(ClosedLoopPlanner(o).filter_posterior->z_rand, 0.2);  // the filter's own model
}

TEST(StatisticsTest, MedianAndQuantile) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(Median({4, 1, 2, 3}), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9);
  EXPECT_DOUBLE_EQ(Quantile({}, 0.9), 0);
  EXPECT_NE(TrialSeed(1, 0, 0), TrialSeed(1, 0, 1));
  EXPECT_NE(TrialSeed(1, 0, 0), TrialSeed(1, 1, 0));
  EXPECT_EQ(TrialSeed(7, 3, 2), TrialSeed(7, 3, 2));
}

}  // namespace
}  // namespace semloc::sim
