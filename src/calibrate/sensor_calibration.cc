#include "calibrate/sensor_calibration.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "common/error.h"
#include "common/geometry.h"
#include "localize/motion_model.h"

namespace semloc::calibrate {
namespace {

// 1 / Phi^-1(3/4): median absolute deviation to the sigma of a Gaussian.
constexpr double kMadToSigma = 1.4826;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  double pos = q * static_cast<double>(v.size() - 1);
  size_t i = static_cast<size_t>(pos);
  if (i + 1 >= v.size()) return v.back();
  double f = pos - static_cast<double>(i);
  return v[i] * (1 - f) + v[i + 1] * f;
}

// The true robot-frame increment from pose a to pose b.
Pose2 RelativePose(const Pose2& a, const Pose2& b) {
  double c = std::cos(a.theta), s = std::sin(a.theta);
  double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, AngleDiff(b.theta, a.theta)};
}

// Least squares of y = a u + b v with weights w, a, b >= 0.
std::pair<double, double> FitPair(const std::vector<double>& u, const std::vector<double>& v,
                                  const std::vector<double>& y, const std::vector<double>& w) {
  double suu = 0, svv = 0, suv = 0, suy = 0, svy = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    suu += w[i] * u[i] * u[i];
    svv += w[i] * v[i] * v[i];
    suv += w[i] * u[i] * v[i];
    suy += w[i] * u[i] * y[i];
    svy += w[i] * v[i] * y[i];
  }
  double det = suu * svv - suv * suv;
  if (det > 1e-12 * std::max(1e-300, suu * svv)) {
    double a = (suy * svv - svy * suv) / det;
    double b = (svy * suu - suy * suv) / det;
    if (a >= 0 && b >= 0) return {a, b};
  }
  // The optimum lies on a boundary: the better of the two one-variable fits.
  double a_only = suu > 0 ? std::max(0.0, suy / suu) : 0;
  double b_only = svv > 0 ? std::max(0.0, svy / svv) : 0;
  auto cost = [&](double a, double b) {
    double c = 0;
    for (size_t i = 0; i < y.size(); ++i) {
      double r = y[i] - a * u[i] - b * v[i];
      c += w[i] * r * r;
    }
    return c;
  };
  return cost(a_only, 0) <= cost(0, b_only) ? std::pair{a_only, 0.0} : std::pair{0.0, b_only};
}

// Weighted least squares for the variance model E[e^2] = a u + b v: the
// variance of e^2 grows as its square, so each step is weighted by the
// inverse square of its predicted variance (from the previous iteration).
std::pair<double, double> FitVariance(const std::vector<double>& u, const std::vector<double>& v,
                                      const std::vector<double>& e2) {
  std::vector<double> w(e2.size());
  for (size_t i = 0; i < e2.size(); ++i) {
    double s = u[i] + v[i];
    w[i] = 1.0 / std::max(s * s, 1e-18);
  }
  auto fit = FitPair(u, v, e2, w);
  for (int iter = 0; iter < 3; ++iter) {
    double mean_pred = 0;
    for (size_t i = 0; i < e2.size(); ++i) mean_pred += fit.first * u[i] + fit.second * v[i];
    mean_pred /= std::max<size_t>(1, e2.size());
    // A floor keeps steps of almost no motion from taking all the weight.
    double floor = std::max(1e-12, 1e-3 * mean_pred);
    for (size_t i = 0; i < e2.size(); ++i) {
      double p = std::max(fit.first * u[i] + fit.second * v[i], floor);
      w[i] = 1.0 / (p * p);
    }
    fit = FitPair(u, v, e2, w);
  }
  return fit;
}

struct Match {
  int landmark = -1;
  double range_error = 0, bearing_error = 0, true_range = 0;
};

}  // namespace

ErrorStats ComputeErrorStats(std::vector<double> errors) {
  ErrorStats s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  s.median = Quantile(errors, 0.5);
  std::vector<double> dev, abs_err;
  double mean = 0;
  for (double e : errors) {
    dev.push_back(std::abs(e - s.median));
    abs_err.push_back(std::abs(e));
    mean += e;
  }
  mean /= static_cast<double>(errors.size());
  double var = 0;
  for (double e : errors) var += (e - mean) * (e - mean);
  s.stddev = errors.size() > 1 ? std::sqrt(var / static_cast<double>(errors.size() - 1)) : 0;
  s.robust_sigma = kMadToSigma * Quantile(dev, 0.5);
  s.p95_abs = Quantile(abs_err, 0.95);
  s.p99_abs = Quantile(abs_err, 0.99);
  int tails = 0;
  for (double d : dev) tails += d > 3 * s.robust_sigma ? 1 : 0;
  s.tail_share = static_cast<double>(tails) / static_cast<double>(errors.size());
  return s;
}

std::pair<double, double> FitNonNegativeLine(const std::vector<double>& x,
                                             const std::vector<double>& y,
                                             const std::vector<double>& w) {
  return FitPair(std::vector<double>(x.size(), 1.0), x, y, w);
}

