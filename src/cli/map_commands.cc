// semloc map check | filter: a map validated against the ontology and its
// contextual map summarised, and the plausibility filter run over a
// detection log (docs/filter.md).
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/output.h"
#include "common/error.h"
#include "common/output_file.h"
#include "common/text.h"
#include "contextmap/checked_map.h"
#include "contextmap/contextual_map.h"
#include "filter/landmark_check.h"
#include "filter/plausibility_filter.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::cli {
namespace {

// ---- semloc map check ----------------------------------------------------------

struct MapCheckOptions {
  std::string map_path;
  std::string rules_dir;
  OutputFormat format = OutputFormat::kTable;
};

void RunMapCheck(const MapCheckOptions& o) {
  map::Map m = map::LoadMap(o.map_path);
  std::string rules_dir = o.rules_dir.empty() ? contextmap::DefaultRulesDir() : o.rules_dir;
  auto cm = contextmap::ContextualMap::Build(m, rules_dir);
  std::cerr << cm->warnings();

  // Against the ontology: the rule every command applies to its map
  // (LoadCheckedMap); here on the contextual map built anyway.
  const std::vector<std::string> errors = contextmap::OntologyProblems(m, *cm);
  std::vector<std::string> warnings;
  std::set<std::string> classes;
  for (const map::Landmark& l : m.landmarks) classes.insert(l.cls);

  // The contextual map: landmarks no node sees cannot help localization.
  auto sees = cm->Rows("sees");
  std::set<std::string> seen;
  std::set<std::string> nodes_seeing;
  for (const auto& row : sees) seen.insert(row[2]), nodes_seeing.insert(row[0]);
  for (const map::Landmark& l : m.landmarks)
    if (!seen.count(l.id))
      warnings.push_back("landmark " + l.id + " is seen from no node at any heading");
  size_t blind = 0;
  for (const map::Node& n : m.nodes) blind += nodes_seeing.count(n.id) ? 0 : 1;
  if (blind > 0)
    warnings.push_back(std::to_string(blind) + " of " + std::to_string(m.nodes.size()) +
                       " nodes see no landmark at any heading");
  contextmap::ThrowIfProblems(m, errors);
  // Landmarks the plausibility rules would reject however well they are seen
  // (filter/landmark_check.h): placed where their class cannot be.
  filter::PlausibilityFilter::Options filter_options;
  filter_options.rules_dir = rules_dir;
  filter::PlausibilityFilter plausibility(m, filter_options);
  const std::vector<filter::LandmarkRejection> rejected =
      filter::RejectedLandmarks(m, plausibility);
  for (const filter::LandmarkRejection& r : rejected) warnings.push_back(filter::Describe(r));
  for (const std::string& w : warnings) std::cerr << o.map_path << ": warning: " << w << "\n";

  Table t;
  t.columns = {"item", "value"};
  auto add = [&](const std::string& item, Cell value) { t.rows.push_back({item, value}); };
  add("map", m.name);
  add("landmarks", static_cast<int64_t>(m.landmarks.size()));
  std::string class_list;
  for (const std::string& c : classes) class_list += (class_list.empty() ? "" : " ") + c;
  add("classes", class_list);
  add("walls", static_cast<int64_t>(m.walls.size()));
  add("nodes", static_cast<int64_t>(m.nodes.size()));
  add("edges", static_cast<int64_t>(m.edges.size()));
  add("sees facts", static_cast<int64_t>(sees.size()));
  add("relation facts", static_cast<int64_t>(cm->Rows("relation").size()));
  add("landmarks seen from some node", static_cast<int64_t>(seen.size()));
  add("nodes seeing no landmark", static_cast<int64_t>(blind));
  add("landmarks the filter would reject", static_cast<int64_t>(rejected.size()));
  add("warnings", static_cast<int64_t>(warnings.size()));
  PrintTable(t, o.format, std::cout);
}

// ---- semloc filter --------------------------------------------------------------

struct FilterOptions {
  std::string map_path;
  std::string log_path;
  std::string out_path;
  std::string rules_dir;
  std::string pose = "none";
  bool report = false;
  std::string explain;
  std::string rejected_path;
  OutputFormat format = OutputFormat::kTable;
};

// "floating: z=3.10 m ..." -> "floating".
std::string ReasonKind(const std::string& reason) {
  size_t colon = reason.find(':');
  return colon == std::string::npos ? reason : reason.substr(0, colon);
}

std::vector<std::string> SplitReasons(const std::string& joined) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    size_t end = joined.find("; ", start);
    out.push_back(joined.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 2;
  }
  return out;
}

void RunExplain(const FilterOptions& o, const map::Map& m, const std::vector<log::Frame>& frames) {
  filter::PlausibilityFilter::Options fo;
  fo.rules_dir = o.rules_dir;
  fo.pose_from_truth = o.pose == "truth";
  fo.provenance = true;
  filter::PlausibilityFilter pf(m, fo);
  std::vector<std::string> ids;
  for (const log::Frame& f : frames) {
    for (const log::Detection& d : f.detections) {
      if (d.id != o.explain) {
        ids.push_back(d.id);
        continue;
      }
      std::string proof = pf.Explain(f, pf.PoseFor(f), d.id);
      if (proof.empty())
        std::cout << d.id << " (" << d.label << ", t=" << f.t
                  << ") is accepted: no rule derives rejected(" << d.id << ", R)\n";
      else
        std::cout << proof;
      return;
    }
  }
  ThrowInput(o.log_path + ": no detection '" + o.explain + "' in the log" +
             DidYouMean(o.explain, ids));
}

