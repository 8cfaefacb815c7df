#include "vision/detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "vision/vision_test_support.h"

namespace semloc::vision {
namespace {

constexpr double kDeg = M_PI / 180;

// Hand measurements, made by viewing zoomed crops (8-10x, nearest
// neighbour, a labelled 10-pixel grid drawn on them) of the two photographs
// in the file viewer and reading off where the edges meet.
// In box_in_scene.png (512 x 384):
const cv::Point2f kSceneBoxTopLeft(118.5f, 162.0f);    // box corner, visible
const cv::Point2f kScenePhotoTopLeft(185.5f, 176.5f);  // corner of the cookie photo
const cv::Point2f kScenePhotoBottomLeft(165.5f, 271.5f);
// Two points on each visible box edge whose corner is hidden (the top-right
// and bottom-right corners lie under the rice box, the bottom-left under the
// white bag): the top edge runs through (120, 161) and (260, 175), the left
// edge through (119, 160) and (99, 250).
const cv::Point2f kTopEdge[2] = {{120, 161}, {260, 175}};
const cv::Point2f kLeftEdge[2] = {{119, 160}, {99, 250}};
// In box.png (324 x 223): the same photo corners.
const cv::Point2f kModelPhotoTopLeft(140.0f, 19.0f);
const cv::Point2f kModelPhotoBottomLeft(139.5f, 203.0f);

double DistanceToLine(const cv::Point2f& p, const cv::Point2f line[2]) {
  cv::Point2f d = line[1] - line[0];
  return std::abs(d.x * (p.y - line[0].y) - d.y * (p.x - line[0].x)) / cv::norm(d);
}

cv::Point2f Apply(const cv::Matx33d& h, const cv::Point2f& p) {
  cv::Vec3d v = h * cv::Vec3d(p.x, p.y, 1);
  return {static_cast<float>(v[0] / v[2]), static_cast<float>(v[1] / v[2])};
}

const cv::Mat& BoxImage() {
  static const cv::Mat image = ReadGreyImage(testdata::DataPath("training/box.png"));
  return image;
}

ObjectModel BoxModel() {
  return TrainObjectModel(BoxImage(), {"box", 0.5, std::nullopt, ""}, "box.png");
}

// More models of the same photograph's parts, so that matching is tested
// with several models sharing an index (and competing for features).
std::vector<ObjectModel> BoxPartModels() {
  std::vector<ObjectModel> models = {BoxModel()};
  models.push_back(
      TrainObjectModel(BoxImage(), {"photo", 0.5, cv::Rect(140, 19, 143, 184), ""}, "box.png"));
  models.push_back(
      TrainObjectModel(BoxImage(), {"brand", 0.5, cv::Rect(0, 0, 140, 223), ""}, "box.png"));
  return models;
}

TEST(DetectorTest, FindsTheBoxInTheRealScene) {
  cv::Mat scene = ReadGreyImage(testdata::DataPath("images/box_in_scene.png"));
  Detector detector({BoxModel()}, Camera(512, 384, 450, 450, 255.5, 191.5));
  auto found = detector.DetectObjects(scene, "box_in_scene.png");
  ASSERT_EQ(found.size(), 1u);
  const ObjectDetection& d = found[0];
  EXPECT_EQ(d.label, "box");
  EXPECT_GT(d.score, 0.95);
  EXPECT_GE(d.inliers, 30);
  // Visible corner and photo corners: within 10 px of the hand measurements.
  EXPECT_LE(cv::norm(d.outline[0] - kSceneBoxTopLeft), 10.0) << d.outline[0];
  EXPECT_LE(cv::norm(Apply(d.homography, kModelPhotoTopLeft) - kScenePhotoTopLeft), 10.0);
  EXPECT_LE(cv::norm(Apply(d.homography, kModelPhotoBottomLeft) - kScenePhotoBottomLeft), 10.0);
  // Hidden corners: on the hand-measured edges they end (6 px: the edges'
  // own reading is good to ~2 px) and beyond the visible part.
  EXPECT_LE(DistanceToLine(d.outline[1], kTopEdge), 6.0) << d.outline[1];
  EXPECT_GT(d.outline[1].x, 245);  // right of where the rice box starts covering it
  EXPECT_LE(DistanceToLine(d.outline[3], kLeftEdge), 6.0) << d.outline[3];
  EXPECT_GT(d.outline[3].y, 257);  // below where the bag starts covering it
  // The box is ~2x smaller than in the model (height 223 -> ~120 px): ~1 m.
  EXPECT_NEAR(d.height_px, 120, 10);
  EXPECT_NEAR(d.range_m, 0.5 * 223 / d.height_px, 1e-9);
  // Its centre is left of the image centre: positive bearing.
  EXPECT_GT(d.bearing_rad, 0);
  EXPECT_NEAR(d.bearing_rad, -std::atan((d.centre.x - 255.5) / 450), 1e-9);
}

TEST(DetectorTest, NothingWhenTheBoxIsBlackedOut) {
  Detector detector(BoxPartModels(), Camera(512, 384, 450, 450, 255.5, 191.5));
  EXPECT_TRUE(detector.DetectObjects(testdata::BackgroundWithoutBox()).empty());
}

TEST(DetectorTest, LogDetectionCarriesOutlineAndMeasures) {
  cv::Mat scene = ReadGreyImage(testdata::DataPath("images/box_in_scene.png"));
  Detector detector({BoxModel()}, Camera(512, 384, 450, 450, 255.5, 191.5));
  auto logged = detector.Detect(scene);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0].label, "box");
  ASSERT_TRUE(logged[0].height_px.has_value());
  EXPECT_NEAR(logged[0].range, 0.5 * 223 / *logged[0].height_px, 1e-9);
  ASSERT_TRUE(logged[0].extra.contains("outline"));
  EXPECT_EQ(logged[0].extra["outline"].size(), 4u);
  EXPECT_NEAR(logged[0].extra["outline"][0][0].get<double>(), kSceneBoxTopLeft.x, 10);
}

