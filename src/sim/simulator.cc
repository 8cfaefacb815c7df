#include "sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "common/error.h"

namespace semloc::sim {
namespace {

constexpr double kPathSample = 0.1;  // metres between collision checks

void CheckProbability(double p, const char* name) {
  if (!(p >= 0 && p <= 1))
    ThrowInput(std::string("simulator: ") + name + " must be a probability in [0, 1]");
}
void CheckNonNegative(double v, const char* name) {
  if (!(v >= 0) || !std::isfinite(v))
    ThrowInput(std::string("simulator: ") + name + " must be a finite number >= 0");
}

}  // namespace

SimulatorOptions SimulatorOptions::NoiseFree() {
  SimulatorOptions o;
  o.odometry = {0, 0, 0, 0};
  o.p_detect_near = o.p_detect_far = 1.0;
  o.range_noise_scale = o.bearing_noise_scale = 0;
  o.sigma_z = 0;
  o.p_misclass = 0;
  o.false_positive_rate = 0;
  o.p_implausible = 0;
  o.score_min = o.score_max = 1.0;
  return o;
}

const char* ImplausibleKindName(ImplausibleKind kind) {
  switch (kind) {
    case ImplausibleKind::kUnknownClass:
      return "unknown_class";
    case ImplausibleKind::kMovingThing:
      return "moving_thing";
    case ImplausibleKind::kFloating:
      return "floating";
    case ImplausibleKind::kOutsideFov:
      return "outside_fov";
    case ImplausibleKind::kBeyondRange:
      return "beyond_range";
    case ImplausibleKind::kImpossibleSize:
      return "impossible_size";
  }
  return "?";
}

Simulator::Simulator(const map::Map& map, SimulatorOptions options, uint64_t seed)
    : map_(map), options_(options), sensor_(map.camera), rng_(seed) {
  if (options_.p_detect_near) CheckProbability(*options_.p_detect_near, "p_detect_near");
  if (options_.p_detect_far) CheckProbability(*options_.p_detect_far, "p_detect_far");
  bool map_knows = map.camera.KnowsDetectionProbability();
  sensor_.p_detect_near =
      options_.p_detect_near.value_or(map_knows ? map.camera.p_detect_near : kDefaultPDetectNear);
  sensor_.p_detect_far =
      options_.p_detect_far.value_or(map_knows ? map.camera.p_detect_far : kDefaultPDetectFar);
  CheckProbability(options_.p_misclass, "p_misclass");
  CheckProbability(options_.p_implausible, "p_implausible");
  CheckProbability(options_.score_min, "score_min");
  CheckProbability(options_.score_max, "score_max");
  if (options_.score_min > options_.score_max)
    ThrowInput("simulator: score_min must not exceed score_max");
  CheckNonNegative(options_.false_positive_rate, "false_positive_rate");
  if (options_.false_positive_rate > kMaxFalsePositiveRate)
    ThrowInput("simulator: false_positive_rate must be at most " +
               std::to_string(static_cast<int>(kMaxFalsePositiveRate)) + " a frame");
  CheckNonNegative(options_.range_noise_scale, "range_noise_scale");
  CheckNonNegative(options_.bearing_noise_scale, "bearing_noise_scale");
  CheckNonNegative(options_.sigma_z, "sigma_z");
  CheckNonNegative(options_.dt, "dt");
  if (map_.landmarks.empty()) ThrowInput("simulator: the map has no landmarks");
  // One entry per class: the first landmark's height and size stand for the
  // class (false positives of a class look like its landmarks).
  std::map<std::string, int> first;
  for (int i = 0; i < static_cast<int>(map_.landmarks.size()); ++i)
    first.emplace(map_.landmarks[i].cls, i);
  for (const auto& [cls, i] : first) {
    classes_.push_back(cls);
    class_z_.push_back(map_.landmarks[i].z);
    class_height_.push_back(map_.landmarks[i].height > 0 ? map_.landmarks[i].height : 0.3);
  }
  pose_ = {map_.min.x, map_.min.y, 0};
}

void Simulator::Reset(const Pose2& pose) { pose_ = {pose.x, pose.y, NormalizeAngle(pose.theta)}; }

Pose2 Simulator::RandomStart() {
  Vec2 p = map_.SampleFreeSpace(rng_);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  return {p.x, p.y, heading(rng_)};
}

double Simulator::Score() {
  if (options_.score_min == options_.score_max) return options_.score_min;
  return std::uniform_real_distribution<double>(options_.score_min, options_.score_max)(rng_);
}

log::Detection Simulator::NewDetection(const std::string& label, double range, double bearing) {
  log::Detection d;
  d.id = "d" + std::to_string(next_id_++);
  d.label = label;
  d.score = Score();
  d.range = std::max(0.0, range);
  d.bearing = NormalizeAngle(bearing);
  return d;
}

void Simulator::AddLandmarkDetections(log::Frame& frame) {
  const map::SymbolDefinitions& sym = map_.symbols;
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int i : map_.VisibleLandmarks(pose_)) {
    const map::Landmark& l = map_.landmarks[i];
    Vec2 target{l.x, l.y};
    double r = (target - pose_.position()).Norm();
    if (uniform(rng_) >= sensor_.DetectionProbability(r)) continue;
    std::string label = l.cls;
    if (options_.p_misclass > 0 && classes_.size() > 1 && uniform(rng_) < options_.p_misclass) {
      // Another class of the map, uniformly.
      int k = std::uniform_int_distribution<int>(0, static_cast<int>(classes_.size()) - 2)(rng_);
      auto own = std::find(classes_.begin(), classes_.end(), l.cls) - classes_.begin();
      if (k >= own) ++k;
      label = classes_[k];
      ++misclassified_;
    }
    // Eqs 6-7's noise: sigma_r grows with range, sigma_omega is constant.
    double sigma_r = options_.range_noise_scale * (sym.sigma_r0 + sym.sigma_r_per_m * r);
    double sigma_w = options_.bearing_noise_scale * sym.sigma_omega;
    double range = r + (sigma_r > 0 ? sigma_r * unit(rng_) : 0.0);
    double bearing = BearingTo(pose_, target) + (sigma_w > 0 ? sigma_w * unit(rng_) : 0.0);
    log::Detection d = NewDetection(label, range, bearing);
    d.z = l.z + (options_.sigma_z > 0 ? options_.sigma_z * unit(rng_) : 0.0);
    frame.detections.push_back(std::move(d));
    ++true_detections_;
  }
}

