#include "vision/object_model.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "common/text.h"
#include "imageio/image_io.h"
#include "map/map.h"
#include "vision/json_file.h"
#include "vision/model_text.h"

namespace semloc::vision {
namespace {

constexpr int kDescriptorSize = 128;
constexpr int kMinTrainingFeatures = 8;
constexpr int kMaxImageSide = 1 << 20;  // pixels; far beyond any camera

}  // namespace

cv::Mat ReadGreyImage(const std::string& path) {
  return imageio::ReadImage(path, imageio::ReadMode::kGrey);
}

TrainingSpec LoadTrainingSpec(const std::string& path) {
  nlohmann::json j = ReadJsonObjectFile(path, "sidecar");
  CheckKnownFields(j, {"label", "reference_distance_m", "bbox", "mask", "$schema"}, path);
  TrainingSpec spec;
  // A class label as the map's (map::IsClassLabel): the detections must name
  // the map's classes, and FileStorage would write some other strings as
  // YAML of another shape (a label "[a]" opens a sequence).
  if (!j.contains("label") || !j["label"].is_string() ||
      !map::IsClassLabel(j["label"].get<std::string>())) {
    ThrowInput(path +
               ": field \"label\" must be the object's class in lower_snake_case, as the map's "
               "classes (e.g. \"fire_plug\")");
  }
  spec.label = j["label"].get<std::string>();
  if (!j.contains("reference_distance_m") || !j["reference_distance_m"].is_number() ||
      !(j["reference_distance_m"].get<double>() > 0) ||
      !std::isfinite(j["reference_distance_m"].get<double>())) {
    ThrowInput(path +
               ": field \"reference_distance_m\" must be a positive number (metres from the "
               "camera to the object when the image was taken)");
  }
  spec.reference_distance_m = j["reference_distance_m"].get<double>();
  if (j.contains("bbox")) {
    const auto& b = j["bbox"];
    bool ok = b.is_array() && b.size() == 4;
    for (size_t i = 0; ok && i < 4; ++i) ok = b[i].is_number_integer();
    if (!ok || b[2].get<int>() <= 0 || b[3].get<int>() <= 0) {
      ThrowInput(path + ": field \"bbox\" must be [x, y, width, height] in whole pixels");
    }
    spec.bbox = cv::Rect(b[0].get<int>(), b[1].get<int>(), b[2].get<int>(), b[3].get<int>());
  }
  if (j.contains("mask")) {
    if (!j["mask"].is_string()) ThrowInput(path + ": field \"mask\" must be an image path");
    std::filesystem::path mask = j["mask"].get<std::string>();
    if (mask.is_relative()) mask = std::filesystem::path(path).parent_path() / mask;
    spec.mask_path = mask.string();
  }
  return spec;
}

ObjectModel TrainObjectModel(const cv::Mat& image, const TrainingSpec& spec,
                             const std::string& what, const TrainingOptions& options,
                             const cv::Mat& mask) {
  if (image.empty()) ThrowInput(what + ": empty training image");
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  const cv::Rect whole(0, 0, grey.cols, grey.rows);

  cv::Mat feature_mask(grey.size(), CV_8U, cv::Scalar(255));
  cv::Rect box = whole;
  if (!mask.empty()) {
    if (mask.size() != grey.size()) ThrowInput(what + ": mask size differs from the image's");
    cv::Mat m = mask;
    if (m.channels() != 1) cv::cvtColor(mask, m, cv::COLOR_BGR2GRAY);
    feature_mask = m > 0;
    box = cv::boundingRect(feature_mask);
    if (box.area() == 0) ThrowInput(what + ": mask has no object pixels");
  }
  if (spec.bbox) {
    if ((*spec.bbox & whole) != *spec.bbox) ThrowInput(what + ": bbox leaves the image");
    box = *spec.bbox;
    cv::Mat inside(grey.size(), CV_8U, cv::Scalar(0));
    inside(box).setTo(255);
    feature_mask &= inside;
  }

  auto sift = cv::SIFT::create(options.max_features, 3, 0.04, 10, 1.6, CV_8U);
  std::vector<cv::KeyPoint> keypoints;
  ObjectModel model;
  sift->detectAndCompute(grey, feature_mask, keypoints, model.descriptors);
  if (static_cast<int>(keypoints.size()) < kMinTrainingFeatures) {
    ThrowInput(what + ": only " + std::to_string(keypoints.size()) +
               " SIFT features on the object; a model needs at least " +
               std::to_string(kMinTrainingFeatures) + " (use a sharper or larger image)");
  }
  model.label = spec.label;
  model.reference_distance_m = spec.reference_distance_m;
  model.image_size = grey.size();
  model.outline = {cv::Point2f(box.x, box.y), cv::Point2f(box.x + box.width, box.y),
                   cv::Point2f(box.x + box.width, box.y + box.height),
                   cv::Point2f(box.x, box.y + box.height)};
  model.reference_height_px = box.height;
  for (const auto& k : keypoints) model.keypoints.push_back(k.pt);
  return model;
}

void ObjectModel::Save(const std::string& path) const {
  cv::Mat points(static_cast<int>(keypoints.size()), 2, CV_32F);
  for (int i = 0; i < points.rows; ++i) {
    points.at<float>(i, 0) = keypoints[i].x;
    points.at<float>(i, 1) = keypoints[i].y;
  }
  cv::Mat corners(static_cast<int>(outline.size()), 2, CV_32F);
  for (int i = 0; i < corners.rows; ++i) {
    corners.at<float>(i, 0) = outline[i].x;
    corners.at<float>(i, 1) = outline[i].y;
  }
  try {
    // Matrices are written base64 (WRITE_BASE64) to keep models small; the
    // scalar fields stay readable text.
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML |
                                 cv::FileStorage::WRITE_BASE64);
    if (!fs.isOpened()) ThrowInput(path + ": cannot write the model file");
    fs << "format" << kObjectModelFormat << "version" << kObjectModelVersion;
    fs << "label" << label << "reference_distance_m" << reference_distance_m;
    fs << "reference_height_px" << reference_height_px;
    fs << "image_width" << image_size.width << "image_height" << image_size.height;
    fs << "outline" << corners;
    fs << "keypoints" << points;
    fs << "descriptors" << descriptors;
    fs.release();
  } catch (const cv::Exception& e) {
    ThrowInput(path + ": cannot write the model file: " + e.what());
  }
}

