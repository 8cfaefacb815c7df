#include "sim/closed_loop.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <thread>

#include "common/counter_random.h"
#include "common/error.h"
#include "context/symbol_model.h"
#include "filter/plausibility_filter.h"
#include "localize/measurement_model.h"
#include "plan/actions.h"
#include "plan/observation_predictor.h"

namespace semloc::sim {
namespace {

// Chooses the next action of one trial.
class PolicyRunner {
 public:
  PolicyRunner(Policy policy, const std::vector<plan::Action>& actions,
               const plan::Planner* planner, bool revisit_views, uint64_t seed)
      : policy_(policy),
        actions_(actions),
        planner_(planner),
        revisit_views_(revisit_views),
        rng_(seed) {
    for (size_t i = 0; i < actions_.size(); ++i)
      (actions_[i].kind == plan::Action::Kind::kTurn ? turns_ : forwards_).push_back(i);
    viewed_.fill(false);
    viewed_[0] = true;  // the first frame's view
  }

  const plan::Action& Choose(const std::vector<localize::Particle>& particles, bool blocked) {
    switch (policy_) {
      case Policy::kRandom:
        return actions_[Uniform(actions_.size())];
      case Policy::kForward:
        if (blocked || forwards_.empty()) return actions_[turns_[Uniform(turns_.size())]];
        return actions_[forwards_.front()];
      case Policy::kActive:
        break;
      case Policy::kOracle:  // RunTrial asks OracleChoice
        ThrowRuntime("sim: the oracle policy does not choose from the belief");
    }
    std::vector<plan::ActionScore> ranked = planner_->Rank(particles);
    if (const plan::ActionScore* s = plan::BestAllowed(ranked, blocked, Viewed()))
      if (const plan::Action* a = Chosen(*s)) return *a;
    return actions_[turns_.empty() ? 0 : turns_.front()];
  }
  // Active policy: the first action of a route (plan/route_planner.h); it
  // has no eq 17 gain of its own.
  const plan::Action& Routed(const plan::Action& action) {
    last_gain_ = std::numeric_limits<double>::quiet_NaN();
    const plan::Action* a = Configured(action);
    return a ? *a : action;
  }
  // Active policy: the planner's information gain (eq 17) of the last choice
  // (NaN after a routed one).
  double last_gain() const { return last_gain_; }

  // What the robot did: a turn takes the view of its new heading sector (relative to
  // the spot's first heading); a forward move that went anywhere starts a new spot. A
  // blocked forward move in corridor mode still turned onto its corridor's axis
  // (`odom_turn`): it takes the view of the sector that turn rounds to (usually the
  // one it faced: the turn is under 40 degrees).
  void Executed(const plan::Action& action, bool blocked, double odom_turn) {
    if (action.kind == plan::Action::Kind::kTurn) {
      heading_ = (heading_ + action.sector) % kSectors;
    } else if (blocked) {
      heading_ = (heading_ + plan::ObservationPredictor::NearestSector(odom_turn)) % kSectors;
    } else {
      viewed_.fill(false);
      heading_ = 0;
    }
    viewed_[heading_] = true;
  }

  // The views taken from this spot, relative to the current heading
  // (plan::ViewedSectors); none with revisit_views.
  plan::ViewedSectors Viewed() const {
    plan::ViewedSectors viewed = 0;
    if (revisit_views_) return viewed;
    for (int k = 1; k < kSectors; ++k)
      if (viewed_[(heading_ + k) % kSectors]) viewed |= 1u << k;
    return viewed;
  }

 private:
  static constexpr int kSectors = context::kBearingSectors;

  // The configured action of the same name as `action` (null if none is).
  const plan::Action* Configured(const plan::Action& action) const {
    for (const plan::Action& a : actions_)
      if (a.name == action.name) return &a;
    return nullptr;
  }
  // The configured action the planner scored as `s` (null if none is), and
  // its expected gain remembered for last_gain().
  const plan::Action* Chosen(const plan::ActionScore& s) {
    const plan::Action* a = Configured(s.action);
    if (a) last_gain_ = s.information_gain;
    return a;
  }
  size_t Uniform(size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng_); }

