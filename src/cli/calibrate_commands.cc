// `semloc calibrate --map MAP --log LOG.jsonl [LOG2.jsonl ...]`: measures the sensor and
// odometry parameters of a log with ground truth (calibrate/
// sensor_calibration.h, docs/calibration.md) and prints them with a JSON
// snippet for the map's "camera" and "symbols.noise" objects.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "calibrate/sensor_calibration.h"
#include "cli/commands.h"
#include "cli/output.h"
#include "contextmap/checked_map.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::cli {

namespace {

struct CalibrateArgs {
  std::string map_path;
  std::vector<std::string> log_paths;
  calibrate::CalibrationOptions options;
  OutputFormat format = OutputFormat::kTable;
};

// Rounded for display and for pasting into a map (4 decimals by default).
// Dividing by the integer 1 / unit gives the double nearest the decimal
// (0.826, not 0.8260000000000001 as multiplying by 1e-3 does).
double Round(double v, double unit = 1e-4) { return std::round(v / unit) / std::round(1 / unit); }

nlohmann::json StatsJson(const calibrate::ErrorStats& s) {
  return {{"count", s.count},          {"median", s.median},   {"robust_sigma", s.robust_sigma},
          {"stddev", s.stddev},        {"p95_abs", s.p95_abs}, {"p99_abs", s.p99_abs},
          {"tail_share", s.tail_share}};
}

// What to paste into the map: only the parts the log could measure.
nlohmann::json MapSnippet(const calibrate::CalibrationReport& r, const map::Map& map) {
  nlohmann::json j = nlohmann::json::object();
  if (r.detection_fitted)
    j["camera"] = {{"p_detect_near", Round(r.p_detect_near, 1e-3)},
                   {"p_detect_far", Round(r.p_detect_far, 1e-3)}};
  // Every log with truth measures it (Calibrate throws without truth), to 3
  // significant digits: real rates are small (MRCLAM: 0.0005 a frame) and
  // fixed decimals would round them to zero, which a map may not state (the
  // localizer's floor is proportional to it). A log with no false positive
  // cannot tell its rate from zero: half of one over its frames stands in.
  const double rate = r.false_positives > 0
                          ? r.false_positive_rate
                          : 0.5 / static_cast<double>(std::max(1, r.frames_with_truth));
  const double scale = std::pow(10.0, 2 - std::floor(std::log10(rate)));  // an integer power
  j["camera"]["false_positive_rate"] = std::round(rate * scale) / scale;
  if (r.noise_fitted)
    j["symbols"]["noise"] = {{"sigma_r0", Round(r.sigma_r0)},
                             {"sigma_r_per_m", Round(r.sigma_r_per_m)},
                             {"sigma_omega", Round(r.sigma_omega)},
                             // o-o relations are not measured: the map's value.
                             {"sigma_zeta", map.symbols.sigma_zeta}};
  return j;
}

nlohmann::json ReportJson(const calibrate::CalibrationReport& r, const map::Map& map) {
  nlohmann::json j;
  j["frames"] = r.frames;
  j["frames_with_truth"] = r.frames_with_truth;
  j["frames_without_detections"] = r.frames_without_detections;
  j["detections"] = r.detections;
  j["matched"] = r.matched;
  j["false_positives"] = r.false_positives;
  j["false_positive_rate"] = r.false_positive_rate;
  j["unknown_labels"] = r.unknown_labels;
  j["unknown_label_rate"] = r.unknown_label_rate;
  j["unknown_label_counts"] = r.unknown_label_counts;
  j["matched_not_visible"] = r.matched_not_visible;
  j["range_error"] = StatsJson(r.range_error);
  j["bearing_error"] = StatsJson(r.bearing_error);
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : r.range_bins)
    bins.push_back({{"lower", b.lower},
                    {"upper", b.upper},
                    {"mean_range", b.mean_range},
                    {"range_error", StatsJson(b.range_error)},
                    {"bearing_error", StatsJson(b.bearing_error)}});
  j["range_bins"] = bins;
  j["noise_fitted"] = r.noise_fitted;
  if (r.noise_fitted)
    j["noise"] = {{"sigma_r0", r.sigma_r0},
                  {"sigma_r_per_m", r.sigma_r_per_m},
                  {"sigma_omega", r.sigma_omega}};
  nlohmann::json det = nlohmann::json::array();
  for (const auto& b : r.detection_bins)
    det.push_back({{"lower", b.lower},
                   {"upper", b.upper},
                   {"in_view", b.in_view},
                   {"detected", b.detected},
                   {"rate", b.rate()}});
  j["detection_bins"] = det;
  j["in_view"] = r.in_view;
  j["in_view_detected"] = r.in_view_detected;
  j["detection_fitted"] = r.detection_fitted;
  if (r.detection_fitted)
    j["detection"] = {{"p_detect_near", r.p_detect_near}, {"p_detect_far", r.p_detect_far}};
  const auto& o = r.odometry;
  j["odometry_fitted"] = r.odometry_fitted;
  j["odometry"] = {{"steps", o.steps},
                   {"alpha1", o.alpha1},
                   {"alpha2", o.alpha2},
                   {"alpha3", o.alpha3},
                   {"alpha4", o.alpha4},
                   {"rotation_gain", o.rotation_gain},
                   {"translation_gain", o.translation_gain},
                   {"rotation_error", StatsJson(o.rotation_error)},
                   {"translation_error", StatsJson(o.translation_error)},
                   {"total_commanded_rotation", o.total_commanded_rotation},
                   {"total_commanded_translation", o.total_commanded_translation}};
  j["map_snippet"] = MapSnippet(r, map);
  return j;
}