ObjectModel ObjectModel::Load(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) ThrowInput(path + ": no such model file");
  ObjectModel model;
  try {
    // From memory, checked and with the base64 blocks decoded (model_text.h).
    const std::string text = ModelTextForOpenCv(ReadFile(path), path);
    cv::FileStorage fs(
        text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) ThrowBadModel(path, "cannot open it as YAML");
    cv::FileNode root = fs.root();
    if (root["format"].empty() || !root["format"].isString() ||
        static_cast<std::string>(root["format"]) != kObjectModelFormat) {
      ThrowBadModel(path, std::string("field \"format\" must be \"") + kObjectModelFormat + "\"");
    }
    if (root["version"].empty() || !root["version"].isInt()) {
      ThrowBadModel(path, "field \"version\" must be a whole number");
    }
    int version = static_cast<int>(root["version"]);
    if (version > kObjectModelVersion) {
      ThrowInput(path + ": object model format version " + std::to_string(version) +
                 " is newer than this semloc supports (version " +
                 std::to_string(kObjectModelVersion) +
                 "); upgrade semloc or retrain the model with this one");
    }
    if (version < 1) ThrowBadModel(path, "field \"version\" must be >= 1");
    auto number = [&](const char* key) {
      cv::FileNode n = root[key];
      if (n.empty() || !(n.isReal() || n.isInt())) {
        ThrowBadModel(path, std::string("field \"") + key + "\" must be a number");
      }
      return static_cast<double>(n);
    };
    if (root["label"].empty() || !root["label"].isString()) {
      ThrowBadModel(path, "field \"label\" must be a string");
    }
    model.label = static_cast<std::string>(root["label"]);
    if (!map::IsClassLabel(model.label))
      ThrowBadModel(path, "field \"label\" must be a class in lower_snake_case");
    model.reference_distance_m = number("reference_distance_m");
    model.reference_height_px = number("reference_height_px");
    // Checked before the cast: a double beyond int's range has no int.
    const double width = number("image_width"), height = number("image_height");
    if (!(width >= 1 && width <= kMaxImageSide && height >= 1 && height <= kMaxImageSide)) {
      ThrowBadModel(path, "image_width and image_height must be positive (at most " +
                              std::to_string(kMaxImageSide) + " pixels)");
    }
    model.image_size = cv::Size(static_cast<int>(width), static_cast<int>(height));
    if (!(model.reference_distance_m > 0) || !std::isfinite(model.reference_distance_m)) {
      ThrowBadModel(path, "reference_distance_m must be positive");
    }
    if (!(model.reference_height_px > 0) || !std::isfinite(model.reference_height_px)) {
      ThrowBadModel(path, "reference_height_px must be positive");
    }
    cv::Mat corners, points;
    root["outline"] >> corners;
    root["keypoints"] >> points;
    root["descriptors"] >> model.descriptors;
    if (corners.rows != 4 || corners.cols != 2 || corners.type() != CV_32F) {
      ThrowBadModel(path, "outline must be a 4 x 2 float matrix");
    }
    for (int i = 0; i < 4; ++i) {
      model.outline.emplace_back(corners.at<float>(i, 0), corners.at<float>(i, 1));
    }
    if (points.cols != 2 || points.type() != CV_32F || points.rows < 1) {
      ThrowBadModel(path, "keypoints must be an n x 2 float matrix");
    }
    for (int i = 0; i < points.rows; ++i) {
      model.keypoints.emplace_back(points.at<float>(i, 0), points.at<float>(i, 1));
    }
    if (model.descriptors.rows != points.rows || model.descriptors.cols != kDescriptorSize ||
        model.descriptors.type() != CV_8U) {
      ThrowBadModel(path, "descriptors must be a " + std::to_string(points.rows) + " x " +
                              std::to_string(kDescriptorSize) + " 8-bit matrix (one per keypoint)");
    }
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    ThrowBadModel(path, std::string("OpenCV could not parse it: ") + e.err);
  } catch (const std::exception& e) {
    // OpenCV 4.6's YAML parser also throws std::length_error on some broken
    // files (regressions/object_model/yaml_parser_length_error.yml).
    ThrowBadModel(path, std::string("OpenCV could not parse it: ") + e.what());
  }
  return model;
}

}  // namespace semloc::vision
