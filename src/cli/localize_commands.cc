// `semloc localize`: Monte Carlo localization over detection logs (one log,
// or a manifest of many run in parallel), and `semloc context`: the
// qualitative facts of one frame. See localize/runner.h and
// context/context_facts.h for what is computed; docs/localizer.md for usage.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/progress.h"
#include "cli/validators.h"
#include "common/error.h"
#include "common/json_document.h"
#include "common/output_file.h"
#include "common/text.h"
#include "context/context_facts.h"
#include "contextmap/checked_map.h"
#include "filter/plausibility_filter.h"
#include "localize/belief_file.h"
#include "localize/measurement_model.h"
#include "localize/runner.h"
#include "log/detection_log.h"
#include "map/map.h"
#include "vision/detector.h"
#include "vision/image_sequence.h"

namespace semloc::cli {
namespace {

struct LocalizeArgs {
  std::string map_path, log_path, manifest_path, out_path, trajectory_path, rules_dir;
  std::string belief_out;                                    // final particle set
  std::string image_list, models_dir, camera_path, log_out;  // images in place of a log
  double period = 1.0;
  std::string model = "contextual", init = "global";
  int particles = 2000;
  int min_particles = 0, max_particles = 0;  // 0: derived from --particles
  uint64_t seed = 1;
  std::optional<double> z_rand;  // unset: the map's camera, else the default
  int threads = 0;
  bool no_filter = false;
  OutputFormat format = OutputFormat::kTable;
};

// Options of one run from the command line (and, for a manifest entry, its
// overrides).
localize::RunOptions MakeRunOptions(const std::string& model, const std::string& init,
                                    int particles, int min_particles, int max_particles,
                                    uint64_t seed, std::optional<double> z_rand) {
  if (particles < 1) ThrowInput("--particles must be at least 1");
  // The command line's --z-rand is checked when parsed; a manifest's is not.
  if (z_rand && !(*z_rand > 0 && *z_rand <= 1)) ThrowInput("z_rand (--z-rand) must lie in (0, 1]");
  localize::RunOptions o;
  (void)localize::ParseInitMode(init);
  if (model != "contextual" && model != "metric")
    ThrowInput("unknown --model '" + model + "': use contextual or metric");
  o.model = model;
  o.init = localize::ParseInitMode(init);
  o.filter.particles = particles;
  o.filter.max_particles = max_particles > 0 ? max_particles : particles;
  o.filter.min_particles = min_particles > 0
                               ? min_particles
                               : localize::DefaultMinParticles(particles, o.filter.max_particles);
  if (o.filter.particles > o.filter.max_particles) o.filter.particles = o.filter.max_particles;
  if (o.filter.particles < o.filter.min_particles) o.filter.particles = o.filter.min_particles;
  o.filter.seed = seed;
  o.measurement.z_rand = z_rand;
  return o;
}

// The plausibility filter every frame goes through before the update
// (issue 6 item 3), or none with --no-filter. One per run: not thread-safe.
std::unique_ptr<filter::DetectionFilter> MakeDetectionFilter(const map::Map& map,
                                                             const LocalizeArgs& a) {
  if (a.no_filter) return nullptr;
  filter::PlausibilityFilter::Options options;
  options.rules_dir = a.rules_dir;
  return std::make_unique<filter::PlausibilityFilter>(map, options);
}

nlohmann::json ResultJson(const std::string& map_path, const map::Map& map,
                          const std::string& log_path, const localize::RunOptions& o,
                          const localize::RunMetrics& m) {
  nlohmann::json j = m.ToJson();
  j["map"] = map_path;
  j["log"] = log_path;
  j["model"] = o.model;
  j["init"] = o.init == localize::InitMode::kGlobal ? "global" : "truth";
  j["particles"] = o.filter.particles;
  j["seed"] = o.filter.seed;
  localize::OutlierFloor floor = localize::DescribeOutlierFloor(o.model, map, o.measurement);
  j["z_rand"] = std::isnan(floor.z_rand) ? nlohmann::json(nullptr) : nlohmann::json(floor.z_rand);
  j["z_rand_source"] = floor.source;
  return j;
}

// The frames of one run: the detection log, or the detections of the image
// list (the same frames `semloc detect --images` writes, so both ways give
// the same result), written to --log-out when asked.
std::vector<log::Frame> ReadRunFrames(const LocalizeArgs& a) {
  if (a.image_list.empty()) return log::ReadDetectionLog(a.log_path);
  if (a.models_dir.empty() || a.camera_path.empty())
    ThrowInput("localize: --images needs --models MODEL_DIR and --camera CAMERA.json");
  std::vector<vision::ImageFrame> images = vision::ReadImageList(a.image_list, a.period);
  vision::Detector detector(vision::LoadModelDirectory(a.models_dir),
                            vision::Camera::Load(a.camera_path));
  std::vector<log::Frame> frames = vision::DetectSequence(detector, images);
  if (!a.log_out.empty()) {
    std::ostringstream text;
    for (const log::Frame& f : frames) log::WriteFrame(text, f);
    WriteOutputFile(a.log_out, text.str());
  }
  return frames;
}

void RunOne(const LocalizeArgs& a) {
  if (a.map_path.empty() || (a.log_path.empty() && a.image_list.empty()))
    ThrowInput(
        "localize: --map and --log (or --images with --models and --camera) are required, or "
        "--manifest FILE.json");
  if (!a.log_path.empty() && !a.image_list.empty())
    ThrowInput("localize: give either --log or --images, not both");
  if (a.image_list.empty() && !a.log_out.empty())
    ThrowInput("localize: --log-out writes the detections of --images; there are none with --log");
  if (a.out_path.empty()) ThrowInput("localize: --out RESULT.json is required");
  localize::RunOptions o = MakeRunOptions(a.model, a.init, a.particles, a.min_particles,
                                          a.max_particles, a.seed, a.z_rand);
  map::Map map = contextmap::LoadCheckedMap(a.map_path, a.rules_dir);
  const std::string source = a.image_list.empty() ? a.log_path : a.image_list;
  std::vector<log::Frame> frames = ReadRunFrames(a);
  if (!a.belief_out.empty() && frames.empty())
    ThrowInput(source + ": no frames, so no belief to write to --belief-out");
  // Complete or absent: a run that fails half way (a refused record) leaves
  // no partial trajectory.
  std::optional<OutputFile> csv;
  if (!a.trajectory_path.empty()) csv.emplace(a.trajectory_path);
  localize::RunMetrics m;
  localize::BeliefFile belief;
  belief.map = map.name;
  {
    ProgressLine bar("localize", "frames");
    std::unique_ptr<filter::DetectionFilter> detection_filter = MakeDetectionFilter(map, a);
    m = localize::RunLocalization(map, frames, source, o, detection_filter.get(),
                                  csv ? &csv->stream() : nullptr,
                                  [&](const localize::FrameProgress& p) {
                                    bar(p.done, p.total);
                                    // The belief after the last frame.
                                    if (!a.belief_out.empty() && p.done == p.total) {
                                      belief.t = p.frame.t;
                                      belief.particles = p.filter.particles();
                                    }
                                  });
  }
  if (csv) csv->Commit();
  if (!a.belief_out.empty()) localize::WriteBeliefFile(a.belief_out, belief);
  nlohmann::json result = ResultJson(a.map_path, map, a.log_path, o, m);
  if (!a.image_list.empty()) {
    result["images"] = a.image_list;
    result["log"] = a.log_out;  // "" when the detections were not saved
  }
  std::string text = result.dump(2) + "\n";
  WriteOutputFile(a.out_path, text);
  std::cout << text;
}

// Manifest: {"runs": [{"name", "map", "log", "model", "init", "particles",
// "min_particles", "max_particles", "seed", "z_rand", "trajectory"}, ...]} (or the
// array itself). Only map and log are required; the rest default to the
// command line's values. Relative paths are relative to the manifest's
// folder.
// A manifest's whole-number field `key` (particles, seed): absent, the
// command line's value; else a whole number in [min, T's maximum], as the
// options' AtLeastOne / AtLeastZero require (nlohmann's get<> would take -1
// for the unsigned seed as 2^64 - 1, and 2.5 particles as 2).
template <typename T>
T WholeField(const nlohmann::json& run, const char* key, T min, T fallback) {
  if (!run.contains(key)) return fallback;
  const nlohmann::json& v = run.at(key);
  // The parser stores every integer >= 0 as unsigned, every negative one as signed.
  if (!v.is_number_unsigned() || v.get<uint64_t>() < static_cast<uint64_t>(min) ||
      v.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<T>::max()))
    ThrowInput(std::string(key) + ": must be a whole number >= " + std::to_string(min) + " (got " +
               v.dump() + ")");
  return v.get<T>();
}

struct ManifestRun {
  std::string name, map_path, log_path, trajectory_path;
  localize::RunOptions options;
};

std::vector<ManifestRun> ReadManifest(const LocalizeArgs& a) {
  std::string text = ReadFile(a.manifest_path);
  const nlohmann::json j = ParseJsonDocument(
      text, a.manifest_path, "a manifest is {\"runs\": [{\"map\": ..., \"log\": ...}, ...]}");
  const nlohmann::json& runs = j.is_object() && j.contains("runs") ? j["runs"] : j;
  if (!runs.is_array()) ThrowInput(a.manifest_path + ": expected {\"runs\": [...]} or an array");
  std::filesystem::path base = std::filesystem::path(a.manifest_path).parent_path();
  auto resolve = [&](const std::string& p) {
    std::filesystem::path path(p);
    return path.is_absolute() || base.empty() ? p : (base / path).string();
  };
  std::vector<ManifestRun> out;
  for (size_t i = 0; i < runs.size(); ++i) {
    const nlohmann::json& r = runs[i];
    std::string where = a.manifest_path + ": runs[" + std::to_string(i) + "]";
    if (!r.is_object()) ThrowInput(where + ": must be an object");
    static const std::vector<std::string> known = {
        "name",          "map",           "log",  "model",  "init",      "particles",
        "min_particles", "max_particles", "seed", "z_rand", "trajectory"};
    for (auto it = r.begin(); it != r.end(); ++it)
      if (std::find(known.begin(), known.end(), it.key()) == known.end())
        ThrowInput(where + ": unknown field '" + it.key() + "'" + DidYouMean(it.key(), known));
    try {
      ManifestRun run;
      if (!r.contains("map") || !r.contains("log")) ThrowInput("needs \"map\" and \"log\"");
      run.map_path = resolve(r.at("map").get<std::string>());
      run.log_path = resolve(r.at("log").get<std::string>());
      run.name = r.value("name", std::filesystem::path(run.log_path).stem().string());
      if (r.contains("trajectory"))
        run.trajectory_path = resolve(r["trajectory"].get<std::string>());
      run.options = MakeRunOptions(
          r.value("model", a.model), r.value("init", a.init),
          WholeField(r, "particles", 1, a.particles),
          WholeField(r, "min_particles", 1, a.min_particles),
          WholeField(r, "max_particles", 1, a.max_particles),
          WholeField<uint64_t>(r, "seed", 0, a.seed),
          r.contains("z_rand") ? std::optional<double>(r.at("z_rand").get<double>()) : a.z_rand);
      out.push_back(std::move(run));
    } catch (const nlohmann::json::exception& e) {
      ThrowInput(where + ": " + e.what());
    } catch (const Error& e) {
      ThrowInput(where + ": " + e.what());
    }
  }
  return out;
}

void RunManifest(const LocalizeArgs& a) {
  std::vector<ManifestRun> runs = ReadManifest(a);
  // Each distinct map is loaded once and shared (a Map is immutable). A map
  // that fails fails its runs, in their error column, not the others.
  std::map<std::string, std::shared_ptr<const map::Map>> maps;
  std::map<std::string, std::string> map_errors;
  for (const ManifestRun& r : runs) {
    if (maps.count(r.map_path) || map_errors.count(r.map_path)) continue;
    try {
      maps[r.map_path] =
          std::make_shared<const map::Map>(contextmap::LoadCheckedMap(r.map_path, a.rules_dir));
    } catch (const Error& e) {
      map_errors[r.map_path] = e.what();
    }
  }

  struct Outcome {
    std::optional<localize::RunMetrics> metrics;
    std::string error;
    double wall_s = 0;
  };
  std::vector<Outcome> outcomes(runs.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next++) < runs.size();) {
      const ManifestRun& r = runs[i];
      if (auto bad = map_errors.find(r.map_path); bad != map_errors.end()) {
        outcomes[i].error = bad->second;
        continue;
      }
      auto start = std::chrono::steady_clock::now();
      try {
        std::optional<OutputFile> csv;
        if (!r.trajectory_path.empty()) csv.emplace(r.trajectory_path);
        std::unique_ptr<filter::DetectionFilter> detection_filter =
            MakeDetectionFilter(*maps[r.map_path], a);
        outcomes[i].metrics =
            localize::RunLocalizationFile(*maps[r.map_path], r.log_path, r.options,
                                          detection_filter.get(), csv ? &csv->stream() : nullptr);
        if (csv) csv->Commit();
      } catch (const Error& e) {
        outcomes[i].error = e.what();
      } catch (const std::exception& e) {
        outcomes[i].error = std::string("internal error: ") + e.what();
      }
      outcomes[i].wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
  };
  unsigned n_threads =
      a.threads > 0 ? a.threads : std::max(1u, std::thread::hardware_concurrency());
  n_threads = std::min<unsigned>(n_threads, std::max<size_t>(1, runs.size()));
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < n_threads; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();

