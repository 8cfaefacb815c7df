// Run metrics against ground truth, with exactly the names of DESIGN.md
// ("Localizer"): ate_rmse_m, converged, time_to_converge_s,
// ate_rmse_converged_m, node_accuracy, frames, detections_in,
// detections_rejected, mean_update_ms, p99_update_ms; plus
// detections_unmatched (labels naming no class of the map), frames_with_truth
// and final_particles.
//
// Convergence: the first frame f (with truth) such that every frame with
// truth in [t_f, t_f + 10 s] has position error < 1.0 m, and the log reaches
// t_f + 10 s. time_to_converge_s = t_f - t_first_frame;
// ate_rmse_converged_m is the RMSE over the frames from f on. When the run
// never converges both are null in the JSON; when no frame has truth,
// ate_rmse_m and node_accuracy are null too.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace semloc::localize {

struct FrameRecord {
  double t = 0;
  bool has_truth = false;
  double error = 0;           // metres, when has_truth
  bool node_correct = false;  // estimate's nearest node == truth's
  double update_ms = 0;
};

struct ConvergenceCriterion {
  double error_m = 1.0;
  double hold_s = 10.0;
};

struct RunMetrics {
  std::optional<double> ate_rmse_m;  // unset when no frame has truth
  bool converged = false;
  std::optional<double> time_to_converge_s;
  std::optional<double> ate_rmse_converged_m;
  std::optional<double> node_accuracy;  // unset when no frame has truth
  int frames = 0, frames_with_truth = 0;
  int detections_in = 0, detections_rejected = 0, detections_unmatched = 0;
  double mean_update_ms = 0, p99_update_ms = 0;
  int final_particles = 0;

  nlohmann::json ToJson() const;
};

// Fills the truth- and timing-derived fields of `metrics` from the records
// (the counters are the caller's).
void ComputeMetrics(const std::vector<FrameRecord>& records, RunMetrics& metrics,
                    ConvergenceCriterion criterion = {});

}  // namespace semloc::localize
