// Camera: the pinhole intrinsics and lens distortion of the one camera the
// robot carries, read from a camera file (schema/camera.schema.json):
//
//   {"width": 640, "height": 480, "fx": 600, "fy": 600, "cx": 319.5, "cy": 239.5,
//    "distortion": [k1, k2, p1, p2, k3]}        // optional; 4, 5, 8, 12 or 14 values
//
// It turns image points into undistorted pixel coordinates and into bearings
// in the robot frame, LEFT POSITIVE (DESIGN.md): a point right of the principal
// point (u > cx) has a negative bearing, bearing = -atan((u' - cx) / fx) with
// u' the undistorted column. Loading validates every field and throws
// Error(kInput) starting "file:line:col: " (or "file: ") naming the field.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace semloc::vision {

class Camera {
 public:
  // Validated intrinsics; throws Error(kInput) on non-positive sizes or focal
  // lengths, a principal point outside the image, or a bad coefficient count.
  Camera(int width, int height, double fx, double fy, double cx, double cy,
         std::vector<double> distortion = {});

  // Reads and validates a camera file.
  static Camera Load(const std::string& path);

  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  const std::vector<double>& distortion() const { return distortion_; }
  bool has_distortion() const { return !distortion_.empty(); }

  // Pixel points with lens distortion removed, still in pixels (the ideal
  // pinhole camera with the same K). Identity when there is no distortion.
  std::vector<cv::Point2f> Undistort(const std::vector<cv::Point2f>& pixels) const;

  // Bearing (radians, robot frame, left positive) of an UNDISTORTED pixel.
  double BearingOfUndistorted(const cv::Point2f& undistorted) const;

  // Throws Error(kInput) naming `what` when an image of `size` was not taken
  // by this camera (its size differs from the camera file's).
  void CheckImageSize(const cv::Size& size, const std::string& what) const;

 private:
  int width_, height_;
  double fx_, fy_, cx_, cy_;
  std::vector<double> distortion_;
};

}  // namespace semloc::vision
