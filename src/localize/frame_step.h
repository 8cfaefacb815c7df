// StepFrame: the localizer's work for one frame, the one implementation
// shared by the batch runner (runner.h, `semloc localize`) and the service's
// session (service/localizer_session.h, POST /frames). In order:
//  1. the detection filter (if any) splits the frame's detections; only the
//     accepted ones go on (without a filter every detection is accepted);
//  2. the odometry predicts (eq 11's increment, ParticleFilter::Predict);
//  3. the measurement model takes the accepted detections (labels that name
//     no class of the map are unmatched and skipped) and the filter weights
//     the particles (eq 13) and resamples when the ESS is low;
//  4. the estimate, its topological location [node, edge, rho, theta]
//     (section II.B) and the nearest node are computed.
// update_ms times steps 2-3 only (steady_clock), the figure the runner has
// always reported as "update time".
//
// Deterministic for a given filter state and frame (the particle filter's
// own seeded generator). Not thread-safe: it changes `filter` and `model`.
#pragma once

#include "filter/detection_filter.h"
#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "localize/topology.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::localize {

// Where a pose estimate is on the map.
struct EstimateLocation {
  TopoLocation topo;      // nearest-edge projection (edge -1 on a map without edges)
  int nearest_node = -1;  // Map::NearestNode of the position; -1 on a map without nodes
  // The heading relative to the direction of topo.edge; the world heading
  // when there is no edge.
  double theta_edge = 0;
};

EstimateLocation LocateEstimate(const map::Map& map, const Pose2& pose);

struct FrameOutcome {
  filter::FilterResult filtered;  // all detections accepted when there is no filter
  int matched = 0;                // accepted detections whose label names a class of the map
  UpdateResult update;
  double update_ms = 0;  // predict + weight + resample
  Estimate estimate;     // after the update
  EstimateLocation location;

  int unmatched() const { return static_cast<int>(filtered.accepted.size()) - matched; }
};

// One frame through `detection_filter` (may be null), `model` and `filter`
// (see the header comment). Both must be for `map`.
FrameOutcome StepFrame(const map::Map& map, const log::Frame& frame,
                       filter::DetectionFilter* detection_filter, MeasurementModel& model,
                       ParticleFilter& filter);

}  // namespace semloc::localize
