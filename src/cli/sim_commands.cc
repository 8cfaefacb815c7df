// `semloc sim`: the simulator and the closed-loop evaluation of issue 7
// (sim/simulator.h, sim/closed_loop.h), and `semloc sim scene`: the paper's
// figs 5 and 6 (sim/paper_scene.h). Usage: docs/simulator.md.
//
//   semloc sim --map MAP --policy active|forward|random|all|oracle --trials N --seed S
//              --max-steps K [--json]          closed-loop trials, summary
//   semloc sim --map MAP --steps K --out LOG.jsonl   one run as a detection log
//   semloc sim scene --map MAP --out-dir DIR         figs 5 and 6 as PNGs

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <thread>
#include <utility>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/progress.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/output_file.h"
#include "contextmap/checked_map.h"
#include "map/map.h"

#ifdef SEMLOC_HAVE_CLOSED_LOOP
#include "contextmap/contextual_map.h"
#include "log/detection_log.h"
#include "plan/actions.h"
#include "plan/observation_predictor.h"
#include "sim/closed_loop.h"
#include "sim/gain_calibration.h"
#include "sim/paper_scene.h"
#endif

namespace semloc::cli {

#ifdef SEMLOC_HAVE_CLOSED_LOOP
namespace {

struct SimArgs {
  std::string map_path, policy = "active", out_path, rules_dir, trials_csv, trace_path;
  int trials = 200, max_steps = 40, steps = 0, particles = 2000, threads = 0, trial = 0;
  int forward_steps = 3, lookahead = 1, oracle_samples = sim::ClosedLoopOptions{}.oracle_samples;
  double plan_bin_theta_deg = 10, plan_bin_xy = 0.5;
  plan::ActionOptions plan_actions;  // costs of the active policy's actions
  double plan_alpha = plan::PlannerOptions{}.alpha;
  uint64_t seed = 1;
  bool json = false, no_filter = false, noise_free = false, no_negative = false;
  bool revisit_views = false, plan_noise_free_moves = false, plan_filter_posterior = false;
  bool no_routes = false;
  plan::RouteOptions routes;
  double p_detect_near = -1, p_detect_far = -1;  // < 0: not given
  std::optional<double> z_rand;  // the filter's outlier floor; unset: the map's, else 0.05
  // The simulated robot's noise (sim/simulator.h); unset: SimulatorOptions'.
  std::optional<double> odometry_noise, p_misclass, false_positive_rate, p_implausible,
      symbol_noise_scale;
  OutputFormat format = OutputFormat::kTable;
};

sim::ClosedLoopOptions MakeOptions(const SimArgs& a, sim::Policy policy) {
  if (a.particles < 1) ThrowInput("sim: --particles must be at least 1");
  sim::ClosedLoopOptions o;
  o.policy = policy;
  o.trials = a.trials;
  o.max_steps = a.max_steps;
  o.seed = a.seed;
  o.threads = a.threads > 0 ? a.threads
                            : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  o.plausibility_filter = !a.no_filter;
  o.rules_dir = a.rules_dir;
  if (a.noise_free) o.simulator = sim::SimulatorOptions::NoiseFree();
  if (a.p_detect_near >= 0) o.simulator.p_detect_near = a.p_detect_near;
  if (a.p_detect_far >= 0) o.simulator.p_detect_far = a.p_detect_far;
  if (a.odometry_noise) {
    const double n = *a.odometry_noise;
    o.simulator.odometry = localize::OdometryNoise{n, n, n, n};
  }
  if (a.p_misclass) o.simulator.p_misclass = *a.p_misclass;
  if (a.false_positive_rate) o.simulator.false_positive_rate = *a.false_positive_rate;
  if (a.p_implausible) o.simulator.p_implausible = *a.p_implausible;
  if (a.symbol_noise_scale)
    o.simulator.range_noise_scale = o.simulator.bearing_noise_scale = *a.symbol_noise_scale;
  o.measurement.negative_information = !a.no_negative;
  o.measurement.z_rand = a.z_rand;
  o.filter.particles = o.filter.max_particles = a.particles;
  o.filter.min_particles = localize::DefaultMinParticles(a.particles, a.particles);
  o.planner.actions = a.plan_actions;
  o.planner.actions.max_forward_steps = a.forward_steps;
  o.planner.alpha = a.plan_alpha;
  o.planner.lookahead = a.lookahead;
  o.revisit_views = a.revisit_views;
  o.oracle_samples = a.oracle_samples;
  if (a.no_routes)
    o.routes.reset();
  else
    o.routes = a.routes;
  o.planner_knows_motion_noise = !a.plan_noise_free_moves;
  o.planner_filter_posterior = a.plan_filter_posterior;
  o.planner.bin_theta = a.plan_bin_theta_deg * std::numbers::pi / 180;
  o.planner.bin_xy = a.plan_bin_xy;
  return o;
}

void RunTrials(const SimArgs& a) {
  map::Map map = contextmap::LoadCheckedMap(a.map_path, a.rules_dir);
  std::vector<sim::Policy> policies;
  if (a.policy == "all")
    policies = {sim::Policy::kActive, sim::Policy::kForward, sim::Policy::kRandom};
  else
    policies = {sim::ParsePolicy(a.policy)};
  std::unique_ptr<contextmap::ContextualMap> cm;
  std::unique_ptr<plan::ObservationPredictor> predictor;
  for (sim::Policy p : policies)
    if (p == sim::Policy::kActive && !predictor) {
      cm = contextmap::ContextualMap::Build(
          map, a.rules_dir.empty() ? contextmap::DefaultRulesDir() : a.rules_dir);
      predictor = std::make_unique<plan::ObservationPredictor>(*cm);
    }
  std::vector<sim::ClosedLoopSummary> summaries;
  sim::SimulatorOptions simulator;  // the same for every policy
  for (sim::Policy p : policies) {
    ProgressLine progress(std::string("sim ") + sim::PolicyName(p), "trials");
    const sim::ClosedLoopOptions options = MakeOptions(a, p);
    simulator = options.simulator;
    summaries.push_back(sim::RunClosedLoop(
        map, predictor.get(), options,
        [&progress](int d, int t) { progress(static_cast<size_t>(d), static_cast<size_t>(t)); }));
  }
  if (!a.trials_csv.empty()) {
    OutputFile file(a.trials_csv);
    std::ostream& csv = file.stream();
    csv << "policy,trial,success,steps,steps_run,final_error_m,plan_ms,start_x,start_y,"
           "start_theta,detections,rejected,forward_moves,blocked_moves,failure,top_weight,"
           "top_error_m,nearest_particle_m,clusters,injected,turns,turn_gain_expected,"
           "turn_gain_realized,forwards,forward_gain_expected,forward_gain_realized,routed\n";
    for (const sim::ClosedLoopSummary& s : summaries)
      for (const sim::TrialResult& r : s.results)
        csv << s.policy << "," << r.trial << "," << (r.success ? 1 : 0) << "," << r.steps << ","
            << r.steps_run << "," << r.final_error << "," << r.plan_ms << "," << r.start.x << ","
            << r.start.y << "," << r.start.theta << "," << r.detections << "," << r.rejected << ","
            << r.forward_moves << "," << r.blocked_moves << "," << sim::FailureKindName(r.failure)
            << "," << r.final_belief.top_weight << "," << r.final_belief.top_error << ","
            << r.final_belief.nearest_particle << "," << r.final_belief.clusters << ","
            << r.injected << "," << r.turn_gains.actions << "," << r.turn_gains.expected << ","
            << r.turn_gains.realized << "," << r.forward_gains.actions << ","
            << r.forward_gains.expected << "," << r.forward_gains.realized << "," << r.routed
            << "\n";
    file.Commit();
  }
  Table table;
  table.columns = {"policy",
                   "trials",
                   "success_rate",
                   "median_steps",
                   "mean_steps",
                   "p90_steps",
                   "mean_plan_ms",
                   "median_steps_successful",
                   "mean_final_error_m"};
  for (const sim::ClosedLoopSummary& s : summaries)
    table.rows.push_back({s.policy, static_cast<int64_t>(s.trials), s.success_rate, s.median_steps,
                          s.mean_steps, s.p90_steps, s.mean_plan_ms, s.median_steps_successful,
                          s.mean_final_error});
  if (a.json && summaries.size() == 1) {
    // One policy: one object with the field names.
    nlohmann::json j = TableJson(table)[0];
    j["map"] = a.map_path;
    j["seed"] = a.seed;
    j["max_steps"] = a.max_steps;
    j["particles"] = a.particles;
    j["forward_mode"] = plan::ForwardModeName(a.plan_actions.along_corridor);
    j["plausibility_filter"] = !a.no_filter;
    localize::MeasurementOptions measurement;
    measurement.z_rand = a.z_rand;
    localize::OutlierFloor floor = localize::DescribeOutlierFloor("contextual", map, measurement);
    j["z_rand"] = floor.z_rand;
    j["z_rand_source"] = floor.source;
    const sim::SimulatorOptions& so = simulator;
    j["simulator"] = {
        {"odometry",
         {so.odometry.alpha1, so.odometry.alpha2, so.odometry.alpha3, so.odometry.alpha4}},
        {"p_misclass", so.p_misclass},
        {"false_positive_rate", so.false_positive_rate},
        {"p_implausible", so.p_implausible},
        {"range_noise_scale", so.range_noise_scale},
        {"bearing_noise_scale", so.bearing_noise_scale}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  PrintTable(table, a.json ? OutputFormat::kJson : a.format, std::cout);
}

// `semloc sim --trace`: one CSV row per frame of the recorded run (sim::BeliefTrace;
// the columns of a cluster the belief does not have are empty).
void WriteTrace(std::ostream& csv, const std::vector<sim::BeliefTrace>& trace) {
  csv.precision(10);
  csv << "step,action,blocked,truth_x,truth_y,truth_theta,detections,rejected,particles,injected,"
         "entropy,weight_near_truth,localized";
  for (int c = 1; c <= 3; ++c)
    for (const char* field : {"weight", "x", "y", "theta", "error_m"})
      csv << ",cluster" << c << "_" << field;
  csv << "\n";
  for (const sim::BeliefTrace& t : trace) {
    csv << t.step << "," << t.action << "," << (t.blocked ? 1 : 0) << "," << t.truth.x << ","
        << t.truth.y << "," << t.truth.theta << "," << t.detections << "," << t.rejected << ","
        << t.particles << "," << t.injected << "," << t.entropy << "," << t.weight_near_truth << ","
        << (t.localized ? 1 : 0);
    for (size_t c = 0; c < 3; ++c) {
      if (c < t.clusters.size()) {
        const sim::BeliefTrace::Cluster& k = t.clusters[c];
        csv << "," << k.weight << "," << k.pose.x << "," << k.pose.y << "," << k.pose.theta << ","
            << k.error;
      } else {
        csv << ",,,,,";
      }
    }
    csv << "\n";
  }
}

void WriteLog(const SimArgs& a) {
  map::Map map = contextmap::LoadCheckedMap(a.map_path, a.rules_dir);
  sim::Policy policy = sim::ParsePolicy(a.policy == "all" ? "active" : a.policy);
  std::unique_ptr<contextmap::ContextualMap> cm;
  std::unique_ptr<plan::ObservationPredictor> predictor;
  if (policy == sim::Policy::kActive) {
    cm = contextmap::ContextualMap::Build(
        map, a.rules_dir.empty() ? contextmap::DefaultRulesDir() : a.rules_dir);
    predictor = std::make_unique<plan::ObservationPredictor>(*cm);
  }
  SimArgs b = a;
  b.max_steps = a.steps;
  // Both files are opened before the run, so that a path that cannot be
  // written fails before the work, and are complete or absent (OutputFile):
  // a run that fails leaves neither behind.
  OutputFile out(a.out_path);
  std::optional<OutputFile> trace_csv;
  if (!a.trace_path.empty()) trace_csv.emplace(a.trace_path);
  sim::TrialResult r;
  std::vector<sim::BeliefTrace> trace;
  std::vector<log::Frame> frames = sim::RecordRun(map, predictor.get(), MakeOptions(b, policy), &r,
                                                  a.trial, a.trace_path.empty() ? nullptr : &trace);
  if (trace_csv) WriteTrace(trace_csv->stream(), trace);
  for (const log::Frame& f : frames) log::WriteFrame(out.stream(), f);
  if (trace_csv) trace_csv->Commit();
  out.Commit();
  nlohmann::json j = {{"out", a.out_path},
                      {"frames", frames.size()},
                      {"policy", sim::PolicyName(policy)},
                      {"seed", a.seed},
                      {"trial", a.trial},
                      {"detections", r.detections},
                      {"localized", r.success},
                      {"localized_at_step", r.success ? nlohmann::json(r.steps) : nullptr},
                      {"failure", sim::FailureKindName(r.failure)}};
  if (!a.trace_path.empty()) j["trace"] = a.trace_path;
  std::cout << j.dump(2) << "\n";
}

struct CalibrateArgs {
  SimArgs sim;  // map, particles, seed, noise and filter switches as `semloc sim`
  sim::GainCalibrationOptions calibration;
};

void RunCalibration(const CalibrateArgs& a) {
  map::Map map = contextmap::LoadCheckedMap(a.sim.map_path, a.sim.rules_dir);
  auto cm = contextmap::ContextualMap::Build(
      map, a.sim.rules_dir.empty() ? contextmap::DefaultRulesDir() : a.sim.rules_dir);
  plan::ObservationPredictor predictor(*cm);
  sim::GainCalibrationOptions c = a.calibration;
  c.seed = a.sim.seed;
  const sim::GainCalibration g =
      sim::CalibrateGains(map, predictor, MakeOptions(a.sim, sim::Policy::kActive), c);
  Table t;
  t.columns = {"belief",        "action",          "kind",          "belief_entropy",
               "expected_gain", "realised_filter", "realised_bayes"};
  for (const sim::ActionCalibration& r : g.rows)
    t.rows.push_back({static_cast<int64_t>(r.belief), r.action,
                      std::string(r.turn ? "turn" : "forward"), r.belief_entropy, r.expected_gain,
                      r.realised_filter, r.realised_bayes});
  auto means = [](const sim::GainCalibration::Means& m) {
    return nlohmann::json{{"actions", m.actions},
                          {"expected_gain", m.expected},
                          {"realised_filter", m.realised_filter},
                          {"realised_bayes", m.realised_bayes}};
  };
  const OutputFormat format = a.sim.json ? OutputFormat::kJson : a.sim.format;
  if (format == OutputFormat::kJson) {
    nlohmann::json j = {{"map", a.sim.map_path},        {"seed", a.sim.seed},
                        {"beliefs", c.beliefs},         {"draws", c.draws},
                        {"particles", a.sim.particles}, {"forward", means(g.forward)},
                        {"turn", means(g.turn)},        {"rows", TableJson(t)}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  PrintTable(t, format, std::cout);
  if (format == OutputFormat::kTable)
    for (const auto& [name, m] : {std::pair{"forward", g.forward}, std::pair{"turn", g.turn}})
      std::cout << name << ": " << m.actions << " actions, expected gain " << m.expected
                << " nats, realised " << m.realised_filter << " (filter), " << m.realised_bayes
                << " (filter likelihood on the planner's moved particles)\n";
}

void RegisterCalibrate(CLI::App* sim) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = sim->add_subcommand(
      "calibrate",
      "Does the planner's expected information gain match what the filter takes? For\n"
      "--beliefs situations (global start, 1..--max-warmup random actions) every action is\n"
      "scored (eq 17 via eq 19) and executed --draws times from truths drawn from the belief;\n"
      "prints expected and realised gains per action and their means by kind (nats;\n"
      "sim/gain_calibration.h, docs/planner.md).");
  cmd->add_option("--map", args->sim.map_path, "map file (JSON)")->required();
  cmd->add_option("--beliefs", args->calibration.beliefs, "situations scored")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--draws", args->calibration.draws, "truths drawn per belief and action")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--max-warmup", args->calibration.max_warmup,
                  "random actions before a belief is scored: 1..N")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--seed", args->sim.seed, "random seed")
      ->check(AtLeastZero())
      ->capture_default_str();
  cmd->add_option("--particles", args->sim.particles, "particles of the filter (KLD maximum)")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_flag("--plan-noise-free-moves", args->sim.plan_noise_free_moves,
                "the planner moves its particles without the filter's odometry noise");
  cmd->add_flag("--plan-filter-posterior", args->sim.plan_filter_posterior,
                "the planner's posteriors are the filter's contextual update (eq 18)");
  cmd->add_flag("--no-filter", args->sim.no_filter, "skip the plausibility filter");
  cmd->add_flag("--noise-free", args->sim.noise_free, "exact motion and detections");
  AddZRandOption(cmd, &args->sim.z_rand);
  AddForwardModeOption(cmd, &args->sim.plan_actions.along_corridor);
  cmd->add_option("--rules", args->sim.rules_dir, "rules folder (default: the bundled rules/)");
  cmd->add_flag("--json", args->sim.json, "print JSON (same as --format json)");
  AddFormatOption(cmd, &args->sim.format);
  cmd->callback([args] { RunCalibration(*args); });
}

struct SceneArgs {
  std::string map_path, out_dir, rules_dir, first_class = "doorplate_a", node;
  int heading = -1, particles = 5000, observations = 3, lookahead = 1;
  double filter_noise = -1;  // < 0: not given
  uint64_t seed = 1;
  bool no_negative = false, along_corridor = false;
  std::optional<double> z_rand;  // unset: the map's floor, else 0.05
};

void RegisterScene(CLI::App* sim) {
  auto args = std::make_shared<SceneArgs>();
  CLI::App* cmd = sim->add_subcommand(
      "scene",
      "The paper's figs 5 and 6: the robot sees one Type A doorplate (belief: one mode per\n"
      "look-alike doorplate), the planner picks the action of largest information gain, the\n"
      "robot executes it, sees a distinctive landmark and the belief collapses. Prints mode\n"
      "counts, the ranking, entropies as JSON; writes fig5_belief.png and fig6_belief.png.");
  cmd->add_option("--map", args->map_path, "map file (JSON)")->required();
  cmd->add_option("--out-dir", args->out_dir, "folder for fig5_belief.png and fig6_belief.png");
  cmd->add_option("--class", args->first_class, "class of the first view's landmark")
      ->capture_default_str();
  cmd->add_option("--node", args->node, "start node id (default: the first fitting view)");
  cmd->add_option("--heading", args->heading, "start heading sector 0..7 (0 = +x, 2 = +y)");
  cmd->add_option("--particles", args->particles, "particles")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--observations", args->observations, "frames taken standing still at a view")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed")->check(AtLeastZero())->capture_default_str();
  cmd->add_option("--rules", args->rules_dir, "rules folder (default: the bundled rules/)");
  cmd->add_option("--lookahead", args->lookahead, "planner: 1 = greedy, 2 = two-step sequences")
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  cmd->add_option("--filter-noise", args->filter_noise,
                  "odometry noise alpha1..4 of the filter (default: the robot's, as in closed-loop "
                  "trials: 0.01 for the noise-free scene)")
      ->check(FiniteRange(0.0, 10.0));
  cmd->add_flag("--no-negative-information", args->no_negative,
                "the filter ignores landmarks it predicts in view but the frame lacks");
  AddZRandOption(cmd, &args->z_rand);
  AddForwardModeOption(cmd, &args->along_corridor);
  cmd->callback([args] {
    map::Map map = contextmap::LoadCheckedMap(args->map_path, args->rules_dir);
    sim::PaperSceneOptions o;
    o.first_class = args->first_class;
    if (!args->node.empty()) o.node = args->node;
    if (args->heading >= 0) o.heading = args->heading;
    o.particles = args->particles;
    o.observations = args->observations;
    o.seed = args->seed;
    o.rules_dir = args->rules_dir;
    o.out_dir = args->out_dir;
    o.measurement.negative_information = !args->no_negative;
    o.measurement.z_rand = args->z_rand;
    o.planner.lookahead = args->lookahead;
    o.planner.actions.along_corridor = args->along_corridor;
    if (args->filter_noise >= 0) {
      const double f = args->filter_noise;
      o.filter_odometry = localize::OdometryNoise{f, f, f, f};
    }
    std::cout << sim::RunPaperScene(map, o).ToJson().dump(2) << "\n";
  });
}

}  // namespace

void RegisterSimCommands(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  const sim::SimulatorOptions kSimDefaults;
  CLI::App* cmd = app.add_subcommand(
      "sim",
      "Closed-loop global-localization trials on a simulated robot (issue 7): a policy\n"
      "(active: largest information gain, eq 20; forward; random) drives, the particle\n"
      "filter localizes from the simulator's detections. Prints success_rate, median_steps,\n"
      "mean_steps, p90_steps (failed trials count as --max-steps), mean_plan_ms. Success:\n"
      "the heaviest cluster holds >= 80% of the weight within 1.0 m of the truth for 3\n"
      "consecutive steps. With --steps K --out LOG.jsonl, writes one run as a detection log\n"
      "with ground truth instead (replay it with `semloc localize`).");
  cmd->add_option("--map", args->map_path, "map file (JSON, schema/map.schema.json)");
  cmd->add_option("--policy", args->policy,
                  "active, forward, random, all (those three; trials only), or oracle (a "
                  "ceiling that knows the true pose: docs/simulator.md)")
      ->check(CLI::IsMember({"active", "forward", "random", "all", "oracle"}))
      ->capture_default_str();
  cmd->add_option("--trials", args->trials, "number of trials")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--max-steps", args->max_steps, "actions per trial at most")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed (trials are deterministic)")
      ->check(AtLeastZero())
      ->capture_default_str();
  cmd->add_option("--particles", args->particles, "particles of the filter (KLD maximum)")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--forward-steps", args->forward_steps, "K of the actions forward_1..forward_K")
      ->check(CLI::Range(1, plan::kMaxForwardSteps))
      ->capture_default_str();
  AddForwardModeOption(cmd, &args->plan_actions.along_corridor);
  cmd->add_option("--lookahead", args->lookahead,
                  "active policy: 1 = greedy one action (eq 20); 2 = score each action by the "
                  "best sequence it starts (the action, then forward 1..K), execute the first")
      ->check(CLI::Range(1, 2))
      ->capture_default_str();
  cmd->add_option("--plan-bin-xy", args->plan_bin_xy,
                  "active policy: position bin of the planner's entropy (eq 15), metres")
      ->check(FiniteRange(0.01, 100.0))
      ->capture_default_str();
  cmd->add_option("--plan-bin-theta", args->plan_bin_theta_deg,
                  "active policy: heading bin of the planner's entropy (eq 15), degrees; 360 "
                  "= entropy of the position only")
      ->check(FiniteRange(0.1, 360.0))
      ->capture_default_str();
  cmd->add_option("--plan-turn-cost", args->plan_actions.turn_cost,
                  "active policy: cost of a turn action (eq 20)")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  cmd->add_option("--plan-forward-cost", args->plan_actions.forward_cost,
                  "active policy: cost per forward step (eq 20)")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  cmd->add_option("--plan-alpha", args->plan_alpha,
                  "active policy: weight of the information gain in the utility (eq 20)")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  cmd->add_flag("--revisit-views", args->revisit_views,
                "active policy: allow turns back to a heading already viewed from the current "
                "spot (default: such turns are left out until the robot has moved)");
  AddRouteOptions(cmd, &args->no_routes, &args->routes, "active policy: ");
  cmd->add_flag("--plan-noise-free-moves", args->plan_noise_free_moves,
                "active policy: the planner moves its particles without the filter's odometry "
                "noise (the planner before session 6; for comparisons)");
  cmd->add_flag("--plan-filter-posterior", args->plan_filter_posterior,
                "active policy: the planner's posterior after each predicted view is the "
                "filter's contextual update (eq 18), not the sensor model's");
  cmd->add_option("--oracle-samples", args->oracle_samples,
                  "oracle policy: outcomes drawn per action from the true pose")
      ->check(AtLeastOne())
      ->capture_default_str();
  cmd->add_option("--threads", args->threads,
                  "worker threads (default: cores); results do not depend on it")
      ->check(AtLeastOne());
  cmd->add_flag("--no-filter", args->no_filter,
                "skip the plausibility filter: every detection reaches the localizer");
  cmd->add_flag("--noise-free", args->noise_free, "exact motion and detections, nothing else");
  cmd->add_option("--p-detect-near", args->p_detect_near,
                  "simulated camera: p_detect at min range (default: the map camera's "
                  "p_detect_near, else 0.95)")
      ->check(FiniteRange(0.0, 1.0));
  cmd->add_option("--p-detect-far", args->p_detect_far,
                  "simulated camera: p_detect at max range (default: the map camera's "
                  "p_detect_far, else 0.6)")
      ->check(FiniteRange(0.0, 1.0));
  // A simulated noise source: unset keeps the simulator's default, which the
  // help text states.
  auto noise_option = [cmd](const char* name, std::optional<double>& value, const std::string& help,
                            const std::string& default_text, const CLI::Validator& check) {
    cmd->add_option(name, value, help + " (default " + default_text + ")")->check(check);
  };
  const localize::OdometryNoise& odometry = kSimDefaults.odometry;
  noise_option("--odometry-noise", args->odometry_noise,
               "simulated robot: odometry noise alpha1..4, all this value; the filter is given "
               "the same",
               CellText(odometry.alpha1) + ", " + CellText(odometry.alpha2) + ", " +
                   CellText(odometry.alpha3) + ", " + CellText(odometry.alpha4),
               FiniteNonNegative());
  noise_option("--p-misclass", args->p_misclass,
               "simulated camera: probability that a detection carries another class's label",
               CellText(kSimDefaults.p_misclass), FiniteRange(0.0, 1.0));
  noise_option("--false-positive-rate", args->false_positive_rate,
               "simulated camera: mean plausible false positives per frame, at most " +
                   CellText(sim::kMaxFalsePositiveRate),
               CellText(kSimDefaults.false_positive_rate),
               FiniteRange(0, sim::kMaxFalsePositiveRate));
  noise_option("--p-implausible", args->p_implausible,
               "simulated camera: probability of one implausible false positive per frame",
               CellText(kSimDefaults.p_implausible), FiniteRange(0.0, 1.0));
  noise_option("--symbol-noise-scale", args->symbol_noise_scale,
               "simulated camera: range and bearing noise as a multiple of the map's sigma_r "
               "and sigma_omega",
               CellText(kSimDefaults.range_noise_scale), FiniteNonNegative());
  cmd->add_flag("--no-negative-information", args->no_negative,
                "the filter ignores landmarks it predicts in view but the frame lacks, even "
                "when the map knows p_detect (for comparisons)");
  AddZRandOption(cmd, &args->z_rand);
  cmd->add_option("--rules", args->rules_dir, "rules folder (default: the bundled rules/)");
  cmd->add_option("--trials-csv", args->trials_csv, "per-trial results as CSV");
  cmd->add_flag("--json", args->json, "print JSON (same as --format json)");
  cmd->add_option("--steps", args->steps, "with --out: actions of the recorded run")
      ->check(AtLeastOne());
  cmd->add_option("--out", args->out_path, "write one run as a detection log (JSON Lines)");
  cmd->add_option("--trial", args->trial,
                  "with --out: record trial I of --seed (its start, noise and choices, as "
                  "numbered in --trials-csv)")
      ->check(AtLeastZero())
      ->capture_default_str();
  cmd->add_option("--trace", args->trace_path,
                  "with --out: the filter's belief after every frame of the recorded run as CSV "
                  "(action, truth, weight within the success radius of the truth, the three "
                  "heaviest clusters and their errors; docs/simulator.md)");
  AddFormatOption(cmd, &args->format);
  RegisterScene(cmd);
  RegisterCalibrate(cmd);
  CLI::App* scene = cmd->get_subcommand("scene");
  CLI::App* calibrate = cmd->get_subcommand("calibrate");
  cmd->callback([args, scene, calibrate] {
    if (scene->parsed() || calibrate->parsed()) return;
    if (args->map_path.empty()) ThrowInput("sim: --map is required");
    if (!args->out_path.empty()) {
      if (args->steps < 1) ThrowInput("sim: --out needs --steps K (K >= 1)");
      // One file for both: the log committed last would silently replace
      // the other.
      std::error_code ec;
      if (!args->trace_path.empty() && (args->trace_path == args->out_path ||
                                        std::filesystem::weakly_canonical(args->trace_path, ec) ==
                                            std::filesystem::weakly_canonical(args->out_path, ec)))
        ThrowInput("sim: --trace and --out name the same file (" + args->out_path +
                   "); give the trace CSV its own path");
      WriteLog(*args);
    } else {
      if (args->steps > 0) ThrowInput("sim: --steps goes with --out LOG.jsonl");
      if (args->trial != 0) ThrowInput("sim: --trial goes with --out LOG.jsonl");
      if (!args->trace_path.empty()) ThrowInput("sim: --trace goes with --out LOG.jsonl");
      RunTrials(*args);
    }
  });
}

#else

// The planner library is not built: no `semloc sim`.
void RegisterSimCommands(CLI::App& /*app*/) {}

#endif

}  // namespace semloc::cli
