#include "vision/image_sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/error.h"
#include "support/process.h"
#include "vision/vision_test_support.h"

namespace semloc::vision {
namespace {

namespace fs = std::filesystem;
using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

// Expects ReadImageList(path) to fail with exit kind kInput and `fragment`.
void ExpectListError(const std::string& path, const std::string& fragment) {
  try {
    ReadImageList(path, 1.0);
    ADD_FAILURE() << "no error for " << path << " (expected: " << fragment << ")";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ImageSequenceTest, JsonLinesListCarriesTimeOdometryTruthAndResolvesPaths) {
  std::string dir = MakeTempDir("semloc-list");
  fs::create_directories(dir + "/frames");
  fs::copy_file(testdata::DataPath("images/box_in_scene.png"), dir + "/frames/a.png");
  WriteFile(dir + "/list.jsonl",
            "{\"t\": 0, \"image\": \"frames/a.png\", \"odom\": null}\n"
            "\n"
            "{\"t\": 0.5, \"image\": \"frames/a.png\", \"odom\": {\"dx\": 0.1, \"dy\": 0, "
            "\"dtheta\": 0.05}, \"truth\": {\"x\": 1, \"y\": 2, \"theta\": 0.3}, \"room\": 7}\n");
  std::vector<ImageFrame> list = ReadImageList(dir + "/list.jsonl", 1.0);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].image, dir + "/frames/a.png");
  EXPECT_EQ(list[0].frame.odom.kind, log::Odometry::Kind::kNone);
  EXPECT_FALSE(list[0].frame.truth);
  EXPECT_DOUBLE_EQ(list[1].frame.t, 0.5);
  EXPECT_EQ(list[1].frame.line, 3);
  EXPECT_EQ(list[1].frame.odom.kind, log::Odometry::Kind::kIncrement);
  EXPECT_DOUBLE_EQ(list[1].frame.odom.dtheta, 0.05);
  ASSERT_TRUE(list[1].frame.truth);
  EXPECT_DOUBLE_EQ(list[1].frame.truth->y, 2);
  // Unknown fields (and the image as written) go on into the log.
  EXPECT_EQ(list[1].frame.extra["room"], 7);
  EXPECT_EQ(list[1].frame.extra["image"], "frames/a.png");
  EXPECT_TRUE(list[1].frame.detections.empty());
}

TEST(ImageSequenceTest, FolderIsSortedByNameAndSpacedByThePeriod) {
  std::string dir = MakeTempDir("semloc-folder");
  for (const char* name : {"b.png", "a.PNG", "c.jpg"}) {
    fs::copy_file(testdata::DataPath("images/box_in_scene.png"), dir + "/" + name);
  }
  WriteFile(dir + "/notes.txt", "not an image");
  std::vector<ImageFrame> list = ReadImageList(dir, 0.25);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(fs::path(list[0].image).filename(), "a.PNG");
  EXPECT_EQ(fs::path(list[2].image).filename(), "c.jpg");
  EXPECT_DOUBLE_EQ(list[2].frame.t, 0.5);
  EXPECT_EQ(list[2].frame.odom.kind, log::Odometry::Kind::kNone);
}

TEST(ImageSequenceTest, BadListsFailWithFileAndLine) {
  std::string dir = MakeTempDir("semloc-badlist");
  fs::copy_file(testdata::DataPath("images/box_in_scene.png"), dir + "/a.png");
  auto write = [&](const std::string& name, const std::string& text) {
    WriteFile(dir + "/" + name, text);
    return dir + "/" + name;
  };
  ExpectListError(dir + "/none.jsonl", "none.jsonl: no such image list");
  ExpectListError(write("empty.jsonl", "\n\n"), "empty.jsonl: the image list holds no images");
  ExpectListError(
      write("syntax.jsonl", "{\"t\": 0, \"image\": \"a.png\", \"odom\": null}\n{\"t\":"),
      "syntax.jsonl:2:");
  ExpectListError(write("noimage.jsonl", "{\"t\": 0, \"odom\": null}\n"),
                  "noimage.jsonl:1: image: missing");
  ExpectListError(write("missing.jsonl", "{\"t\": 0, \"image\": \"b.png\", \"odom\": null}\n"),
                  "missing.jsonl:1: image: " + dir + "/b.png: no such image file");
  ExpectListError(
      write("dets.jsonl", "{\"t\": 0, \"image\": \"a.png\", \"odom\": null, \"detections\": []}\n"),
      "dets.jsonl:1: detections: not expected in an image list");
  ExpectListError(write("noodom.jsonl", "{\"t\": 0, \"image\": \"a.png\"}\n"),
                  "noodom.jsonl:1: odom");
  ExpectListError(write("order.jsonl",
                        "{\"t\": 1, \"image\": \"a.png\", \"odom\": null}\n"
                        "{\"t\": 0.5, \"image\": \"a.png\", \"odom\": null}\n"),
                  "order.jsonl:2: t: 0.5 is before the previous frame's t 1.0 (line 1)");
  ExpectListError(write("array.jsonl", "[1, 2]\n"), "array.jsonl:1: an image-list line must be");
  ExpectListError(dir + "/a.png", "a.png: is an image, not an image list");
  std::string empty_dir = MakeTempDir("semloc-emptydir");
  ExpectListError(empty_dir, "no image files");
}

// The bundled approach sequence (data/vision/sequence): each frame's box is
// found once, its range and bearing match the truth of the generator, and
// the log frames keep the list's time, odometry and truth.
TEST(ImageSequenceTest, DetectSequenceMeasuresTheBundledApproach) {
  ObjectModel box_model =
      TrainObjectModel(ReadGreyImage(testdata::DataPath("training/box.png")),
                       LoadTrainingSpec(testdata::DataPath("training/box.json")), "box.png");
  Detector detector({box_model}, Camera::Load(testdata::DataPath("camera.json")));
  std::vector<ImageFrame> list = ReadImageList(testdata::DataPath("sequence/images.jsonl"), 1.0);
  ASSERT_EQ(list.size(), 5u);
  size_t seen = 0;
  std::vector<log::Frame> frames =
      DetectSequence(detector, list, [&](size_t i, const cv::Mat& image, const auto& found) {
        EXPECT_EQ(i, seen++);
        EXPECT_EQ(image.cols, 512);
        EXPECT_EQ(found.size(), 1u);
      });
  EXPECT_EQ(seen, 5u);
  ASSERT_EQ(frames.size(), 5u);
  const Vec2 box{4.0, 1.1};
  for (size_t i = 0; i < frames.size(); ++i) {
    const log::Frame& f = frames[i];
    EXPECT_DOUBLE_EQ(f.t, list[i].frame.t);
    EXPECT_EQ(f.odom.kind, list[i].frame.odom.kind);
    ASSERT_TRUE(f.truth);
    ASSERT_EQ(f.detections.size(), 1u) << "frame " << i;
    const log::Detection& d = f.detections[0];
    EXPECT_EQ(d.id, "d" + std::to_string(i + 1));
    EXPECT_EQ(d.label, "box");
    EXPECT_EQ(d.extra["image"], "frame_" + std::to_string(i) + ".jpg");
    // The apparent height measures depth along the optical axis (heading 0).
    const double depth = box.x - f.truth->x;
    const double bearing = std::atan2(box.y - f.truth->y, depth);
    EXPECT_NEAR(d.range, depth, 0.05 * depth) << "frame " << i;
    EXPECT_NEAR(d.bearing, bearing, 1.0 * M_PI / 180) << "frame " << i;
    EXPECT_GT(d.score, 0.9);
  }
}

}  // namespace
}  // namespace semloc::vision
