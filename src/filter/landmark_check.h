// RejectedLandmarks: which of a map's landmarks the plausibility rules would
// reject even when the camera sees them exactly — a check for map authors
// (`semloc map check`). A landmark placed where its class cannot be (a
// doorplate off every wall, a fire plug inside one, a plate at a height
// outside its class's mounting range) passes the map loader, but every true
// detection of it would then be rejected by the filter, and the localizer
// would never use it.
//
// The rules themselves decide (no second geometry path): for each landmark,
// poses of the free space that see it (map::Map::Visible) are searched on
// rings around it, facing it; a frame with one exact detection of it (its
// class, range, bearing, height z, and apparent height in pixels when the map
// gives its physical height) goes through `filter` with that pose. A landmark
// is reported when every viewpoint tried (up to kViewpoints, spread around
// it) is rejected, with the reasons of the nearest one; or when no pose of the
// free space within the camera's range sees it at all.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "filter/plausibility_filter.h"
#include "map/map.h"

namespace semloc::filter {

struct LandmarkRejection {
  std::string landmark_id;
  std::string cls;
  // The nearest viewpoint tried, or none when no pose of the free space sees
  // the landmark (then `reason` is empty).
  std::optional<Pose2> viewpoint;
  std::string reason;  // the filter's reasons, joined by "; "
};

// Viewpoints tried per landmark before it counts as rejected.
inline constexpr int kViewpoints = 4;

// `filter` must have been built on `map`. Landmarks in the map's order.
std::vector<LandmarkRejection> RejectedLandmarks(const map::Map& map, PlausibilityFilter& filter);

// One line for a person: "landmark L3 (doorplate_a): ...".
std::string Describe(const LandmarkRejection& rejection);

}  // namespace semloc::filter
