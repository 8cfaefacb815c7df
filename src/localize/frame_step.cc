#include "localize/frame_step.h"

#include <chrono>

namespace semloc::localize {

EstimateLocation LocateEstimate(const map::Map& map, const Pose2& pose) {
  EstimateLocation loc;
  loc.topo = ProjectToGraph(map, pose);
  loc.nearest_node = map.nodes.empty() ? -1 : map.NearestNode(pose.position());
  loc.theta_edge =
      loc.topo.edge >= 0 ? AngleDiff(pose.theta, EdgeDirection(map, loc.topo.edge)) : pose.theta;
  return loc;
}

FrameOutcome StepFrame(const map::Map& map, const log::Frame& frame,
                       filter::DetectionFilter* detection_filter, MeasurementModel& model,
                       ParticleFilter& filter) {
  FrameOutcome out;
  if (detection_filter) {
    out.filtered = detection_filter->Filter(frame);
  } else {
    out.filtered.accepted = frame.detections;
  }
  const auto start = std::chrono::steady_clock::now();
  filter.Predict(frame.odom.AsIncrement());
  out.matched = model.BeginFrame(out.filtered.accepted);
  out.update = filter.Update(model);
  const auto stop = std::chrono::steady_clock::now();
  out.update_ms = std::chrono::duration<double, std::milli>(stop - start).count();
  out.estimate = filter.ComputeEstimate();
  out.location = LocateEstimate(map, out.estimate.pose);
  return out;
}

}  // namespace semloc::localize
