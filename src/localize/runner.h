// Runner: localizes over one detection log (the batch mode of
// `semloc localize`). Per frame: the detection filter (if any) splits the
// detections and only accepted ones go on (rejections are counted); the
// odometry predicts; the measurement model weights (unmatched labels are
// counted and skipped); the estimate, its topological location and the
// entropy are recorded, with the error against truth when the frame has it.
// Update time = predict + weight + resample, measured with steady_clock.
//
// Trajectory CSV columns: t,x,y,theta,node,edge,rho,theta_edge,entropy,
// n_particles,truth_x,truth_y,truth_theta,error (truth columns empty when the
// frame has no truth; node and edge as map ids, edge "from-to"; theta_edge
// the heading relative to the edge's direction).
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "filter/detection_filter.h"
#include "localize/measurement_model.h"
#include "localize/metrics.h"
#include "localize/particle_filter.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::localize {

enum class InitMode { kGlobal, kTruth };
InitMode ParseInitMode(const std::string& name);  // throws Error(kInput)

struct RunOptions {
  std::string model = "contextual";
  InitMode init = InitMode::kGlobal;
  double init_sigma_xy = 0.3;     // truth init spread, metres
  double init_sigma_theta = 0.1;  // radians
  ParticleFilterOptions filter;
  MeasurementOptions measurement;
};

// What an observer sees after each frame: progress, the frame, the filter
// (particles, entropy) and the estimate just computed. Used for progress
// bars and for pictures of the belief.
struct FrameProgress {
  size_t done = 0, total = 0;
  const log::Frame& frame;
  const ParticleFilter& filter;
  const Estimate& estimate;
};
using ProgressFn = std::function<void(const FrameProgress&)>;

// Runs the filter over `frames`; `source` names the log in errors. Throws
// Error(kInput) for a truth init on a log without truth.
RunMetrics RunLocalization(const map::Map& map, const std::vector<log::Frame>& frames,
                           const std::string& source, const RunOptions& options,
                           filter::DetectionFilter* detection_filter,
                           std::ostream* trajectory_csv = nullptr,
                           const ProgressFn& progress = nullptr);

// Reads the log (file:line errors from the log reader) and runs it.
RunMetrics RunLocalizationFile(const map::Map& map, const std::string& log_path,
                               const RunOptions& options, filter::DetectionFilter* detection_filter,
                               std::ostream* trajectory_csv = nullptr,
                               const ProgressFn& progress = nullptr);

}  // namespace semloc::localize