  Policy policy_;
  const std::vector<plan::Action>& actions_;
  const plan::Planner* planner_;
  bool revisit_views_;
  std::mt19937_64 rng_;
  std::vector<size_t> turns_, forwards_;
  // Active policy: the heading sectors viewed from the current spot, relative to the
  // heading the robot had when it got there.
  std::array<bool, kSectors> viewed_;
  int heading_ = 0;
  double last_gain_ = 0;
};

// The belief against the truth (the success test and the failure analysis).
// `estimate` (optional) gets the filter's estimate the check used, its
// hypotheses' weights as shares of the total weight.
BeliefCheck CheckBelief(const localize::ParticleFilter& pf, const Pose2& truth, double radius,
                        double* error, localize::Estimate* estimate = nullptr) {
  localize::Estimate e = pf.ComputeEstimate();
  BeliefCheck b;
  double total = 0, near = 0;
  b.nearest_particle = std::numeric_limits<double>::infinity();
  for (const localize::Particle& p : pf.particles()) {
    total += p.weight;
    const double d = (p.pose.position() - truth.position()).Norm();
    b.nearest_particle = std::min(b.nearest_particle, d);
    if (d <= radius) near += p.weight;
  }
  if (total > 0) b.weight_near_truth = near / total;
  *error = (e.pose.position() - truth.position()).Norm();
  b.clusters = static_cast<int>(e.hypotheses.size());
  if (e.hypotheses.empty() || total <= 0) {
    b.top_error = std::numeric_limits<double>::infinity();
    return b;
  }
  const localize::Hypothesis& top = e.hypotheses.front();
  b.top_weight = top.weight / total;
  b.top_error = (top.pose.position() - truth.position()).Norm();
  if (estimate) {
    for (localize::Hypothesis& h : e.hypotheses) h.weight /= total;
    *estimate = std::move(e);
  }
  return b;
}

// The trace entry of the frame just taken (see BeliefTrace) from the check and
// the estimate (weights as shares) CheckBelief made of it.
BeliefTrace TraceBelief(const localize::ParticleFilter& pf, const BeliefCheck& check,
                        const localize::Estimate& estimate, const Pose2& truth) {
  BeliefTrace t;
  t.truth = truth;
  t.particles = static_cast<int>(pf.particles().size());
  t.entropy = pf.Entropy();
  t.weight_near_truth = check.weight_near_truth;
  for (const localize::Hypothesis& h : estimate.hypotheses) {
    if (t.clusters.size() == 3) break;
    t.clusters.push_back({h.weight, h.pose, (h.pose.position() - truth.position()).Norm()});
  }
  return t;
}

// Issue 7 item 5: the heaviest cluster holds >= cluster_weight of the weight
// and its mean lies within radius of the truth.
bool Localized(const BeliefCheck& b, const SuccessCriterion& success) {
  return b.top_weight >= success.cluster_weight && b.top_error <= success.radius;
}

// The oracle policy's choice (closed_loop.h): for each action, the sum over
// the outcomes drawn from `seeds` (the same ones for every action, so that
// actions are compared on the same luck) of the weight the filter then holds
// within the success radius of the truth, plus 1 for a frame that passes the
// success test. Works on copies: the trial's simulator and filter do not
// move. Ties go to the earlier action.
const plan::Action& OracleChoice(const std::vector<plan::Action>& actions, const Simulator& sim,
                                 const localize::ParticleFilter& pf,
                                 const localize::ContextualModel& model,
                                 filter::PlausibilityFilter* plausibility,
                                 const ClosedLoopOptions& o, const std::vector<uint64_t>& seeds) {
  const plan::Action* best = &actions.front();
  double best_score = -1;
  for (const plan::Action& action : actions) {
    double score = 0;
    for (uint64_t seed : seeds) {
      Simulator outcome = sim;
      outcome.Reseed(seed);
      localize::ParticleFilter filter = pf;
      localize::ContextualModel m = model;
      TakeFrame(outcome.Execute(action).frame, plausibility, filter, m, false);
      double error = 0;
      const BeliefCheck c = CheckBelief(filter, outcome.pose(), o.success.radius, &error);
      score += c.weight_near_truth + (Localized(c, o.success) ? 1 : 0);
    }
    if (score > best_score) {
      best_score = score;
      best = &action;
    }
  }
  return *best;
}

// The options both a recorded run and the trials need.
void CheckPolicyOptions(const ClosedLoopOptions& o, const plan::ObservationPredictor* predictor) {
  if (o.policy == Policy::kActive && predictor == nullptr)
    ThrowInput("sim: the active policy needs the observation predictor");
  if (o.oracle_samples < 1) ThrowInput("sim: --oracle-samples must be at least 1");
}

struct Worker {
  std::unique_ptr<filter::PlausibilityFilter> plausibility;
};

TrialResult RunTrial(const map::Map& map, const ClosedLoopOptions& o,
                     const std::vector<plan::Action>& actions, const plan::Planner* planner,
                     Worker& worker, int trial, std::vector<log::Frame>* frames = nullptr,
                     std::vector<BeliefTrace>* trace = nullptr) {
  TrialResult r;
  r.trial = trial;
  Simulator sim(map, o.simulator, TrialSeed(o.seed, trial, 0));
  r.start = sim.RandomStart();
  sim.Reset(r.start);
  localize::ParticleFilter pf(map, ClosedLoopFilterOptions(o, TrialSeed(o.seed, trial, 1)));
  pf.InitGlobal();
  localize::ContextualModel model(map, o.measurement);
  std::optional<plan::RoutePlanner> routes;
  if (o.policy == Policy::kActive && o.routes) routes.emplace(*planner, o.measurement, *o.routes);
  PolicyRunner policy(o.policy, actions, planner, o.revisit_views, TrialSeed(o.seed, trial, 2));
  std::mt19937_64 oracle_seeds(TrialSeed(o.seed, trial, 3));
  std::vector<uint64_t> outcome_seeds(o.policy == Policy::kOracle ? o.oracle_samples : 0);

  double realized_gain = 0;
  FrameOutcome last;  // of the frame just taken
  int last_detections = 0;
  auto process = [&](const log::Frame& frame) {
    if (frames) frames->push_back(frame);
    // Eq 17 as realised: recorded for the active policy only.
    const FrameOutcome f =
        TakeFrame(frame, worker.plausibility.get(), pf, model, o.policy == Policy::kActive);
    r.detections += static_cast<int>(frame.detections.size());
    r.rejected += f.rejected;
    r.injected += f.injected;
    realized_gain = f.gain;
    last = f;
    last_detections = static_cast<int>(frame.detections.size());
  };

  log::Frame frame = sim.Observe();
  process(frame);
  int run = 0;  // consecutive localized frames
  bool blocked = false;
  std::string last_action;  // the action that led to the current frame
  for (int step = 0;; ++step) {
    localize::Estimate estimate;  // shares of the weight; for the trace and the routes
    r.final_belief = CheckBelief(pf, sim.pose(), o.success.radius, &r.final_error,
                                 trace || routes ? &estimate : nullptr);
    const bool localized = Localized(r.final_belief, o.success);
    if (trace) {
      BeliefTrace t = TraceBelief(pf, r.final_belief, estimate, sim.pose());
      t.step = step;
      t.action = last_action;
      t.blocked = blocked;
      t.detections = last_detections;
      t.rejected = last.rejected;
      t.injected = last.injected;
      t.localized = localized;
      trace->push_back(std::move(t));
    }
    if (localized) {
      if (++run >= o.success.consecutive && !r.success) {
        r.success = true;
        r.steps = step - o.success.consecutive + 1;
        if (!frames) break;  // a recording runs all its steps
      }
    } else {
      run = 0;
    }
    if (step >= o.max_steps) break;
    auto t0 = std::chrono::steady_clock::now();
    std::optional<plan::RouteChoice> route;
    if (routes) route = routes->Choose(pf.particles(), estimate, blocked, policy.Viewed());
    for (uint64_t& seed : outcome_seeds) seed = oracle_seeds();
    const plan::Action& action =
        o.policy == Policy::kOracle
            ? OracleChoice(actions, sim, pf, model, worker.plausibility.get(), o, outcome_seeds)
        : route ? policy.Routed(route->route.front())
                : policy.Choose(pf.particles(), blocked);
    r.routed += route ? 1 : 0;
    auto t1 = std::chrono::steady_clock::now();
    r.plan_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    ++r.decisions;
    StepResult s = sim.Execute(action);
    blocked = s.blocked;
    last_action = action.name;
    policy.Executed(action, s.blocked, s.frame.odom.dtheta);
    process(s.frame);
    if (o.policy == Policy::kActive && !route) {
      GainRecord& g = action.kind == plan::Action::Kind::kTurn ? r.turn_gains : r.forward_gains;
      ++g.actions;
      g.expected += policy.last_gain();
      g.realized += realized_gain;
    }
    if (action.kind == plan::Action::Kind::kForward) ++r.forward_moves;
    r.blocked_moves += s.blocked ? 1 : 0;
    ++r.steps_run;
  }
  if (!r.success) r.steps = o.max_steps;
  r.failure = ClassifyFailure(r.success, r.final_belief, o.success);
  return r;
}

}  // namespace

