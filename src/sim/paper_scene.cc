#include "sim/paper_scene.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <unordered_map>

#include "common/error.h"
#include "common/text.h"
#include "contextmap/contextual_map.h"
#include "localize/measurement_model.h"
#include "plan/observation_predictor.h"
#include "plan/route_planner.h"
#include "render/belief_picture.h"
#include "sim/closed_loop.h"
#include "sim/simulator.h"

namespace semloc::sim {
namespace {

// What a noise-free camera at `pose` reports, named by map id (detections
// carry classes only).
std::vector<std::string> LandmarkIds(const map::Map& map, const Pose2& pose) {
  std::vector<std::string> ids;
  for (int i : map.VisibleLandmarks(pose)) ids.push_back(map.landmarks[i].id);
  return ids;
}

render::BeliefScene Scene(const map::Map& map, const localize::ParticleFilter& pf,
                          const Pose2& truth, const std::string& title) {
  render::BeliefScene scene;
  scene.map = &map;
  for (const localize::Particle& p : pf.particles()) scene.particles.push_back({p.pose, p.weight});
  scene.truth = truth;
  scene.estimate = pf.ComputeEstimate().pose;
  scene.title = title;
  return scene;
}

nlohmann::json ModesJson(const std::vector<SceneMode>& modes) {
  nlohmann::json j = nlohmann::json::array();
  for (const SceneMode& m : modes)
    j.push_back({{"x", m.mean.x}, {"y", m.mean.y}, {"weight", m.weight}});
  return j;
}

}  // namespace

std::vector<SceneMode> CountModes(const std::vector<localize::Particle>& particles, double cell,
                                  double min_weight) {
  if (!(cell > 0)) ThrowInput("scene: the mode cell must be > 0");
  struct Cell {
    double w = 0, wx = 0, wy = 0;
    int component = -1;
  };
  std::map<std::pair<int64_t, int64_t>, Cell> cells;
  double total = 0;
  for (const localize::Particle& p : particles) {
    Cell& c = cells[{static_cast<int64_t>(std::floor(p.pose.x / cell)),
                     static_cast<int64_t>(std::floor(p.pose.y / cell))}];
    c.w += p.weight;
    c.wx += p.weight * p.pose.x;
    c.wy += p.weight * p.pose.y;
    total += p.weight;
  }
  std::vector<SceneMode> modes;
  if (total <= 0) return modes;
  // Only cells above the average weight of an occupied cell take part, so
  // that the thin floor of unlikely particles does not join the modes.
  double floor = total / static_cast<double>(cells.size());
  for (auto it = cells.begin(); it != cells.end();)
    it = it->second.w > floor ? std::next(it) : cells.erase(it);
  int next = 0;
  for (auto& [key, start] : cells) {
    if (start.component >= 0) continue;
    // Flood fill over 8-neighbours.
    SceneMode mode;
    double wx = 0, wy = 0;
    std::vector<std::pair<int64_t, int64_t>> stack = {key};
    start.component = next;
    while (!stack.empty()) {
      auto [cx, cy] = stack.back();
      stack.pop_back();
      const Cell& c = cells[{cx, cy}];
      mode.weight += c.w;
      wx += c.wx;
      wy += c.wy;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          auto it = cells.find({cx + dx, cy + dy});
          if (it == cells.end() || it->second.component >= 0) continue;
          it->second.component = next;
          stack.push_back(it->first);
        }
    }
    ++next;
    if (mode.weight / total < min_weight) continue;
    mode.mean = {wx / mode.weight, wy / mode.weight};
    mode.weight /= total;
    modes.push_back(mode);
  }
  std::sort(modes.begin(), modes.end(),
            [](const SceneMode& a, const SceneMode& b) { return a.weight > b.weight; });
  return modes;
}