// The sweep: the model pasted into the real background (scene without the
// box, 320 x 240) at 10 depths x 5 image positions, rotated a few degrees in
// the image plane, blurred and noisy. Truth from the pinhole model: the box
// was trained 223 px tall at 0.5 m, so at scale s it is at depth 0.5 / s;
// its centre column u gives bearing -atan((u - cx) / fx).
TEST(DetectorTest, RangeAndBearingSweepOnRealBackground) {
  cv::Mat background;
  cv::resize(testdata::BackgroundWithoutBox(), background, cv::Size(320, 240), 0, 0,
             cv::INTER_AREA);
  const Camera camera(320, 240, 280, 280, 159.5, 119.5);
  Detector detector({BoxModel()}, camera);
  const double position_u[5] = {-1, -0.5, 0, 0.5, 1};
  const double position_v[5] = {0.5, -1, 0, 1, -0.5};
  const double rotation[5] = {-6, 3, 0, -3, 6};
  std::vector<double> range_errors, bearing_errors;
  double worst_range = 0, worst_bearing = 0;
  std::string worst_range_case, worst_bearing_case;
  int missed = 0;
  for (int si = 0; si < 10; ++si) {
    const double scale = 0.2 * std::pow(0.7 / 0.2, si / 9.0);  // 45 .. 156 px tall
    const double depth = 0.5 / scale;
    for (int pi = 0; pi < 5; ++pi) {
      const double w = 324 * scale, h = 223 * scale;
      cv::Point2d centre(160 + position_u[pi] * (320 - w) / 2 * 0.9,
                         120 + position_v[pi] * (240 - h) / 2 * 0.9);
      cv::Mat image = testdata::PasteObject(background, BoxImage(), scale, centre, rotation[pi],
                                            0.7, 3.0, static_cast<unsigned>(si * 5 + pi));
      auto found = detector.DetectObjects(image);
      std::string name = "scale " + std::to_string(scale) + " position " + std::to_string(pi);
      if (found.empty()) {
        ++missed;
        std::cout << "missed: " << name << "\n";
        continue;
      }
      EXPECT_EQ(found.size(), 1u) << name;
      const double truth_bearing = -std::atan((centre.x - 159.5) / 280);
      double re = std::abs(found[0].range_m - depth) / depth;
      double be = std::abs(found[0].bearing_rad - truth_bearing);
      range_errors.push_back(re);
      bearing_errors.push_back(be);
      if (re > worst_range) worst_range = re, worst_range_case = name;
      if (be > worst_bearing) worst_bearing = be, worst_bearing_case = name;
    }
  }
  ASSERT_FALSE(range_errors.empty());
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  double median_range = median(range_errors), median_bearing = median(bearing_errors);
  std::cout << "sweep: detected " << range_errors.size() << "/50; median range error "
            << median_range * 100 << "%, median bearing error " << median_bearing / kDeg
            << " deg; worst range " << worst_range * 100 << "% (" << worst_range_case
            << "), worst bearing " << worst_bearing / kDeg << " deg (" << worst_bearing_case
            << ")\n";
  EXPECT_LE(missed, 2);  // the box is textured: all but the tiniest views are found
  EXPECT_LE(median_range, 0.05);
  EXPECT_LE(median_bearing, 1.0 * kDeg);
}