std::unique_ptr<filter::PlausibilityFilter> MakePlausibilityFilter(const map::Map& map,
                                                                   const ClosedLoopOptions& o) {
  if (!o.plausibility_filter) return nullptr;
  filter::PlausibilityFilter::Options fo;
  fo.rules_dir = o.rules_dir;
  return std::make_unique<filter::PlausibilityFilter>(map, fo);
}

FrameOutcome TakeFrame(const log::Frame& frame, filter::PlausibilityFilter* plausibility,
                       localize::ParticleFilter& pf, localize::ContextualModel& model,
                       bool measure_gain) {
  FrameOutcome out;
  std::vector<log::Detection> accepted;
  if (plausibility) {
    filter::FilterResult fr = plausibility->Filter(frame);
    out.rejected = static_cast<int>(fr.rejected.size());
    accepted = std::move(fr.accepted);
  } else {
    accepted = frame.detections;
  }
  if (frame.odom.kind != log::Odometry::Kind::kNone) pf.Predict(frame.odom.AsIncrement());
  // The moved belief's entropy minus the updated one's (after the filter's
  // resampling, which keeps each bin's mass up to sampling noise, and its
  // recovery injection, which adds entropy).
  const double moved_entropy = measure_gain ? pf.Entropy() : 0;
  model.BeginFrame(accepted);
  out.injected = pf.Update(model).injected;
  if (measure_gain) out.gain = moved_entropy - pf.Entropy();
  return out;
}