nlohmann::json PaperSceneResult::ToJson() const {
  nlohmann::json ranked = nlohmann::json::array();
  for (const plan::ActionScore& s : ranking)
    ranked.push_back({{"action", s.action.name},
                      {"expected_entropy", s.expected_entropy},
                      {"information_gain", s.information_gain},
                      {"cost", s.action.cost},
                      {"utility", s.utility}});
  return {{"start_node", start_node},
          {"start_heading", start_heading_name},
          {"start_pose", {{"x", start_pose.x}, {"y", start_pose.y}, {"theta", start_pose.theta}}},
          {"first_view", first_view},
          {"expected_landmarks", expected_landmarks},
          {"expected_modes", expected_modes},
          {"modes_before", modes_before},
          {"modes_before_detail", ModesJson(before)},
          {"chosen_action", chosen_action},
          {"recommended_action", chosen_action},
          {"recommended_by", chosen_route.empty() ? "eq20" : "route"},
          {"recommended_route",
           chosen_route.empty() ? nlohmann::json(nullptr) : nlohmann::json(chosen_route)},
          {"ranking", ranked},
          {"second_view", second_view},
          {"modes_after", modes_after},
          {"modes_after_detail", ModesJson(after)},
          {"entropy_before", entropy_before},
          {"entropy_after", entropy_after},
          {"expected_entropy", expected_entropy},
          {"information_gain", information_gain},
          {"error_before_m", error_before},
          {"error_after_m", error_after},
          {"before_png", before_png},
          {"after_png", after_png}};
}

