// Closed-loop evaluation (issue 7 item 5): global-localization trials in
// which a policy drives the simulated robot (sim/simulator.h) and a particle
// filter (localize/particle_filter.h, contextual model eq 13, optionally
// behind the plausibility filter) localizes it from the simulator's frames.
//
// A trial: the robot starts at a random pose (Simulator::RandomStart), the
// filter is initialised globally (the start is unknown), the first frame is
// observed; then up to max_steps times the policy picks an action, the
// simulator executes it and the frame it returns is filtered, predicted with
// its odometry and weighted. After every frame (step k = actions executed so
// far, from 0) the trial checks success: the highest-weight cluster of the
// filter holds >= cluster_weight of the weight and its mean lies within
// radius metres of the truth. A trial succeeds when this holds for
// `consecutive` frames in a row; its steps are the k of the first of them.
// A trial that never gets there fails; its steps count as max_steps in the
// step statistics (censored, so that failures cannot make a policy look fast).
//
// Policies:
//  - active: plan::Planner::Rank's best action (eq 20). After a forward move
//    that was blocked, forward actions are left out of the next choice (the
//    belief may still say the way is free; repeating the move would change
//    nothing and the robot would stand forever). With `routes` set, a belief
//    split between two distant hypotheses takes the first action of
//    plan::RoutePlanner's best route instead (plan/route_planner.h), unless
//    that route starts with a turn to a heading already viewed from the spot;
//  - forward: forward 1 step; after a blocked move a turn drawn uniformly;
//  - random: an action drawn uniformly from all actions;
//  - oracle: a ceiling, not a policy a robot could run: it knows the true
//    pose. For each action it draws `oracle_samples` outcomes from copies of
//    the simulator placed at the truth (fresh noise, not the draws the trial
//    will make), puts each frame through a copy of the filter, and takes the
//    action whose frames leave the most weight within the success radius of
//    the truth (a frame that passes the success test counts 1 more). What a
//    planner would reach if its belief named the right hypothesis.
//
// Trial i is independent: its simulator, filter and policy draw from seeds
// derived from (seed, i) alone, so results do not depend on the number of
// threads or on which thread ran which trial.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "filter/plausibility_filter.h"
#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "map/map.h"
#include "plan/observation_predictor.h"
#include "plan/planner.h"
#include "plan/route_planner.h"
#include "sim/simulator.h"