plan::PlannerOptions PlannerFor(const plan::PlannerOptions& planner,
                                const localize::MeasurementOptions& measurement,
                                std::optional<localize::OdometryNoise> filter_odometry) {
  plan::PlannerOptions p = planner;
  p.confusion.negative_information = measurement.negative_information;
  p.motion_noise = filter_odometry;
  return p;
}

plan::PlannerOptions ClosedLoopPlanner(const ClosedLoopOptions& o) {
  plan::PlannerOptions p =
      PlannerFor(o.planner, o.measurement,
                 o.planner_knows_motion_noise
                     ? std::optional<localize::OdometryNoise>(ClosedLoopFilterOdometry(o))
                     : std::nullopt);
  if (o.planner_filter_posterior) p.filter_posterior = o.measurement;
  return p;
}

localize::ParticleFilterOptions ClosedLoopFilterOptions(const ClosedLoopOptions& o, uint64_t seed) {
  localize::ParticleFilterOptions fo = o.filter;
  fo.seed = seed;
  fo.odometry = ClosedLoopFilterOdometry(o);
  return fo;
}

localize::OdometryNoise ClosedLoopFilterOdometry(const ClosedLoopOptions& o) {
  return o.filter_knows_odometry_noise ? FilterOdometryNoise(o.simulator.odometry)
                                       : o.filter.odometry;
}

std::vector<log::Frame> RecordRun(const map::Map& map, const plan::ObservationPredictor* predictor,
                                  const ClosedLoopOptions& o, TrialResult* result, int trial,
                                  std::vector<BeliefTrace>* trace) {
  if (o.max_steps < 1) ThrowInput("sim: --steps must be at least 1");
  if (trial < 0) ThrowInput("sim: --trial must be at least 0");
  CheckPolicyOptions(o, predictor);
  std::vector<plan::Action> actions = plan::MakeActions(map, o.planner.actions);
  std::unique_ptr<plan::Planner> planner;
  if (o.policy == Policy::kActive)
    planner = std::make_unique<plan::Planner>(*predictor, ClosedLoopPlanner(o));
  Worker worker{MakePlausibilityFilter(map, o)};
  std::vector<log::Frame> frames;
  TrialResult r = RunTrial(map, o, actions, planner.get(), worker, trial, &frames, trace);
  if (result) *result = r;
  return frames;
}

localize::OdometryNoise FilterOdometryNoise(const localize::OdometryNoise& actual) {
  auto at_least = [](double a) { return std::max(a, kMinFilterOdometryNoise); };
  return {at_least(actual.alpha1), at_least(actual.alpha2), at_least(actual.alpha3),
          at_least(actual.alpha4)};
}