  Table table;
  table.columns = {"name",
                   "model",
                   "init",
                   "map",
                   "ate_rmse_m",
                   "converged",
                   "time_to_converge_s",
                   "ate_rmse_converged_m",
                   "node_accuracy",
                   "frames",
                   "detections_in",
                   "detections_rejected",
                   "detections_unmatched",
                   "mean_update_ms",
                   "p99_update_ms",
                   "wall_s",
                   "error"};
  nlohmann::json all = nlohmann::json::array();
  bool failed = false;
  for (size_t i = 0; i < runs.size(); ++i) {
    const ManifestRun& r = runs[i];
    const Outcome& o = outcomes[i];
    std::string init = r.options.init == localize::InitMode::kGlobal ? "global" : "truth";
    std::vector<Cell> row = {r.name, r.options.model, init,
                             std::filesystem::path(r.map_path).filename().string()};
    nlohmann::json j;
    if (o.metrics) {
      const localize::RunMetrics& m = *o.metrics;
      auto opt = [](const std::optional<double>& v) -> Cell {
        return v ? Cell{*v} : Cell{std::string("")};
      };
      row.insert(row.end(), {opt(m.ate_rmse_m), m.converged, opt(m.time_to_converge_s),
                             opt(m.ate_rmse_converged_m), opt(m.node_accuracy), int64_t{m.frames},
                             int64_t{m.detections_in}, int64_t{m.detections_rejected},
                             int64_t{m.detections_unmatched}, m.mean_update_ms, m.p99_update_ms,
                             o.wall_s, std::string("")});
      j = ResultJson(r.map_path, *maps.at(r.map_path), r.log_path, r.options, m);
    } else {
      failed = true;
      for (int k = 0; k < 11; ++k) row.push_back(std::string(""));
      row.push_back(o.wall_s);
      row.push_back(o.error);
      j = {{"map", r.map_path},
           {"log", r.log_path},
           {"model", r.options.model},
           {"init", init},
           {"error", o.error}};
    }
    j["name"] = r.name;
    j["wall_s"] = o.wall_s;
    all.push_back(j);
    table.rows.push_back(std::move(row));
  }
  if (!a.out_path.empty()) WriteOutputFile(a.out_path, all.dump(2) + "\n");
  PrintTable(table, a.format, std::cout);
  if (failed) ThrowRuntime("localize: some runs failed (see the error column)");
}

