// Map: the building (or arena) a robot localizes in — landmarks, walls, the
// metric-topological graph of nodes and edges, the camera, and the
// qualitative symbol definitions — loaded from the JSON format of
// schema/map.schema.json. Units: metres, radians.
//
// LoadMap validates the whole file and throws Error(kInput) with
// "file: <json path>: <what is wrong>" (and line:col for JSON syntax errors).
// A loaded Map is immutable and safe to share between threads.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/geometry.h"

namespace semloc::map {

struct Landmark {
  std::string id;       // unique, e.g. "L07"
  std::string cls;      // ontology class label, e.g. "doorplate_a"
  double x = 0, y = 0;  // position on the floor plan
  double z = 0;         // mounting height (centre), metres
  double facing = 0;    // direction its front faces (normal), radians
  double width = 0, height = 0;  // physical size, metres
};

struct Wall {
  Vec2 a, b;
};

struct Node {
  std::string id;  // e.g. "n3"
  double x = 0, y = 0;
};

struct Edge {
  int from = 0, to = 0;  // indices into Map::nodes
  double width = 1.0;    // corridor width, metres
};

struct Camera {
  double fov = 1.05;          // horizontal field of view, radians
  double max_range = 8.0;     // metres
  double min_range = 0.3;
  double mount_height = 0.5;  // camera height above floor, metres
  double vertical_fov = 0.8;  // radians
  // Pinhole intrinsics (pixels) and optional distortion coefficients.
  double fx = 525, fy = 525, cx = 320, cy = 240;
  int image_width = 640, image_height = 480;
  std::vector<double> distortion;
};

// Qualitative symbols (paper II.A) and their metric meaning. Distance and
// relation symbols are ordinal (index = encoding used by f_c in eq 10);
// bearing sectors are circular.
struct DistanceSymbol {
  std::string name;      // nearby, near, far
  double upper = 0;      // metres; range < upper (last: +inf)
  double reference = 0;  // r^s of eq 6: the trained reference distance
};
struct SymbolDefinitions {
  std::vector<DistanceSymbol> distance;  // ordered by range
  // 8 bearing sectors, counter-clockwise from front: front, left_front, left,
  // left_rear, rear, right_rear, right, right_front; centres k * pi/4.
  std::vector<std::string> bearing;
  // o-o relation symbols ordered left_far..right_far (6); side from the sign
  // of the bearing difference, band from the o-o distance thresholds.
  std::vector<std::string> relation;
  std::vector<double> relation_upper;  // o-o distance bands (nearby, near)
  // Noise of eqs 6-8: sigma_r = sigma_r0 + sigma_r_per_m * range.
  double sigma_r0 = 0.3, sigma_r_per_m = 0.1;
  double sigma_omega = 0.15;
  double sigma_zeta = 0.2;
};

struct Map {
  std::string name;
  std::string source_path;
  std::vector<Landmark> landmarks;
  std::vector<Wall> walls;
  std::vector<Node> nodes;
  std::vector<Edge> edges;
  Camera camera;
  SymbolDefinitions symbols;
  double step_length = 1.0;  // metres per "move forward 1 step" (planner)
  // Free-space bounds (axis aligned); global initialisation samples in the
  // union of edge corridors (or the bounds when there are no edges).
  Vec2 min, max;

  // Index of the node / landmark with this id, if any.
  std::optional<int> FindNode(const std::string& id) const;
  std::optional<int> FindLandmark(const std::string& id) const;
  // True when the segment a-b crosses no wall.
  bool LineOfSight(Vec2 a, Vec2 b) const;
  // Index of the node nearest to p (nodes must not be empty).
  int NearestNode(Vec2 p) const;
};

Map LoadMap(const std::string& path);

}  // namespace semloc::map