FailureKind ClassifyFailure(bool success, const BeliefCheck& b, const SuccessCriterion& c) {
  if (success) return FailureKind::kNone;
  if (b.nearest_particle > c.radius) return FailureKind::kTruthLost;
  if (b.top_error <= 2 * c.radius) return FailureKind::kPrecision;
  return b.top_weight >= c.cluster_weight ? FailureKind::kWrongPlace : FailureKind::kMultimodal;
}

const char* FailureKindName(FailureKind kind) {
  switch (kind) {
    case FailureKind::kNone:
      return "none";
    case FailureKind::kTruthLost:
      return "truth_lost";
    case FailureKind::kWrongPlace:
      return "wrong_place";
    case FailureKind::kMultimodal:
      return "multimodal";
    case FailureKind::kPrecision:
      return "precision";
  }
  return "?";
}

Policy ParsePolicy(const std::string& name) {
  if (name == "active") return Policy::kActive;
  if (name == "forward") return Policy::kForward;
  if (name == "random") return Policy::kRandom;
  if (name == "oracle") return Policy::kOracle;
  ThrowInput("unknown policy '" + name + "': use active, forward, random or oracle");
}

const char* PolicyName(Policy policy) {
  switch (policy) {
    case Policy::kActive:
      return "active";
    case Policy::kForward:
      return "forward";
    case Policy::kRandom:
      return "random";
    case Policy::kOracle:
      return "oracle";
  }
  return "?";
}

uint64_t TrialSeed(uint64_t seed, int trial, int stream) {
  // SplitMix64 over a combination of the three: well-spread, reproducible.
  return MixBits(seed + kMixIncrement * (static_cast<uint64_t>(trial) * 4 + stream + 1));
}

double Median(std::vector<double> values) { return Quantile(std::move(values), 0.5); }

double Quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  if (p == 0.5 && values.size() % 2 == 0)
    return 0.5 * (values[values.size() / 2 - 1] + values[values.size() / 2]);
  size_t rank = static_cast<size_t>(std::ceil(p * values.size()));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

ClosedLoopSummary RunClosedLoop(const map::Map& map, const plan::ObservationPredictor* predictor,
                                const ClosedLoopOptions& o, const TrialProgressFn& progress) {
  if (o.trials < 1) ThrowInput("sim: --trials must be at least 1");
  if (o.max_steps < 1) ThrowInput("sim: --max-steps must be at least 1");
  if (o.threads < 1) ThrowInput("sim: --threads must be at least 1");
  CheckPolicyOptions(o, predictor);
  std::vector<plan::Action> actions = plan::MakeActions(map, o.planner.actions);
  std::unique_ptr<plan::Planner> planner;
  if (o.policy == Policy::kActive)
    planner = std::make_unique<plan::Planner>(*predictor, ClosedLoopPlanner(o));

  ClosedLoopSummary summary;
  summary.policy = PolicyName(o.policy);
  summary.trials = o.trials;
  summary.results.resize(o.trials);
  std::atomic<int> next{0};
  std::mutex mutex;
  int done = 0;
  std::exception_ptr failure;
  auto work = [&] {
    try {
      Worker worker{MakePlausibilityFilter(map, o)};
      for (int i = next++; i < o.trials; i = next++) {
        TrialResult r = RunTrial(map, o, actions, planner.get(), worker, i);
        std::lock_guard<std::mutex> lock(mutex);
        summary.results[i] = r;
        ++done;
        if (progress) progress(done, o.trials);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
      next = o.trials;  // stop the others
    }
  };
  int threads = std::min(o.threads, o.trials);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  std::vector<double> steps, successful;
  double plan_ms = 0, errors = 0;
  int decisions = 0;
  for (const TrialResult& r : summary.results) {
    steps.push_back(r.steps);
    if (r.success) {
      ++summary.successes;
      successful.push_back(r.steps);
    }
    plan_ms += r.plan_ms;
    decisions += r.decisions;
    errors += r.final_error;
  }
  summary.success_rate = static_cast<double>(summary.successes) / o.trials;
  summary.median_steps = Median(steps);
  summary.mean_steps = std::accumulate(steps.begin(), steps.end(), 0.0) / o.trials;
  summary.p90_steps = Quantile(steps, 0.9);
  summary.median_steps_successful = Median(successful);
  summary.mean_plan_ms = decisions > 0 ? plan_ms / decisions : 0;
  summary.mean_final_error = errors / o.trials;
  return summary;
}

}  // namespace semloc::sim