namespace semloc::sim {

enum class Policy { kActive, kForward, kRandom, kOracle };
Policy ParsePolicy(const std::string& name);  // throws Error(kInput)
const char* PolicyName(Policy policy);

struct SuccessCriterion {
  double cluster_weight = 0.8;
  double radius = 1.0;  // metres
  int consecutive = 3;
};

struct ClosedLoopOptions {
  Policy policy = Policy::kActive;
  int trials = 200;
  int max_steps = 40;
  uint64_t seed = 1;
  int threads = 1;
  bool plausibility_filter = true;
  std::string rules_dir;  // empty: contextmap::DefaultRulesDir()
  SimulatorOptions simulator;
  localize::ParticleFilterOptions filter;  // its seed is replaced per trial
  // The contextual model's options (negative information, floors).
  localize::MeasurementOptions measurement;
  // The filter's motion model uses the simulator's odometry noise (as a
  // localizer is configured with its robot's calibrated noise) instead of
  // filter.odometry; see FilterOdometryNoise.
  bool filter_knows_odometry_noise = true;
  plan::PlannerOptions planner;
  // The planner moves its particles with the filter's odometry noise
  // (plan/planner.h "Motion noise"); false: noise-free moves, the planner
  // before session 6 (for comparisons).
  bool planner_knows_motion_noise = true;
  // The planner's posteriors are the filter's contextual update (eq 18 with
  // the measurement model's terms, PlannerOptions::filter_posterior) with
  // `measurement`; false: the sensor model's Bayes update.
  bool planner_filter_posterior = false;
  // Active policy: false leaves out a turn to a heading sector already viewed
  // from the current spot (since the last forward move that went anywhere);
  // see the header comment. true: every turn the planner ranks.
  bool revisit_views = false;
  // Active policy: routes of several actions for a split belief
  // (plan/route_planner.h, scored with `measurement`); unset: eq 20 alone.
  std::optional<plan::RouteOptions> routes = plan::RouteOptions{};
  // Oracle policy: outcomes drawn per action (>= 1).
  int oracle_samples = 4;
  SuccessCriterion success;
};

// The odometry noise a filter uses for a simulated robot with `actual`
// noise: the same, but each coefficient at least kMinFilterOdometryNoise,
// so that a noise-free robot still keeps its particle set diverse (a filter
// without motion noise collapses to copies of one particle).
inline constexpr double kMinFilterOdometryNoise = 0.01;
localize::OdometryNoise FilterOdometryNoise(const localize::OdometryNoise& actual);
// The odometry noise of the closed loop's filter: FilterOdometryNoise of the
// simulator's when filter_knows_odometry_noise, else filter.odometry.
localize::OdometryNoise ClosedLoopFilterOdometry(const ClosedLoopOptions& options);
// The options of a trial's particle filter: filter, with `seed` and
// ClosedLoopFilterOdometry.
localize::ParticleFilterOptions ClosedLoopFilterOptions(const ClosedLoopOptions& options,
                                                        uint64_t seed);

// Why a trial failed, from the belief after its last frame (issue 7
// diagnosis; docs/simulator.md "Failures"). "Near the truth" is within
// 2 x SuccessCriterion::radius of it.
enum class FailureKind {
  kNone,        // the trial succeeded
  kTruthLost,   // no particle within radius of the truth (depletion)
  kWrongPlace,  // the heaviest cluster holds >= cluster_weight but lies far from the truth
  kMultimodal,  // the heaviest cluster is far from the truth and holds < cluster_weight
  kPrecision,   // the heaviest cluster is near the truth but too light or its mean > radius
};
const char* FailureKindName(FailureKind kind);

// The filter's belief against the truth after one frame.
struct BeliefCheck {
  double top_weight = 0;         // share of the weight in the heaviest cluster
  double top_error = 0;          // metres, the heaviest cluster's mean vs the truth
  double nearest_particle = 0;   // metres, the particle nearest the truth
  int clusters = 0;              // clusters of ComputeEstimate (at most 5 listed)
  double weight_near_truth = 0;  // share of the weight within SuccessCriterion::radius of the truth
};

// The active policy's expected information gain (eq 17, as the planner
// computed it for the action it chose) against the gain the filter realised
// on the frame after the action: its entropy (eq 15) after the motion update
// minus after the measurement update (resampling and recovery injection
// included), summed over the actions of one kind.
struct GainRecord {
  int actions = 0;
  double expected = 0, realized = 0;  // nats, sums
};

struct TrialResult {
  int trial = 0;
  bool success = false;
  int steps = 0;           // see the header comment (max_steps when failed)
  int steps_run = 0;       // actions executed
  double final_error = 0;  // metres, estimate vs truth after the last frame
  double plan_ms = 0;      // total time the policy took to decide
  int decisions = 0;
  int routed = 0;  // active policy: decisions taken from RoutePlanner
  int detections = 0, rejected = 0;
  int forward_moves = 0, blocked_moves = 0;  // executed forward actions, of which blocked
  GainRecord turn_gains, forward_gains;      // active policy only
  int injected = 0;                          // random particles the filter's recovery injected
  BeliefCheck final_belief;                  // after the last frame
  FailureKind failure = FailureKind::kNone;
  Pose2 start;
};

// The failure kind of a trial that ended with belief `b` (kNone if success).
FailureKind ClassifyFailure(bool success, const BeliefCheck& b, const SuccessCriterion& criterion);

struct ClosedLoopSummary {
  std::string policy;
  int trials = 0, successes = 0;
  double success_rate = 0;
  double median_steps = 0, mean_steps = 0, p90_steps = 0;  // failures as max_steps
  double median_steps_successful = 0;                      // over successful trials (0 when none)
  double mean_plan_ms = 0;                                 // per decision
  double mean_final_error = 0;
  std::vector<TrialResult> results;  // by trial index
};

// Progress: trials done of total (called from worker threads, serialised).
using TrialProgressFn = std::function<void(int done, int total)>;

// Runs the trials. `predictor` is needed for the active policy (nullptr
// otherwise is fine for forward/random); it is shared read-only by the
// threads. Throws Error(kInput) for bad options (trials < 1, max_steps < 1,
// threads < 1, oracle_samples < 1, active without predictor).
ClosedLoopSummary RunClosedLoop(const map::Map& map, const plan::ObservationPredictor* predictor,
                                const ClosedLoopOptions& options,
                                const TrialProgressFn& progress = nullptr);

// The filter's belief after one frame of a recorded trial, against the truth
// (why a trial failed, frame by frame: `semloc sim --trace`).
struct BeliefTrace {
  int step = 0;                  // actions executed before the frame
  std::string action;            // the action that led to the frame ("" for step 0)
  bool blocked = false;          // that action was a forward move the walls stopped
  Pose2 truth;                   // the robot's true pose at the frame
  int detections = 0;            // detections of the frame, before the plausibility filter
  int rejected = 0;              // of which the plausibility filter dropped
  int particles = 0;             // the filter's particle count after the frame
  int injected = 0;              // recovery particles of the frame's update
  double entropy = 0;            // eq 15, nats
  double weight_near_truth = 0;  // share of the weight within SuccessCriterion::radius of the truth
  bool localized = false;        // the frame passes the success test (Localized)
  // The heaviest clusters (ParticleFilter::ComputeEstimate, at most 3): the
  // share of the weight, the mean pose, and the mean's distance to the truth.
  struct Cluster {
    double weight = 0;
    Pose2 pose;
    double error = 0;
  };
  std::vector<Cluster> clusters;
};

// Trial `trial` of the seed (the same start, noise and choices as trial
// `trial` of RunClosedLoop) driven for exactly max_steps actions; returns
// every frame (the first without odometry), each with its truth: a detection
// log `semloc localize` can replay. `result` (optional) gets the trial's
// outcome, `trace` (optional) one BeliefTrace per frame. Throws
// Error(kInput) for max_steps < 1 or trial < 0.
std::vector<log::Frame> RecordRun(const map::Map& map, const plan::ObservationPredictor* predictor,
                                  const ClosedLoopOptions& options, TrialResult* result = nullptr,
                                  int trial = 0, std::vector<BeliefTrace>* trace = nullptr);

// The closed loop's plausibility filter (rules_dir's rules/plausibility.dl);
// null when !plausibility_filter.
std::unique_ptr<filter::PlausibilityFilter> MakePlausibilityFilter(
    const map::Map& map, const ClosedLoopOptions& options);

// One frame of a trial: the plausibility filter (when given) drops the
// implausible detections, the particle filter predicts with the frame's
// odometry and updates with the contextual model (eq 13). With
// measure_gain, `gain` is eq 17 as realised: the moved belief's eq 15
// entropy minus the updated one's.
struct FrameOutcome {
  double gain = 0;
  int rejected = 0;  // detections the plausibility filter dropped
  int injected = 0;  // recovery particles of the update
};
FrameOutcome TakeFrame(const log::Frame& frame, filter::PlausibilityFilter* plausibility,
                       localize::ParticleFilter& pf, localize::ContextualModel& model,
                       bool measure_gain);

// `planner` with its sensor model told whether the filter applies negative
// information (measurement.negative_information), and its motion noise set
// to the filter's odometry noise (none: noise-free moves), so that the
// planner expects from a view and a move what the filter will take from them.
plan::PlannerOptions PlannerFor(const plan::PlannerOptions& planner,
                                const localize::MeasurementOptions& measurement,
                                std::optional<localize::OdometryNoise> filter_odometry);
// The planner of a closed-loop run's active policy: PlannerFor with the
// filter's odometry noise (none when !planner_knows_motion_noise).
plan::PlannerOptions ClosedLoopPlanner(const ClosedLoopOptions& options);

// Median and the p-quantile (nearest rank) of values (empty -> 0).
double Median(std::vector<double> values);
double Quantile(std::vector<double> values, double p);

// The seed of trial i's random source number `stream` (SplitMix64 mixing).
uint64_t TrialSeed(uint64_t seed, int trial, int stream);

}  // namespace semloc::sim
