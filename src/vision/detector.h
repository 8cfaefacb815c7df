// Detector: finds trained objects in a camera image and measures them
// (paper II.B; DESIGN.md data flow "camera image -> detections").
//
//   Detector detector(LoadModelDirectory("models/"), Camera::Load("camera.json"));
//   std::vector<log::Detection> d = detector.Detect(image, "frame_0042.png");
//
// Pipeline: SIFT features of the image (ExtractFeatures), then (Match) one
// FLANN kd-tree index over the descriptors of ALL models, k nearest
// neighbours per image feature, Lowe's ratio test taken within each model,
// a RANSAC homography per model with enough matches, and a sanity check of
// the projected outline (finite, convex, same orientation as the model, not
// degenerate, plausible area and aspect). An accepted object is measured:
//   height_px = mean length of the outline's two vertical sides (undistorted)
//   range     = reference_distance_m * reference_height_px / height_px
//   bearing   = -atan((u - cx) / fx), u the undistorted outline centre (left positive)
//   score     = MatchScore(inliers, inlier_ratio), p(o|z) in [0, 1]
// A model can be found up to `max_instances_per_model` times per image (its
// inliers are removed and the search repeated). Deterministic: the kd-trees
// are built from `seed`; results do not depend on thread count.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "log/detection_log.h"
#include "vision/camera.h"
#include "vision/object_model.h"

namespace semloc::vision {

struct DetectorOptions {
  int max_features = 1000;  // strongest SIFT keypoints kept per image (0: all)
  float ratio = 0.75f;      // Lowe ratio test: best < ratio * second best
  int neighbours = 6;       // k of the k-NN search over all models
  int flann_checks = 32;    // leaves visited per kd-tree search (FLANN default)
  int min_matches = 10;     // ratio-test matches a model needs for RANSAC
  int min_inliers = 10;     // RANSAC inliers an object needs
  double ransac_threshold_px = 5.0;
  int ransac_max_iterations = 2000;
  double ransac_confidence = 0.995;
  // Stop RANSAC after the iterations that find an instance of min_inliers
  // among the model's n matches with ransac_confidence (see RansacIterations);
  // false: always up to ransac_max_iterations (the benchmark's baseline).
  bool ransac_iterations_for_min_inliers = true;
  int max_instances_per_model = 2;
  double min_side_px = 8.0;        // shortest outline side
  double min_area_px = 300.0;      // outline area (pixels^2)
  double max_aspect_change = 3.0;  // outline aspect vs the model's, either way
  unsigned seed = 0;               // kd-tree randomisation
};

// SIFT features of one image, descriptors as CV_32F (what FLANN searches).
struct Features {
  std::vector<cv::Point2f> points;
  cv::Mat descriptors;
  cv::Size image_size;
};

// One recognised object with everything measured about it.
struct ObjectDetection {
  int model = -1;  // index into the detector's models
  std::string label;
  std::vector<cv::Point2f> outline;  // model outline in image pixels (as seen, distorted)
  cv::Point2f centre;                // image of the model outline's centre
  cv::Matx33d homography;            // training-image pixels -> image pixels
  int matches = 0;                   // ratio-test matches of the model
  int inliers = 0;                   // RANSAC inliers
  double inlier_ratio = 0;           // inliers / matches
  double height_px = 0;
  double range_m = 0;
  double bearing_rad = 0;
  double score = 0;
};

// p(o|z): the calibrated match score (see docs/vision.md "Score"),
//   logistic(0.5 * (inliers - 12)) * logistic(12 * (inlier_ratio - 0.2)).
double MatchScore(int inliers, double inlier_ratio);

// RANSAC iterations that draw, with probability `confidence`, at least one
// all-inlier sample of 4 from `matches` of which `inliers` are inliers:
// log(1 - confidence) / log(1 - (inliers / matches)^4), in [1, max_iterations].
// With inliers = min_inliers this is what finding the weakest acceptable
// instance needs; a stronger one ends RANSAC earlier by its own adaptive rule.
int RansacIterations(int matches, int inliers, double confidence, int max_iterations);

class Detector {
 public:
  // Throws Error(kInput) when `models` is empty.
  Detector(std::vector<ObjectModel> models, Camera camera, DetectorOptions options = {});
  ~Detector();
  Detector(Detector&&) noexcept;

  const std::vector<ObjectModel>& models() const { return models_; }
  const Camera& camera() const { return camera_; }

  // SIFT features of a grey (or colour) image.
  Features ExtractFeatures(const cv::Mat& image) const;
  // Matching, geometric verification and measurement.
  std::vector<ObjectDetection> Match(const Features& features) const;
  // Both, after checking that the image is non-empty and the camera's size
  // (Error(kInput) naming `what` otherwise).
  std::vector<ObjectDetection> DetectObjects(const cv::Mat& image,
                                             const std::string& what = "image") const;
  // The same in the detection-log form (ids left empty for the caller to
  // number; the outline goes into extra["outline"], inliers into extra["inliers"]).
  std::vector<log::Detection> Detect(const cv::Mat& image, const std::string& what = "image") const;

 private:
  struct Index;
  std::vector<ObjectModel> models_;
  Camera camera_;
  DetectorOptions options_;
  std::unique_ptr<Index> index_;
};

log::Detection ToLogDetection(const ObjectDetection& detection);

// Loads every *.yml model of a directory (sorted by file name, so model
// indices are stable). Throws Error(kInput) when there is none.
std::vector<ObjectModel> LoadModelDirectory(const std::string& dir);

// Draws outlines, labels, score and range onto a copy of `image` (BGR out).
cv::Mat DrawDetections(const cv::Mat& image, const std::vector<ObjectDetection>& detections);

}  // namespace semloc::vision
