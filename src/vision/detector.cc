#include "vision/detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace semloc::vision {
namespace {

double Logistic(double x) { return 1.0 / (1.0 + std::exp(-x)); }

double SignedArea(const std::vector<cv::Point2f>& polygon) {
  double area = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const cv::Point2f& a = polygon[i];
    const cv::Point2f& b = polygon[(i + 1) % polygon.size()];
    area += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  return area / 2;
}

double Distance(const cv::Point2f& a, const cv::Point2f& b) { return cv::norm(a - b); }

// Width / height of a TL, TR, BR, BL quadrilateral (mean of opposite sides).
double Aspect(const std::vector<cv::Point2f>& q) {
  double w = (Distance(q[0], q[1]) + Distance(q[3], q[2])) / 2;
  double h = (Distance(q[0], q[3]) + Distance(q[1], q[2])) / 2;
  return h > 0 ? w / h : 0;
}

}  // namespace

double MatchScore(int inliers, double inlier_ratio) {
  // Two logistic factors, calibrated in docs/vision.md ("Score"): the inlier
  // count (10 inliers ~ 0.27, 12 ~ 0.5, 20 ~ 0.98) and the share of the
  // model's ratio-test matches that agree with the homography.
  return Logistic(0.5 * (inliers - 12)) * Logistic(12.0 * (inlier_ratio - 0.2));
}

int RansacIterations(int matches, int inliers, double confidence, int max_iterations) {
  if (matches <= 0 || inliers >= matches) return 1;
  const double w = static_cast<double>(inliers) / matches;
  const double all_inliers = w * w * w * w;  // one sample of 4 is all inliers
  const double iterations = std::log(1 - confidence) / std::log1p(-all_inliers);
  if (!(iterations < max_iterations)) return max_iterations;
  return std::max(1, static_cast<int>(std::ceil(iterations)));
}

struct Detector::Index {
  cv::Mat descriptors;        // all models' descriptors, CV_32F, stacked
  std::vector<int> model;     // row -> model index
  std::vector<int> keypoint;  // row -> keypoint index within its model
  cv::flann::Index flann;
};

