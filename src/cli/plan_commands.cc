// `semloc plan`: the active planner (paper section III, eqs 15-20) on a saved
// belief. Builds the map's contextual map (rules/context.dl), scores every
// action of plan/actions.h by the expected entropy after it (eq 19), the
// information gain (eq 17) and the utility alpha * gain - cost (eq 20), and
// prints them best first, with the action the active policy recommends: eq
// 20's best, or for a belief split between two distant hypotheses the first
// action of the best route (plan/route_planner.h). See plan/planner.h and
// docs/planner.md.
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/validators.h"
#include "common/error.h"
#include "contextmap/checked_map.h"
#include "contextmap/contextual_map.h"
#include "localize/belief_file.h"
#include "localize/measurement_model.h"
#include "localize/motion_model.h"
#include "map/map.h"
#include "plan/planner.h"
#include "plan/route_planner.h"

namespace semloc::cli {
namespace {

struct PlanArgs {
  std::string map_path, belief_path, rules_dir;
  plan::PlannerOptions options;
  double bin_theta_degrees = 10.0;
  // The filter's odometry noise the particles move with (plan/planner.h
  // "Motion noise"): alpha1..4 all this value; default the localizer's.
  double odometry_noise = localize::OdometryNoise{}.alpha1;
  bool noise_free_moves = false;
  bool filter_posterior = false;  // --filter-posterior (plan/planner.h "Filter posterior")
  bool no_routes = false;         // --no-routes: recommend eq 20's best always
  plan::RouteOptions routes;
  bool blocked = false;             // --blocked: the robot's last forward move was
  std::vector<std::string> viewed;  // --viewed: turns whose view this spot has had
  OutputFormat format = OutputFormat::kTable;
};

void RunPlan(PlanArgs a) {
  a.options.bin_theta = a.bin_theta_degrees * std::numbers::pi / 180;
  if (a.filter_posterior) a.options.filter_posterior = localize::MeasurementOptions{};
  if (!a.noise_free_moves) {
    const double n = a.odometry_noise;
    a.options.motion_noise = localize::OdometryNoise{n, n, n, n};
  }
  map::Map map = contextmap::LoadCheckedMap(a.map_path, a.rules_dir);
  localize::BeliefFile belief = localize::ReadBeliefFile(a.belief_path);
  if (!belief.map.empty() && belief.map != map.name)
    std::cerr << a.belief_path << ": warning: the belief is for map '" << belief.map
              << "', planning on '" << map.name << "'\n";
  const std::string rules_dir = a.rules_dir.empty() ? contextmap::DefaultRulesDir() : a.rules_dir;
  auto cm = contextmap::ContextualMap::Build(map, rules_dir);
  std::cerr << cm->warnings();
  plan::ObservationPredictor predictor(*cm);
  plan::Planner planner(predictor, a.options);
  plan::ViewedSectors viewed = 0;
  for (const std::string& turn : a.viewed) {
    const std::optional<int> sector = plan::TurnSector(planner.actions(), turn);
    if (!sector) ThrowInput("--viewed: " + plan::NoSuchTurn(planner.actions(), turn));
    viewed |= 1u << *sector;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<plan::ActionScore> ranked = planner.Rank(belief.particles);
  std::optional<plan::RoutePlanner> routes;
  if (!a.no_routes) routes.emplace(planner, localize::MeasurementOptions{}, a.routes);
  const plan::Recommendation recommended =
      plan::Recommend(ranked, routes ? &*routes : nullptr, belief.particles, a.blocked, viewed);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  Table t;
  t.columns = {
      "rank",        "action",   "expected_entropy", "information_gain", "cost",
      "utility",     "outcomes", "moved_entropy",    "blocked",          "likely_observation",
      "recommended", "route"};
  for (size_t i = 0; i < ranked.size(); ++i) {
    const plan::ActionScore& s = ranked[i];
    const bool take = s.action.name == recommended.action;
    t.rows.push_back({static_cast<int64_t>(i + 1), s.action.name, s.expected_entropy,
                      s.information_gain, s.action.cost, s.utility,
                      static_cast<int64_t>(s.outcomes), s.moved_entropy, s.blocked_weight,
                      predictor.Describe(s.likely_observation), static_cast<int64_t>(take),
                      take && recommended.route ? plan::RouteText(*recommended.route) : ""});
  }
  if (a.format == OutputFormat::kTable) {
    std::cout << "belief: " << belief.particles.size() << " particles, entropy "
              << planner.Entropy(belief.particles) << " nats; planned in " << ms << " ms\n";
    const plan::ConfusionModel& c = planner.confusion();
    std::cout << "sensor: p_detect (" << c.DetectSource() << ")";
    for (size_t d = 0; d < map.symbols.distance.size(); ++d)
      std::cout << " " << map.symbols.distance[d].name << " "
                << c.DetectProbability(static_cast<int>(d));
    std::cout << "; false positives " << c.FalsePositiveRate() << " a frame ("
              << c.FalsePositiveSource() << ")";
    std::cout << "; an empty frame "
              << (c.EmptyObservationInforms() ? "is evidence (negative information)"
                                              : "leaves the belief unchanged")
              << "\n";
    std::cout << "actions: forward 1.." << a.options.actions.max_forward_steps << " x "
              << map.step_length << " m "
              << (a.options.actions.along_corridor ? "along the corridor" : "straight")
              << " (--forward-mode), 7 turns\n";
    std::cout << "recommended: " << recommended.action << " ("
              << (a.no_routes ? std::string("eq 20's best; --no-routes")
                              : plan::WhyRecommended(recommended, true))
              << ")\n";
  }
  PrintTable(t, a.format, std::cout);
}

}  // namespace

void RegisterPlanCommands(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Score the planner's actions on a belief (eqs 15-20): for each action the expected\n"
      "entropy after it (eq 19, nats), the information gain (eq 17), its cost and the\n"
      "utility alpha * gain - cost (eq 20), best first, and the action the active policy\n"
      "recommends (eq 20's best, or the first action of the best route when the belief is\n"
      "split between two distant hypotheses). Exit 2 on a bad map or belief.");
  cmd->add_option("--map", args->map_path, "map file (JSON, schema/map.schema.json)")->required();
  cmd->add_option("--belief", args->belief_path,
                  "belief file (JSON, schema/belief.schema.json; `semloc localize --belief-out`)")
      ->required();
  cmd->add_option("--rules", args->rules_dir,
                  "rules folder (default: $SEMLOC_RULES_DIR, else semloc's own rules/)");
  cmd->add_option("--max-forward", args->options.actions.max_forward_steps,
                  "K: forward actions of 1..K steps (step length from the map)")
      ->check(CLI::Range(1, plan::kMaxForwardSteps))
      ->capture_default_str();
  cmd->add_option("--forward-cost", args->options.actions.forward_cost, "cost per forward step")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  cmd->add_option("--turn-cost", args->options.actions.turn_cost, "cost of a turn")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  AddForwardModeOption(cmd, &args->options.actions.along_corridor);
  cmd->add_option("--alpha", args->options.alpha, "weight of the information gain (eq 20)")
      ->check(FiniteNonNegative())
      ->capture_default_str();
  // --p-detect and --false-positives fill the sensor model's optionals
  // directly: unset, the model takes them from the map's camera.
  cmd->add_option("--p-detect", args->options.confusion.p_detect,
                  "sensor model: probability that a visible landmark is detected, for every "
                  "distance\n(default: the map camera's p_detect_near/far at each distance "
                  "symbol's reference\ndistance when the map gives them, else 0.9)")
      ->check(FiniteRange(0.0, 1.0));
  cmd->add_option("--p-symbol", args->options.confusion.p_symbol_correct,
                  "sensor model: probability that a distance/bearing/relation symbol is right")
      ->check(FiniteRange(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--false-positives", args->options.confusion.p_false_positive,
                  "sensor model: expected false detections per frame (default: the map "
                  "camera's\nfalse_positive_rate when the map gives it, else 0.05)")
      ->check(FiniteNonNegative());
  cmd->add_option("--bin-xy", args->options.bin_xy, "entropy histogram cell, metres (eq 15)")
      ->check(FinitePositive())
      ->capture_default_str();
  cmd->add_option("--bin-theta", args->bin_theta_degrees,
                  "entropy histogram heading bin, degrees (eq 15)")
      ->check(FinitePositive())
      ->capture_default_str();
  cmd->add_option("--odometry-noise", args->odometry_noise,
                  "the filter's odometry noise alpha1..4 (localize/motion_model.h): each\n"
                  "particle's heading after an action gets that move's heading noise")
      ->check(FiniteRange(0.0, 10.0))
      ->capture_default_str();
  cmd->add_flag("--noise-free-moves", args->noise_free_moves,
                "move the particles without motion noise (the planner before session 6)");
  cmd->add_flag("--filter-posterior", args->filter_posterior,
                "each predicted view's posterior is the localizer's contextual update (eq 18\n"
                "with the measurement model's terms), not the sensor model's Bayes update");
  AddRouteOptions(cmd, &args->no_routes, &args->routes, "");
  cmd->add_flag("--blocked", args->blocked,
                "the robot's last forward move was blocked: the recommendation is no forward\n"
                "move (a route starts with a turn)");
  cmd->add_option("--viewed", args->viewed,
                  "turns whose view the robot has already taken from where it stands (since it\n"
                  "last moved), e.g. --viewed turn_left,turn_rear: the recommendation, as the\n"
                  "sim's active policy, turns to none of them unless every action is left out")
      ->delimiter(',');
  AddFormatOption(cmd, &args->format);
  cmd->callback([args] { RunPlan(*args); });
}

}  // namespace semloc::cli
