#include "localize/runner.h"

#include <ostream>

#include "common/error.h"
#include "localize/frame_step.h"

namespace semloc::localize {
namespace {

std::string EdgeName(const map::Map& map, int edge) {
  if (edge < 0) return "";
  return map.nodes[map.edges[edge].from].id + "-" + map.nodes[map.edges[edge].to].id;
}

}  // namespace

InitMode ParseInitMode(const std::string& name) {
  if (name == "global") return InitMode::kGlobal;
  if (name == "truth") return InitMode::kTruth;
  ThrowInput("unknown --init '" + name + "': use global or truth");
}

RunMetrics RunLocalization(const map::Map& map, const std::vector<log::Frame>& frames,
                           const std::string& source, const RunOptions& options,
                           filter::DetectionFilter* detection_filter, std::ostream* trajectory_csv,
                           const ProgressFn& progress) {
  RunMetrics metrics;
  if (map.landmarks.empty()) ThrowInput(map.source_path + ": the map has no landmarks");
  std::unique_ptr<MeasurementModel> model =
      MakeMeasurementModel(options.model, map, options.measurement);
  ParticleFilter pf(map, options.filter);
  if (options.init == InitMode::kTruth) {
    const log::Frame* first = nullptr;
    for (const log::Frame& f : frames)
      if (f.truth) {
        first = &f;
        break;
      }
    if (!first)
      ThrowInput(source + ": --init truth needs a frame with \"truth\"; the log has none");
    pf.InitAround(*first->truth, options.init_sigma_xy, options.init_sigma_theta);
  } else {
    pf.InitGlobal();
  }
  if (trajectory_csv) {
    *trajectory_csv << "t,x,y,theta,node,edge,rho,theta_edge,entropy,n_particles,truth_x,truth_y,"
                       "truth_theta,error\n";
    trajectory_csv->precision(15);
  }
  std::vector<FrameRecord> records;
  records.reserve(frames.size());
  for (size_t fi = 0; fi < frames.size(); ++fi) {
    const log::Frame& frame = frames[fi];
    metrics.detections_in += static_cast<int>(frame.detections.size());
    FrameOutcome step;
    try {
      step = StepFrame(map, frame, detection_filter, *model, pf);
    } catch (const Error& e) {
      // A frame the filter refuses (an impossible odometry increment): name
      // the log line, as the log reader does for malformed frames.
      if (e.kind() != Error::Kind::kInput) throw;
      ThrowInput(source + (frame.line > 0 ? ":" + std::to_string(frame.line) : "") + ": " +
                 e.what());
    }
    metrics.detections_rejected += static_cast<int>(step.filtered.rejected.size());
    metrics.detections_unmatched += step.unmatched();
    const Estimate& est = step.estimate;
    const EstimateLocation& loc = step.location;

    FrameRecord rec;
    rec.t = frame.t;
    rec.update_ms = step.update_ms;
    if (frame.truth) {
      rec.has_truth = true;
      rec.error = (est.pose.position() - frame.truth->position()).Norm();
      rec.node_correct =
          loc.nearest_node >= 0 && loc.nearest_node == map.NearestNode(frame.truth->position());
    }
    records.push_back(rec);
    if (trajectory_csv) {
      std::ostream& o = *trajectory_csv;
      o << frame.t << ',' << est.pose.x << ',' << est.pose.y << ',' << est.pose.theta << ','
        << (loc.nearest_node >= 0 ? map.nodes[loc.nearest_node].id : "") << ','
        << EdgeName(map, loc.topo.edge) << ',' << loc.topo.rho << ',' << loc.theta_edge << ','
        << pf.Entropy() << ',' << pf.particles().size() << ',';
      if (frame.truth)
        o << frame.truth->x << ',' << frame.truth->y << ',' << frame.truth->theta << ','
          << rec.error;
      else
        o << ",,,";
      o << '\n';
    }
    if (progress) progress(FrameProgress{fi + 1, frames.size(), frame, pf, est});
  }
  ComputeMetrics(records, metrics);
  metrics.final_particles = static_cast<int>(pf.particles().size());
  return metrics;
}

RunMetrics RunLocalizationFile(const map::Map& map, const std::string& log_path,
                               const RunOptions& options, filter::DetectionFilter* detection_filter,
                               std::ostream* trajectory_csv, const ProgressFn& progress) {
  std::vector<log::Frame> frames = log::ReadDetectionLog(log_path);
  return RunLocalization(map, frames, log_path, options, detection_filter, trajectory_csv,
                         progress);
}

}  // namespace semloc::localize