void PrintSection(const std::string& title, const Table& t, OutputFormat format) {
  if (format == OutputFormat::kTable) std::cout << "\n" << title << "\n";
  PrintTable(t, format, std::cout);
  if (format == OutputFormat::kCsv) std::cout << "\n";
}

void PrintReportTables(const calibrate::CalibrationReport& r, const map::Map& map,
                       OutputFormat format) {
  Table summary{{"quantity", "value"}, {}};
  auto add = [&](const std::string& k, Cell v) { summary.rows.push_back({k, std::move(v)}); };
  add("frames", static_cast<int64_t>(r.frames));
  add("frames_with_truth", static_cast<int64_t>(r.frames_with_truth));
  add("frames_without_detections", static_cast<int64_t>(r.frames_without_detections));
  add("detections", static_cast<int64_t>(r.detections));
  add("matched", static_cast<int64_t>(r.matched));
  add("matched_not_visible", static_cast<int64_t>(r.matched_not_visible));
  add("false_positives (map class, no landmark in gate)", static_cast<int64_t>(r.false_positives));
  add("false_positives_per_frame", r.false_positive_rate);
  add("unknown_labels", static_cast<int64_t>(r.unknown_labels));
  add("unknown_labels_per_frame", r.unknown_label_rate);
  for (const auto& [label, n] : r.unknown_label_counts)
    add("  label " + label, static_cast<int64_t>(n));
  PrintSection("Detections", summary, format);

  Table noise{{"quantity", "count", "median", "robust_sigma", "stddev", "p95_abs", "p99_abs",
               "tail_share_3sigma"},
              {}};
  auto stats_row = [](const std::string& name, const calibrate::ErrorStats& s) {
    return std::vector<Cell>{name,      static_cast<int64_t>(s.count),
                             s.median,  s.robust_sigma,
                             s.stddev,  s.p95_abs,
                             s.p99_abs, s.tail_share};
  };
  noise.rows.push_back(stats_row("range_error_m", r.range_error));
  noise.rows.push_back(stats_row("bearing_error_rad", r.bearing_error));
  noise.rows.push_back(stats_row("odom_rotation_error_rad", r.odometry.rotation_error));
  noise.rows.push_back(stats_row("odom_translation_error_m", r.odometry.translation_error));
  PrintSection("Errors (all matched detections; odometry per step)", noise, format);

  Table bins{{"range_from", "range_to", "count", "range_median", "range_robust_sigma",
              "range_p95_abs", "bearing_robust_sigma", "in_view", "detected", "p_detect"},
             {}};
  for (const auto& d : r.detection_bins) {
    std::vector<Cell> row{d.lower, d.upper};
    const calibrate::RangeBin* rb = nullptr;
    for (const auto& b : r.range_bins)
      if (b.lower == d.lower) rb = &b;
    if (rb) {
      row.insert(row.end(), {static_cast<int64_t>(rb->range_error.count), rb->range_error.median,
                             rb->range_error.robust_sigma, rb->range_error.p95_abs,
                             rb->bearing_error.robust_sigma});
    } else {
      row.insert(row.end(), {static_cast<int64_t>(0), std::string("-"), std::string("-"),
                             std::string("-"), std::string("-")});
    }
    row.insert(row.end(),
               {static_cast<int64_t>(d.in_view), static_cast<int64_t>(d.detected), d.rate()});
    bins.rows.push_back(std::move(row));
  }
  PrintSection("By true range (detection trials: landmarks Map::Visible from the true pose)", bins,
               format);

  Table fit{{"parameter", "value", "map_now", "where"}, {}};
  const auto& s = map.symbols;
  const auto& c = map.camera;
  auto fitted = [](bool ok, double v) -> Cell { return ok ? Cell{v} : Cell{std::string("-")}; };
  fit.rows.push_back({"sigma_r0", fitted(r.noise_fitted, r.sigma_r0), s.sigma_r0, "symbols.noise"});
  fit.rows.push_back(
      {"sigma_r_per_m", fitted(r.noise_fitted, r.sigma_r_per_m), s.sigma_r_per_m, "symbols.noise"});
  fit.rows.push_back(
      {"sigma_omega", fitted(r.noise_fitted, r.sigma_omega), s.sigma_omega, "symbols.noise"});
  fit.rows.push_back(
      {"p_detect_near", fitted(r.detection_fitted, r.p_detect_near), c.p_detect_near, "camera"});
  fit.rows.push_back(
      {"p_detect_far", fitted(r.detection_fitted, r.p_detect_far), c.p_detect_far, "camera"});
  fit.rows.push_back({"false_positive_rate (per frame)", r.false_positive_rate,
                      fitted(c.KnowsFalsePositiveRate(), c.false_positive_rate), "camera"});
  const auto& o = r.odometry;
  const std::string odo = "localizer OdometryNoise";
  fit.rows.push_back({"alpha1 (rot from rot)", fitted(r.odometry_fitted, o.alpha1), 0.2, odo});
  fit.rows.push_back({"alpha2 (rot from trans)", fitted(r.odometry_fitted, o.alpha2), 0.2, odo});
  fit.rows.push_back({"alpha3 (trans from trans)", fitted(r.odometry_fitted, o.alpha3), 0.2, odo});
  fit.rows.push_back({"alpha4 (trans from rot)", fitted(r.odometry_fitted, o.alpha4), 0.2, odo});
  fit.rows.push_back({"rotation_gain (true/cmd)", fitted(r.odometry_fitted, o.rotation_gain), 1.0,
                      "bias, not modelled"});
  fit.rows.push_back({"translation_gain (true/cmd)", fitted(r.odometry_fitted, o.translation_gain),
                      1.0, "bias, not modelled"});
  PrintSection("Fitted parameters", fit, format);
  if (format == OutputFormat::kTable)
    std::cout << "\nMap snippet (camera, symbols.noise):\n" << MapSnippet(r, map).dump(2) << "\n";
}