void Simulator::AddFalsePositives(log::Frame& frame) {
  if (options_.false_positive_rate <= 0) return;
  const map::Camera& cam = map_.camera;
  int n = std::poisson_distribution<int>(options_.false_positive_rate)(rng_);
  std::uniform_int_distribution<int> cls(0, static_cast<int>(classes_.size()) - 1);
  std::uniform_real_distribution<double> range(cam.min_range, cam.max_range);
  std::uniform_real_distribution<double> bearing(-cam.fov / 2, cam.fov / 2);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < n; ++k) {
    int c = cls(rng_);
    double r = range(rng_);
    double b = bearing(rng_);
    log::Detection d = NewDetection(classes_[c], r, b);
    d.z = class_z_[c] + options_.sigma_z * unit(rng_);
    frame.detections.push_back(std::move(d));
    ++false_positives_;
  }
}

void Simulator::AddImplausible(log::Frame& frame) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  if (options_.p_implausible <= 0 || uniform(rng_) >= options_.p_implausible) return;
  const map::Camera& cam = map_.camera;
  auto kind = static_cast<ImplausibleKind>(
      std::uniform_int_distribution<int>(0, kImplausibleKinds - 1)(rng_));
  int c = std::uniform_int_distribution<int>(0, static_cast<int>(classes_.size()) - 1)(rng_);
  double r = cam.min_range + uniform(rng_) * (cam.max_range - cam.min_range);
  double b = (uniform(rng_) - 0.5) * cam.fov;
  std::string label = classes_[c];
  double z = class_z_[c];
  std::optional<double> height_px;
  switch (kind) {
    case ImplausibleKind::kUnknownClass:
      label = "unidentified_object";  // no class of the ontology
      break;
    case ImplausibleKind::kMovingThing:
      label = "robot";  // a moving thing of the ontology, never a landmark
      break;
    case ImplausibleKind::kFloating:
      // Below the floor or above the ceiling: outside every class's range.
      z = uniform(rng_) < 0.5 ? -0.5 - uniform(rng_) : 4.0 + 2 * uniform(rng_);
      break;
    case ImplausibleKind::kOutsideFov:
      b = (uniform(rng_) < 0.5 ? -1 : 1) * (cam.fov / 2 + 0.3 + 0.5 * uniform(rng_));
      break;
    case ImplausibleKind::kBeyondRange:
      r = cam.max_range * 1.5 + 1.0 + 2.0 * uniform(rng_);
      break;
    case ImplausibleKind::kImpossibleSize:
      // The image height of an object five times the class's height.
      height_px = cam.fy * 5.0 * class_height_[c] / std::max(r, 1e-3);
      break;
  }
  log::Detection d = NewDetection(label, r, b);
  d.z = z;
  d.height_px = height_px;
  frame.detections.push_back(std::move(d));
  ++implausible_;
}