PaperSceneResult RunPaperScene(const map::Map& map, const PaperSceneOptions& o) {
  if (o.particles < 1) ThrowInput("scene: --particles must be at least 1");
  if (o.observations < 1) ThrowInput("scene: --observations must be at least 1");
  if (map.nodes.empty()) ThrowInput("scene: the map has no topological nodes");
  if (!o.out_dir.empty()) CreateFolder(o.out_dir, "output folder");  // before the work
  std::unique_ptr<contextmap::ContextualMap> cm = contextmap::ContextualMap::Build(
      map, o.rules_dir.empty() ? contextmap::DefaultRulesDir() : o.rules_dir);
  plan::ObservationPredictor predictor(*cm);
  auto cls_index = std::find(predictor.classes().begin(), predictor.classes().end(), o.first_class);
  if (cls_index == predictor.classes().end())
    ThrowInput("scene: the map has no landmark of class '" + o.first_class + "'");
  int cls = static_cast<int>(cls_index - predictor.classes().begin());

  // Views that show one landmark of the class alone (the doorplate of fig 5).
  PaperSceneResult r;
  std::set<std::string> expected;
  std::optional<std::pair<int, int>> first_fit;
  for (int n = 0; n < static_cast<int>(map.nodes.size()); ++n)
    for (int k = 0; k < 8; ++k) {
      const plan::PredictedObservation& obs = predictor.ViewAt(n, k);
      if (obs.sightings.size() != 1 || obs.sightings[0].cls != cls) continue;
      expected.insert(obs.sightings[0].landmark);
      if (!first_fit) first_fit = {n, k};
    }
  r.expected_landmarks.assign(expected.begin(), expected.end());
  r.expected_modes = static_cast<int>(expected.size());
  int node = 0, heading = 0;
  if (o.node) {
    std::optional<int> found = map.FindNode(*o.node);
    if (!found) ThrowInput("scene: the map has no node '" + *o.node + "'");
    node = *found;
    heading = o.heading.value_or(0);
  } else {
    if (!first_fit)
      ThrowInput("scene: no node view of the map shows a '" + o.first_class + "' landmark alone");
    node = first_fit->first;
    heading = o.heading.value_or(first_fit->second);
  }
  if (heading < 0 || heading > 7) ThrowInput("scene: the heading sector must be 0..7");
  r.start_node = map.nodes[node].id;
  r.start_heading = heading;
  r.start_heading_name =
      map.symbols.bearing.size() == 8 ? map.symbols.bearing[heading] : std::to_string(heading);
  r.start_pose = {map.nodes[node].x, map.nodes[node].y, heading * std::numbers::pi / 4};

  Simulator sim(map, SimulatorOptions::NoiseFree(), o.seed);
  sim.Reset(r.start_pose);
  localize::ParticleFilterOptions fo;
  fo.particles = fo.max_particles = o.particles;
  fo.min_particles = localize::DefaultMinParticles(o.particles, o.particles);
  fo.seed = o.seed;
  fo.odometry =
      o.filter_odometry.value_or(FilterOdometryNoise(SimulatorOptions::NoiseFree().odometry));
  localize::ParticleFilter pf(map, fo);
  pf.InitGlobal();
  localize::ContextualModel model(map, o.measurement);
  auto update = [&](const log::Frame& frame) {
    if (frame.odom.kind != log::Odometry::Kind::kNone) pf.Predict(frame.odom.AsIncrement());
    model.BeginFrame(frame.detections);
    pf.Update(model);
  };
  auto error = [&] {
    return (pf.ComputeEstimate().pose.position() - sim.pose().position()).Norm();
  };

  log::Frame frame = sim.Observe();
  r.first_view = LandmarkIds(map, sim.pose());
  update(frame);
  log::Odometry still;
  still.kind = log::Odometry::Kind::kIncrement;
  for (int i = 1; i < o.observations; ++i) update(sim.Observe(still));
  r.before = CountModes(pf.particles(), o.mode_cell, o.mode_min_weight);
  r.modes_before = static_cast<int>(r.before.size());
  r.entropy_before = pf.Entropy();
  r.error_before = error();
  std::string dir = o.out_dir;
  if (!dir.empty()) {
    r.before_png = (std::filesystem::path(dir) / "fig5_belief.png").string();
    render::WriteBeliefPng(
        Scene(map, pf, sim.pose(),
              "fig 5: " + o.first_class + " seen at " + r.start_node + " facing " +
                  r.start_heading_name + ": " + std::to_string(r.modes_before) + " modes"),
        r.before_png);
  }

  plan::Planner planner(predictor, PlannerFor(o.planner, o.measurement, fo.odometry));
  r.ranking = planner.Rank(pf.particles());
  if (r.ranking.empty()) ThrowRuntime("scene: the planner ranked no action");
  // The robot does what the active policy of the closed-loop trials would:
  // eq 20's best unless the belief is split between two distant hypotheses.
  plan::RoutePlanner routes(planner, o.measurement);
  const plan::Recommendation recommended =
      plan::Recommend(r.ranking, &routes, pf.particles(), false, 0);
  if (recommended.route) r.chosen_route = plan::RouteText(*recommended.route);
  r.chosen_why = plan::WhyRecommended(recommended, true);
  auto taken = std::find_if(r.ranking.begin(), r.ranking.end(), [&](const plan::ActionScore& s) {
    return s.action.name == recommended.action;
  });
  if (taken == r.ranking.end())
    ThrowRuntime("scene: the recommended action '" + recommended.action + "' is not ranked");
  const plan::ActionScore& best = *taken;
  r.chosen_action = best.action.name;
  r.expected_entropy = best.expected_entropy;
  r.information_gain = best.information_gain;
  update(sim.Execute(best.action).frame);
  r.second_view = LandmarkIds(map, sim.pose());
  for (int i = 1; i < o.observations; ++i) update(sim.Observe(still));
  r.after = CountModes(pf.particles(), o.mode_cell, o.mode_min_weight);
  r.modes_after = static_cast<int>(r.after.size());
  r.entropy_after = pf.Entropy();
  r.error_after = error();
  if (!dir.empty()) {
    r.after_png = (std::filesystem::path(dir) / "fig6_belief.png").string();
    std::string seen;
    for (const std::string& id : r.second_view) seen += (seen.empty() ? "" : ", ") + id;
    render::WriteBeliefPng(Scene(map, pf, sim.pose(),
                                 "fig 6: after " + r.chosen_action + " (sees " + seen +
                                     "): " + std::to_string(r.modes_after) + " modes"),
                           r.after_png);
  }
  return r;
}

}  // namespace semloc::sim