void RegisterLocalize(CLI::App& app) {
  auto args = std::make_shared<LocalizeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "localize",
      "Monte Carlo localization over a detection log (paper II.B). Prints the run's metrics\n"
      "as JSON (ate_rmse_m, converged, time_to_converge_s, ate_rmse_converged_m,\n"
      "node_accuracy, frames, detections_in, detections_rejected, detections_unmatched,\n"
      "mean_update_ms, p99_update_ms) and writes them to --out. With --images (and --models,\n"
      "--camera) it detects the landmarks in camera images first, as `semloc detect --images`\n"
      "does, and localizes on those detections. With --manifest, runs many logs in parallel\n"
      "and prints one table.");
  cmd->add_option("--map", args->map_path, "map file (JSON, schema/map.schema.json)");
  cmd->add_option("--log", args->log_path, "detection log (JSON Lines)");
  cmd->add_option("--images", args->image_list,
                  "camera images in place of --log: a folder, or a JSON Lines list of {t, image, "
                  "odom, truth} (docs/vision.md \"Image lists\")");
  cmd->add_option("--models", args->models_dir, "with --images: folder of object models (*.yml)");
  cmd->add_option("--camera", args->camera_path, "with --images: the camera file");
  cmd->add_option("--period", args->period,
                  "with --images FOLDER: seconds between images (default 1)")
      ->check(FinitePositive());
  cmd->add_option("--log-out", args->log_out,
                  "with --images: also write the detections as a detection log here");
  cmd->add_option("--model", args->model, "measurement model: contextual (eq 13) or metric")
      ->check(CLI::IsMember({"contextual", "metric"}));
  cmd->add_option("--particles", args->particles, "initial (and by default maximum) particles")
      ->capture_default_str();
  cmd->add_option("--min-particles", args->min_particles,
                  "KLD lower bound (default max(100, particles/10))")
      ->check(AtLeastOne());
  cmd->add_option("--max-particles", args->max_particles, "KLD upper bound (default --particles)")
      ->check(AtLeastOne());
  cmd->add_option("--init", args->init,
                  "global: uniform over the map's free space; truth: around the first "
                  "ground-truth pose")
      ->check(CLI::IsMember({"global", "truth"}));
  cmd->add_option("--seed", args->seed, "random seed (runs are deterministic)")
      ->check(AtLeastZero())
      ->capture_default_str();
  AddZRandOption(cmd, &args->z_rand);
  cmd->add_option("--rules", args->rules_dir,
                  "rules folder of the plausibility filter (default: the bundled rules/)");
  cmd->add_flag("--no-filter", args->no_filter,
                "skip the plausibility filter: every detection reaches the localizer");
  cmd->add_option("--out", args->out_path,
                  "result JSON (required for one log; with --manifest, all results)");
  cmd->add_option("--trajectory", args->trajectory_path,
                  "per-frame estimates as CSV: t,x,y,theta,node,edge,rho,theta_edge,entropy,"
                  "n_particles,truth_x,truth_y,truth_theta,error");
  cmd->add_option("--belief-out", args->belief_out,
                  "write the final particle set here (belief file: {map, t, particles: [[x, y, "
                  "theta, weight], ...]}, for `semloc plan --belief`)");
  cmd->add_option("--manifest", args->manifest_path,
                  "JSON manifest {\"runs\": [{\"map\", \"log\", ...}]}: run them all in parallel");
  cmd->add_option("--threads", args->threads, "worker threads for --manifest (default: cores)")
      ->check(AtLeastOne());
  AddFormatOption(cmd, &args->format);
  cmd->callback([args] {
    if (!args->manifest_path.empty()) {
      if (!args->log_path.empty() || !args->image_list.empty())
        ThrowInput("localize: give either --log/--images or --manifest, not both");
      if (!args->belief_out.empty())
        ThrowInput("localize: --belief-out works with one run (--log or --images), not --manifest");
      RunManifest(*args);
    } else {
      RunOne(*args);
    }
  });
}