// 50 crops of the real background (no box), of random size and place,
// some mirrored, resized to the camera's 320 x 240: at most one detection
// in all, with three models of the box in the index.
TEST(DetectorTest, FewFalsePositivesOnBackgroundCrops) {
  cv::Mat background = testdata::BackgroundWithoutBox();
  Detector detector(BoxPartModels(), Camera(320, 240, 280, 280, 159.5, 119.5));
  cv::RNG rng(7);
  int detections = 0;
  for (int i = 0; i < 50; ++i) {
    int w = rng.uniform(160, 480), h = w * 3 / 4;
    int x = rng.uniform(0, background.cols - w + 1), y = rng.uniform(0, background.rows - h + 1);
    cv::Mat crop;
    cv::resize(background(cv::Rect(x, y, w, h)), crop, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
    int flip = rng.uniform(-1, 3);
    if (flip < 2) cv::flip(crop, crop, flip);
    for (const auto& d : detector.DetectObjects(crop)) {
      ++detections;
      std::cout << "false positive in crop " << i << ": " << d.label << " inliers " << d.inliers
                << " score " << d.score << "\n";
    }
  }
  EXPECT_LE(detections, 1);
}

TEST(DetectorTest, DeterministicAcrossRuns) {
  cv::Mat scene = ReadGreyImage(testdata::DataPath("images/box_in_scene.png"));
  Camera camera(512, 384, 450, 450, 255.5, 191.5);
  auto a = Detector(BoxPartModels(), camera).DetectObjects(scene);
  auto b = Detector(BoxPartModels(), camera).DetectObjects(scene);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].inliers, b[i].inliers);
    EXPECT_EQ(a[i].outline, b[i].outline);
  }
}

TEST(DetectorTest, RejectsBadImages) {
  Detector detector({BoxModel()}, Camera(512, 384, 450, 450, 255.5, 191.5));
  EXPECT_THROW(detector.DetectObjects(cv::Mat(), "empty.png"), Error);
  EXPECT_THROW(detector.DetectObjects(cv::Mat(100, 100, CV_8U, cv::Scalar(0)), "small.png"), Error);
  EXPECT_THROW(Detector({}, Camera(512, 384, 450, 450, 255.5, 191.5)), Error);
}

TEST(DetectorTest, ScoreIsAProbabilityIncreasingWithEvidence) {
  EXPECT_LT(MatchScore(7, 0.3), 0.1);    // what spurious RANSAC fits look like
  EXPECT_GT(MatchScore(30, 0.6), 0.99);  // a clear view
  double last = 0;
  for (int n = 0; n <= 200; n += 5) {
    double s = MatchScore(n, 0.5);
    EXPECT_GE(s, last);
    EXPECT_GE(s, 0.0);
    EXPECT_LE(s, 1.0);
    last = s;
  }
  EXPECT_LT(MatchScore(40, 0.05), MatchScore(40, 0.5));
}

TEST(DetectorTest, RansacIterationsFindTheWeakestAcceptableInstance) {
  // 10 inliers among 20: a sample of 4 is all inliers with p = 1/16, and
  // 1 - (15/16)^83 = 0.9953 >= 0.995 > 1 - (15/16)^82.
  EXPECT_EQ(RansacIterations(20, 10, 0.995, 2000), 83);
  EXPECT_EQ(RansacIterations(10, 10, 0.995, 2000), 1);      // every sample is all inliers
  EXPECT_EQ(RansacIterations(100, 10, 0.995, 2000), 2000);  // needs ~53,000: the cap
  EXPECT_EQ(RansacIterations(0, 10, 0.995, 2000), 1);
  int last = 0;
  for (int n = 10; n <= 60; n += 5) {  // more matches to sift: more iterations
    int it = RansacIterations(n, 10, 0.995, 2000);
    EXPECT_GE(it, last);
    last = it;
  }
}

// The bound on the iterations changes no detection of the fixtures: the
// same boxes, with the same inliers, as the full 2000-iteration budget.
TEST(DetectorTest, BoundedRansacFindsWhatTheFullBudgetFinds) {
  DetectorOptions full;
  full.ransac_iterations_for_min_inliers = false;
  const Camera camera(512, 384, 450, 450, 255.5, 191.5);
  Detector bounded({BoxModel()}, camera), reference({BoxModel()}, camera, full);
  cv::Mat scene = ReadGreyImage(testdata::DataPath("images/box_in_scene.png"));
  auto a = bounded.DetectObjects(scene), b = reference.DetectObjects(scene);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].inliers, b[0].inliers);
  EXPECT_NEAR(a[0].range_m, b[0].range_m, 1e-3 * b[0].range_m);
}

}  // namespace
}  // namespace semloc::vision