log::Frame Simulator::Observe(const log::Odometry& odom) {
  log::Frame frame;
  if (started_) t_ += options_.dt;
  started_ = true;
  frame.t = t_;
  frame.odom = odom;
  AddLandmarkDetections(frame);
  AddFalsePositives(frame);
  AddImplausible(frame);
  // The camera reports detections in no particular order; keep the landmark
  // order out of the log by sorting on bearing (left to right).
  std::stable_sort(
      frame.detections.begin(), frame.detections.end(),
      [](const log::Detection& a, const log::Detection& b) { return a.bearing > b.bearing; });
  frame.truth = pose_;
  return frame;
}

StepResult Simulator::Execute(const plan::Action& action) {
  Pose2 command;  // robot-frame increment the robot is told to make
  // A forward move along the corridor turns onto its axis first (plan/actions.h).
  double align = 0;
  if (action.kind == plan::Action::Kind::kTurn) {
    command.theta = NormalizeAngle(action.sector * std::numbers::pi / 4);
  } else {
    align = AngleDiff(plan::ForwardHeading(map_, pose_, action.along_corridor), pose_.theta);
    const double length = action.steps * map_.step_length;
    command = {length * std::cos(align), length * std::sin(align), align};
  }
  Pose2 actual = localize::SampleOdometry(pose_, command, options_.odometry, rng_);
  StepResult result;
  double fraction = 1.0;
  Vec2 start = pose_.position(), end = actual.position();
  double length = (end - start).Norm();
  Vec2 reached = start;
  if (length > 0) {
    int samples = std::max(1, static_cast<int>(std::ceil(length / kPathSample)));
    for (int k = 1; k <= samples; ++k) {
      Vec2 p = start + (end - start) * (static_cast<double>(k) / samples);
      if (!map_.InFreeSpace(p) || !map_.LineOfSight(reached, p)) {
        result.blocked = true;
        break;
      }
      reached = p;
    }
    fraction = (reached - start).Norm() / length;
  }
  // A turn's small translation noise may hit a wall; the turn still happens.
  if (action.kind == plan::Action::Kind::kTurn) result.blocked = false;
  double dtheta = AngleDiff(actual.theta, pose_.theta);
  // A blocked move turns only as much as it drove, after the turn onto the
  // corridor, which it made before driving.
  if (action.kind == plan::Action::Kind::kForward) dtheta = align + (dtheta - align) * fraction;
  pose_ = {reached.x, reached.y, NormalizeAngle(pose_.theta + dtheta)};
  log::Odometry odom;
  odom.kind = log::Odometry::Kind::kIncrement;
  odom.dx = command.x * fraction;
  odom.dy = command.y * fraction;
  odom.dtheta = command.theta;
  result.frame = Observe(odom);
  return result;
}

}  // namespace semloc::sim
