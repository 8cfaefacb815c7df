// `semloc calibrate` end to end: on a log the simulator made (its sensor and
// odometry noise are known: sim/simulator.h), on the hand-made MRCLAM
// dataset data/logs/mrclam_tiny (checked by hand, data/logs/README.md), and
// its errors.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/process.h"

namespace semloc::testing {
namespace {

// The snippet's camera.false_positive_rate (what goes into the map), or a
// test failure when it is missing.
double SnippetFalsePositiveRate(const nlohmann::json& report) {
  const nlohmann::json& snippet = report.at("map_snippet");
  EXPECT_TRUE(snippet.contains("camera") && snippet["camera"].contains("false_positive_rate"))
      << snippet.dump();
  if (!snippet.contains("camera") || !snippet["camera"].contains("false_positive_rate")) return -1;
  return snippet["camera"]["false_positive_rate"].get<double>();
}

TEST(CalibrateCli, RecoversTheSimulatorsParameters) {
  std::string dir = MakeTempDir("calibrate_sim");
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string log = dir + "/sim.jsonl";
  ProcessResult sim = RunSemloc({"sim", "--map", map, "--policy", "random", "--steps", "1500",
                                 "--seed", "5", "--particles", "200", "--out", log});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ProcessResult r = RunSemloc({"calibrate", "--map", map, "--log", log, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  // The simulator draws range and bearing noise from the map's symbols.noise
  // and detects with the map camera's p_detect_near / far (0.95 / 0.6).
  ASSERT_TRUE(j["noise_fitted"].get<bool>());
  ASSERT_TRUE(j["detection_fitted"].get<bool>());
  EXPECT_GT(j["matched"].get<int>(), 300);
  EXPECT_NEAR(j["noise"]["sigma_omega"].get<double>(), 0.15, 0.03);
  // sigma_r = 0.3 + 0.1 r on this map: the fitted line at 2.5 m. Far out the
  // gate (4 sigma of the map's wide noise) lets the simulator's misclassified
  // and false detections of same-class landmarks in, so only the middle is
  // checked (docs/calibration.md).
  double s0 = j["noise"]["sigma_r0"].get<double>(), s1 = j["noise"]["sigma_r_per_m"].get<double>();
  EXPECT_NEAR(s0 + s1 * 2.5, 0.55, 0.1);
  EXPECT_NEAR(j["detection"]["p_detect_near"].get<double>(), 0.95, 0.12);
  EXPECT_NEAR(j["detection"]["p_detect_far"].get<double>(), 0.6, 0.1);
  // The simulator's odometry: alpha {0.05, 0.02, 0.05, 0.02}; turns and
  // straight moves only, so each alpha is seen on its own.
  ASSERT_TRUE(j["odometry_fitted"].get<bool>());
  EXPECT_NEAR(j["odometry"]["alpha1"].get<double>(), 0.05, 0.02);
  EXPECT_NEAR(j["odometry"]["alpha3"].get<double>(), 0.05, 0.02);
  EXPECT_LT(j["odometry"]["alpha2"].get<double>(), 0.05);
  EXPECT_LT(j["odometry"]["alpha4"].get<double>(), 0.05);
  EXPECT_TRUE(j["map_snippet"].contains("camera"));
  EXPECT_TRUE(j["map_snippet"]["symbols"].contains("noise"));
  // The simulator's false positives (plausible and implausible ones of map
  // classes) and misclassifications: a non-zero rate, into the snippet
  // rounded to 1e-4.
  double rate = j["false_positive_rate"].get<double>();
  EXPECT_GT(rate, 0.01);
  EXPECT_NEAR(SnippetFalsePositiveRate(j), rate, 0.005 * rate);
}

// A log without false positives cannot tell its rate from zero, which a map
// may not state: the snippet gives half of one over the log's frames, and
// the map it makes loads.
TEST(CalibrateCli, NoFalsePositiveGivesARateAMapAccepts) {
  std::string dir = MakeTempDir("calibrate_fp0");
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string log = dir + "/clean.jsonl";
  ProcessResult sim = RunSemloc({"sim", "--map", map, "--policy", "random", "--steps", "40",
                                 "--noise-free", "--particles", "100", "--out", log});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ProcessResult r = RunSemloc({"calibrate", "--map", map, "--log", log, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["false_positives"].get<int>(), 0);
  const double half = 0.5 / j["frames_with_truth"].get<int>();
  EXPECT_NEAR(SnippetFalsePositiveRate(j), half, 0.005 * half);  // 3 significant digits
  std::ifstream in(map);
  nlohmann::json m = nlohmann::json::parse(in);
  m["camera"]["false_positive_rate"] = j["map_snippet"]["camera"]["false_positive_rate"];
  WriteFile(dir + "/calibrated.json", m.dump());
  ProcessResult check = RunSemloc({"map", "check", dir + "/calibrated.json"});
  EXPECT_EQ(check.exit_code, 0) << check.err << check.out;
}

TEST(CalibrateCli, FalsePositiveRateOfTheFilteredLog) {
  // docs/calibration.md's workflow: the localizer sees detections after the
  // plausibility filter, so the map's rate is measured on a filtered log.
  std::string dir = MakeTempDir("calibrate_fp");
  std::string map = SourcePath("data/maps/paper_corridor.json");
  std::string log = dir + "/sim.jsonl", filtered = dir + "/filtered.jsonl";
  ProcessResult sim = RunSemloc({"sim", "--map", map, "--policy", "random", "--steps", "1500",
                                 "--seed", "5", "--particles", "200", "--out", log});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ProcessResult f = RunSemloc({"filter", "--map", map, "--log", log, "--out", filtered});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  ProcessResult raw = RunSemloc({"calibrate", "--map", map, "--log", log, "--format", "json"});
  ASSERT_EQ(raw.exit_code, 0) << raw.err;
  ProcessResult r = RunSemloc({"calibrate", "--map", map, "--log", filtered, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json jr = nlohmann::json::parse(raw.out), j = nlohmann::json::parse(r.out);
  double raw_rate = jr["false_positive_rate"].get<double>();
  double rate = j["false_positive_rate"].get<double>();
  // The filter drops the simulator's implausible detections of map classes
  // (floating, beyond range, ...); what is left is its plausible false
  // positives (Poisson 0.05 a frame) plus misclassifications outside the gate.
  EXPECT_LT(rate, raw_rate);
  EXPECT_NEAR(rate, 0.05, 0.03);
  EXPECT_NEAR(SnippetFalsePositiveRate(j), rate, 0.005 * rate);
  // The table shows it next to the map's value: "-" on a map without one,
  // the value on a map that states it.
  std::ifstream in(map);
  nlohmann::json m = nlohmann::json::parse(in);
  auto table_row = [&](const std::string& path) {
    ProcessResult t = RunSemloc({"calibrate", "--map", path, "--log", filtered});
    EXPECT_EQ(t.exit_code, 0) << t.err;
    EXPECT_NE(t.out.find("\"false_positive_rate\""), std::string::npos) << t.out;
    size_t row = t.out.find("false_positive_rate (per frame)");
    EXPECT_NE(row, std::string::npos) << t.out;
    return row == std::string::npos ? std::string()
                                    : t.out.substr(row, t.out.find('\n', row) - row);
  };
  m["camera"].erase("false_positive_rate");
  std::string unstated = dir + "/unstated.json";
  WriteFile(unstated, m.dump());
  std::string line = table_row(unstated);
  EXPECT_NE(line.find(" - "), std::string::npos) << line;
  m["camera"]["false_positive_rate"] = 0.0123;
  std::string stated = dir + "/stated.json";
  WriteFile(stated, m.dump());
  line = table_row(stated);
  EXPECT_NE(line.find(" 0.0123 "), std::string::npos) << line;
}

TEST(CalibrateCli, TinyMrclamDatasetByHand) {
  std::string dir = MakeTempDir("calibrate_tiny");
  std::string map = SourcePath("data/logs/mrclam_tiny/map.json");
  std::string log = dir + "/tiny.jsonl";
  ProcessResult imp =
      RunSemloc({"import", "mrclam", "--dataset", SourcePath("data/logs/mrclam_tiny"), "--robot",
                 "1", "--map", map, "--out", log});
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  ProcessResult r = RunSemloc({"calibrate", "--map", map, "--log", log, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  // Frames 10.0, 10.25 (odometry only), 10.5, 10.75, 11.0 (odometry only),
  // 11.25; truth only up to 10.51 (the next sample is 3.5 s later).
  EXPECT_EQ(j["frames"], 6);
  EXPECT_EQ(j["frames_with_truth"], 3);
  EXPECT_EQ(j["detections"], 4);
  // At t = 10.0 the robot is at (0.1, 0) facing -x: tube 6 (L6, 2.19 m) lies
  // 2.04 rad to its right, yet the detection says bearing 0.1: outside the
  // gate, a false positive; L7 (1.68 m, bearing -0.35) is in view but not
  // reported. The robot and barcode 99 are no map class. Frame 11.25 (L7)
  // has no truth.
  EXPECT_EQ(j["matched"], 0);
  EXPECT_EQ(j["false_positives"], 1);
  EXPECT_EQ(j["unknown_labels"], 2);
  EXPECT_EQ(j["unknown_label_counts"]["robot"], 1);
  EXPECT_EQ(j["unknown_label_counts"]["unknown_barcode_99"], 1);
  EXPECT_EQ(j["in_view"], 1);
  EXPECT_EQ(j["in_view_detected"], 0);
  EXPECT_FALSE(j["noise_fitted"].get<bool>());
  EXPECT_FALSE(j["map_snippet"].contains("symbols"));
  // One false positive in three frames with truth.
  EXPECT_NEAR(SnippetFalsePositiveRate(j), 0.333, 1e-12);  // 3 significant digits

  ProcessResult table = RunSemloc({"calibrate", "--map", map, "--log", log});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("p_detect_near"), std::string::npos);
  EXPECT_NE(table.out.find("Map snippet"), std::string::npos);
}

TEST(CalibrateCli, RealMrclamExcerpt) {
  // The first minute of MRCLAM dataset 6 robot 1 (data/logs/README.md):
  // bearing errors of a few milliradians, range errors of centimetres.
  ProcessResult r =
      RunSemloc({"calibrate", "--map", SourcePath("data/maps/mrclam.json"), "--log",
                 SourcePath("data/logs/mrclam6_robot1_60s.jsonl"), "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["matched"].get<int>(), 100);
  EXPECT_LT(j["bearing_error"]["robust_sigma"].get<double>(), 0.05);
  EXPECT_LT(j["range_error"]["robust_sigma"].get<double>(), 0.3);
  EXPECT_GT(j["unknown_labels"].get<int>(), 0);  // robots and false barcodes
  double pn = j["detection"]["p_detect_near"].get<double>();
  EXPECT_GT(pn, 0.0);
  EXPECT_LE(pn, 1.0);
}

TEST(CalibrateCli, LogWithoutTruthAndBadInput) {
  std::string dir = MakeTempDir("calibrate_err");
  std::string log = dir + "/plain.jsonl";
  WriteFile(log, R"({"t": 0, "odom": null, "detections": []})"
                 "\n");
  std::string map = SourcePath("data/maps/paper_corridor.json");
  ProcessResult r = RunSemloc({"calibrate", "--map", map, "--log", log});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no frame has ground truth"), std::string::npos) << r.err;
  ProcessResult missing = RunSemloc({"calibrate", "--map", map, "--log", dir + "/none.jsonl"});
  EXPECT_EQ(missing.exit_code, 2);
  ProcessResult bad_gate = RunSemloc({"calibrate", "--map", map, "--log", log, "--gate", "0"});
  EXPECT_EQ(bad_gate.exit_code, 2);
  EXPECT_NE(bad_gate.err.find("gate_sigmas"), std::string::npos) << bad_gate.err;
}

}  // namespace
}  // namespace semloc::testing
