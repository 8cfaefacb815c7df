// DetectionFilter: the false-positive filter between the detector and the
// localizer (paper II.A; DESIGN "Data flow"). Given one frame it splits the
// detections into accepted ones and rejected ones with a human-readable
// reason each. Rejected detections never reach the localizer.
//
// The production implementation evaluates the plausibility rules
// (rules/plausibility.dl) frame-scoped on the rule engine; see
// filter/plausibility_filter.h.
#pragma once

#include <string>
#include <vector>

#include "log/detection_log.h"

namespace semloc::filter {

struct Rejection {
  std::string detection_id;
  std::string reason;  // e.g. "floating: z 3.10 m outside mounting range 1.2..2.0 m"
};

struct FilterResult {
  std::vector<log::Detection> accepted;  // in the frame's order, unchanged
  std::vector<Rejection> rejected;
};

class DetectionFilter {
 public:
  virtual ~DetectionFilter() = default;
  virtual FilterResult Filter(const log::Frame& frame) = 0;
};

}  // namespace semloc::filter
