// Fuzz target: a camera file (`--camera`, schema/camera.schema.json). An
// accepted camera then turns the image's corners and centre into bearings,
// which must be finite (the detector's range and bearing come from them).
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_target.h"
#include "vision/camera.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const semloc::fuzz::ScratchDir dir;
  const std::string path = dir.Write("camera.json", semloc::fuzz::AsText(data, size));
  semloc::fuzz::ExpectOnlyInputErrors([&] {
    const semloc::vision::Camera camera = semloc::vision::Camera::Load(path);
    const float w = static_cast<float>(camera.width()), h = static_cast<float>(camera.height());
    const std::vector<cv::Point2f> pixels = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w / 2, h / 2}};
    for (const cv::Point2f& p : camera.Undistort(pixels))
      if (!std::isfinite(camera.BearingOfUndistorted(p)) && std::isfinite(p.x))
        semloc::fuzz::Fail("a finite undistorted pixel has no finite bearing");
  });
  return 0;
}