void RunCalibrate(const CalibrateArgs& a) {
  map::Map map = contextmap::LoadCheckedMap(a.map_path);
  std::vector<std::vector<log::Frame>> logs;
  std::string names;
  for (const std::string& path : a.log_paths) {
    logs.push_back(log::ReadDetectionLog(path));
    names += (names.empty() ? "" : ", ") + path;
  }
  calibrate::CalibrationReport r = calibrate::Calibrate(map, logs, a.options, names);
  if (a.format == OutputFormat::kJson) {
    std::cout << ReportJson(r, map).dump(2) << "\n";
    return;
  }
  PrintReportTables(r, map, a.format);
}

}  // namespace

void RegisterCalibrateCommands(CLI::App& app) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Measure sensor and odometry parameters from a detection log with ground truth.\n"
      "Detections are associated with the map's landmarks using the true pose; prints range\n"
      "and bearing errors (median, 1.4826 x MAD, tails) by true range, the fitted\n"
      "sigma_r0 + sigma_r_per_m * r and sigma_omega, the detection probability of landmarks\n"
      "Map::Visible from the true pose with the fitted p_detect_near/far, false-positive and\n"
      "unknown-label rates, the odometry model's alpha1..alpha4 and gains, and a JSON\n"
      "snippet for the map's \"camera\" (p_detect_near/far, false_positive_rate) and\n"
      "\"symbols.noise\". The localizer sees detections after the plausibility filter, so\n"
      "calibrate a filtered log (semloc filter --map MAP --log LOG --out F.jsonl) for the\n"
      "map's false_positive_rate. Several --log files are pooled into one estimate\n"
      "(odometry steps never span two logs). docs/calibration.md.\n"
      "Exit 2 on a bad map or log, or a log without truth.");
  cmd->add_option("--map", args->map_path, "map file (JSON, schema/map.schema.json)")->required();
  cmd->add_option("--log", args->log_paths,
                  "detection logs with truth (JSON Lines); several are pooled into one estimate")
      ->required();
  cmd->add_option("--range-bin", args->options.range_bin, "width of the true-range bins, metres")
      ->capture_default_str();
  cmd->add_option("--gate", args->options.gate_sigmas,
                  "association gate in the map's sigmas (range and bearing)")
      ->capture_default_str();
  AddFormatOption(cmd, &args->format);
  cmd->callback([args] { RunCalibrate(*args); });
}

}  // namespace semloc::cli
