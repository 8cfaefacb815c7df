// Simulator: a robot on a map (map/map.h) that executes the planner's actions
// (plan/actions.h) with odometry noise and reports what its camera sees as
// detection-log frames (log/detection_log.h) with ground truth, so that the
// localizer, the filter and `semloc localize` can run on them.
//
// World physics: a turn rotates in place by sector * pi/4; a forward move
// drives step_length * k along the heading. The true motion is the commanded
// one perturbed by the odometry model of localize/motion_model.h with
// SimulatorOptions::odometry; the robot stops at the last free point
// (sampled every 0.1 m) before leaving the map's free space or crossing a
// wall, and is then `blocked`. The frame's odometry is the commanded
// increment scaled by the fraction of the move the wheels made before
// stopping: what the robot believes it did.
//
// Sensor, per landmark Map::Visible from the true pose:
//  - detected with probability falling linearly with range, from
//    p_detect_near at min_range to p_detect_far at max_range
//    (map::Camera::DetectionProbability). Each of the two is taken from
//    SimulatorOptions when set there, else from the map's camera when the map
//    knows it (KnowsDetectionProbability), else 0.95 / 0.6 — so that on a map
//    that states its camera's p_detect, the simulated sensor and the
//    localizer's negative information agree by construction;
//  - range and bearing with the map's symbol noise (the noise eqs 6-7 assume):
//    sigma_r = sigma_r0 + sigma_r_per_m * r, sigma_omega; height z with
//    sigma_z; score uniform in [score_min, score_max];
//  - misclassified (the label of another class of the map) with p_misclass;
// plus false positives: Poisson(false_positive_rate) per frame of map classes
// at random ranges and bearings in the field of view (plausible, so only the
// localizer's outlier floor copes), and with p_implausible per frame one
// implausible detection of a kind rules/plausibility.dl rejects: a label that
// is no ontology class, a moving thing ("robot"), a height below the floor or
// above the ceiling, a bearing outside the field of view, a range beyond the
// camera's, or an apparent size five times the class's.
//
// Noise-free mode (SimulatorOptions::NoiseFree()): every visible landmark is
// detected at its exact range, bearing and height, the motion is exact, and
// nothing else is reported. Deterministic: all randomness comes from the
// simulator's own std::mt19937_64 seeded at construction. Not thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "localize/motion_model.h"
#include "log/detection_log.h"
#include "map/map.h"
#include "plan/actions.h"

namespace semloc::sim {

// Upper bound of SimulatorOptions::false_positive_rate: every false positive
// of a frame goes through the plausibility rules and the filter one by one,
// and a Poisson mean of 1e8 would run for hours (1e300: forever, and beyond
// int, undefined). 100 a frame is far beyond any camera worth localizing with.
inline constexpr double kMaxFalsePositiveRate = 100;

struct SimulatorOptions {
  localize::OdometryNoise odometry{0.05, 0.02, 0.05, 0.02};
  // Unset: the map camera's (when it knows it), else kDefaultPDetect*.
  std::optional<double> p_detect_near, p_detect_far;
  double range_noise_scale = 1.0;    // x the map's sigma_r
  double bearing_noise_scale = 1.0;  // x the map's sigma_omega
  double sigma_z = 0.05;             // metres
  double p_misclass = 0.03;
  double false_positive_rate =
      0.05;                    // mean plausible false positives a frame, <= kMaxFalsePositiveRate
  double p_implausible = 0.1;  // an implausible false positive a frame
  double score_min = 0.7, score_max = 0.95;
  double dt = 1.0;  // seconds between frames

  static SimulatorOptions NoiseFree();
};

inline constexpr double kDefaultPDetectNear = 0.95, kDefaultPDetectFar = 0.6;

// The kinds of implausible false positives (see the header comment).
enum class ImplausibleKind {
  kUnknownClass,
  kMovingThing,
  kFloating,
  kOutsideFov,
  kBeyondRange,
  kImpossibleSize
};
inline constexpr int kImplausibleKinds = 6;
const char* ImplausibleKindName(ImplausibleKind kind);

struct StepResult {
  log::Frame frame;
  bool blocked = false;
};

class Simulator {
 public:
  // Throws Error(kInput) for probabilities outside [0, 1], negative rates or
  // scales, or a map without landmarks.
  Simulator(const map::Map& map, SimulatorOptions options, uint64_t seed);

  // Places the robot (no frame is produced).
  void Reset(const Pose2& pose);
  // Draws the noise of what follows from `seed` (a copy of a simulator that
  // should not repeat the original's draws: the oracle policy's samples).
  void Reseed(uint64_t seed) { rng_.seed(seed); }
  // A random start: a point of the free space with a uniform heading.
  Pose2 RandomStart();

  // The frame the camera produces at the current pose, with `odom` as its
  // odometry (kNone for the first frame of a log).
  log::Frame Observe(const log::Odometry& odom = {});
  // Executes `action` (see the header comment) and observes.
  StepResult Execute(const plan::Action& action);

  const Pose2& pose() const { return pose_; }
  const map::Map& map() const { return map_; }
  const SimulatorOptions& options() const { return options_; }
  // The camera the simulator uses: the map's, with the detection
  // probability resolved as in the header comment.
  const map::Camera& sensor() const { return sensor_; }
  // Counts of what was emitted so far (tests, reports).
  int true_detections() const { return true_detections_; }
  int misclassified() const { return misclassified_; }
  int false_positives() const { return false_positives_; }
  int implausible() const { return implausible_; }

 private:
  void AddLandmarkDetections(log::Frame& frame);
  void AddFalsePositives(log::Frame& frame);
  void AddImplausible(log::Frame& frame);
  log::Detection NewDetection(const std::string& label, double range, double bearing);
  double Score();

  const map::Map& map_;
  SimulatorOptions options_;
  map::Camera sensor_;
  std::mt19937_64 rng_;
  Pose2 pose_;
  double t_ = 0;
  bool started_ = false;
  int next_id_ = 1;
  std::vector<std::string> classes_;  // distinct classes of the map, sorted
  std::vector<double> class_z_;       // a mounting height of each class
  std::vector<double> class_height_;  // a physical height of each class
  int true_detections_ = 0, misclassified_ = 0, false_positives_ = 0, implausible_ = 0;
};

}  // namespace semloc::sim
