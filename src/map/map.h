// Map: the building (or arena) a robot localizes in — landmarks, walls, the
// metric-topological graph of nodes and edges, the camera, and the
// qualitative symbol definitions — loaded from the JSON format of
// schema/map.schema.json. Units: metres, radians.
//
// LoadMap validates the whole file and throws Error(kInput) with
// "file: <json path>: <what is wrong>" (and line:col for JSON syntax errors).
// A loaded Map is immutable and safe to share between threads.
//
// Geometry queries (LineOfSight, LandmarksNear, InFreeSpace, FreeReach) go
// through uniform grids built by BuildIndex() (LoadMap calls it), so their
// cost depends on the local density of walls/landmarks, not on the map's size. A
// Map assembled by hand works without BuildIndex() too (brute force), and
// falls back to brute force whenever its vectors changed size after the
// index was built. The file format is described in docs/maps.md.
#pragma once

#include <memory>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "common/geometry.h"

namespace semloc::map {

// The robot's own symbol in the rules' facts (context::kRobotConstant, as in
// near(d3, robot)): no node or landmark may take it as its id.
inline constexpr const char* kRobotId = "robot";
// The largest |coordinate| a map (or a pose read from data) may have, in
// metres: keeps every extent, distance and product finite.
inline constexpr double kMaxCoordinate = 1e7;

struct Landmark {
  std::string id;                // unique, e.g. "L07"
  std::string cls;               // ontology class label, e.g. "doorplate_a"
  double x = 0, y = 0;           // position on the floor plan
  double z = 0;                  // mounting height (centre), metres
  double facing = 0;             // direction its front faces (normal), radians
  double width = 0, height = 0;  // physical size, metres
  // False for landmarks seen alike from every side (a tube): "facing" is
  // omitted in the file and Visible() does not test which side is seen.
  bool has_facing = true;
};

struct Wall {
  Vec2 a, b;
  std::string id = {};  // "w<index in the file>", assigned by LoadMap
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
  double fov = 1.05;       // horizontal field of view, radians
  double max_range = 8.0;  // metres
  double min_range = 0.3;
  double mount_height = 0.5;  // camera height above floor, metres
  double vertical_fov = 0.8;  // radians
  // Pinhole intrinsics (pixels) and optional distortion coefficients.
  double fx = 525, fy = 525, cx = 320, cy = 240;
  int image_width = 640, image_height = 480;
  std::vector<double> distortion;
  // Probability that a landmark in view is reported in one frame, falling
  // linearly with range from p_detect_near (at min_range) to p_detect_far
  // (at max_range). Both 0 (the default) mean "not known": the localizer
  // then draws no information from landmarks it predicts but does not see.
  double p_detect_near = 0, p_detect_far = 0;
  bool KnowsDetectionProbability() const { return p_detect_near > 0 || p_detect_far > 0; }
  // Expected number of detections a frame that no landmark explains (false
  // positives and misclassifications of map classes that pass the
  // plausibility filter), as `semloc calibrate` measures it; < 0 (the
  // default) means "not known". The localizer derives its per-detection
  // outlier floor from it and the planner its false-positive rate.
  double false_positive_rate = -1;
  bool KnowsFalsePositiveRate() const { return false_positive_rate >= 0; }
  // p_detect at `range` (clamped to [min_range, max_range]).
  double DetectionProbability(double range) const;
  // The bearing sectors (8, centred on k * pi/4, each pi/4 wide) that
  // overlap the horizontal field of view: where a detection can fall. The
  // localizer's outlier floor and the planner's false-positive model both
  // spread a false detection uniformly over these sectors.
  int BearingSectorsInView() const;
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

// The built-in symbol set (nearby < 1.5 m <= near < 4 m <= far, the 8
// sectors, the 6 o-o relations with bands at 1.5 m and 4 m): what a map gets
// for each part of "symbols" it leaves out.
SymbolDefinitions DefaultSymbols();

class MapIndex;  // spatial grids over walls, landmarks and edge corridors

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

  // Indices (ascending) of the landmarks within `radius` of p.
  std::vector<int> LandmarksNear(Vec2 p, double radius) const;
  // True when p lies in some edge corridor (within width/2 of the edge's
  // segment), or inside the bounds when the map has no edges.
  bool InFreeSpace(Vec2 p) const;
  // InFreeSpace(p) with a distance: nullopt when p is not free; else a
  // distance >= 0 within which every point around p is free too (its depth
  // inside the corridor that holds it deepest; the distance to the bounds'
  // border without edges), and with a unit heading `dir`, at least the
  // distance along dir within which every point is free (where the ray
  // leaves a corridor holding p); each less kReachMargin, so that rounding
  // cannot carry a point within the reach outside. The free/not-free
  // answer is InFreeSpace's, bit for bit. For walks that test many points
  // (the planner's forward moves skip the samples within the reach).
  std::optional<double> FreeReach(Vec2 p, const Vec2* dir = nullptr) const;
  static constexpr double kReachMargin = 1e-9;  // metres
  // The direction (radians, (-pi, pi]) along an edge corridor holding p,
  // either way along the edge, that is nearest to `heading`, when it is
  // within `tolerance` of it; nullopt when p is in no corridor, no corridor's
  // axis is that close, or the map has no edges. A robot told to move
  // forward in a corridor drives along it (plan/actions.h, corridor mode).
  // On an exact tie the first edge in the map's order (from-to direction
  // before its reverse) wins.
  std::optional<double> CorridorAxis(Vec2 p, double heading, double tolerance) const;
  // A point drawn from the free space: an edge chosen with probability
  // proportional to its corridor area (length x width), then a uniform point
  // of its rectangle; uniform in the bounds when there are no edges. Points
  // where corridors overlap are slightly over-represented.
  Vec2 SampleFreeSpace(std::mt19937_64& rng) const;
  // Distance from p to the nearest wall (+inf when there are none).
  double DistanceToNearestWall(Vec2 p) const;
  // True when the camera at `pose` would see landmark `i`: range within
  // [min_range, max_range]; |bearing| <= fov/2; elevation of its centre
  // (z - mount_height) within vertical_fov/2; its front turned towards the
  // camera (has_facing); and no wall between (the sight line stops
  // kSurfaceMargin short of the landmark so that one mounted on a wall is not
  // hidden by that wall).
  bool Visible(const Pose2& pose, int i) const;
  // Indices (ascending) of every landmark Visible() from `pose`.
  std::vector<int> VisibleLandmarks(const Pose2& pose) const;
  static constexpr double kSurfaceMargin = 0.05;  // metres

  // (Re)builds the spatial index from the current contents; call after
  // editing a Map by hand for fast queries.
  void BuildIndex();

  std::shared_ptr<const MapIndex> index;  // set by BuildIndex()
};

// True for a class label as the ontology spells them: lower_snake_case,
// [a-z][a-z0-9_]* ("fire_plug"). Landmark classes and symbols must be one;
// so must an object model's label (vision/object_model.h).
bool IsClassLabel(std::string_view label);

// Reads, validates and indexes a map file (see the header comment).
Map LoadMap(const std::string& path);
// The same from text already in memory; `path` names it in messages.
Map ParseMap(const std::string& text, const std::string& path);

// Whether p lies within the map's bounds, give or take kBoundsTolerance
// (what the loader demands of nodes, landmarks and walls; NaN is outside).
inline constexpr double kBoundsTolerance = 1e-6;  // metres
bool InsideBounds(const Map& m, Vec2 p);
// The bounds for messages: "[min.x, max.x] x [min.y, max.y]".
std::string BoundsText(const Map& m);

}  // namespace semloc::map
