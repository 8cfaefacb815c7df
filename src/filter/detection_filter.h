// DetectionFilter: the false-positive filter between the detector and the
// localizer (paper II.A; DESIGN "Data flow"). Given one frame it splits the
// detections into accepted ones and rejected ones with a human-readable
// reason each. Rejected detections never reach the localizer.
//
// The production implementation evaluates the plausibility rules
// (rules/plausibility.dl) frame-scoped on the rule engine; see
// filter/plausibility_filter.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "log/detection_log.h"

namespace semloc::filter {

struct Rejection {
  std::string detection_id;
  // e.g. "floating: z 3.10 m outside mounting range 1.2..2.0 m"; several
  // reasons of one detection are joined by "; " (PlausibilityFilter sorts them).
  std::string reason;
};

struct FilterResult {
  std::vector<log::Detection> accepted;  // in the frame's order, unchanged
  std::vector<Rejection> rejected;
};

class DetectionFilter {
 public:
  virtual ~DetectionFilter() = default;
  virtual FilterResult Filter(const log::Frame& frame) = 0;
  // The same with the robot pose the caller believes for this frame (e.g. a
  // confident localizer estimate), which enables checks that need a pose
  // (inside / behind a wall). nullopt: no pose. A filter without
  // pose-dependent checks ignores it.
  virtual FilterResult FilterWithPose(const log::Frame& frame, const std::optional<Pose2>& pose) {
    (void)pose;
    return Filter(frame);
  }
};

}  // namespace semloc::filter