CalibrationReport Calibrate(const map::Map& map, const std::vector<log::Frame>& frames,
                            const CalibrationOptions& options, const std::string& log_name) {
  return Calibrate(map, std::vector<std::vector<log::Frame>>{frames}, options, log_name);
}

CalibrationReport Calibrate(const map::Map& map, const std::vector<std::vector<log::Frame>>& logs,
                            const CalibrationOptions& options, const std::string& log_name) {
  if (!(options.range_bin > 0) || !(options.gate_sigmas > 0) || options.min_bin_count < 1)
    ThrowInput("calibrate: range_bin and gate_sigmas must be > 0, min_bin_count >= 1");
  CalibrationReport rep;
  for (const auto& frames : logs) {
    rep.frames += static_cast<int>(frames.size());
    for (const auto& f : frames) rep.frames_with_truth += f.truth ? 1 : 0;
  }
  if (rep.frames_with_truth == 0)
    ThrowInput(log_name +
               ": no frame has ground truth (\"truth\"); calibrate needs a log with truth, e.g. "
               "from `semloc import mrclam` or `semloc sim --out`");

  std::set<std::string> classes;
  for (const auto& l : map.landmarks) classes.insert(l.cls);
  const map::SymbolDefinitions& sym = map.symbols;
  const map::Camera& cam = map.camera;
  auto sigma_r = [&](double r) { return sym.sigma_r0 + sym.sigma_r_per_m * r; };

  const int nbins = std::max(1, static_cast<int>(std::ceil(cam.max_range / options.range_bin)));
  std::vector<std::vector<double>> bin_range_err(nbins), bin_bearing_err(nbins),
      bin_true_range(nbins);
  std::vector<DetectionBin> det_bins(nbins);
  for (int b = 0; b < nbins; ++b) {
    det_bins[b].lower = b * options.range_bin;
    det_bins[b].upper = (b + 1) * options.range_bin;
  }
  auto bin_of = [&](double r) {
    return std::clamp(static_cast<int>(r / options.range_bin), 0, nbins - 1);
  };
  std::vector<double> all_range_err, all_bearing_err;
  // Detection trials for the p_detect fit: u in [0, 1] along the camera's
  // range interval, y = 1 when detected.
  std::vector<double> trial_u, trial_y;
  const double span = std::max(1e-9, cam.max_range - cam.min_range);

  for (const auto& frames : logs) {
    for (const auto& f : frames) {
      rep.detections += static_cast<int>(f.detections.size());
      if (f.detections.empty()) ++rep.frames_without_detections;
      if (!f.truth) continue;
      const Pose2& pose = *f.truth;
      // Candidate pairs (detection, landmark of its class) by normalized cost.
      struct Pair {
        double cost;
        size_t det;
        Match m;
      };
      std::vector<Pair> pairs;
      for (size_t d = 0; d < f.detections.size(); ++d) {
        const log::Detection& det = f.detections[d];
        if (!classes.count(det.label)) {
          ++rep.unknown_labels;
          ++rep.unknown_label_counts[det.label];
          continue;
        }
        for (size_t i = 0; i < map.landmarks.size(); ++i) {
          const map::Landmark& l = map.landmarks[i];
          if (l.cls != det.label) continue;
          double r = std::hypot(l.x - pose.x, l.y - pose.y);
          Match m{static_cast<int>(i), det.range - r,
                  AngleDiff(det.bearing, BearingTo(pose, {l.x, l.y})), r};
          double zr = m.range_error / sigma_r(r), zb = m.bearing_error / sym.sigma_omega;
          if (std::abs(zr) > options.gate_sigmas || std::abs(zb) > options.gate_sigmas) continue;
          pairs.push_back({zr * zr + zb * zb, d, m});
        }
      }
      std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
        return a.cost != b.cost ? a.cost < b.cost : a.det < b.det;
      });
      std::vector<bool> det_used(f.detections.size(), false);
      std::set<int> seen;
      for (const Pair& p : pairs) {
        if (det_used[p.det] || seen.count(p.m.landmark)) continue;
        det_used[p.det] = true;
        seen.insert(p.m.landmark);
        ++rep.matched;
        all_range_err.push_back(p.m.range_error);
        all_bearing_err.push_back(p.m.bearing_error);
        int b = bin_of(p.m.true_range);
        bin_range_err[b].push_back(p.m.range_error);
        bin_bearing_err[b].push_back(p.m.bearing_error);
        bin_true_range[b].push_back(p.m.true_range);
        if (!map.Visible(pose, p.m.landmark)) ++rep.matched_not_visible;
      }
      for (size_t d = 0; d < f.detections.size(); ++d)
        if (!det_used[d] && classes.count(f.detections[d].label)) ++rep.false_positives;
      for (int i : map.VisibleLandmarks(pose)) {
        const map::Landmark& l = map.landmarks[i];
        double r = std::hypot(l.x - pose.x, l.y - pose.y);
        bool hit = seen.count(i) > 0;
        DetectionBin& db = det_bins[bin_of(r)];
        ++db.in_view;
        db.detected += hit ? 1 : 0;
        ++rep.in_view;
        rep.in_view_detected += hit ? 1 : 0;
        trial_u.push_back(std::clamp((r - cam.min_range) / span, 0.0, 1.0));
        trial_y.push_back(hit ? 1.0 : 0.0);
      }
    }
  }

  // Range and bearing noise.
  rep.range_error = ComputeErrorStats(all_range_err);
  rep.bearing_error = ComputeErrorStats(all_bearing_err);
  std::vector<double> fx, fy, fw;
  for (int b = 0; b < nbins; ++b) {
    if (bin_range_err[b].empty()) continue;
    RangeBin rb;
    rb.lower = b * options.range_bin;
    rb.upper = (b + 1) * options.range_bin;
    double sum = 0;
    for (double r : bin_true_range[b]) sum += r;
    rb.mean_range = sum / static_cast<double>(bin_true_range[b].size());
    rb.range_error = ComputeErrorStats(bin_range_err[b]);
    rb.bearing_error = ComputeErrorStats(bin_bearing_err[b]);
    if (rb.range_error.count >= options.min_bin_count) {
      fx.push_back(rb.mean_range);
      fy.push_back(rb.range_error.robust_sigma);
      fw.push_back(rb.range_error.count);
    }
    rep.range_bins.push_back(rb);
  }
  if (!fx.empty() && rep.bearing_error.count >= options.min_bin_count) {
    auto [a, b] = FitNonNegativeLine(fx, fy, fw);
    // The map format needs sigma_r0 > 0.
    rep.sigma_r0 = std::max(a, 1e-3);
    rep.sigma_r_per_m = b;
    rep.sigma_omega = std::max(rep.bearing_error.robust_sigma, 1e-4);
    rep.noise_fitted = true;
  }

  // Detection probability.
  for (const auto& db : det_bins)
    if (db.in_view > 0) rep.detection_bins.push_back(db);
  if (rep.in_view > 0) {
    std::vector<double> near(trial_u.size()), w(trial_u.size(), 1.0);
    for (size_t i = 0; i < trial_u.size(); ++i) near[i] = 1 - trial_u[i];
    auto [pn, pf] = FitPair(near, trial_u, trial_y, w);
    rep.p_detect_near = std::min(pn, 1.0);
    rep.p_detect_far = std::min(pf, 1.0);
    rep.detection_fitted = true;
  }
  rep.false_positive_rate = static_cast<double>(rep.false_positives) / rep.frames_with_truth;
  rep.unknown_label_rate = static_cast<double>(rep.unknown_labels) / rep.frames_with_truth;

  // Odometry (localize/motion_model.h's decomposition and variances).
  OdometryCalibration& od = rep.odometry;
  std::vector<double> u_rot, v_rot, e2_rot, u_tr, v_tr, e2_tr, e_rot, e_tr;
  double rot_num = 0, rot_den = 0, tr_num = 0, tr_den = 0;
  for (const auto& frames : logs) {
    for (size_t k = 1; k < frames.size(); ++k) {
      const log::Frame& prev = frames[k - 1];
      const log::Frame& cur = frames[k];
      if (!prev.truth || !cur.truth || cur.odom.kind == log::Odometry::Kind::kNone) continue;
      Pose2 cmd = cur.odom.AsIncrement();
      Pose2 real = RelativePose(*prev.truth, *cur.truth);
      localize::OdometryStep step = localize::MakeOdometryStep(cmd, {});
      // The rotation sizes the motion model's noise grows with.
      double r1 = step.rot1_size, r2 = step.rot2_size;
      double R = r1 * r1 + r2 * r2, T = step.trans * step.trans;
      double eth = AngleDiff(real.theta, cmd.theta);
      double real_trans = std::hypot(real.x, real.y);
      double etr = real_trans - step.trans;
      u_rot.push_back(R);
      v_rot.push_back(2 * T);
      e2_rot.push_back(eth * eth);
      u_tr.push_back(T);
      v_tr.push_back(R);
      e2_tr.push_back(etr * etr);
      e_rot.push_back(eth);
      e_tr.push_back(etr);
      rot_num += cmd.theta * (cmd.theta + eth);
      rot_den += cmd.theta * cmd.theta;
      tr_num += step.trans * real_trans;
      tr_den += T;
      od.total_commanded_rotation += std::abs(cmd.theta);
      od.total_commanded_translation += step.trans;
    }
  }
  od.steps = static_cast<int>(e_rot.size());
  if (od.steps >= options.min_bin_count && (rot_den > 0 || tr_den > 0)) {
    std::tie(od.alpha1, od.alpha2) = FitVariance(u_rot, v_rot, e2_rot);
    std::tie(od.alpha3, od.alpha4) = FitVariance(u_tr, v_tr, e2_tr);
    od.rotation_gain = rot_den > 0 ? rot_num / rot_den : 1;
    od.translation_gain = tr_den > 0 ? tr_num / tr_den : 1;
    od.rotation_error = ComputeErrorStats(e_rot);
    od.translation_error = ComputeErrorStats(e_tr);
    rep.odometry_fitted = true;
  }
  return rep;
}

}  // namespace semloc::calibrate