void RunFilter(const FilterOptions& o) {
  map::Map m = contextmap::LoadCheckedMap(o.map_path, o.rules_dir);
  std::vector<log::Frame> frames = log::ReadDetectionLog(o.log_path);
  if (!o.explain.empty()) return RunExplain(o, m, frames);

  filter::PlausibilityFilter::Options fo;
  fo.rules_dir = o.rules_dir;
  fo.pose_from_truth = o.pose == "truth";
  filter::PlausibilityFilter pf(m, fo);

  // Complete or absent (OutputFile): a frame the filter fails on leaves no
  // partial log.
  OutputFile out(o.out_path);
  std::optional<OutputFile> rejected_out;
  if (!o.rejected_path.empty()) rejected_out.emplace(o.rejected_path);

  struct KindStats {
    int64_t detections = 0;
    std::string example;
  };
  std::map<std::string, KindStats> kinds;
  int64_t total = 0, rejected = 0, frames_with_pose = 0;
  for (const log::Frame& frame : frames) {
    if (pf.PoseFor(frame)) ++frames_with_pose;
    filter::FilterResult result = pf.Filter(frame);
    total += static_cast<int64_t>(frame.detections.size());
    rejected += static_cast<int64_t>(result.rejected.size());
    log::Frame kept = frame;
    kept.detections = result.accepted;
    log::WriteFrame(out.stream(), kept);
    for (const filter::Rejection& r : result.rejected) {
      std::vector<std::string> reasons = SplitReasons(r.reason);
      std::set<std::string> counted;
      for (const std::string& reason : reasons) {
        std::string kind = ReasonKind(reason);
        if (!counted.insert(kind).second) continue;
        KindStats& k = kinds[kind];
        ++k.detections;
        if (k.example.empty()) k.example = r.detection_id + ": " + reason;
      }
      if (rejected_out) {
        std::string label;
        for (const log::Detection& d : frame.detections)
          if (d.id == r.detection_id) label = d.label;
        nlohmann::json j = {
            {"id", r.detection_id}, {"label", label}, {"t", frame.t}, {"reasons", reasons}};
        rejected_out->stream() << j.dump() << "\n";
      }
    }
  }
  out.Commit();
  if (rejected_out) rejected_out->Commit();
  std::cerr << "semloc filter: " << frames.size() << " frames, " << total << " detections, "
            << rejected << " rejected, " << (total - rejected) << " accepted (pose: " << o.pose;
  if (o.pose == "truth") std::cerr << ", " << frames_with_pose << " frames with truth";
  std::cerr << ")\n";
  if (!o.report) return;
  Table t;
  t.columns = {"reason", "detections", "share", "example"};
  for (const auto& [kind, k] : kinds)
    t.rows.push_back(
        {kind, k.detections,
         total > 0 ? static_cast<double>(k.detections) / static_cast<double>(total) : 0.0,
         k.example});
  t.rows.push_back({std::string("total rejected"), rejected,
                    total > 0 ? static_cast<double>(rejected) / static_cast<double>(total) : 0.0,
                    std::string("")});
  t.rows.push_back(
      {std::string("total accepted"), total - rejected,
       total > 0 ? static_cast<double>(total - rejected) / static_cast<double>(total) : 0.0,
       std::string("")});
  PrintTable(t, o.format, std::cout);
}

}  // namespace

void RegisterMapCommands(CLI::App& app) {
  CLI::App* map_group = app.add_subcommand("map", "Maps: validation and summaries");
  map_group->require_subcommand(1);
  auto check_options = std::make_shared<MapCheckOptions>();
  CLI::App* check = map_group->add_subcommand(
      "check",
      "Validate a map file and its classes against the ontology, build its contextual map\n"
      "(node contexts of rules/context.dl) and print a summary. Exit 2 on an invalid map.\n"
      "Warns about landmarks no node sees, and about landmarks the plausibility rules\n"
      "(rules/plausibility.dl) would reject even when seen exactly: placed off a wall,\n"
      "inside one, outside their class's mounting heights, or visible from nowhere.");
  check->add_option("MAP", check_options->map_path, "Map file (JSON)")->required();
  check->add_option("--rules", check_options->rules_dir,
                    "Rules folder (default: $SEMLOC_RULES_DIR, else semloc's own rules/)");
  AddFormatOption(check, &check_options->format);
  check->callback([check_options] { RunMapCheck(*check_options); });

  auto filter_options = std::make_shared<FilterOptions>();
  CLI::App* filter = app.add_subcommand(
      "filter",
      "Run the plausibility rules (rules/plausibility.dl) over a detection log and write\n"
      "the same frames with only the accepted detections (ids and fields kept).");
  filter->add_option("--map", filter_options->map_path, "Map file (JSON)")->required();
  filter->add_option("--log", filter_options->log_path, "Input detection log (JSON Lines)")
      ->required();
  filter->add_option("--out", filter_options->out_path, "Output detection log (JSON Lines)");
  filter->add_option("--rules", filter_options->rules_dir,
                     "Rules folder (default: $SEMLOC_RULES_DIR, else semloc's own rules/)");
  filter
      ->add_option("--pose", filter_options->pose,
                   "Robot pose for the checks that need one (inside/behind a wall): none, or\n"
                   "truth (the frame's ground truth, where the log has it)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "truth"}));
  filter->add_flag("--report", filter_options->report,
                   "Print the rejections per reason (see --format)");
  filter->add_option("--explain", filter_options->explain,
                     "Print the proof tree of rejected(DET_ID, R) for this detection instead");
  filter->add_option("--rejected", filter_options->rejected_path,
                     "Also write every rejected detection with its reasons (JSON Lines)");
  AddFormatOption(filter, &filter_options->format);
  filter->callback([filter_options] {
    if (filter_options->explain.empty() && filter_options->out_path.empty())
      ThrowInput("semloc filter: --out is required (except with --explain)");
    RunFilter(*filter_options);
  });
}

}  // namespace semloc::cli
