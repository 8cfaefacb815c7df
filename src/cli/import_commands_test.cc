// `semloc import mrclam` end to end: the binary on the hand-made dataset in
// data/logs/mrclam_tiny, its errors and exit codes, and (when
// ../shared/data is present) the real MRCLAM dataset 6.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "log/detection_log.h"
#include "support/process.h"

namespace semloc::cli {
namespace {

namespace fs = std::filesystem;
using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::SourcePath;
using semloc::testing::WriteFile;

std::string Tiny() { return SourcePath("data/logs/mrclam_tiny"); }

std::vector<std::string> TinyArgs(const std::string& out) {
  // Frames at measurements only: these cases check the format (the
  // odometry-only frames have their own unit test in src/log).
  return {"import",
          "mrclam",
          "--dataset",
          Tiny(),
          "--robot",
          "1",
          "--map",
          Tiny() + "/map.json",
          "--out",
          out,
          "--max-odometry-step",
          "0"};
}

TEST(ImportMrclam, WritesAValidLogAndASummary) {
  std::string out = MakeTempDir("import_mrclam") + "/tiny.jsonl";
  auto r = RunSemloc(TinyArgs(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("wrote 3 frames (2 with ground truth, 0 odometry-only)"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("detections: 4 = 2 landmark + 1 robot + 1 unknown barcode"),
            std::string::npos)
      << r.err;
  std::vector<log::Frame> frames = log::ReadDetectionLog(out);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].detections[0].label, "tube_red");
  EXPECT_EQ(frames[0].detections[1].label, "robot");
  EXPECT_EQ(frames[1].detections[0].label, "unknown_barcode_99");
  EXPECT_EQ(frames[2].detections[0].extra["landmark"], "L7");
  EXPECT_NEAR(frames[1].odom.dx, 0.06, 1e-12);
  EXPECT_TRUE(semloc::testing::LeftoverTemporaries(fs::path(out).parent_path().string()).empty());
}

TEST(ImportMrclam, StdoutAndExcerpt) {
  auto args = TinyArgs("-");
  args.insert(args.end(), {"--start", "0.5", "--duration", "1"});
  auto r = RunSemloc(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Frames at 10.5 and 11.25; the first of an excerpt has no odometry.
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
  EXPECT_EQ(r.out.rfind(R"({"detections":[{"barcode":99,"bearing":0.0,"id":"r1_3")", 0), 0u)
      << r.out;
  EXPECT_NE(r.out.find(R"("odom":null,"t":10.5)"), std::string::npos) << r.out;
}

TEST(ImportMrclam, HelpDescribesTheCommand) {
  auto r = RunSemloc({"import", "mrclam", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--dataset"), std::string::npos);
  EXPECT_NE(r.out.find("--duration"), std::string::npos);
  EXPECT_NE(r.out.find("L<S>"), std::string::npos);
}

TEST(ImportMrclam, BadInputExitsTwoWithFileAndLine) {
  std::string dir = MakeTempDir("import_mrclam_bad");
  for (const auto& e : fs::directory_iterator(Tiny())) {
    fs::copy_file(e.path(), fs::path(dir) / e.path().filename());
  }
  WriteFile(dir + "/Robot1_Odometry.dat", "# h\n9.0 0.0 0.0\n9.5 0.1\n");
  std::string out = dir + "/out.jsonl";
  auto r = RunSemloc({"import", "mrclam", "--dataset", dir, "--robot", "1", "--map",
                      Tiny() + "/map.json", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir + "/Robot1_Odometry.dat:3: expected 3 columns, found 2"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));

  r = RunSemloc({"import", "mrclam", "--dataset", Tiny(), "--robot", "4", "--map",
                 Tiny() + "/map.json", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("robot 4 is not in this dataset (robots present: 1)"), std::string::npos)
      << r.err;

  r = RunSemloc({"import", "mrclam", "--dataset", dir + "/nope", "--robot", "1", "--map",
                 Tiny() + "/map.json", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("MRCLAM dataset folder not found"), std::string::npos) << r.err;

  // A map without the landmark a subject needs.
  WriteFile(dir + "/small_map.json",
            R"({"name": "m", "bounds": {"min": [-3, -3], "max": [3, 3]}, "landmarks": [)"
            R"({"id": "L6", "class": "tube_red", "x": 1, "y": 2, "z": 0.3, "width": 0.1,)"
            R"( "height": 0.4}]})");
  r = RunSemloc({"import", "mrclam", "--dataset", Tiny(), "--robot", "1", "--map",
                 dir + "/small_map.json", "--out", out});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("map has no landmark 'L7' for MRCLAM landmark subject 7"), std::string::npos)
      << r.err;

  r = RunSemloc({"import", "mrclam", "--dataset", Tiny(), "--map", Tiny() + "/map.json"});
  EXPECT_EQ(r.exit_code, 2);  // --robot and --out missing
  r = RunSemloc(TinyArgs(dir + "/no/such/dir/out.jsonl"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot create the output file"), std::string::npos) << r.err;
}

TEST(ImportMrclam, CommittedExcerptReadsBack) {
  // data/logs/mrclam6_robot1_60s.jsonl is what other stages test on: it must
  // stay a valid log with the expected content (see data/logs/README.md).
  auto frames = log::ReadDetectionLog(SourcePath("data/logs/mrclam6_robot1_60s.jsonl"));
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.front().odom.kind, log::Odometry::Kind::kNone);
  EXPECT_LT(frames.back().t - frames.front().t, 60.0);
  for (const auto& f : frames) {
    EXPECT_TRUE(f.truth.has_value()) << "line " << f.line;
    for (const auto& d : f.detections) EXPECT_EQ(d.id.rfind("r1_", 0), 0u);
  }
}

TEST(ImportMrclam, RealDatasetSixRobotOne) {
  std::string dataset = SourcePath("../shared/data/mrclam/MRCLAM_Dataset6");
  if (!fs::exists(dataset + "/Barcodes.dat")) {
    GTEST_SKIP() << "MRCLAM dataset 6 not found at " << dataset;
  }
  std::string map = SourcePath("data/maps/mrclam.json");
  if (!fs::exists(map)) GTEST_SKIP() << "map " << map << " not found";
  std::string out = MakeTempDir("import_mrclam_real") + "/r1.jsonl";
  auto r = RunSemloc({"import", "mrclam", "--dataset", dataset, "--robot", "1", "--map", map,
                      "--out", out, "--duration", "120"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto frames = log::ReadDetectionLog(out);
  ASSERT_GT(frames.size(), 50u);
  std::set<std::string> labels;
  for (const auto& f : frames) {
    for (const auto& d : f.detections) labels.insert(d.label);
  }
  EXPECT_TRUE(labels.count("tube_14")) << "barcode 61 is subject 14";
  // The excerpt regenerated from the real data equals the committed one.
  std::string excerpt = MakeTempDir("import_mrclam_excerpt") + "/e.jsonl";
  r = RunSemloc({"import", "mrclam", "--dataset", dataset, "--robot", "1", "--map", map, "--out",
                 excerpt, "--duration", "60"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream a(excerpt), b(SourcePath("data/logs/mrclam6_robot1_60s.jsonl"));
  std::string sa((std::istreambuf_iterator<char>(a)), {}),
      sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb) << "regenerate the excerpt as data/logs/README.md says";
}

}  // namespace
}  // namespace semloc::cli
