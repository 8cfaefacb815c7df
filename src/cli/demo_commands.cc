// `semloc demo`: the main job on the bundled data, stage by stage, as far as
// the stages exist — the contextual map of the paper's corridor (node
// contexts derived by rules), then plausibility filtering and Monte Carlo
// localization from a global start on a real minute of MRCLAM robot 1, with
// pictures of the belief before and after, then the paper's active-planning
// scene (figs 5 and 6) on the corridor: a Type A doorplate leaves one mode per
// Type A doorplate, the planner picks the action of largest information gain,
// and the next view collapses the belief.
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/install_layout.h"
#include "common/text.h"
#include "contextmap/checked_map.h"
#include "contextmap/contextual_map.h"
#include "filter/plausibility_filter.h"
#include "localize/runner.h"
#include "log/detection_log.h"
#include "map/map.h"
#include "render/belief_picture.h"
#include "rules/query.h"
#include "sim/paper_scene.h"

namespace semloc::cli {
namespace {

struct DemoArgs {
  std::string data_dir = ShippedFilesDir() + "/data";
  std::string out_dir = "semloc-demo";
  uint64_t seed = 1;
  int particles = 2000;
};

std::string DataPath(const DemoArgs& a, const std::string& relative) {
  std::string path = a.data_dir + "/" + relative;
  if (!std::filesystem::exists(path))
    ThrowInput(path + ": bundled data not found; give --data DIR (the repository's data/)");
  return path;
}

// Stage 1: the paper's floor as a contextual map; which places show a Type A
// doorplate straight ahead and nearby (the ambiguity of the paper's fig 5).
void ShowContextualMap(const DemoArgs& a) {
  map::Map m = contextmap::LoadCheckedMap(DataPath(a, "maps/paper_corridor.json"));
  auto cm = contextmap::ContextualMap::Build(m, contextmap::DefaultRulesDir());
  const kb::Relation* sees = cm->database().Find("sees");
  std::cout << "== 1. Contextual map of " << m.name << " (" << m.landmarks.size() << " landmarks, "
            << m.nodes.size() << " nodes): " << (sees ? sees->size() : 0)
            << " sees(node, heading, landmark, distance, bearing) "
            << "facts derived by rules/context.dl\n";
  rules::QueryResult places = rules::RunQuery(
      cm->database(),
      "sees(Node, Heading, Landmark, nearby, front), landmark(Landmark, doorplate_a, _, _, _)");
  std::cout << "Where a Type A doorplate is seen nearby, in front (paper fig 5: the doorplate "
               "alone leaves "
            << places.rows.size() << " (node, heading) hypotheses):\n";
  Table t;
  t.columns = places.columns;
  for (const auto& row : places.rows) {
    std::vector<Cell> cells;
    for (size_t i = 0; i < row.size(); ++i)
      cells.emplace_back(cm->database().Format(row[i], places.types[i]));
    t.rows.push_back(std::move(cells));
  }
  PrintTable(t, OutputFormat::kTable, std::cout);
}

// Stage 2: filter + localize a real minute of MRCLAM robot 1 from a global
// start with both measurement models; belief pictures of the contextual run.
void ShowLocalization(const DemoArgs& a) {
  const std::string map_path = DataPath(a, "maps/mrclam.json");
  const std::string log_path = DataPath(a, "logs/mrclam6_robot1_60s.jsonl");
  map::Map m = contextmap::LoadCheckedMap(map_path);
  std::vector<log::Frame> frames = log::ReadDetectionLog(log_path);
  std::cout << "\n== 2. Localization: " << log_path << " (" << frames.size()
            << " frames, real MRCLAM camera detections) on " << m.name
            << ", global start, plausibility rules before every update\n";

  Table t;
  t.columns = {"model",
               "converged",
               "time_to_converge_s",
               "ate_rmse_m",
               "ate_rmse_converged_m",
               "node_accuracy",
               "detections_in",
               "detections_rejected",
               "mean_update_ms"};
  for (const std::string model : {"contextual", "metric"}) {
    localize::RunOptions o;
    o.model = model;
    o.init = localize::InitMode::kGlobal;
    o.filter.particles = o.filter.max_particles = a.particles;
    o.filter.min_particles = localize::DefaultMinParticles(a.particles, a.particles);
    o.filter.seed = a.seed;
    filter::PlausibilityFilter plausibility(m);
    auto to_scene = [&m](const localize::FrameProgress& p, const std::string& title) {
      render::BeliefScene scene;
      scene.map = &m;
      for (const auto& particle : p.filter.particles())
        scene.particles.push_back({particle.pose, particle.weight});
      scene.truth = p.frame.truth;
      scene.estimate = p.estimate.pose;
      scene.title = title;
      return scene;
    };
    std::string first_png = a.out_dir + "/belief_" + model + "_start.png";
    std::string last_png = a.out_dir + "/belief_" + model + "_end.png";
    localize::RunMetrics r = localize::RunLocalization(
        m, frames, log_path, o, &plausibility, nullptr, [&](const localize::FrameProgress& p) {
          if (p.done == 1)
            render::WriteBeliefPng(to_scene(p, model + " model, after the first frame"), first_png);
          if (p.done == p.total)
            render::WriteBeliefPng(
                to_scene(p, model + " model, after " + std::to_string(p.total) + " frames"),
                last_png);
        });
    auto opt = [](const std::optional<double>& v) -> Cell {
      return v ? Cell(*v) : Cell(std::string("-"));
    };
    t.rows.push_back({model, r.converged, opt(r.time_to_converge_s), opt(r.ate_rmse_m),
                      opt(r.ate_rmse_converged_m), opt(r.node_accuracy),
                      static_cast<int64_t>(r.detections_in),
                      static_cast<int64_t>(r.detections_rejected), r.mean_update_ms});
    std::cout << "belief pictures: " << first_png << ", " << last_png << "\n";
  }
  PrintTable(t, OutputFormat::kTable, std::cout);
}

// Stage 3: the paper's figs 5 and 6 (sim/paper_scene.h), with pictures.
void ShowActivePlanning(const DemoArgs& a) {
  map::Map m = contextmap::LoadCheckedMap(DataPath(a, "maps/paper_corridor.json"));
  sim::PaperSceneOptions o;
  o.seed = a.seed;
  // The scene's own count (5000) unless more are asked for: a global start
  // needs enough particles per node view (sim/paper_scene.h).
  o.particles = std::max(o.particles, a.particles);
  o.out_dir = a.out_dir;
  sim::PaperSceneResult r = sim::RunPaperScene(m, o);
  auto join = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out.empty() ? std::string("nothing") : out;
  };
  std::cout << "\n== 3. Active planning (paper III, eqs 15-20) on " << m.name << "\n"
            << "The robot stands at node " << r.start_node << " facing " << r.start_heading_name
            << " and sees " << join(r.first_view) << ".\n"
            << "Belief (fig 5): " << r.modes_before << " modes (the contextual map predicts "
            << r.expected_modes << ": one per " << o.first_class
            << " seen alone from some node), entropy " << r.entropy_before << " nats.\n"
            << "The planner's ranking, best first:\n";
  Table t;
  t.columns = {"action", "expected_entropy", "information_gain", "cost", "utility", "outcomes"};
  for (const auto& s : r.ranking)
    t.rows.push_back({s.action.name, s.expected_entropy, s.information_gain, s.action.cost,
                      s.utility, static_cast<int64_t>(s.outcomes)});
  PrintTable(t, OutputFormat::kTable, std::cout);
  std::cout << "Chosen: " << r.chosen_action << " (" << r.chosen_why << ")"
            << "; the robot then sees " << join(r.second_view)
            << ".\nBelief (fig 6): " << r.modes_after << " mode(s), entropy " << r.entropy_after
            << " nats, estimate " << r.error_after << " m from the truth.\n"
            << "belief pictures: " << r.before_png << ", " << r.after_png << "\n";
}

void RunDemo(const DemoArgs& a) {
  CreateFolder(a.out_dir, "--out-dir folder");  // before the work, not after it
  ShowContextualMap(a);
  ShowLocalization(a);
  ShowActivePlanning(a);
}

}  // namespace

void RegisterDemoCommands(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo",
      "Run the main job on the bundled data: the contextual map of the paper's corridor, then\n"
      "plausibility filtering and localization of a real MRCLAM minute from a global start,\n"
      "then the paper's active-planning scene (figs 5 and 6), printing the results and\n"
      "writing belief pictures (PNG) to --out-dir");
  cmd->add_option("--data", args->data_dir, "folder of the bundled data")->capture_default_str();
  cmd->add_option("--out-dir", args->out_dir, "where the pictures go")->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed (runs are deterministic)")
      ->check(AtLeastZero())
      ->capture_default_str();
  cmd->add_option("--particles", args->particles, "particles of the filter")
      ->check(CLI::Range(10, 1000000))
      ->capture_default_str();
  cmd->callback([args] { RunDemo(*args); });
}

}  // namespace semloc::cli
