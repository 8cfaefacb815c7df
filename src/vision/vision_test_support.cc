#include "vision/vision_test_support.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "imageio/image_io.h"

namespace semloc::vision::testdata {

std::string DataPath(const std::string& relative) {
  return std::string(SEMLOC_SOURCE_DIR) + "/data/vision/" + relative;
}

cv::Mat BackgroundWithoutBox() {
  cv::Mat scene = ReadGreyImage(DataPath("images/box_in_scene.png"));
  // The box's visible region in box_in_scene.png, measured by hand in the
  // file viewer (zoomed crops with a 10-pixel grid): top-left corner
  // (118.5, 162), top edge down to y~175 where the rice box covers it at
  // x~245, the rice box's edge to (262, 300), the bottom edge hidden by the
  // bag near (90, 275). The polygon adds a margin of ~8 pixels all round.
  std::vector<cv::Point> region = {{108, 152}, {298, 166}, {282, 312}, {78, 288}};
  cv::fillConvexPoly(scene, region, cv::Scalar(0));
  return scene;
}

cv::Mat PasteObject(const cv::Mat& background, const cv::Mat& object, double scale,
                    cv::Point2d centre, double rotation_deg, double blur, double noise,
                    unsigned seed) {
  cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(object.cols / 2.0f, object.rows / 2.0f),
                                      rotation_deg, scale);
  m.at<double>(0, 2) += centre.x - object.cols / 2.0;
  m.at<double>(1, 2) += centre.y - object.rows / 2.0;
  // Low-pass before shrinking, as a camera's pixels average light, so that
  // the exact affine map can be used (the truth stays exact).
  cv::Mat source;
  if (scale < 1) {
    cv::GaussianBlur(object, source, cv::Size(0, 0), 0.5 / scale);
  } else {
    source = object;
  }
  cv::Mat warped, mask;
  cv::warpAffine(source, warped, m, background.size(), cv::INTER_LINEAR);
  cv::warpAffine(cv::Mat(object.size(), CV_8U, cv::Scalar(255)), mask, m, background.size(),
                 cv::INTER_NEAREST);
  cv::Mat out = background.clone();
  warped.copyTo(out, mask);
  if (blur > 0) cv::GaussianBlur(out, out, cv::Size(0, 0), blur);
  if (noise > 0) {
    cv::Mat n(out.size(), CV_32F);
    cv::RNG rng(seed);
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    cv::Mat f;
    out.convertTo(f, CV_32F);
    f += n;
    f.convertTo(out, CV_8U);  // saturates
  }
  return out;
}

std::vector<Pose2> WriteApproachSequence(const std::string& dir) {
  const Camera camera = Camera::Load(DataPath("camera.json"));
  const cv::Mat box = ReadGreyImage(DataPath("training/box.png"));
  const cv::Mat background = BackgroundWithoutBox();
  const double reference_distance_m = 0.5;  // training/box.json
  const Vec2 box_at{4.0, 1.1};
  std::ofstream list(dir + "/images.jsonl", std::ios::binary);
  std::vector<Pose2> poses;
  for (int i = 0; i < 5; ++i) {
    const Pose2 pose{2.0 + 0.25 * i, 1.0, 0.0};
    // The box in the camera frame: depth along the optical axis, lateral
    // offset to the left; apparent size goes with 1 / depth (pinhole).
    const double depth = box_at.x - pose.x, left = box_at.y - pose.y;
    const double u = camera.cx() - camera.fx() * left / depth;
    const cv::Mat image = PasteObject(background, box, reference_distance_m / depth,
                                      {u, camera.cy()}, 0.0, 0.6, 2.0, 100 + i);
    const std::string name = "frame_" + std::to_string(i) + ".jpg";
    imageio::WriteImage(dir + "/" + name, image, {.jpeg_quality = 92});
    nlohmann::json line = {{"t", 1.0 * i},
                           {"image", name},
                           {"truth", {{"x", pose.x}, {"y", pose.y}, {"theta", pose.theta}}}};
    line["odom"] =
        i == 0 ? nlohmann::json(nullptr) : nlohmann::json{{"v", 0.25}, {"w", 0.0}, {"dt", 1.0}};
    list << line.dump() << "\n";
    poses.push_back(pose);
  }
  if (!list) ThrowRuntime(dir + "/images.jsonl: cannot write");
  return poses;
}

}  // namespace semloc::vision::testdata
