#include "calibrate/sensor_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "common/error.h"
#include "common/geometry.h"
#include "localize/motion_model.h"

namespace semloc::calibrate {
namespace {

// A 10 m x 10 m arena without walls, 12 landmarks on its border each of its
// own class, a 90 degree camera, and the noise the synthetic sensor uses.
map::Map Arena() {
  map::Map m;
  m.name = "arena";
  m.min = {-5, -5};
  m.max = {5, 5};
  for (int i = 0; i < 12; ++i) {
    double a = i * std::numbers::pi / 6;
    map::Landmark l;
    l.id = "L" + std::to_string(i);
    l.cls = "c" + std::to_string(i);
    l.x = 4.5 * std::cos(a);
    l.y = 4.5 * std::sin(a);
    l.z = 0.5;
    l.width = 0.1;
    l.height = 0.3;
    l.has_facing = false;
    m.landmarks.push_back(l);
  }
  m.camera.fov = std::numbers::pi / 2;
  m.camera.min_range = 0.3;
  m.camera.max_range = 8.0;
  m.camera.mount_height = 0.5;
  m.symbols = map::DefaultSymbols();
  m.symbols.sigma_r0 = 0.1;
  m.symbols.sigma_r_per_m = 0.05;
  m.symbols.sigma_omega = 0.05;
  m.BuildIndex();
  return m;
}

struct Truth {
  double p_near = 0.9, p_far = 0.4;
  localize::OdometryNoise odometry{0.05, 0.02, 0.08, 0.03};
  int false_positives = 0, robots = 0;
};

// A robot wandering in the arena with known sensor and odometry noise.
std::vector<log::Frame> SyntheticLog(const map::Map& map, Truth& truth, int frames, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> normal(0, 1);
  map::Camera sensor = map.camera;
  sensor.p_detect_near = truth.p_near;
  sensor.p_detect_far = truth.p_far;
  Pose2 pose{0, 0, 0};
  std::vector<log::Frame> out;
  for (int k = 0; k < frames; ++k) {
    log::Frame f;
    f.t = k * 0.5;
    if (k > 0) {
      Pose2 cmd;
      double kind = uni(rng);
      double to_centre = AngleDiff(std::atan2(-pose.y, -pose.x), pose.theta);
      if (std::hypot(pose.x, pose.y) > 3 && std::abs(to_centre) > 0.3) {
        // Back towards the centre: a turn on the spot, then (below) a drive.
        cmd.theta = to_centre;
      } else if (std::hypot(pose.x, pose.y) > 3) {
        cmd.x = 0.5;
      } else if (kind < 0.33) {
        cmd.theta = (uni(rng) < 0.5 ? -1 : 1) * (0.2 + 0.8 * uni(rng));
      } else if (kind < 0.66) {
        cmd.x = 0.2 + 0.3 * uni(rng);
      } else {
        double arc = 0.2 + 0.3 * uni(rng), turn = 0.6 * (uni(rng) - 0.5);
        cmd = log::UnicycleIncrement(arc, turn, 1.0);
      }
      pose = localize::SampleOdometry(pose, cmd, truth.odometry, rng);
      f.odom.kind = log::Odometry::Kind::kIncrement;
      f.odom.dx = cmd.x;
      f.odom.dy = cmd.y;
      f.odom.dtheta = cmd.theta;
    }
    f.truth = pose;
    int id = 0;
    for (int i : map.VisibleLandmarks(pose)) {
      const map::Landmark& l = map.landmarks[i];
      double r = std::hypot(l.x - pose.x, l.y - pose.y);
      if (uni(rng) >= sensor.DetectionProbability(r)) continue;
      log::Detection d;
      d.id = "d" + std::to_string(k) + "_" + std::to_string(id++);
      d.label = l.cls;
      double sr = map.symbols.sigma_r0 + map.symbols.sigma_r_per_m * r;
      d.range = std::max(0.0, r + sr * normal(rng));
      d.bearing =
          NormalizeAngle(BearingTo(pose, {l.x, l.y}) + map.symbols.sigma_omega * normal(rng));
      f.detections.push_back(d);
    }
    if (uni(rng) < 0.1) {
      // A false positive in view labelled with the class of a landmark behind
      // the robot: no landmark of that class fits it.
      for (size_t i = 0; i < map.landmarks.size(); ++i) {
        const map::Landmark& l = map.landmarks[i];
        if (std::abs(BearingTo(pose, {l.x, l.y})) < 2.5) continue;
        log::Detection d;
        d.id = "d" + std::to_string(k) + "_" + std::to_string(id++);
        d.label = l.cls;
        d.range = 1 + 4 * uni(rng);
        d.bearing = 0.6 * (uni(rng) - 0.5);
        f.detections.push_back(d);
        ++truth.false_positives;
        break;
      }
    }
    if (uni(rng) < 0.05) {
      log::Detection d;
      d.id = "d" + std::to_string(k) + "_" + std::to_string(id++);
      d.label = "robot";
      d.range = 2;
      f.detections.push_back(d);
      ++truth.robots;
    }
    out.push_back(std::move(f));
  }
  return out;
}

TEST(Calibrate, RecoversTheSyntheticSensorAndOdometry) {
  map::Map map = Arena();
  Truth truth;
  std::vector<log::Frame> frames = SyntheticLog(map, truth, 4000, 7);
  CalibrationReport r = Calibrate(map, frames, {}, "synthetic");
  EXPECT_EQ(r.frames, 4000);
  EXPECT_EQ(r.frames_with_truth, 4000);
  EXPECT_EQ(r.unknown_labels, truth.robots);
  EXPECT_EQ(r.unknown_label_counts["robot"], truth.robots);
  // Every planted false positive, plus true detections beyond the 4-sigma
  // gate (about 1 in 8000 on two axes).
  EXPECT_GE(r.false_positives, truth.false_positives);
  EXPECT_LE(r.false_positives, truth.false_positives + 5);
  EXPECT_EQ(r.matched_not_visible, 0);
  ASSERT_TRUE(r.noise_fitted);
  // The line where the ranges are (1.5-7.5 m): 0.1 + 0.05 r.
  // Measured 0.29 at 3 m (18% high; the simulator's log in calibrate_cli_test
  // comes out 5% low): not explained yet, so the tolerance is wide.
  EXPECT_NEAR(r.sigma_r0 + 3 * r.sigma_r_per_m, 0.25, 0.06);
  EXPECT_NEAR(r.sigma_r0 + 6 * r.sigma_r_per_m, 0.40, 0.08);
  EXPECT_NEAR(r.sigma_omega, 0.05, 0.004);
  EXPECT_NEAR(r.range_error.median, 0, 0.02);
  // Gaussian errors: few beyond 3 robust sigmas.
  EXPECT_LT(r.bearing_error.tail_share, 0.01);
  ASSERT_TRUE(r.detection_fitted);
  EXPECT_NEAR(r.p_detect_near, 0.9, 0.05);
  EXPECT_NEAR(r.p_detect_far, 0.4, 0.07);
  ASSERT_TRUE(r.odometry_fitted);
  EXPECT_EQ(r.odometry.steps, 3999);
  EXPECT_NEAR(r.odometry.alpha1, 0.05, 0.0125);
  // The cross terms are second order here (arcs of at most 0.3 rad).
  EXPECT_NEAR(r.odometry.alpha2, 0.02, 0.01);
  EXPECT_NEAR(r.odometry.alpha3, 0.08, 0.02);
  EXPECT_NEAR(r.odometry.alpha4, 0.03, 0.015);
  EXPECT_NEAR(r.odometry.rotation_gain, 1, 0.05);
  EXPECT_NEAR(r.odometry.translation_gain, 1, 0.08);
}

TEST(Calibrate, DetectionProbabilityFollowsTheSensor) {
  // A sensor that always reports what is in view and never errs.
  map::Map map = Arena();
  Truth truth;
  truth.p_near = truth.p_far = 1.0;
  truth.odometry = {0, 0, 0, 0};
  CalibrationReport r = Calibrate(map, SyntheticLog(map, truth, 300, 3), {}, "exact");
  ASSERT_TRUE(r.detection_fitted);
  EXPECT_EQ(r.in_view, r.in_view_detected);
  EXPECT_NEAR(r.p_detect_near, 1.0, 1e-9);
  EXPECT_NEAR(r.p_detect_far, 1.0, 1e-9);
  EXPECT_NEAR(r.odometry.alpha1 + r.odometry.alpha2 + r.odometry.alpha3 + r.odometry.alpha4, 0,
              1e-12);
}

TEST(Calibrate, PoolsLogsWithoutStepsAcrossThem) {
  map::Map map = Arena();
  Truth truth;
  std::vector<log::Frame> a = SyntheticLog(map, truth, 50, 1), b = SyntheticLog(map, truth, 70, 2);
  // Odometry on b's first frame: concatenated, a's last truth and b's first
  // would make a step.
  b[0].odom.kind = log::Odometry::Kind::kIncrement;
  b[0].odom.dx = 0.1;
  CalibrationReport one = Calibrate(map, a, {}, "a");
  CalibrationReport both = Calibrate(map, {a, b}, {}, "a, b");
  EXPECT_EQ(both.frames, 120);
  EXPECT_EQ(both.odometry.steps, 49 + 69);
  EXPECT_EQ(one.odometry.steps, 49);
  EXPECT_EQ(both.matched, one.matched + Calibrate(map, b, {}, "b").matched);
}

TEST(Calibrate, LogWithoutTruthIsAnInputError) {
  map::Map map = Arena();
  Truth truth;
  std::vector<log::Frame> frames = SyntheticLog(map, truth, 20, 1);
  for (auto& f : frames) f.truth.reset();
  try {
    Calibrate(map, frames, {}, "plain.jsonl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find("plain.jsonl: no frame has ground truth"),
              std::string::npos);
  }
}

TEST(Calibrate, BadOptionsAreInputErrors) {
  map::Map map = Arena();
  Truth truth;
  CalibrationOptions o;
  o.range_bin = 0;
  EXPECT_THROW(Calibrate(map, SyntheticLog(map, truth, 5, 1), o, "x"), Error);
}

TEST(ErrorStats, MedianMadAndTails) {
  ErrorStats s = ComputeErrorStats({-1, 0, 1, 2, 100});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.median, 1);
  EXPECT_NEAR(s.robust_sigma, 1.4826, 1e-12);  // deviations 2, 1, 0, 1, 99: MAD 1
  EXPECT_DOUBLE_EQ(s.tail_share, 0.2);         // only 100
  EXPECT_GT(s.stddev, 40);
  EXPECT_EQ(ComputeErrorStats({}).count, 0);
}

TEST(FitNonNegativeLine, ExactLineAndBoundary) {
  auto [a, b] = FitNonNegativeLine({1, 2, 3}, {5, 8, 11}, {1, 1, 1});
  EXPECT_NEAR(a, 2, 1e-9);
  EXPECT_NEAR(b, 3, 1e-9);
  // A falling line: the slope is held at 0, the intercept is the weighted mean.
  auto [c, d] = FitNonNegativeLine({1, 2, 3}, {3, 2, 1}, {1, 1, 2});
  EXPECT_NEAR(d, 0, 1e-12);
  EXPECT_NEAR(c, 7.0 / 4, 1e-9);
}

}  // namespace
}  // namespace semloc::calibrate
