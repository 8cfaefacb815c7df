// BeliefPicture: draws a map and a belief as a PNG, to be looked at — walls,
// topological nodes and edges, landmarks coloured by class, particles shaded
// by weight, the true pose and the estimate (paper figs 5 and 6).
//
// Takes plain data (poses and weights) so that any stage — localizer,
// planner, simulator, service — can draw without this stage knowing their
// types. The map area follows the map's aspect ratio, its longer side
// `max_side_px` pixels; a legend band kLegendBandPx wide lies right of it.
// Throws Error(kRuntime) when the file cannot be written.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "map/map.h"

namespace semloc::render {

inline constexpr int kLegendBandPx = 130;

struct WeightedPose {
  Pose2 pose;
  double weight = 0;
};

struct BeliefScene {
  const map::Map* map = nullptr;
  std::vector<WeightedPose> particles;
  std::optional<Pose2> truth;
  std::optional<Pose2> estimate;
  std::string title;  // drawn in the top-left corner
};

struct PictureOptions {
  int max_side_px = 900;
  bool draw_nodes = true;
  bool draw_landmark_ids = true;
};

void WriteBeliefPng(const BeliefScene& scene, const std::string& path,
                    const PictureOptions& options = {});

}  // namespace semloc::render
