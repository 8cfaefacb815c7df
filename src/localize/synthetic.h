// Synthetic maps and logs whose answer is known, for the localizer's tests
// and benchmarks: a rectangular arena with a grid of topological nodes and
// randomly placed landmarks, and the detection log a robot following a given
// path would produce (odometry increments, detections of every landmark
// Map::Visible from the true pose with Gaussian range/bearing noise, truth).
// Seeded: the same arguments give the same map and log.
#pragma once

#include <cstdint>
#include <vector>

#include "common/geometry.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::localize {

struct ArenaSpec {
  double width = 10, height = 8;  // metres, from (0, 0)
  double node_spacing = 2.0;      // grid of nodes, edges to 4-neighbours
  int landmarks = 10;
  int classes = 10;  // landmark i has class "c<i % classes>"
  uint64_t seed = 7;
};

// The map is indexed (BuildIndex) and uses map::DefaultSymbols().
map::Map MakeArena(const ArenaSpec& spec);

struct SimulatedSensor {
  double range_sigma = 0.1, bearing_sigma = 0.03;
  double score = 0.9;
  double dt = 0.2;  // seconds between frames
  uint64_t seed = 11;
};

// One frame per pose of `path`; the first frame carries no odometry.
std::vector<log::Frame> SimulateLog(const map::Map& map, const std::vector<Pose2>& path,
                                    const SimulatedSensor& sensor);

// A closed rectangular loop inset `margin` from the arena's edges, driven
// counter-clockwise at `speed` m/s sampled every `dt` s, `laps` times.
std::vector<Pose2> RectangleLoop(const ArenaSpec& spec, double margin, double speed, double dt,
                                 int laps);

}  // namespace semloc::localize
