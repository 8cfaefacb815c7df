#include "filter/landmark_check.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "contextmap/geometry_functors.h"

namespace semloc::filter {
namespace {

// Rings around the landmark every kRingStep metres within the camera's range,
// kDirections directions on each: fine enough to find a viewpoint in a
// corridor a metre wide, few enough that a map of hundreds of landmarks is
// checked in well under a second of geometry.
constexpr double kRingStep = 0.25;
constexpr int kDirections = 24;
// Viewpoints kept for one landmark lie at least this far apart in direction,
// so that a grazing line of sight from one side does not decide alone.
constexpr double kMinSeparation = std::numbers::pi / 6;

struct Viewpoint {
  Pose2 pose;
  double range = 0;
  double direction = 0;  // from the landmark to the viewpoint
};

// Up to kViewpoints poses of the free space that see landmark i, facing it,
// nearest first.
std::vector<Viewpoint> ViewpointsOf(const map::Map& map, int i) {
  const map::Landmark& l = map.landmarks[i];
  const map::Camera& cam = map.camera;
  std::vector<Viewpoint> found;
  double first = std::max(cam.min_range, kRingStep);
  for (double r = first; r <= cam.max_range && static_cast<int>(found.size()) < kViewpoints;
       r += kRingStep) {
    for (int k = 0; k < kDirections && static_cast<int>(found.size()) < kViewpoints; ++k) {
      double a = 2 * std::numbers::pi * k / kDirections;
      Vec2 p{l.x + r * std::cos(a), l.y + r * std::sin(a)};
      if (!map.InFreeSpace(p)) continue;
      Pose2 pose{p.x, p.y, NormalizeAngle(a + std::numbers::pi)};
      if (!map.Visible(pose, i)) continue;
      bool apart = std::all_of(found.begin(), found.end(), [&](const Viewpoint& v) {
        return std::abs(AngleDiff(v.direction, a)) >= kMinSeparation;
      });
      if (apart) found.push_back({pose, r, a});
    }
  }
  return found;
}

// The frame an exact camera at `v` reports of landmark l alone.
log::Frame ExactFrame(const map::Map& map, const map::Landmark& l, const Viewpoint& v) {
  log::Detection d;
  d.id = "d1";
  d.label = l.cls;
  d.score = 1.0;
  d.range = v.range;
  d.bearing = BearingTo(v.pose, Vec2{l.x, l.y});
  d.z = l.z;
  if (l.height > 0) d.height_px = l.height * map.camera.fy / v.range;
  log::Frame frame;
  frame.detections.push_back(std::move(d));
  frame.truth = v.pose;
  return frame;
}

}  // namespace

std::vector<LandmarkRejection> RejectedLandmarks(const map::Map& map, PlausibilityFilter& filter) {
  std::vector<LandmarkRejection> out;
  for (size_t i = 0; i < map.landmarks.size(); ++i) {
    const map::Landmark& l = map.landmarks[i];
    std::vector<Viewpoint> views = ViewpointsOf(map, static_cast<int>(i));
    if (views.empty()) {
      out.push_back({l.id, l.cls, std::nullopt, ""});
      continue;
    }
    std::optional<LandmarkRejection> nearest;
    bool accepted = false;
    for (const Viewpoint& v : views) {
      FilterResult r = filter.FilterWithPose(ExactFrame(map, l, v), v.pose);
      if (r.rejected.empty()) {
        accepted = true;
        break;
      }
      if (!nearest) nearest = LandmarkRejection{l.id, l.cls, v.pose, r.rejected.front().reason};
    }
    if (!accepted) out.push_back(*nearest);
  }
  return out;
}

std::string Describe(const LandmarkRejection& r) {
  std::string head = "landmark " + r.landmark_id + " (" + r.cls + ")";
  if (!r.viewpoint)
    return head +
           " is visible from no pose of the free space (camera range, field of view, height "
           "and walls): no detection of it can reach the localizer";
  return head + ": the plausibility rules reject even an exact detection of it from (" +
         contextmap::GeometryFunctors::Fixed(r.viewpoint->x, 2) + ", " +
         contextmap::GeometryFunctors::Fixed(r.viewpoint->y, 2) +
         ") and every other viewpoint tried, so the filter would drop every true detection: " +
         r.reason;
}

}  // namespace semloc::filter