Detector::Detector(std::vector<ObjectModel> models, Camera camera, DetectorOptions options)
    : models_(std::move(models)), camera_(std::move(camera)), options_(options) {
  if (models_.empty()) ThrowInput("no object models to detect");
  index_ = std::make_unique<Index>();
  std::vector<cv::Mat> parts;
  for (size_t m = 0; m < models_.size(); ++m) {
    cv::Mat d;
    models_[m].descriptors.convertTo(d, CV_32F);
    parts.push_back(d);
    for (int i = 0; i < d.rows; ++i) {
      index_->model.push_back(static_cast<int>(m));
      index_->keypoint.push_back(i);
    }
  }
  cv::vconcat(parts, index_->descriptors);
  // FLANN's randomised kd-trees draw from std::rand: seed it so that the same
  // models give the same trees (and detections) in every run.
  cvflann::seed_random(options_.seed);
  index_->flann.build(index_->descriptors, cv::flann::KDTreeIndexParams(4), cvflann::FLANN_DIST_L2);
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;

Features Detector::ExtractFeatures(const cv::Mat& image) const {
  cv::Mat grey = image;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  if (image.channels() == 4) cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  auto sift = cv::SIFT::create(options_.max_features);
  std::vector<cv::KeyPoint> keypoints;
  Features features;
  sift->detectAndCompute(grey, cv::noArray(), keypoints, features.descriptors);
  if (features.descriptors.type() != CV_32F && !features.descriptors.empty()) {
    features.descriptors.convertTo(features.descriptors, CV_32F);
  }
  for (const auto& k : keypoints) features.points.push_back(k.pt);
  features.image_size = grey.size();
  return features;
}

std::vector<ObjectDetection> Detector::Match(const Features& features) const {
  std::vector<ObjectDetection> detections;
  const int n = features.descriptors.rows;
  if (n == 0) return detections;
  const int k = std::min<int>(options_.neighbours, index_->descriptors.rows);
  cv::Mat indices(n, k, CV_32S), dists(n, k, CV_32F);
  index_->flann.knnSearch(features.descriptors, indices, dists, k,
                          cv::flann::SearchParams(options_.flann_checks));

  // Ratio test within each model: the second-best neighbour of the same model
  // is at least as far as the k-th neighbour overall, so when the model occurs
  // once among the k, that distance bounds it (dists are squared L2).
  const float ratio2 = options_.ratio * options_.ratio;
  std::map<int, std::vector<std::pair<int, int>>> matches;  // model -> (image, keypoint)
  for (int i = 0; i < n; ++i) {
    const int* idx = indices.ptr<int>(i);
    const float* d = dists.ptr<float>(i);
    for (int a = 0; a < k; ++a) {
      if (idx[a] < 0) continue;
      int model = index_->model[idx[a]];
      bool first = true;
      for (int b = 0; b < a; ++b) first = first && (idx[b] < 0 || index_->model[idx[b]] != model);
      if (!first) continue;
      float second = d[k - 1];
      for (int b = a + 1; b < k; ++b) {
        if (idx[b] >= 0 && index_->model[idx[b]] == model) {
          second = d[b];
          break;
        }
      }
      if (d[a] < ratio2 * second) matches[model].emplace_back(i, index_->keypoint[idx[a]]);
    }
  }

  const double image_area = static_cast<double>(features.image_size.area());
  for (auto& [m, pairs] : matches) {
    const ObjectModel& model = models_[m];
    const double model_aspect = Aspect(model.outline);
    const double model_orientation = SignedArea(model.outline);
    const int all_matches = static_cast<int>(pairs.size());
    for (int instance = 0; instance < options_.max_instances_per_model; ++instance) {
      if (static_cast<int>(pairs.size()) < options_.min_matches) break;
      std::vector<cv::Point2f> from, to;
      for (const auto& [i, kp] : pairs) {
        from.push_back(model.keypoints[kp]);
        to.push_back(features.points[i]);
      }
      std::vector<unsigned char> mask;
      // A second instance is searched among the matches the first did not
      // explain, mostly outliers: bounding the iterations by what the weakest
      // acceptable instance needs keeps that search from always running the
      // full budget (docs/vision.md "Speed").
      const int iterations =
          options_.ransac_iterations_for_min_inliers
              ? RansacIterations(static_cast<int>(pairs.size()), options_.min_inliers,
                                 options_.ransac_confidence, options_.ransac_max_iterations)
              : options_.ransac_max_iterations;
      cv::Mat h = cv::findHomography(from, to, cv::RANSAC, options_.ransac_threshold_px, mask,
                                     iterations, options_.ransac_confidence);
      if (h.empty()) break;
      int inliers = 0;
      for (unsigned char v : mask) inliers += v != 0;
      if (inliers < options_.min_inliers) break;

      ObjectDetection det;
      det.model = m;
      det.label = model.label;
      det.homography = cv::Matx33d(h);
      cv::perspectiveTransform(model.outline, det.outline, h);
      cv::Point2f model_centre = (model.outline[0] + model.outline[2]) * 0.5f;
      std::vector<cv::Point2f> centre;
      cv::perspectiveTransform(std::vector<cv::Point2f>{model_centre}, centre, h);
      det.centre = centre[0];

      // Sanity of the projected outline: a real view of a planar object is a
      // convex quadrilateral of the same orientation, not tiny, not a sliver.
      bool sane = true;
      for (const auto& p : det.outline) sane = sane && std::isfinite(p.x) && std::isfinite(p.y);
      sane = sane && std::isfinite(det.centre.x) && std::isfinite(det.centre.y);
      sane = sane && cv::isContourConvex(det.outline);
      if (sane) {
        double area = SignedArea(det.outline);
        sane = (area > 0) == (model_orientation > 0) && std::abs(area) >= options_.min_area_px &&
               std::abs(area) <= 4 * image_area;
        for (int s = 0; s < 4 && sane; ++s) {
          sane = Distance(det.outline[s], det.outline[(s + 1) % 4]) >= options_.min_side_px;
        }
        double change = model_aspect > 0 ? Aspect(det.outline) / model_aspect : 0;
        sane = sane && change >= 1 / options_.max_aspect_change &&
               change <= options_.max_aspect_change;
      }
      // Drop this instance's inliers before looking for another one (and
      // also when the outline is insane: those matches are explained away).
      std::vector<std::pair<int, int>> rest;
      for (size_t j = 0; j < pairs.size(); ++j) {
        if (!mask[j]) rest.push_back(pairs[j]);
      }
      pairs.swap(rest);
      if (!sane) continue;

      std::vector<cv::Point2f> measured = det.outline;
      measured.push_back(det.centre);
      measured = camera_.Undistort(measured);
      det.height_px = (Distance(measured[0], measured[3]) + Distance(measured[1], measured[2])) / 2;
      det.range_m = model.reference_distance_m * model.reference_height_px / det.height_px;
      det.bearing_rad = camera_.BearingOfUndistorted(measured[4]);
      det.matches = all_matches;
      det.inliers = inliers;
      det.inlier_ratio = static_cast<double>(inliers) / all_matches;
      det.score = MatchScore(inliers, det.inlier_ratio);
      detections.push_back(std::move(det));
    }
  }
  return detections;
}

std::vector<ObjectDetection> Detector::DetectObjects(const cv::Mat& image,
                                                     const std::string& what) const {
  if (image.empty()) ThrowInput(what + ": empty image");
  camera_.CheckImageSize(image.size(), what);
  return Match(ExtractFeatures(image));
}

std::vector<log::Detection> Detector::Detect(const cv::Mat& image, const std::string& what) const {
  std::vector<log::Detection> out;
  for (const auto& d : DetectObjects(image, what)) out.push_back(ToLogDetection(d));
  return out;
}

log::Detection ToLogDetection(const ObjectDetection& d) {
  log::Detection out;
  out.label = d.label;
  out.score = d.score;
  out.range = d.range_m;
  out.bearing = d.bearing_rad;
  out.height_px = d.height_px;
  nlohmann::json outline = nlohmann::json::array();
  for (const auto& p : d.outline) {
    // Two decimals: a hundredth of a pixel is below any measurement here.
    outline.push_back({std::round(p.x * 100.0) / 100.0, std::round(p.y * 100.0) / 100.0});
  }
  out.extra["outline"] = outline;
  out.extra["inliers"] = d.inliers;
  return out;
}

std::vector<ObjectModel> LoadModelDirectory(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) ThrowInput(dir + ": no such model directory");
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yml") {
      paths.push_back(entry.path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  if (paths.empty()) {
    ThrowInput(dir + ": no object models (*.yml) here; make some with `semloc models train`");
  }
  std::vector<ObjectModel> models;
  for (const auto& p : paths) models.push_back(ObjectModel::Load(p));
  return models;
}

cv::Mat DrawDetections(const cv::Mat& image, const std::vector<ObjectDetection>& detections) {
  cv::Mat out;
  if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else {
    out = image.clone();
  }
  const cv::Scalar colour(0, 220, 0), shadow(0, 0, 0);
  for (const auto& d : detections) {
    std::vector<cv::Point> polygon;
    for (const auto& p : d.outline) polygon.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::polylines(out, polygon, true, colour, 2, cv::LINE_AA);
    char text[160];
    std::snprintf(text, sizeof text, "%s %.2f %.2fm", d.label.c_str(), d.score, d.range_m);
    cv::Point at(cvRound(std::min(d.outline[0].x, d.outline[3].x)),
                 cvRound(std::min(d.outline[0].y, d.outline[1].y)) - 6);
    at.x = std::clamp(at.x, 2, std::max(2, out.cols - 120));
    at.y = std::clamp(at.y, 14, std::max(14, out.rows - 4));
    cv::putText(out, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, shadow, 3, cv::LINE_AA);
    cv::putText(out, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace semloc::vision
