#include "vision/object_model.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "common/error.h"
#include "common/text.h"
#include "support/process.h"
#include "vision/vision_test_support.h"

namespace semloc::vision {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

ObjectModel BoxModel() {
  return TrainObjectModel(ReadGreyImage(testdata::DataPath("training/box.png")),
                          {"box", 0.5, std::nullopt, ""}, "box.png");
}

TEST(ObjectModelTest, TrainsFromTheWholeImage) {
  ObjectModel m = BoxModel();
  EXPECT_EQ(m.label, "box");
  EXPECT_EQ(m.image_size, cv::Size(324, 223));
  EXPECT_DOUBLE_EQ(m.reference_height_px, 223);
  ASSERT_EQ(m.outline.size(), 4u);
  EXPECT_EQ(m.outline[2], cv::Point2f(324, 223));
  EXPECT_GT(m.keypoints.size(), 200u);  // a textured box: hundreds of SIFT features
  EXPECT_EQ(m.descriptors.rows, static_cast<int>(m.keypoints.size()));
  EXPECT_EQ(m.descriptors.cols, 128);
}

TEST(ObjectModelTest, BboxAndMaskRestrictFeatures) {
  cv::Mat image = ReadGreyImage(testdata::DataPath("training/box.png"));
  TrainingSpec spec{"photo", 1.0, cv::Rect(140, 19, 143, 184), ""};
  ObjectModel m = TrainObjectModel(image, spec, "box.png");
  EXPECT_DOUBLE_EQ(m.reference_height_px, 184);
  for (const auto& p : m.keypoints) {
    EXPECT_TRUE(cv::Rect2f(140, 19, 143, 184).contains(p)) << p;
  }
  cv::Mat mask(image.size(), CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(0, 0, 140, 223), cv::Scalar(255), cv::FILLED);
  ObjectModel left = TrainObjectModel(image, {"left", 1.0, std::nullopt, ""}, "box.png", {}, mask);
  EXPECT_EQ(left.outline[1], cv::Point2f(140, 0));
  for (const auto& p : left.keypoints) EXPECT_LT(p.x, 140.5f);
}

TEST(ObjectModelTest, RefusesBadTrainingInput) {
  cv::Mat flat(100, 100, CV_8U, cv::Scalar(128));
  EXPECT_THROW(TrainObjectModel(flat, {"flat", 1.0, std::nullopt, ""}, "flat.png"), Error);
  EXPECT_THROW(TrainObjectModel(cv::Mat(), {"x", 1.0, std::nullopt, ""}, "x.png"), Error);
  cv::Mat image = ReadGreyImage(testdata::DataPath("training/box.png"));
  EXPECT_THROW(TrainObjectModel(image, {"x", 1.0, cv::Rect(300, 0, 100, 10), ""}, "x.png"), Error);
}

TEST(ObjectModelTest, SaveLoadRoundTrip) {
  ObjectModel m = BoxModel();
  std::string path = MakeTempDir("semloc-model") + "/box.yml";
  m.Save(path);
  ObjectModel back = ObjectModel::Load(path);
  EXPECT_EQ(back.label, m.label);
  EXPECT_DOUBLE_EQ(back.reference_distance_m, 0.5);
  EXPECT_DOUBLE_EQ(back.reference_height_px, 223);
  EXPECT_EQ(back.outline, m.outline);
  EXPECT_EQ(back.keypoints, m.keypoints);
  EXPECT_EQ(cv::norm(back.descriptors, m.descriptors, cv::NORM_INF), 0);
}

// The saved text with `from` replaced by `to`, written next to the original.
std::string Edited(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = ReadFile(path);
  size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  std::string out = path + ".edited.yml";
  WriteFile(out, text);
  return out;
}

void ExpectLoadError(const std::string& path, const std::string& fragment) {
  try {
    ObjectModel::Load(path);
    FAIL() << "accepted " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ObjectModelTest, LoadValidatesVersionAndFields) {
  std::string path = MakeTempDir("semloc-model") + "/box.yml";
  BoxModel().Save(path);
  ExpectLoadError(Edited(path, "version: 1", "version: 2"),
                  "format version 2 is newer than this semloc supports (version 1)");
  ExpectLoadError(Edited(path, "format: semloc-object-model", "format: something-else"),
                  "field \"format\"");
  ExpectLoadError(Edited(path, "reference_distance_m: 5.", "reference_distance_m: -5."),
                  "reference_distance_m must be positive");
  ExpectLoadError(Edited(path, "label: box", "label: [1, 2]"),
                  "a top-level value must be a number, a name");
  ExpectLoadError(Edited(path, "label: box", "label: Box"),
                  "field \"label\" must be a class in lower_snake_case");
  ExpectLoadError(Edited(path, "rows: 4", "rows: 3"), "not a valid object model");
  // Sizes OpenCV would reserve memory for before reading the data.
  ExpectLoadError(Edited(path, "rows: 4", "rows: 400000000"), "is larger than any model");
  ExpectLoadError(Edited(path, "cols: 2",
                         "cols: \xd6"
                         "2"),
                  ".yml:12: not a valid object model: a matrix's cols must be");
  // A size beyond int's range is refused before any cast.
  ExpectLoadError(Edited(path, "image_width: 324", "image_width: 1e300"),
                  "image_width and image_height must be positive");
  ExpectLoadError(Edited(path, "image_width: 324", "image_width: 0"),
                  "image_width and image_height must be positive");
  // A base64 block whose header names no type hung OpenCV 4.6's reader
  // (tools/fuzz/regressions/object_model); it is an error naming the line.
  std::string text = ReadFile(path);
  const size_t block = text.find("data: !!binary |", text.find("keypoints:"));
  ASSERT_NE(block, std::string::npos);
  const size_t end = text.find('\n', block);
  text.replace(end, text.find("descriptors:") - end, "\n      " + std::string(32, 'A') + "\n");
  const std::string hang = path + ".no_type.yml";
  WriteFile(hang, text);
  ExpectLoadError(hang, "a base64 block must name one element type");
  std::string garbage = path + ".garbage.yml";
  WriteFile(garbage, "this is: [not, a model\n");
  ExpectLoadError(garbage, "not a valid object model");
  // Not YAML: OpenCV 4.6 took this one for XML and crashed (null pointer).
  WriteFile(garbage, "<?xmlA1\tm=");
  ExpectLoadError(garbage, "it must start with %YAML");
  // OpenCV's YAML parser threw std::length_error on this one; its layout is
  // not one FileStorage writes (vision/model_text.h), so it no longer gets there.
  WriteFile(garbage, ReadFile(semloc::testing::SourcePath(
                         "tools/fuzz/regressions/object_model/yaml_parser_length_error.yml")));
  ExpectLoadError(garbage, "not a valid object model");
  // What OpenCV's parser refuses within that layout is a bad model too.
  ExpectLoadError(Edited(path, "cols: 2", "cols: 3"), "OpenCV could not parse it");
  ExpectLoadError(path + ".missing.yml", "no such model file");
}

TEST(ObjectModelTest, SidecarIsValidated) {
  std::string dir = MakeTempDir("semloc-sidecar");
  WriteFile(dir + "/a.json",
            R"({"label": "box", "reference_distance_m": 0.5, "bbox": [1, 2, 30, 40],
                                "mask": "a_mask.png"})");
  TrainingSpec spec = LoadTrainingSpec(dir + "/a.json");
  EXPECT_EQ(spec.label, "box");
  EXPECT_EQ(*spec.bbox, cv::Rect(1, 2, 30, 40));
  EXPECT_EQ(spec.mask_path, dir + "/a_mask.png");
  auto expect_error = [&](const std::string& text, const std::string& fragment) {
    WriteFile(dir + "/b.json", text);
    try {
      LoadTrainingSpec(dir + "/b.json");
      FAIL() << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"reference_distance_m": 0.5})", "\"label\"");
  expect_error(R"({"label": "x", "reference_distance_m": 0})", "reference_distance_m");
  expect_error(R"({"label": "x", "reference_distance_m": 1, "bbox": [1, 2, 3]})", "bbox");
  expect_error(R"({"label": "x", "reference_distance_m": 1, "lable": 2})", "did you mean");
  // A class as the map's: FileStorage would write "[a]" as a sequence.
  expect_error(R"({"label": "[a]", "reference_distance_m": 1})", "lower_snake_case");
  expect_error(R"({"label": "Fire Plug", "reference_distance_m": 1})", "lower_snake_case");
  expect_error("{\"label\": \"x\",\n\"reference_distance_m\": 1,,}", "b.json:2:27");
}

TEST(ObjectModelTest, ReadGreyImageRejectsBadFiles) {
  std::string dir = MakeTempDir("semloc-image");
  WriteFile(dir + "/empty.png", "");
  WriteFile(dir + "/text.png", "not an image at all");
  EXPECT_THROW(ReadGreyImage(dir + "/empty.png"), Error);
  EXPECT_THROW(ReadGreyImage(dir + "/text.png"), Error);
  EXPECT_THROW(ReadGreyImage(dir + "/none.png"), Error);
  try {
    ReadGreyImage(dir + "/empty.png");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("image file is empty"), std::string::npos);
  }
}

}  // namespace
}  // namespace semloc::vision
