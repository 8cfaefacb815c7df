#include "vision/image_sequence.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>

#include "common/error.h"
#include "common/json_lines.h"

namespace semloc::vision {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<ImageFrame> ReadImageFolder(const std::string& dir, double period) {
  std::error_code ec;
  std::vector<std::string> paths;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && IsImageFileName(entry.path())) {
      paths.push_back(entry.path().string());
    }
  }
  if (ec) ThrowInput(dir + ": cannot list the folder: " + ec.message());
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) ThrowInput(dir + ": no image files (.png, .jpg, ...) in this folder");
  return ImageFramesFromPaths(paths, period);
}

std::vector<ImageFrame> ReadImageJsonLines(const std::string& path) {
  JsonLinesReader lines(path, "the image list", "image-list line");
  const fs::path base = fs::path(path).parent_path();
  std::vector<ImageFrame> out;
  int previous_line = 0;
  json j;
  while (lines.Next(j)) {
    const int line = lines.line();
    const std::string where = lines.where();
    if (!j.is_object()) {
      ThrowInput(where + ": an image-list line must be a JSON object {\"t\", \"image\", \"odom\"}");
    }
    auto image = j.find("image");
    if (image == j.end()) ThrowInput(where + ": image: missing (the path of the camera image)");
    if (!image->is_string() || image->get<std::string>().empty()) {
      ThrowInput(where + ": image: must be a non-empty string (a file path)");
    }
    if (j.contains("detections")) {
      ThrowInput(where +
                 ": detections: not expected in an image list (detections come from the image; "
                 "a line with detections belongs in a detection log)");
    }
    ImageFrame f;
    fs::path image_path(image->get<std::string>());
    f.image = image_path.is_absolute() || base.empty() ? image_path.string()
                                                       : (base / image_path).string();
    std::error_code ec;
    if (!fs::is_regular_file(f.image, ec)) {
      ThrowInput(where + ": image: " + f.image + ": no such image file");
    }
    // The rest of the line is a detection-log frame without detections; its
    // reader checks t, odom, truth (and keeps "image" among the extra fields).
    j["detections"] = json::array();
    f.frame = log::FrameFromJson(j, where);
    if (!out.empty() && f.frame.t < out.back().frame.t) {
      ThrowInput(where + ": t: " + json(f.frame.t).dump() + " is before the previous frame's t " +
                 json(out.back().frame.t).dump() + " (line " + std::to_string(previous_line) +
                 "); frames must be in non-decreasing time order");
    }
    f.frame.line = line;
    previous_line = line;
    out.push_back(std::move(f));
  }
  if (out.empty()) ThrowInput(path + ": the image list holds no images");
  return out;
}

}  // namespace

bool IsImageFileName(const fs::path& path) {
  static const std::set<std::string> kExtensions = {".png", ".jpg", ".jpeg", ".bmp",
                                                    ".pgm", ".ppm", ".tif",  ".tiff"};
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return kExtensions.count(ext) > 0;
}

std::vector<ImageFrame> ReadImageList(const std::string& path, double period) {
  if (!(period >= 0)) ThrowInput("the period between images must be >= 0 seconds");
  std::error_code ec;
  if (fs::is_directory(path, ec)) return ReadImageFolder(path, period);
  if (!fs::exists(path, ec)) ThrowInput(path + ": no such image list (a folder or a .jsonl file)");
  if (IsImageFileName(path)) {
    ThrowInput(path +
               ": is an image, not an image list; give images as arguments to `detect`, "
               "or list them in a JSON Lines file (docs/vision.md \"Image lists\")");
  }
  return ReadImageJsonLines(path);
}

std::vector<ImageFrame> ImageFramesFromPaths(const std::vector<std::string>& paths, double period) {
  if (!(period >= 0)) ThrowInput("the period between images must be >= 0 seconds");
  std::vector<ImageFrame> out;
  for (size_t i = 0; i < paths.size(); ++i) {
    ImageFrame f;
    f.image = paths[i];
    f.frame.t = static_cast<double>(i) * period;
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<log::Frame> DetectSequence(const Detector& detector,
                                       const std::vector<ImageFrame>& images,
                                       const ImageDetectedFn& on_image) {
  std::vector<log::Frame> frames;
  frames.reserve(images.size());
  int next_id = 1;
  for (size_t i = 0; i < images.size(); ++i) {
    const ImageFrame& input = images[i];
    cv::Mat image = ReadGreyImage(input.image);
    std::vector<ObjectDetection> found = detector.DetectObjects(image, input.image);
    log::Frame frame = input.frame;
    const std::string name = fs::path(input.image).filename().string();
    for (const auto& d : found) {
      log::Detection det = ToLogDetection(d);
      det.id = "d" + std::to_string(next_id++);
      det.extra["image"] = name;
      frame.detections.push_back(std::move(det));
    }
    if (on_image) on_image(i, image, found);
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace semloc::vision
