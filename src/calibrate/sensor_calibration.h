// Sensor and motion calibration from a detection log with ground truth: the
// numbers a map's "camera" and "symbols.noise" objects and the localizer's
// odometry model (localize/motion_model.h) should carry, measured instead of
// guessed (docs/calibration.md).
//
// Association: a detection whose label is a class of the map is matched,
// using the frame's true pose, to the landmark of that class whose predicted
// range and bearing are nearest (in units of the map's sigma_r(r) and
// sigma_omega); it is a true detection when both errors are within
// `gate_sigmas`, else a false positive. Each landmark takes at most one
// detection a frame (the nearest). Labels that are no class of the map
// (robots, false reads, implausible kinds) are counted apart.
//
// Estimates:
//  - range error e_r = measured - true range, in bins of true range: median
//    (bias) and 1.4826 x median absolute deviation (robust sigma), fitted as
//    sigma_r0 + sigma_r_per_m * r (eqs 6-7) by least squares over the bins
//    weighted by their counts; tails as the share of errors beyond 3 robust
//    sigmas (0.27% for a Gaussian) and the 95th/99th percentiles of |e_r|;
//  - bearing error (the same statistics, one value: sigma_omega);
//  - detection probability: every (frame with truth, landmark) pair with
//    Map::Visible(truth, landmark) is one trial, a success when the frame
//    reported it; p(r) = p_detect_near + (p_detect_far - p_detect_near) *
//    (r - min_range) / (max_range - min_range) is fitted by least squares, as
//    map::Camera::DetectionProbability defines it. Frames without detections
//    count: the localizer's negative information applies to every frame;
//  - odometry, for consecutive frames with truth: the commanded increment
//    decomposed as rot1, trans, rot2 (localize::MakeOdometryStep) against
//    the true increment; E[e_theta^2] = alpha1 R + 2 alpha2 T and
//    E[e_trans^2] = alpha3 T + alpha4 R with R = rot1^2 + rot2^2 (folded as
//    the motion model folds them) and T = trans^2 are fitted for alpha >= 0,
//    plus the gains true/commanded of rotation and translation (a bias the
//    zero-mean model cannot represent).
//
// Throws Error(kInput) when no frame has truth. Deterministic, no state.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::calibrate {

struct CalibrationOptions {
  double range_bin = 1.0;    // metres: width of the true-range bins
  double gate_sigmas = 4.0;  // association gate in the map's sigmas
  int min_bin_count = 5;     // bins with fewer samples are not fitted
};

// Robust statistics of one error sample.
struct ErrorStats {
  int count = 0;
  double median = 0;                // bias
  double robust_sigma = 0;          // 1.4826 x median absolute deviation (from the median)
  double stddev = 0;                // plain standard deviation (about the mean)
  double p95_abs = 0, p99_abs = 0;  // percentiles of |error|
  double tail_share = 0;            // share of |error - median| > 3 robust sigmas
};
ErrorStats ComputeErrorStats(std::vector<double> errors);

struct RangeBin {
  double lower = 0, upper = 0;  // true range [lower, upper)
  double mean_range = 0;        // mean true range of the bin's samples
  ErrorStats range_error;       // metres
  ErrorStats bearing_error;     // radians
};

struct DetectionBin {
  double lower = 0, upper = 0;
  int in_view = 0, detected = 0;
  double rate() const { return in_view ? static_cast<double>(detected) / in_view : 0; }
};

struct OdometryCalibration {
  int steps = 0;
  double alpha1 = 0, alpha2 = 0, alpha3 = 0, alpha4 = 0;
  double rotation_gain = 1, translation_gain = 1;  // true / commanded (least squares)
  ErrorStats rotation_error;                       // e_theta, radians a step
  ErrorStats translation_error;                    // e_trans, metres a step
  double total_commanded_rotation = 0, total_commanded_translation = 0;
};

struct CalibrationReport {
  int frames = 0, frames_with_truth = 0, frames_without_detections = 0;
  int detections = 0, matched = 0;
  int false_positives = 0;  // map class, no landmark within the gate
  int unknown_labels = 0;   // label not a class of the map
  std::map<std::string, int> unknown_label_counts;
  int matched_not_visible = 0;            // matched, but Map::Visible(truth) says not in view
  ErrorStats range_error, bearing_error;  // all matched detections
  std::vector<RangeBin> range_bins;
  double sigma_r0 = 0, sigma_r_per_m = 0, sigma_omega = 0;
  bool noise_fitted = false;
  std::vector<DetectionBin> detection_bins;
  int in_view = 0, in_view_detected = 0;
  double p_detect_near = 0, p_detect_far = 0;
  bool detection_fitted = false;
  OdometryCalibration odometry;
  bool odometry_fitted = false;
  double false_positive_rate = 0;  // false_positives / frames_with_truth
  double unknown_label_rate = 0;   // unknown_labels / frames_with_truth
};

// `log_name` names the log in errors.
CalibrationReport Calibrate(const map::Map& map, const std::vector<log::Frame>& frames,
                            const CalibrationOptions& options, const std::string& log_name);
// Several logs pooled (e.g. every robot of a dataset): one set of
// statistics; odometry steps never span two logs.
CalibrationReport Calibrate(const map::Map& map, const std::vector<std::vector<log::Frame>>& logs,
                            const CalibrationOptions& options, const std::string& log_name);

// Least squares of y on the line a + b x, weights w, with a, b >= 0 (the
// constrained optimum on the boundary when the free one is negative).
// Returns {a, b}; both 0 without data.
std::pair<double, double> FitNonNegativeLine(const std::vector<double>& x,
                                             const std::vector<double>& y,
                                             const std::vector<double>& w);

}  // namespace semloc::calibrate
