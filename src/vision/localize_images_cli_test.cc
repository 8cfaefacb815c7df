// Camera images to a belief, as a user runs it: `semloc detect --images`
// then `semloc localize --log`, or `semloc localize --images` in one go, on
// the bundled approach sequence (data/vision/sequence) and its corridor map;
// and `semloc localize --belief-out`.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/text.h"
#include "log/detection_log.h"
#include "support/process.h"
#include "vision/vision_test_support.h"

namespace semloc::vision {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;

const std::string kList = testdata::DataPath("sequence/images.jsonl");
const std::string kMap = testdata::DataPath("sequence/corridor.json");
const std::string kCamera = testdata::DataPath("camera.json");

std::string TrainedModels() {
  std::string dir = MakeTempDir("semloc-models");
  auto r = RunSemloc({"models", "train", "--images", testdata::DataPath("training"), "--out", dir});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir;
}

// The result without the fields that differ between the two ways by
// design (where the detections came from, and timings).
nlohmann::json Metrics(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  for (const char* k : {"log", "images", "mean_update_ms", "p99_update_ms"}) j.erase(k);
  return j;
}

TEST(LocalizeImagesCliTest, ImagesGiveTheSameResultAsDetectingThenLocalizingTheLog) {
  std::string models = TrainedModels();
  std::string dir = MakeTempDir("semloc-images");
  auto detect = RunSemloc({"detect", "--models", models, "--camera", kCamera, "--images", kList,
                           "--log-out", dir + "/detect.jsonl"});
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  // The log carries the list's odometry and truth and one box a frame.
  std::vector<log::Frame> frames = log::ReadDetectionLog(dir + "/detect.jsonl");
  ASSERT_EQ(frames.size(), 5u);
  for (const log::Frame& f : frames) {
    ASSERT_TRUE(f.truth);
    ASSERT_EQ(f.detections.size(), 1u);
  }
  EXPECT_EQ(frames[1].odom.kind, log::Odometry::Kind::kVelocity);

  // --no-filter: the ontology has no class "box" yet, so the plausibility
  // filter would reject every detection as of an unknown class.
  const std::vector<std::string> common = {"--map",       kMap,  "--init",     "truth",
                                           "--particles", "500", "--no-filter"};
  std::vector<std::string> from_log = {"localize", "--log", dir + "/detect.jsonl", "--out",
                                       dir + "/from_log.json"};
  from_log.insert(from_log.end(), common.begin(), common.end());
  auto by_log = RunSemloc(from_log);
  ASSERT_EQ(by_log.exit_code, 0) << by_log.err;

  std::vector<std::string> from_images = {"localize",
                                          "--images",
                                          kList,
                                          "--models",
                                          models,
                                          "--camera",
                                          kCamera,
                                          "--out",
                                          dir + "/from_images.json",
                                          "--log-out",
                                          dir + "/localize.jsonl"};
  from_images.insert(from_images.end(), common.begin(), common.end());
  auto by_images = RunSemloc(from_images);
  ASSERT_EQ(by_images.exit_code, 0) << by_images.err;

  EXPECT_EQ(Metrics(by_images.out), Metrics(by_log.out));
  nlohmann::json result = nlohmann::json::parse(by_images.out);
  EXPECT_EQ(result["images"], kList);
  EXPECT_EQ(result["frames"], 5);
  EXPECT_EQ(result["detections_in"], 5);
  EXPECT_EQ(result["detections_unmatched"], 0);
  EXPECT_EQ(result["detections_rejected"], 0);
  EXPECT_LT(result["ate_rmse_m"].get<double>(), 0.3);
  // --log-out writes exactly the log `detect` wrote.
  EXPECT_EQ(ReadFile(dir + "/localize.jsonl"), ReadFile(dir + "/detect.jsonl"));
}

TEST(LocalizeImagesCliTest, BeliefOutWritesTheFinalParticleSet) {
  std::string dir = MakeTempDir("semloc-belief");
  // A detection log (what `detect` makes of the sequence) written by hand,
  // so that this test is about the belief, not the detector.
  semloc::testing::WriteFile(
      dir + "/log.jsonl",
      "{\"t\": 0, \"odom\": null, \"truth\": {\"x\": 2, \"y\": 1, \"theta\": 0}, \"detections\": "
      "[{\"id\": \"d1\", \"label\": \"box\", \"score\": 0.99, \"range\": 2.0, \"bearing\": "
      "0.05}]}\n"
      "{\"t\": 1, \"odom\": {\"v\": 0.5, \"w\": 0, \"dt\": 1}, \"truth\": {\"x\": 2.5, \"y\": 1, "
      "\"theta\": 0}, \"detections\": [{\"id\": \"d2\", \"label\": \"box\", \"score\": 0.99, "
      "\"range\": 1.5, \"bearing\": 0.066}]}\n");
  auto r = RunSemloc({"localize", "--map", kMap, "--log", dir + "/log.jsonl", "--init", "truth",
                      "--particles", "300", "--no-filter", "--out", dir + "/result.json",
                      "--belief-out", dir + "/belief.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json belief = nlohmann::json::parse(ReadFile(dir + "/belief.json"));
  EXPECT_EQ(belief["map"], "vision_corridor");
  EXPECT_DOUBLE_EQ(belief["t"].get<double>(), 1.0);
  ASSERT_TRUE(belief["particles"].is_array());
  ASSERT_GE(belief["particles"].size(), 30u);  // the KLD lower bound of 300 particles
  double total = 0, mean_x = 0, mean_y = 0;
  for (const auto& p : belief["particles"]) {
    ASSERT_EQ(p.size(), 4u);
    double w = p[3].get<double>();
    EXPECT_GE(w, 0);
    total += w;
    mean_x += w * p[0].get<double>();
    mean_y += w * p[1].get<double>();
  }
  ASSERT_GT(total, 0);
  // The belief sits where the robot was at the last frame.
  EXPECT_NEAR(mean_x / total, 2.5, 0.3);
  EXPECT_NEAR(mean_y / total, 1.0, 0.3);

  // The same log, no --belief-out: no file; --belief-out with --manifest:
  // refused; an unwritable path: an input error.
  auto manifest = RunSemloc({"localize", "--manifest", dir + "/m.json", "--belief-out", "b.json"});
  EXPECT_EQ(manifest.exit_code, 2);
  EXPECT_NE(manifest.err.find("--belief-out works with one run"), std::string::npos)
      << manifest.err;
  auto unwritable = RunSemloc({"localize", "--map", kMap, "--log", dir + "/log.jsonl", "--out",
                               dir + "/r2.json", "--belief-out", dir + "/no/such/dir/b.json"});
  EXPECT_NE(unwritable.exit_code, 0);
  EXPECT_NE(unwritable.err.find("b.json"), std::string::npos) << unwritable.err;
}

TEST(LocalizeImagesCliTest, ImageInputMistakesExitTwo) {
  std::string dir = MakeTempDir("semloc-images-bad");
  auto expect = [](const std::vector<std::string>& args, const std::string& fragment) {
    auto r = RunSemloc(args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
  };
  expect({"localize", "--map", kMap, "--images", kList, "--out", dir + "/r.json"},
         "--images needs --models MODEL_DIR and --camera CAMERA.json");
  expect({"localize", "--map", kMap, "--images", kList, "--log", kList, "--out", dir + "/r.json"},
         "either --log or --images");
  expect({"localize", "--map", kMap, "--images", dir + "/none.jsonl", "--models", dir, "--camera",
          kCamera, "--out", dir + "/r.json"},
         "none.jsonl: no such image list");
  expect({"detect", "--models", dir, "--camera", kCamera}, "give the images either as arguments");
}

}  // namespace
}  // namespace semloc::vision
