// `semloc models train` and `semloc detect` end to end, as a user runs them.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/text.h"
#include "log/detection_log.h"
#include "support/process.h"
#include "vision/object_model.h"
#include "vision/vision_test_support.h"

namespace semloc::vision {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::WriteFile;

const std::string kScene = testdata::DataPath("images/box_in_scene.png");
const std::string kCamera = testdata::DataPath("camera.json");

// Trains the bundled box model into a fresh directory; returns it.
std::string TrainedModels() {
  std::string dir = MakeTempDir("semloc-models");
  auto r = RunSemloc({"models", "train", "--images", testdata::DataPath("training"), "--out", dir,
                      "--format", "json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"label\": \"box\""), std::string::npos) << r.out;
  return dir;
}

TEST(VisionCliTest, TrainThenDetectWritesADetectionLog) {
  std::string models = TrainedModels();
  ASSERT_TRUE(std::filesystem::exists(models + "/box.yml"));
  std::string out = MakeTempDir("semloc-detect");
  auto r = RunSemloc({"detect", "--models", models, "--camera", kCamera, kScene, kScene, "--out",
                      out + "/log.jsonl", "--annotate", out + "/annotated", "--period", "0.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("box"), std::string::npos);
  // The log reads back through the detection-log reader (what filter and
  // localize use): two frames, one box each, unique ids.
  auto frames = log::ReadDetectionLog(out + "/log.jsonl");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames[1].t, 0.5);
  ASSERT_EQ(frames[0].detections.size(), 1u);
  ASSERT_EQ(frames[1].detections.size(), 1u);
  EXPECT_NE(frames[0].detections[0].id, frames[1].detections[0].id);
  const log::Detection& d = frames[0].detections[0];
  EXPECT_EQ(d.label, "box");
  EXPECT_GT(d.score, 0.95);
  EXPECT_GT(d.bearing, 0);  // left of the image centre
  EXPECT_NEAR(d.range, 0.93, 0.1);
  EXPECT_EQ(d.extra["outline"].size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(out + "/annotated/box_in_scene.png"));
  ReadGreyImage(out + "/annotated/box_in_scene.png");  // a real image
}

TEST(VisionCliTest, DetectToStdoutIsJsonLines) {
  std::string models = TrainedModels();
  auto r = RunSemloc({"detect", "--models", models, "--camera", kCamera, kScene});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["detections"][0]["label"], "box");
  EXPECT_TRUE(j["detections"][0].contains("height_px"));
}

void ExpectInputError(const std::vector<std::string>& args, const std::string& fragment) {
  auto r = RunSemloc(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
}

TEST(VisionCliTest, BadInputExitsTwoWithAClearMessage) {
  std::string models = TrainedModels();
  std::string dir = MakeTempDir("semloc-bad");
  WriteFile(dir + "/empty.png", "");
  WriteFile(dir + "/text.png", "GIF89a but not really an image");
  WriteFile(dir + "/camera.json", R"({"width": 512, "height": 384, "fx": 450})");
  WriteFile(dir + "/camera_small.json",
            R"({"width": 320, "height": 240, "fx": 300, "fy": 300, "cx": 160, "cy": 120})");
  ExpectInputError({"detect", "--models", models, "--camera", kCamera, dir + "/text.png"},
                   "text.png: not an image in a format semloc reads");
  ExpectInputError({"detect", "--models", models, "--camera", kCamera, dir + "/empty.png"},
                   "empty.png: image file is empty");
  ExpectInputError({"detect", "--models", models, "--camera", kCamera, dir + "/none.png"},
                   "none.png: no such image file");
  ExpectInputError({"detect", "--models", models, "--camera", dir + "/camera.json", kScene},
                   "camera.json: missing field \"fy\"");
  ExpectInputError({"detect", "--models", models, "--camera", dir + "/camera_small.json", kScene},
                   "image is 512x384 pixels but the camera file describes a 320x240 camera");
  ExpectInputError({"detect", "--models", dir, "--camera", kCamera, kScene}, "no object models");
  // A model file from a newer semloc is refused, naming both versions.
  std::string text = ReadFile(models + "/box.yml");
  text.replace(text.find("version: 1"), 10, "version: 7");
  WriteFile(dir + "/newer/box.yml", text);
  ExpectInputError({"detect", "--models", dir + "/newer", "--camera", kCamera, kScene},
                   "format version 7 is newer than this semloc supports (version 1)");
  // Training: an image without a sidecar.
  std::filesystem::create_directories(dir + "/train");
  std::filesystem::copy_file(testdata::DataPath("training/box.png"), dir + "/train/box.png",
                             std::filesystem::copy_options::none);
  ExpectInputError({"models", "train", "--images", dir + "/train", "--out", dir + "/m"},
                   "no sidecar box.json");
}

}  // namespace
}  // namespace semloc::vision
