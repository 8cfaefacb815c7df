#include "vision/camera.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>

#include "common/error.h"
#include "vision/json_file.h"

namespace semloc::vision {
namespace {

double NumberField(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) ThrowInput(path + ": missing field \"" + key + "\" (a number)");
  const auto& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    ThrowInput(path + ": field \"" + key + "\" must be a finite number, got " + v.dump());
  }
  return v.get<double>();
}

int IntField(const nlohmann::json& j, const char* key, const std::string& path) {
  double v = NumberField(j, key, path);
  if (v != std::floor(v) || v < 1 || v > 100000) {
    ThrowInput(path + ": field \"" + key + "\" must be a whole number of pixels in [1, 100000]");
  }
  return static_cast<int>(v);
}

}  // namespace

Camera::Camera(int width, int height, double fx, double fy, double cx, double cy,
               std::vector<double> distortion)
    : width_(width),
      height_(height),
      fx_(fx),
      fy_(fy),
      cx_(cx),
      cy_(cy),
      distortion_(std::move(distortion)) {
  if (width <= 0 || height <= 0) ThrowInput("camera: width and height must be positive");
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    ThrowInput("camera: fx and fy must be positive focal lengths in pixels");
  }
  if (!(cx >= 0 && cx <= width) || !(cy >= 0 && cy <= height)) {
    ThrowInput("camera: the principal point (cx, cy) must lie inside the image");
  }
  size_t n = distortion_.size();
  if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    ThrowInput(
        "camera: distortion must have 4, 5, 8, 12 or 14 coefficients (OpenCV order "
        "k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]]), got " +
        std::to_string(n));
  }
  for (double d : distortion_) {
    if (!std::isfinite(d)) ThrowInput("camera: distortion coefficients must be finite numbers");
  }
}

Camera Camera::Load(const std::string& path) {
  nlohmann::json j = ReadJsonObjectFile(path, "camera file");
  CheckKnownFields(j, {"width", "height", "fx", "fy", "cx", "cy", "distortion", "$schema", "name"},
                   path);
  std::vector<double> distortion;
  if (j.contains("distortion")) {
    const auto& d = j.at("distortion");
    if (!d.is_array()) ThrowInput(path + ": field \"distortion\" must be an array of numbers");
    for (const auto& c : d) {
      if (!c.is_number()) ThrowInput(path + ": field \"distortion\" must be an array of numbers");
      distortion.push_back(c.get<double>());
    }
  }
  // One field at a time, in file-format order, so the first missing one is named.
  const int width = IntField(j, "width", path);
  const int height = IntField(j, "height", path);
  const double fx = NumberField(j, "fx", path);
  const double fy = NumberField(j, "fy", path);
  const double cx = NumberField(j, "cx", path);
  const double cy = NumberField(j, "cy", path);
  try {
    return Camera(width, height, fx, fy, cx, cy, std::move(distortion));
  } catch (const Error& e) {
    // Constructor messages start "camera: "; name the file instead.
    std::string message = e.what();
    if (message.rfind("camera: ", 0) == 0) message = path + ": " + message.substr(8);
    throw Error(e.kind(), message);
  }
}

std::vector<cv::Point2f> Camera::Undistort(const std::vector<cv::Point2f>& pixels) const {
  if (!has_distortion() || pixels.empty()) return pixels;
  cv::Matx33d k(fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1);
  std::vector<cv::Point2f> out;
  // P = K maps the normalised undistorted points back into pixels.
  cv::undistortPoints(pixels, out, k, distortion_, cv::noArray(), k);
  return out;
}

double Camera::BearingOfUndistorted(const cv::Point2f& undistorted) const {
  // Camera x points right, the robot frame's y points left: negate.
  return -std::atan((undistorted.x - cx_) / fx_);
}

void Camera::CheckImageSize(const cv::Size& size, const std::string& what) const {
  if (size.width != width_ || size.height != height_) {
    ThrowInput(what + ": image is " + std::to_string(size.width) + "x" +
               std::to_string(size.height) + " pixels but the camera file describes a " +
               std::to_string(width_) + "x" + std::to_string(height_) +
               " camera; give the camera file of the camera that took it");
  }
}

}  // namespace semloc::vision
