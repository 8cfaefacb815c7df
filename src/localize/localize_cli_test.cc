// `semloc localize` and `semloc context` end to end: what a user sees.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "common/text.h"
#include "localize/synthetic.h"
#include "support/process.h"

namespace semloc::localize {
namespace {

using semloc::testing::LeftoverTemporaries;
using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::SourcePath;
using semloc::testing::WriteFile;

// A synthetic drive through the MRCLAM arena map: detections of the map's
// landmarks seen from a known path, so the answer is known.
std::string WriteSyntheticLog(const std::string& dir) {
  map::Map m = map::LoadMap(SourcePath("data/maps/mrclam.json"));
  std::vector<Pose2> path;
  for (int i = 0; i < 300; ++i) {  // 60 s: a slow circle of radius 2 m around (2, 0)
    double a = i * 0.02;
    path.push_back({2 + 2 * std::cos(a), 2 * std::sin(a), a + std::numbers::pi / 2});
  }
  std::ostringstream out;
  for (const log::Frame& f : SimulateLog(m, path, {})) log::WriteFrame(out, f);
  std::string file = dir + "/synthetic.jsonl";
  WriteFile(file, out.str());
  return file;
}

TEST(LocalizeCliTest, RunsALogAndPrintsTheDesignMetrics) {
  std::string dir = MakeTempDir("loc_cli");
  std::string log = WriteSyntheticLog(dir);
  auto r = RunSemloc({"localize", "--map", SourcePath("data/maps/mrclam.json"), "--log", log,
                      "--model", "metric", "--particles", "1000", "--init", "global", "--seed", "3",
                      "--out", dir + "/r.json", "--trajectory", dir + "/t.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j, nlohmann::json::parse(ReadFile(dir + "/r.json")));
  for (const char* key : {"ate_rmse_m", "converged", "time_to_converge_s", "ate_rmse_converged_m",
                          "node_accuracy", "frames", "detections_in", "detections_rejected",
                          "mean_update_ms", "p99_update_ms", "detections_unmatched"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["frames"], 300);
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_LT(j["ate_rmse_converged_m"].get<double>(), 0.5);
  std::string csv = ReadFile(dir + "/t.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 301);
  EXPECT_TRUE(r.err.empty()) << "no progress bar when stderr is not a terminal: " << r.err;
}

TEST(LocalizeCliTest, SameSeedSameTrajectoryCsv) {
  std::string dir = MakeTempDir("loc_cli_seed");
  std::string log = WriteSyntheticLog(dir);
  auto run = [&](const std::string& seed, const std::string& name) {
    auto r = RunSemloc({"localize", "--map", SourcePath("data/maps/mrclam.json"), "--log", log,
                        "--particles", "500", "--seed", seed, "--out", dir + "/" + name + ".json",
                        "--trajectory", dir + "/" + name + ".csv"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return ReadFile(dir + "/" + name + ".csv");
  };
  std::string a = run("9", "a"), b = run("9", "b"), c = run("10", "c");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// --z-rand reaches the measurement model (the trajectory's entropies change)
// and the result JSON; values outside (0, 1] are usage errors, on the command
// line and in a manifest.
TEST(LocalizeCliTest, ZRandReachesTheModelAndIsEchoed) {
  std::string dir = MakeTempDir("loc_cli_zrand");
  std::string log = WriteSyntheticLog(dir);
  const std::string map = SourcePath("data/maps/mrclam.json");
  auto run_on = [&](const std::string& map_path, const std::vector<std::string>& extra,
                    const std::string& name) {
    std::vector<std::string> args = {"localize",
                                     "--map",
                                     map_path,
                                     "--log",
                                     log,
                                     "--particles",
                                     "300",
                                     "--out",
                                     dir + "/" + name + ".json",
                                     "--trajectory",
                                     dir + "/" + name + ".csv"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  auto run = [&](const std::vector<std::string>& extra, const std::string& name) {
    return run_on(map, extra, name);
  };
  nlohmann::json plain = run({}, "plain"), flat = run({"--z-rand", "0.5"}, "flat");
  EXPECT_DOUBLE_EQ(plain["z_rand"].get<double>(), 0.05);
  EXPECT_EQ(plain["z_rand_source"], "default");
  EXPECT_DOUBLE_EQ(flat["z_rand"].get<double>(), 0.5);
  EXPECT_EQ(flat["z_rand_source"], "option");
  EXPECT_NE(ReadFile(dir + "/plain.csv"), ReadFile(dir + "/flat.csv"));
  // Unset, the floor comes from the camera's false_positive_rate, when the
  // map states one (measurement_model.h): another trajectory; the metric
  // model's floor depends on each detection's range, so it echoes null.
  nlohmann::json m = nlohmann::json::parse(ReadFile(map));
  m["camera"]["false_positive_rate"] = 0.01;
  const std::string stated = dir + "/stated_map.json";
  WriteFile(stated, m.dump());
  nlohmann::json derived = run_on(stated, {}, "stated");
  EXPECT_EQ(derived["z_rand_source"], "map");
  EXPECT_GT(derived["z_rand"].get<double>(), 0);
  EXPECT_LT(derived["z_rand"].get<double>(), 0.01);  // lambda / classes x Z_d Z_b / cells
  EXPECT_NE(ReadFile(dir + "/stated.csv"), ReadFile(dir + "/plain.csv"));
  nlohmann::json metric = run_on(stated, {"--model", "metric"}, "stated");
  EXPECT_TRUE(metric["z_rand"].is_null()) << metric.dump();
  EXPECT_EQ(metric["z_rand_source"], "map");
  EXPECT_EQ(run_on(stated, {"--z-rand", "0.5"}, "stated")["z_rand_source"], "option");
  for (const char* bad : {"0", "1.5", "nan", "-0.1"}) {
    auto r = RunSemloc(
        {"localize", "--map", map, "--log", log, "--out", dir + "/x.json", "--z-rand", bad});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--z-rand"), std::string::npos) << r.err;
  }
  // A manifest run's "z_rand" overrides the command line's, which is the
  // default of the other runs.
  nlohmann::json runs = {{{"map", map}, {"log", log}, {"particles", 300}, {"z_rand", 0.5}},
                         {{"map", map}, {"log", log}, {"particles", 300}}};
  WriteFile(dir + "/ok.json", nlohmann::json({{"runs", runs}}).dump());
  auto r = RunSemloc(
      {"localize", "--manifest", dir + "/ok.json", "--z-rand", "0.2", "--out", dir + "/all.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json all = nlohmann::json::parse(ReadFile(dir + "/all.json"));
  ASSERT_EQ(all.size(), 2u);
  EXPECT_DOUBLE_EQ(all[0]["z_rand"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(all[1]["z_rand"].get<double>(), 0.2);
  WriteFile(dir + "/m.json",
            nlohmann::json({{"runs", {{{"map", map}, {"log", log}, {"z_rand", 2}}}}}).dump());
  r = RunSemloc({"localize", "--manifest", dir + "/m.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("runs[0]: z_rand"), std::string::npos) << r.err;
}

struct BadLog {
  const char* name;
  const char* second_line;
  const char* expect;  // in stderr
};

TEST(LocalizeCliTest, BadLogsGiveFileLineErrors) {
  std::string dir = MakeTempDir("loc_cli_bad");
  const std::string good =
      R"({"t": 0, "odom": null, "detections": [], "truth": {"x": 1, "y": 1, "theta": 0}})";
  const std::vector<BadLog> cases = {
      {"malformed", R"({"t": 1, "odom": {"v": 0.1, "w": 0, "dt": 1}, "detections": [)", ":2"},
      {"nan_range",
       R"({"t": 1, "odom": {"v": 0.1, "w": 0, "dt": 1}, "detections": [{"id": "d1", "label": "tube_6", "score": 1, "range": NaN, "bearing": 0}]})",
       ":2"},
      {"string_range",
       R"({"t": 1, "odom": {"v": 0.1, "w": 0, "dt": 1}, "detections": [{"id": "d1", "label": "tube_6", "score": 1, "range": "far", "bearing": 0}]})",
       "range"},
      {"negative_dt", R"({"t": 1, "odom": {"v": 0.1, "w": 0, "dt": -1}, "detections": []})", "dt"},
      {"missing_odom", R"({"t": 1, "detections": []})", "odom"},
  };
  for (const BadLog& c : cases) {
    std::string file = dir + "/" + c.name + ".jsonl";
    WriteFile(file, good + "\n" + c.second_line + "\n");
    auto r = RunSemloc({"localize", "--map", SourcePath("data/maps/mrclam.json"), "--log", file,
                        "--out", dir + "/out.json"});
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(std::string(c.name) + ".jsonl:2"), std::string::npos)
        << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.name << ": " << r.err;
  }
}

// A frame whose odometry no robot on the map can make is an input error at its
// line (it used to turn the belief into NaN and exit 0); a log without truth
// reports no error figures rather than 0.
TEST(LocalizeCliTest, ImpossibleOdometryAndMissingTruth) {
  std::string dir = MakeTempDir("loc_cli_odom");
  const std::string first = R"({"t": 0, "odom": null, "detections": []})";
  WriteFile(dir + "/huge.jsonl",
            first + "\n" +
                R"({"t": 1, "odom": {"dx": 1e160, "dy": 0, "dtheta": 0}, "detections": []})" +
                "\n");
  auto r = RunSemloc({"localize", "--map", SourcePath("data/maps/paper_corridor.json"), "--log",
                      dir + "/huge.jsonl", "--out", dir + "/huge.json", "--belief-out",
                      dir + "/huge_belief.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("huge.jsonl:2: odometry increment"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("longer than the map"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/huge_belief.json"));
  WriteFile(dir + "/no_truth.jsonl",
            first + "\n" +
                R"({"t": 1, "odom": {"dx": 0.5, "dy": 0, "dtheta": 0.1}, "detections": []})" +
                "\n");
  auto ok =
      RunSemloc({"localize", "--map", SourcePath("data/maps/paper_corridor.json"), "--log",
                 dir + "/no_truth.jsonl", "--out", dir + "/no_truth.json", "--format", "json"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  nlohmann::json j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["frames_with_truth"], 0);
  EXPECT_TRUE(j["ate_rmse_m"].is_null()) << j.dump();
  EXPECT_TRUE(j["node_accuracy"].is_null()) << j.dump();
  EXPECT_FALSE(j["converged"].get<bool>());
}

// A record refused half way through the log fails the run, and the run
// leaves no output behind: not the trajectory rows of the frames before it
// (which looked like a complete, shorter run), nor the result or belief;
// a file already at such a path is left as it was.
TEST(LocalizeCliTest, ARefusedRecordLeavesNoPartialOutput) {
  std::string dir = MakeTempDir("loc_cli_partial");
  std::string lines = R"({"t": 0, "odom": null, "detections": []})"
                      "\n";
  for (int t = 1; t <= 5; ++t)
    lines += R"({"t": )" + std::to_string(t) +
             R"(, "odom": {"dx": 0.2, "dy": 0, "dtheta": 0}, "detections": []})"
             "\n";
  lines += R"({"t": 6, "odom": {"dx": 1e160, "dy": 0, "dtheta": 0}, "detections": []})"
           "\n";
  WriteFile(dir + "/late.jsonl", lines);
  WriteFile(dir + "/old.csv", "an earlier run\n");
  const std::string map = SourcePath("data/maps/paper_corridor.json");
  auto r = RunSemloc({"localize", "--map", map, "--log", dir + "/late.jsonl", "--particles", "200",
                      "--out", dir + "/late.json", "--trajectory", dir + "/late.csv",
                      "--belief-out", dir + "/late_belief.json"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("late.jsonl:7: odometry increment"), std::string::npos) << r.err;
  for (const char* name : {"late.csv", "late.json", "late_belief.json"})
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name)) << name;
  EXPECT_TRUE(LeftoverTemporaries(dir).empty());
  r = RunSemloc({"localize", "--map", map, "--log", dir + "/late.jsonl", "--particles", "200",
                 "--out", dir + "/late.json", "--trajectory", dir + "/old.csv"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(ReadFile(dir + "/old.csv"), "an earlier run\n");
  // A manifest run that fails has no trajectory either.
  WriteFile(dir + "/m.json", nlohmann::json({{"runs",
                                              {{{"map", map},
                                                {"log", "late.jsonl"},
                                                {"particles", 200},
                                                {"trajectory", "run.csv"}}}}})
                                 .dump());
  r = RunSemloc({"localize", "--manifest", dir + "/m.json", "--format", "json"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.out.find("odometry increment"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/run.csv"));
  // The same log cut before the bad record: a complete trajectory.
  WriteFile(dir + "/good.jsonl", lines.substr(0, lines.rfind("{\"t\": 6")));
  r = RunSemloc({"localize", "--map", map, "--log", dir + "/good.jsonl", "--particles", "200",
                 "--out", dir + "/good.json", "--trajectory", dir + "/good.csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = ReadFile(dir + "/good.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7) << csv;  // header + 6 frames
  EXPECT_TRUE(LeftoverTemporaries(dir).empty());
}

TEST(LocalizeCliTest, UnknownLabelsAreCountedNotFatal) {
  std::string dir = MakeTempDir("loc_cli_unknown");
  std::string file = dir + "/unknown.jsonl";
  WriteFile(
      file,
      R"({"t": 0, "odom": null, "detections": [{"id": "d1", "label": "unknown_barcode_42", "score": 1, "range": 2, "bearing": 0}], "truth": {"x": 1, "y": 1, "theta": 0}})"
      "\n"
      R"({"t": 1, "odom": {"v": 0.1, "w": 0, "dt": 1}, "detections": [{"id": "d2", "label": "robot", "score": 1, "range": 2, "bearing": 0}], "truth": {"x": 1.1, "y": 1, "theta": 0}})"
      "\n");
  // The plausibility rules reject both (unknown class, moving object)...
  auto r = RunSemloc({"localize", "--map", SourcePath("data/maps/mrclam.json"), "--log", file,
                      "--init", "truth", "--particles", "200", "--out", dir + "/o.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["detections_in"], 2);
  EXPECT_EQ(j["detections_rejected"], 2);
  EXPECT_EQ(j["detections_unmatched"], 0);
  // ...and without the filter the model skips them and counts them.
  r = RunSemloc({"localize", "--map", SourcePath("data/maps/mrclam.json"), "--log", file, "--init",
                 "truth", "--particles", "200", "--no-filter", "--out", dir + "/o.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["detections_rejected"], 0);
  EXPECT_EQ(j["detections_unmatched"], 2);
}

TEST(LocalizeCliTest, UsageErrors) {
  std::string dir = MakeTempDir("loc_cli_usage");
  std::string log = WriteSyntheticLog(dir);
  std::string map = SourcePath("data/maps/mrclam.json");
  auto r = RunSemloc({"localize", "--map", map, "--log", log});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  r = RunSemloc({"localize", "--map", map, "--log", log, "--model", "laser", "--out", "x"});
  EXPECT_EQ(r.exit_code, 2);
  r = RunSemloc({"localize", "--map", map, "--log", dir + "/missing.jsonl", "--out", "x"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.jsonl"), std::string::npos) << r.err;
  r = RunSemloc({"localize", "--map", map, "--log", log, "--out", dir + "/o.json", "--rules",
                 dir + "/no-such-rules"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-such-rules"), std::string::npos) << r.err;
}

// Every frame goes through the plausibility rules: the robots MRCLAM's
// cameras saw (31 in the bundled minute of robot 1) are rejected before the
// update; with --no-filter they reach the model, which can only skip them.
// Counts are whole numbers >= 1 and the seed one >= 0, on the command line
// (exit 2 naming the option) and in a manifest (naming the run and field):
// -1 used to wrap round to 2^64 - 1 for the seed, 0 and -1 particles to mean
// "the default", -1 threads to mean "every core".
TEST(LocalizeCliTest, NegativeSeedsAndCountsAreRefused) {
  std::string dir = MakeTempDir("loc_cli_counts");
  std::string log = WriteSyntheticLog(dir);
  std::string map = SourcePath("data/maps/mrclam.json");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"--seed", "-1"},         {"--seed", "1.5"},        {"--threads", "-1"},
      {"--threads", "0"},       {"--min-particles", "0"}, {"--min-particles", "-5"},
      {"--max-particles", "0"}, {"--max-particles", "-1"}};
  for (const auto& [option, value] : bad) {
    auto r = RunSemloc(
        {"localize", "--map", map, "--log", log, "--out", dir + "/o.json", option, value});
    EXPECT_EQ(r.exit_code, 2) << option << " " << value;
    const std::string floor = option == "--seed" ? "0" : "1";
    EXPECT_NE(
        r.err.find(option + ": must be a whole number >= " + floor + " (got '" + value + "')"),
        std::string::npos)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/o.json"));
  }
  for (const auto& [field, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"seed", -1}, {"min_particles", 0}, {"max_particles", -3}, {"particles", 2.5}}) {
    nlohmann::json run = {{"map", map}, {"log", "synthetic.jsonl"}};
    run[field] = value;
    WriteFile(dir + "/m.json", nlohmann::json({{"runs", {run}}}).dump());
    auto r = RunSemloc({"localize", "--manifest", dir + "/m.json"});
    EXPECT_EQ(r.exit_code, 2) << field;
    EXPECT_NE(r.err.find("m.json: runs[0]: " + field + ": must be a whole number >= " +
                         (field == "seed" ? "0" : "1") + " (got " + value.dump() + ")"),
              std::string::npos)
        << r.err;
  }
}

TEST(LocalizeCliTest, PlausibilityFilterRejectsBeforeTheUpdate) {
  std::string dir = MakeTempDir("loc_cli_filter");
  std::string map = SourcePath("data/maps/mrclam.json");
  std::string log = SourcePath("data/logs/mrclam6_robot1_60s.jsonl");
  auto r = RunSemloc({"localize", "--map", map, "--log", log, "--init", "truth", "--particles",
                      "300", "--out", dir + "/filtered.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto filtered = nlohmann::json::parse(r.out);
  EXPECT_EQ(filtered["detections_in"], 202);
  EXPECT_GE(filtered["detections_rejected"].get<int>(), 31);
  EXPECT_EQ(filtered["detections_unmatched"], 0);
  r = RunSemloc({"localize", "--map", map, "--log", log, "--init", "truth", "--particles", "300",
                 "--no-filter", "--out", dir + "/unfiltered.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto unfiltered = nlohmann::json::parse(r.out);
  EXPECT_EQ(unfiltered["detections_rejected"], 0);
  EXPECT_EQ(unfiltered["detections_unmatched"], 31);
}

TEST(LocalizeCliTest, ManifestRunsInParallelIntoOneTable) {
  std::string dir = MakeTempDir("loc_cli_manifest");
  std::string log = WriteSyntheticLog(dir);
  nlohmann::json manifest = {
      {"runs",
       {{{"name", "ctx"},
         {"map", SourcePath("data/maps/mrclam.json")},
         {"log", "synthetic.jsonl"},
         {"model", "contextual"},
         {"particles", 500}},
        {{"name", "met"},
         {"map", SourcePath("data/maps/mrclam.json")},
         {"log", "synthetic.jsonl"},
         {"model", "metric"},
         {"particles", 500},
         {"init", "truth"}},
        {{"name", "broken"}, {"map", SourcePath("data/maps/mrclam.json")}, {"log", "nope.jsonl"}},
        {{"name", "no_map"}, {"map", "missing_map.json"}, {"log", "synthetic.jsonl"}}}}};
  WriteFile(dir + "/m.json", manifest.dump());
  auto r = RunSemloc(
      {"localize", "--manifest", dir + "/m.json", "--format", "json", "--out", dir + "/all.json"});
  EXPECT_EQ(r.exit_code, 1) << "one run failed";
  nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0]["name"], "ctx");
  EXPECT_EQ(rows[1]["model"], "metric");
  EXPECT_EQ(rows[1]["init"], "truth");
  EXPECT_EQ(rows[1]["frames"], 300);
  EXPECT_NE(rows[2]["error"].get<std::string>().find("nope.jsonl"), std::string::npos);
  // A map that cannot be loaded fails its own runs, not the manifest.
  EXPECT_NE(rows[3]["error"].get<std::string>().find("missing_map.json"), std::string::npos)
      << rows[3];
  nlohmann::json all = nlohmann::json::parse(ReadFile(dir + "/all.json"));
  EXPECT_TRUE(all[0].contains("ate_rmse_m"));
  // A manifest with an unknown field is an input error naming it.
  WriteFile(dir + "/bad.json", R"({"runs": [{"map": "a", "log": "b", "modle": "metric"}]})");
  r = RunSemloc({"localize", "--manifest", dir + "/bad.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("modle"), std::string::npos) << r.err;
}

TEST(ContextCliTest, PrintsTheFramesFacts) {
  std::string dir = MakeTempDir("ctx_cli");
  std::string log = WriteSyntheticLog(dir);
  auto r = RunSemloc({"context", "--map", SourcePath("data/maps/mrclam.json"), "--log", log,
                      "--frame", "0", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json rows = nlohmann::json::parse(r.out);
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0]["object"], "robot");
  r = RunSemloc(
      {"context", "--map", SourcePath("data/maps/mrclam.json"), "--log", log, "--frame", "5000"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace semloc::localize
