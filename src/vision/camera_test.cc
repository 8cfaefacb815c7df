#include "vision/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "common/error.h"
#include "support/process.h"

namespace semloc::vision {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

TEST(CameraTest, BearingIsLeftPositive) {
  Camera camera(640, 480, 500, 500, 320, 240);
  EXPECT_NEAR(camera.BearingOfUndistorted({320, 100}), 0.0, 1e-12);
  // 500 px right of the centre with fx = 500 is 45 degrees to the right.
  EXPECT_NEAR(camera.BearingOfUndistorted({820, 240}), -M_PI / 4, 1e-9);
  EXPECT_GT(camera.BearingOfUndistorted({100, 240}), 0.0);  // left of centre
}

TEST(CameraTest, UndistortInvertsOpenCvProjection) {
  std::vector<double> k = {-0.28, 0.09, 0.001, -0.0005, -0.01};
  Camera camera(640, 480, 520, 515, 322, 238, k);
  // A point 20 degrees right of the optical axis, projected with distortion.
  std::vector<cv::Point3d> object = {{std::tan(20 * M_PI / 180), 0.1, 1.0}};
  std::vector<cv::Point2d> projected;
  cv::Matx33d kmat(520, 0, 322, 0, 515, 238, 0, 0, 1);
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), kmat, k, projected);
  std::vector<cv::Point2f> seen = {cv::Point2f(projected[0])};
  auto ideal = camera.Undistort(seen);
  EXPECT_NEAR(camera.BearingOfUndistorted(ideal[0]), -20 * M_PI / 180, 1e-3);
  // Without undistortion the bearing would be off by ~0.7 degrees here.
  EXPECT_GT(std::abs(camera.BearingOfUndistorted(seen[0]) + 20 * M_PI / 180), 0.005);
}

TEST(CameraTest, LoadsAValidFile) {
  std::string dir = MakeTempDir("semloc-camera");
  WriteFile(dir + "/c.json",
            R"({"width": 320, "height": 240, "fx": 300, "fy": 301, "cx": 160, "cy": 120,
                "distortion": [0.1, -0.05, 0, 0]})");
  Camera c = Camera::Load(dir + "/c.json");
  EXPECT_EQ(c.width(), 320);
  EXPECT_DOUBLE_EQ(c.fy(), 301);
  EXPECT_EQ(c.distortion().size(), 4u);
}

void ExpectLoadError(const std::string& text, const std::string& fragment) {
  std::string dir = MakeTempDir("semloc-camera");
  WriteFile(dir + "/c.json", text);
  try {
    Camera::Load(dir + "/c.json");
    FAIL() << "accepted: " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("c.json"), std::string::npos) << e.what();
  }
}

TEST(CameraTest, RejectsBadFilesWithTheReason) {
  ExpectLoadError("{\"width\": 320,\n \"height\": }", "c.json:2:12");
  ExpectLoadError("[1, 2]", "must be a JSON object");
  ExpectLoadError(R"({"width": 320, "height": 240, "fx": 300, "fy": 300, "cx": 160})",
                  "missing field \"cy\"");
  ExpectLoadError(R"({"width": 320, "height": 240, "fx": -3, "fy": 300, "cx": 160, "cy": 120})",
                  "fx and fy must be positive");
  ExpectLoadError(R"({"width": 320, "height": 240, "fx": 3, "fy": 3, "cx": 900, "cy": 120})",
                  "principal point");
  ExpectLoadError(R"({"width": 32.5, "height": 240, "fx": 3, "fy": 3, "cx": 9, "cy": 12})",
                  "whole number");
  ExpectLoadError(
      R"({"width": 320, "height": 240, "fx": 3, "fy": 3, "cx": 9, "cy": 12, "distortion": [1,2,3]})",
      "4, 5, 8, 12 or 14");
  ExpectLoadError(R"({"width": 320, "height": 240, "fx": 3, "fy": 3, "cx": 9, "cy": 12, "fxx": 1})",
                  "unknown field \"fxx\"");
}

TEST(CameraTest, ChecksImageSize) {
  Camera camera(640, 480, 500, 500, 320, 240);
  EXPECT_NO_THROW(camera.CheckImageSize({640, 480}, "a.png"));
  EXPECT_THROW(camera.CheckImageSize({512, 384}, "a.png"), Error);
}

}  // namespace
}  // namespace semloc::vision
