// `semloc filter` and `semloc map check` end to end, as a user runs them.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.h"

namespace semloc {
namespace {

using testing::MakeTempDir;
using testing::RunSemloc;
using testing::SourcePath;
using testing::WriteFile;

std::vector<nlohmann::json> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  return out;
}

const char* kLog =
    R"({"t": 1.0, "odom": null, "detections": [)"
    R"({"id": "d1", "label": "doorplate_a", "score": 0.9, "range": 3.0, "bearing": 0.1, "z": 1.5, "note": {"cam": 2}},)"
    R"({"id": "d2", "label": "robot", "score": 1.0, "range": 2.0, "bearing": 0.0}],)"
    R"( "truth": {"x": 1.0, "y": 1.0, "theta": 0.0}, "session": "s1"})"
    "\n"
    R"({"t": 2.0, "odom": {"v": 0.1, "w": 0.0, "dt": 1.0}, "detections": [)"
    R"({"id": "d3", "label": "unknown_barcode_7", "score": 1.0, "range": 2.0, "bearing": 0.0},)"
    R"({"id": "d4", "label": "doorplate_a", "score": 0.9, "range": 3.0, "bearing": 0.1, "z": 3.4}]})"
    "\n";

class FilterCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-filter-cli");
    log_ = dir_ + "/in.jsonl";
    out_ = dir_ + "/out.jsonl";
    WriteFile(log_, kLog);
  }
  std::string map_ = SourcePath("data/maps/paper_corridor.json");
  std::string dir_, log_, out_;
};

TEST_F(FilterCliTest, KeepsFramesIdsAndFieldsOfAcceptedDetections) {
  auto r = RunSemloc({"filter", "--map", map_, "--log", log_, "--out", out_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto frames = ReadLines(out_);
  ASSERT_EQ(frames.size(), 2u);
  ASSERT_EQ(frames[0]["detections"].size(), 1u);
  const auto& d1 = frames[0]["detections"][0];
  EXPECT_EQ(d1["id"], "d1");
  EXPECT_EQ(d1["note"]["cam"], 2);
  EXPECT_EQ(d1["z"], 1.5);
  EXPECT_EQ(frames[0]["session"], "s1");
  EXPECT_EQ(frames[0]["truth"]["x"], 1.0);
  EXPECT_EQ(frames[1]["detections"].size(), 0u);
  EXPECT_EQ(frames[1]["t"], 2.0);
  EXPECT_NE(r.err.find("4 detections, 3 rejected"), std::string::npos) << r.err;
}

TEST_F(FilterCliTest, ReportCountsRejectionsPerReason) {
  auto r = RunSemloc({"filter", "--map", map_, "--log", log_, "--out", out_, "--report", "--format",
                      "json", "--rejected", dir_ + "/rejected.jsonl"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto rows = nlohmann::json::parse(r.out);
  std::map<std::string, int64_t> counts;
  for (const auto& row : rows) counts[row["reason"]] = row["detections"];
  EXPECT_EQ(counts["moving object"], 1);
  EXPECT_EQ(counts["unknown class"], 1);
  EXPECT_EQ(counts["floating"], 1);
  EXPECT_EQ(counts["total rejected"], 3);
  EXPECT_EQ(counts["total accepted"], 1);
  auto rejected = ReadLines(dir_ + "/rejected.jsonl");
  ASSERT_EQ(rejected.size(), 3u);
  EXPECT_EQ(rejected[0]["id"], "d2");
  EXPECT_EQ(rejected[0]["label"], "robot");
  EXPECT_EQ(rejected[2]["reasons"][0],
            "floating: z=3.40 m outside mounting range 1.20..1.80 m of doorplate_a");
}

TEST_F(FilterCliTest, ExplainPrintsTheProofTree) {
  auto r = RunSemloc({"filter", "--map", map_, "--log", log_, "--explain", "d4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("floating"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mounting_range"), std::string::npos) << r.out;
  r = RunSemloc({"filter", "--map", map_, "--log", log_, "--explain", "d1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("d1 (doorplate_a, t=1) is accepted"), std::string::npos) << r.out;
  r = RunSemloc({"filter", "--map", map_, "--log", log_, "--explain", "d9"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no detection 'd9'"), std::string::npos) << r.err;
}

TEST_F(FilterCliTest, BadInputExitsTwo) {
  WriteFile(dir_ + "/bad.jsonl", "{\"t\": 1, \"odom\": null, \"detections\": [{\"id\": 3}]}\n");
  auto r = RunSemloc({"filter", "--map", map_, "--log", dir_ + "/bad.jsonl", "--out", out_});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.jsonl:1"), std::string::npos) << r.err;
  WriteFile(dir_ + "/bad_map.json", "{\"name\": \"x\",}");
  r = RunSemloc({"filter", "--map", dir_ + "/bad_map.json", "--log", log_, "--out", out_});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad_map.json"), std::string::npos) << r.err;
  r = RunSemloc({"filter", "--map", map_, "--log", log_});  // no --out
  EXPECT_EQ(r.exit_code, 2);
  r = RunSemloc({"filter", "--map", map_, "--log", log_, "--out", out_, "--pose", "guess"});
  EXPECT_EQ(r.exit_code, 2);
  r = RunSemloc({"filter", "--map", map_, "--log", dir_ + "/missing.jsonl", "--out", out_});
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(FilterCliTest, MapCheckSummarisesAndRejectsUnknownClasses) {
  auto r = RunSemloc({"map", "check", map_, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto rows = nlohmann::json::parse(r.out);
  std::map<std::string, nlohmann::json> items;
  for (const auto& row : rows) items[row["item"]] = row["value"];
  EXPECT_EQ(items["landmarks"], 16);
  EXPECT_GT(items["sees facts"].get<int64_t>(), 0);

  std::ifstream in(map_);
  std::stringstream text;
  text << in.rdbuf();
  auto j = nlohmann::json::parse(text.str());
  j["landmarks"][0]["class"] = "doorplate_c";
  WriteFile(dir_ + "/unknown_class.json", j.dump());
  r = RunSemloc({"map", "check", dir_ + "/unknown_class.json"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("class 'doorplate_c' is not in the ontology"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace semloc
