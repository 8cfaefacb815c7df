// LocalizerSession: one robot's localizer kept between requests (the
// service's POST /frames, GET /belief, POST /plan, POST /reset). Step() is
// localize::StepFrame (localize/frame_step.h), the same per-frame step as the
// batch runner: the detection filter splits the frame's detections, only
// accepted ones go on; the odometry predicts; the measurement model weights
// (eq 13) and the filter resamples when the ESS is low; then the estimate
// and its topological location [node, edge, rho, theta] (section II.B).
//
// Frames need not arrive in time order (several clients may post): `t` is
// informative and the belief's t is the last frame's. Deterministic for a
// given sequence of calls (the filter's own seeded generator). Not
// thread-safe: the service serializes frames.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "filter/detection_filter.h"
#include "localize/belief_file.h"
#include "localize/frame_step.h"
#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "localize/runner.h"
#include "localize/topology.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::service {

class LocalizerSession {
 public:
  // `detection_filter` may be null (no filtering). The map must outlive the
  // session. Starts with a global initialisation.
  LocalizerSession(const map::Map& map, localize::RunOptions options,
                   std::unique_ptr<filter::DetectionFilter> detection_filter);

  void InitGlobal();
  void InitAround(const Pose2& pose, double sigma_xy, double sigma_theta);

  localize::FrameOutcome Step(const log::Frame& frame);

  // The particle set as a belief file (localize/belief_file.h).
  localize::BeliefFile Belief() const;
  // {"t", "frames", "particles", "entropy", "estimate": {x, y, theta},
  //  "location": {node, edge, rho, theta_edge}, "hypotheses": [...]}
  nlohmann::json Summary() const;
  // The same from the outcome of the Step() just taken (its estimate, not
  // computed twice). `last` must be the latest step's outcome.
  nlohmann::json Summary(const localize::FrameOutcome& last) const;
  double t() const { return t_; }

  const localize::ParticleFilter& filter() const { return pf_; }
  size_t frames() const { return frames_; }

 private:
  const map::Map& map_;
  localize::RunOptions options_;
  std::unique_ptr<filter::DetectionFilter> detection_filter_;
  nlohmann::json SummaryOf(const localize::Estimate& estimate,
                           const localize::EstimateLocation& location) const;

  std::unique_ptr<localize::MeasurementModel> model_;
  localize::ParticleFilter pf_;
  size_t frames_ = 0;
  double t_ = 0;
};

// The JSON of one step's detections: {"accepted": [ids], "rejected":
// [{"id", "reason"}], "unmatched": n, "resampled": bool}.
nlohmann::json FrameStepJson(const localize::FrameOutcome& step);

}  // namespace semloc::service
