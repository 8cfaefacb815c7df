// `semloc sim` end to end: closed-loop trials, a recorded log that `semloc
// localize` replays, the paper's scene, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "log/detection_log.h"
#include "support/process.h"

namespace semloc::sim {
namespace {

using testing::MakeTempDir;
using testing::RunSemloc;
using testing::SourcePath;

TEST(SimCliTest, TrialsPrintTheIssuesFields) {
  testing::ProcessResult r =
      RunSemloc({"sim", "--map", SourcePath("data/maps/paper_corridor.json"), "--policy", "forward",
                 "--trials", "2", "--max-steps", "5", "--particles", "200", "--seed", "3",
                 "--no-filter", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"success_rate", "median_steps", "mean_steps", "p90_steps", "mean_plan_ms"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["policy"], "forward");
  EXPECT_GE(j["success_rate"].get<double>(), 0.0);
  EXPECT_LE(j["p90_steps"].get<double>(), 5.0);
}

TEST(SimCliTest, RecordedLogReplaysWithLocalize) {
  std::string dir = MakeTempDir("sim_cli");
  std::string log_path = dir + "/run.jsonl";
  testing::ProcessResult r =
      RunSemloc({"sim", "--map", SourcePath("data/maps/paper_corridor.json"), "--policy", "random",
                 "--steps", "15", "--out", log_path, "--particles", "200"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(log::ReadDetectionLog(log_path).size(), 16u);
  testing::ProcessResult l =
      RunSemloc({"localize", "--map", SourcePath("data/maps/paper_corridor.json"), "--log",
                 log_path, "--out", dir + "/result.json", "--particles", "300"});
  ASSERT_EQ(l.exit_code, 0) << l.err;
  nlohmann::json j = nlohmann::json::parse(l.out);
  EXPECT_EQ(j["frames"], 16);
}

TEST(SimCliTest, SceneWritesBothPictures) {
  std::string dir = MakeTempDir("sim_scene");
  testing::ProcessResult r =
      RunSemloc({"sim", "scene", "--map", SourcePath("data/maps/paper_corridor.json"), "--out-dir",
                 dir, "--particles", "1000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j.contains("modes_before"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig5_belief.png"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/fig6_belief.png"));
}

TEST(SimCliTest, BadInputExitsWithTwo) {
  std::string map = SourcePath("data/maps/paper_corridor.json");
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--trials", "0"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "--map", map, "--out", "/tmp/x.jsonl"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "--map", "/nonexistent.json", "--trials", "1"}).exit_code, 2);
  EXPECT_EQ(RunSemloc({"sim", "scene", "--map", map, "--class", "unicorn"}).exit_code, 2);
  for (const char* option : {"--plan-bin-xy", "--plan-bin-theta"})
    for (const char* bad : {"0", "-1", "nan"}) {
      testing::ProcessResult r = RunSemloc({"sim", "--map", map, "--trials", "1", option, bad});
      EXPECT_EQ(r.exit_code, 2) << option << " " << bad;
      EXPECT_NE(r.err.find(option), std::string::npos) << r.err;
    }
  testing::ProcessResult r = RunSemloc({"sim", "calibrate", "--map", map, "--beliefs", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--beliefs"), std::string::npos) << r.err;
  EXPECT_EQ(RunSemloc({"sim", "calibrate", "--map", "/nonexistent.json"}).exit_code, 2);
}

// `sim calibrate`: one row per belief and action, the means by kind in JSON.
TEST(SimCliTest, CalibratePrintsExpectedAndRealisedGains) {
  testing::ProcessResult r =
      RunSemloc({"sim", "calibrate", "--map", SourcePath("data/maps/paper_corridor.json"),
                 "--beliefs", "1", "--draws", "2", "--particles", "200", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["rows"].is_array());
  EXPECT_EQ(j["rows"].size(), 10u);  // forward 1..3 and 7 turns
  EXPECT_EQ(j["forward"]["actions"].get<int>() + j["turn"]["actions"].get<int>(), 10);
  for (const char* key : {"expected_gain", "realised_filter", "realised_bayes"}) {
    EXPECT_TRUE(j["turn"].contains(key)) << key;
    EXPECT_TRUE(j["rows"][0].contains(key)) << key;
  }
}

}  // namespace
}  // namespace semloc::sim