struct ContextArgs {
  std::string map_path, log_path;
  int frame = 0;
  OutputFormat format = OutputFormat::kTable;
};

void RegisterContext(CLI::App& app) {
  auto args = std::make_shared<ContextArgs>();
  CLI::App* cmd = app.add_subcommand(
      "context",
      "The qualitative facts of one frame (paper II.A, eqs 5-8): distance and bearing symbols\n"
      "of each detection relative to the robot and o-o relations between detections, e.g.\n"
      "near(d3, robot), left_front(d3, robot), right_near(d3, d5), with the symbol's\n"
      "likelihood. Symbols and noise come from the map.");
  cmd->add_option("--map", args->map_path, "map file (symbol definitions)")->required();
  cmd->add_option("--log", args->log_path, "detection log (JSON Lines)")->required();
  cmd->add_option("--frame", args->frame, "frame index in the log, 0-based")->capture_default_str();
  AddFormatOption(cmd, &args->format);
  cmd->callback([args] {
    map::Map map = contextmap::LoadCheckedMap(args->map_path);
    context::SymbolModel model(map.symbols);
    std::vector<log::Frame> frames = log::ReadDetectionLog(args->log_path);
    if (args->frame < 0 || args->frame >= static_cast<int>(frames.size()))
      ThrowInput("context: --frame " + std::to_string(args->frame) + " is out of range: " +
                 args->log_path + " has " + std::to_string(frames.size()) + " frames (0-based)");
    const log::Frame& f = frames[args->frame];
    std::vector<context::ContextFact> facts = context::FrameContext(model, f.detections);
    Table table;
    table.columns = {"fact", "relation", "subject", "object", "probability"};
    for (const context::ContextFact& c : facts)
      table.rows.push_back({c.relation + "(" + c.subject + ", " + c.object + ")", c.relation,
                            c.subject, c.object, c.probability});
    PrintTable(table, args->format, std::cout);
  });
}

}  // namespace

void RegisterLocalizeCommands(CLI::App& app) {
  RegisterLocalize(app);
  RegisterContext(app);
}

}  // namespace semloc::cli
