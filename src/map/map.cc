#include "map/map.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "map/map_index.h"

namespace semloc::map {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The area the grids cover: the bounds, grown to everything in the map so
// that a hand-built map without bounds still indexes correctly.
void Extent(const Map& m, Vec2& lo, Vec2& hi) {
  lo = m.min;
  hi = m.max;
  auto grow = [&](Vec2 p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  };
  for (const Wall& w : m.walls) grow(w.a), grow(w.b);
  for (const Landmark& l : m.landmarks) grow({l.x, l.y});
  for (const Node& n : m.nodes) grow({n.x, n.y});
}

double Area(Vec2 lo, Vec2 hi) { return std::max(hi.x - lo.x, 1.0) * std::max(hi.y - lo.y, 1.0); }

// Cell edge giving about `per_cell` items a cell, never below `floor`.
double CellFor(Vec2 lo, Vec2 hi, size_t items, double per_cell, double floor) {
  double c = std::sqrt(Area(lo, hi) * per_cell / static_cast<double>(std::max<size_t>(items, 1)));
  return std::max(c, floor);
}

double WallCell(const Map& m, Vec2 lo, Vec2 hi) {
  return std::clamp(CellFor(lo, hi, m.walls.size(), 1.0, 0.5), 0.5, 4.0);
}

// Landmark cells are no smaller than a quarter of the camera range: a
// visibility query (radius max_range) then scans at most ~81 cells.
double LandmarkCell(const Map& m, Vec2 lo, Vec2 hi) {
  return CellFor(lo, hi, m.landmarks.size(), 2.0, std::max(0.25, m.camera.max_range / 4));
}

// Corridor cells a quarter of the narrowest corridor wide, so that the cells
// of a corridor's middle half lie wholly inside it (MapIndex::
// CorridorCellInside), but no more than about 2^18 cells over the map.
double CorridorCell(const Map& m, Vec2 lo, Vec2 hi) {
  double narrowest = std::numeric_limits<double>::infinity();
  for (const Edge& e : m.edges)
    if (e.width > 0) narrowest = std::min(narrowest, e.width);
  if (!std::isfinite(narrowest)) return WallCell(m, lo, hi);
  return std::max(narrowest / 4, std::sqrt(Area(lo, hi) / static_cast<double>(1 << 18)));
}

Vec2 NodePos(const Map& m, size_t i) { return {m.nodes[i].x, m.nodes[i].y}; }

}  // namespace

bool InsideBounds(const Map& m, Vec2 p) {
  return p.x >= m.min.x - kBoundsTolerance && p.x <= m.max.x + kBoundsTolerance &&
         p.y >= m.min.y - kBoundsTolerance && p.y <= m.max.y + kBoundsTolerance;
}

std::string BoundsText(const Map& m) {
  std::ostringstream o;
  o << "[" << m.min.x << ", " << m.max.x << "] x [" << m.min.y << ", " << m.max.y << "]";
  return o.str();
}

namespace {

// The free space of a map without edges (NaN is outside).
bool InBounds(const Map& m, Vec2 p) {
  return p.x >= m.min.x && p.x <= m.max.x && p.y >= m.min.y && p.y <= m.max.y;
}

bool EdgeContains(const Map& m, const Edge& e, Vec2 p) {
  return PointSegmentDistance(p, NodePos(m, e.from), NodePos(m, e.to)) <= e.width / 2;
}

// The last t >= 0 at which p + t u (u a unit vector) is within r of the
// segment [a, b] (p within it), or -1 when the ray misses it: the capsule is
// the union of the swept rectangle and the two end disks, so its exit is the
// largest of their exits.
double CapsuleExit(Vec2 p, Vec2 u, Vec2 a, Vec2 b, double r) {
  double exit = -1;
  auto disk = [&](Vec2 c) {
    const Vec2 w = p - c;
    const double wu = w.Dot(u);
    const double disc = wu * wu - (w.Dot(w) - r * r);
    if (disc >= 0) exit = std::max(exit, -wu + std::sqrt(disc));
  };
  disk(a);
  disk(b);
  const Vec2 ab = b - a;
  const double length = std::sqrt(ab.Dot(ab));
  if (length > 0) {
    const Vec2 e{ab.x / length, ab.y / length}, normal{-e.y, e.x};
    // [lo, hi]: the ray's t with 0 <= along <= length and |across| <= r.
    double lo = 0, hi = std::numeric_limits<double>::infinity();
    auto slab = [&](double start, double rate, double min, double max) {
      if (rate == 0) {
        if (start < min || start > max) hi = -1;
        return;
      }
      double t0 = (min - start) / rate, t1 = (max - start) / rate;
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    };
    slab((p - a).Dot(e), u.Dot(e), 0, length);
    slab((p - a).Dot(normal), u.Dot(normal), -r, r);
    if (lo <= hi && std::isfinite(hi)) exit = std::max(exit, hi);
  }
  return exit;
}

// FreeReach's share of one corridor (centre line a-b, half width `half`):
// false when p is outside it (EdgeContains' answer); else raises *reach to
// p's depth in it less kReachMargin and, with a heading, to its exit along
// the heading (less the margin too).
bool CorridorReach(Vec2 p, Vec2 a, Vec2 b, double half, const Vec2* dir, double* reach) {
  // EdgeContains' test (distance <= width / 2) on the squared distance,
  // with the PointSegmentDistance it uses only where the two could disagree
  // (within 1e-12 of the corridor's edge).
  const Vec2 ab = b - a;
  const double len2 = ab.Dot(ab);
  const double t = len2 > 0 ? std::clamp((p - a).Dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Vec2 off = p - (a + ab * t);
  const double d2 = off.Dot(off), half2 = half * half;
  double d;
  if (d2 > half2 * (1 + 1e-12)) {
    return false;
  } else if (d2 < half2 * (1 - 1e-12)) {
    d = std::sqrt(d2);  // a depth estimate only: the callers keep a margin
  } else {
    d = PointSegmentDistance(p, a, b);
    if (!(d <= half)) return false;
  }
  constexpr double kMargin = Map::kReachMargin;
  *reach = std::max(*reach, half - d - kMargin);
  if (dir != nullptr && d < half - 2 * kMargin) {
    // Along the heading the corridor reaches to its capsule's exit; taken
    // for a capsule kMargin narrower and kMargin short of the exit, so that
    // every point before it is inside by that margin whatever the rounding
    // (near a grazing exit the distance to the centre line changes only
    // quadratically along the ray). p is inside that capsule, which is
    // convex: the ray stays inside up to the exit.
    const double exit = CapsuleExit(p, *dir, a, b, half - kMargin);
    *reach = std::max(*reach, exit - kMargin);
  }
  return true;
}

}  // namespace

double Camera::DetectionProbability(double range) const {
  double span = max_range - min_range;
  double f = span > 0 ? std::clamp((range - min_range) / span, 0.0, 1.0) : 0.0;
  return p_detect_near + f * (p_detect_far - p_detect_near);
}

int Camera::BearingSectorsInView() const {
  int sectors = 0;
  for (int k = 0; k < 8; ++k) {
    double centre = std::abs(NormalizeAngle(k * std::numbers::pi / 4));
    if (centre - std::numbers::pi / 8 < fov / 2) ++sectors;  // touching is not overlapping
  }
  return std::max(1, sectors);
}

SymbolDefinitions DefaultSymbols() {
  SymbolDefinitions s;
  s.distance = {{"nearby", 1.5, 1.0}, {"near", 4.0, 2.5}, {"far", kInf, 6.0}};
  s.bearing = {"front", "left_front", "left",  "left_rear",
               "rear",  "right_rear", "right", "right_front"};
  s.relation = {"left_far", "left_near", "left_nearby", "right_nearby", "right_near", "right_far"};
  s.relation_upper = {1.5, 4.0};
  return s;
}

MapIndex::MapIndex(const Map& m)
    : walls_(m.walls.size()),
      landmarks_(m.landmarks.size()),
      edges_(m.edges.size()),
      nodes_(m.nodes.size()),
      wall_grid_({0, 0}, {1, 1}, 1),
      landmark_grid_({0, 0}, {1, 1}, 1),
      corridor_grid_({0, 0}, {1, 1}, 1),
      node_grid_({0, 0}, {1, 1}, 1) {
  Vec2 lo, hi;
  Extent(m, lo, hi);
  wall_grid_ = SpatialGrid(lo, hi, WallCell(m, lo, hi));
  for (size_t i = 0; i < m.walls.size(); ++i)
    wall_grid_.AddSegment(static_cast<int>(i), m.walls[i].a, m.walls[i].b, 0);
  landmark_grid_ = SpatialGrid(lo, hi, LandmarkCell(m, lo, hi));
  for (size_t i = 0; i < m.landmarks.size(); ++i)
    landmark_grid_.AddPoint(static_cast<int>(i), {m.landmarks[i].x, m.landmarks[i].y});
  node_grid_ = SpatialGrid(lo, hi, CellFor(lo, hi, m.nodes.size(), 2.0, 0.5));
  for (size_t i = 0; i < m.nodes.size(); ++i)
    node_grid_.AddPoint(static_cast<int>(i), NodePos(m, i));
  corridor_grid_ = SpatialGrid(lo, hi, CorridorCell(m, lo, hi));
  double total = 0;
  for (size_t i = 0; i < m.edges.size(); ++i) {
    const Edge& e = m.edges[i];
    Vec2 a = NodePos(m, e.from), b = NodePos(m, e.to);
    corridor_grid_.AddSegment(static_cast<int>(i), a, b, e.width / 2);
    corridor_segments_.push_back({a, b, e.width / 2});
    total += (b - a).Norm() * e.width;
    cumulative_area_.push_back(total);
  }
  const size_t cells = static_cast<size_t>(corridor_grid_.cols()) * corridor_grid_.rows();
  corridor_inside_.assign(cells, 0);
  for (size_t c = 0; c < cells; ++c) {
    Vec2 lo, hi;
    corridor_grid_.CellBounds(c, lo, hi);
    const Vec2 corners[] = {lo, {hi.x, lo.y}, {lo.x, hi.y}, hi};
    for (int i : corridor_grid_.Cell(c)) {
      const Edge& e = m.edges[i];
      const Vec2 a = NodePos(m, e.from), b = NodePos(m, e.to);
      const double inner = e.width / 2 - kInteriorMargin;
      if (std::all_of(std::begin(corners), std::end(corners),
                      [&](Vec2 q) { return PointSegmentDistance(q, a, b) <= inner; })) {
        corridor_inside_[c] = 1;
        break;
      }
    }
  }
}

void Map::BuildIndex() { index = std::make_shared<const MapIndex>(*this); }

std::optional<int> Map::FindNode(const std::string& id) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].id == id) return static_cast<int>(i);
  return std::nullopt;
}

std::optional<int> Map::FindLandmark(const std::string& id) const {
  for (size_t i = 0; i < landmarks.size(); ++i)
    if (landmarks[i].id == id) return static_cast<int>(i);
  return std::nullopt;
}

bool Map::LineOfSight(Vec2 a, Vec2 b) const {
  auto blocked = [&](int w) { return SegmentsIntersect(a, b, walls[w].a, walls[w].b); };
  if (!index || !index->Covers(*this)) {
    for (size_t w = 0; w < walls.size(); ++w)
      if (blocked(static_cast<int>(w))) return false;
    return true;
  }
  bool clear = true;
  const SpatialGrid& grid = index->walls();
  grid.ForEachCellOnSegment(a, b, [&](size_t cell) {
    if (!clear) return;
    for (int w : grid.Cell(cell))
      if (blocked(w)) {
        clear = false;
        return;
      }
  });
  return clear;
}

int Map::NearestNode(Vec2 p) const {
  int best = 0;
  double best_d = kInf;
  auto consider = [&](int i) {
    double d = (NodePos(*this, i) - p).Norm();
    // Ties go to the lower index, as a scan in order would.
    if (d < best_d || (d == best_d && i < best)) best_d = d, best = i;
  };
  if (!index || !index->Covers(*this) || nodes.empty()) {
    for (size_t i = 0; i < nodes.size(); ++i) consider(static_cast<int>(i));
    return best;
  }
  // Rings of cells around p: a node not seen after ring k lies at least k
  // cells away.
  const SpatialGrid& grid = index->nodes();
  for (int ring = 0;; ++ring) {
    bool inside = grid.ForEachCellOnRing(p, ring, [&](size_t cell) {
      for (int i : grid.Cell(cell)) consider(i);
    });
    if (!inside || best_d <= ring * grid.cell_size()) break;
  }
  return best;
}

std::vector<int> Map::LandmarksNear(Vec2 p, double radius) const {
  std::vector<int> out;
  auto consider = [&](int i) {
    if ((Vec2{landmarks[i].x, landmarks[i].y} - p).Norm() <= radius) out.push_back(i);
  };
  if (!index || !index->Covers(*this)) {
    for (size_t i = 0; i < landmarks.size(); ++i) consider(static_cast<int>(i));
    return out;
  }
  const SpatialGrid& grid = index->landmarks();
  grid.ForEachCellInBox({p.x - radius, p.y - radius}, {p.x + radius, p.y + radius},
                        [&](size_t cell) {
                          for (int i : grid.Cell(cell)) consider(i);
                        });
  std::sort(out.begin(), out.end());
  return out;
}

bool Map::InFreeSpace(Vec2 p) const {
  if (edges.empty()) return InBounds(*this, p);
  if (!index || !index->Covers(*this))
    return std::any_of(edges.begin(), edges.end(),
                       [&](const Edge& e) { return EdgeContains(*this, e, p); });
  const SpatialGrid& corridors = index->corridors();
  const size_t cell = corridors.CellIndex(p);
  if (index->CorridorCellInside(cell) && corridors.Contains(p)) return true;
  for (int e : corridors.Cell(cell))
    if (EdgeContains(*this, edges[e], p)) return true;
  return false;
}

std::optional<double> Map::FreeReach(Vec2 p, const Vec2* dir) const {
  if (edges.empty()) {
    if (!InBounds(*this, p)) return std::nullopt;
    return std::max(0.0,
                    std::min({p.x - min.x, max.x - p.x, p.y - min.y, max.y - p.y}) - kReachMargin);
  }
  bool inside = false;
  double reach = 0;
  if (!index || !index->Covers(*this)) {
    for (const Edge& e : edges)
      inside |=
          CorridorReach(p, NodePos(*this, e.from), NodePos(*this, e.to), e.width / 2, dir, &reach);
  } else {
    const std::vector<MapIndex::CorridorSegment>& segments = index->corridor_segments();
    for (int i : index->corridors().At(p)) {
      const MapIndex::CorridorSegment& c = segments[i];
      inside |= CorridorReach(p, c.a, c.b, c.half_width, dir, &reach);
    }
  }
  if (!inside) return std::nullopt;
  return reach;
}

std::optional<double> Map::CorridorAxis(Vec2 p, double heading, double tolerance) const {
  std::optional<double> best;
  double best_off = 0;
  auto consider = [&](Vec2 a, Vec2 b, double half) {
    double reach = 0;
    if ((b - a).Norm() == 0 || !CorridorReach(p, a, b, half, nullptr, &reach)) return;
    const double along = std::atan2(b.y - a.y, b.x - a.x);
    for (double axis : {along, NormalizeAngle(along + std::numbers::pi)}) {
      const double off = std::abs(AngleDiff(axis, heading));
      if (off <= tolerance && (!best || off < best_off)) {
        best_off = off;
        best = NormalizeAngle(axis);
      }
    }
  };
  if (!index || !index->Covers(*this)) {
    for (const Edge& e : edges) consider(NodePos(*this, e.from), NodePos(*this, e.to), e.width / 2);
  } else {
    const std::vector<MapIndex::CorridorSegment>& segments = index->corridor_segments();
    for (int i : index->corridors().At(p))
      consider(segments[i].a, segments[i].b, segments[i].half_width);
  }
  return best;
}

Vec2 Map::SampleFreeSpace(std::mt19937_64& rng) const {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (edges.empty()) {
    double u = unit(rng), v = unit(rng);
    return {min.x + u * (max.x - min.x), min.y + v * (max.y - min.y)};
  }
  std::vector<double> local;
  const std::vector<double>* cumulative = nullptr;
  if (index && index->Covers(*this)) {
    cumulative = &index->cumulative_area();
  } else {
    double total = 0;
    for (const Edge& e : edges)
      local.push_back(total += (NodePos(*this, e.to) - NodePos(*this, e.from)).Norm() * e.width);
    cumulative = &local;
  }
  double pick = unit(rng) * cumulative->back();
  size_t k = std::upper_bound(cumulative->begin(), cumulative->end(), pick) - cumulative->begin();
  const Edge& e = edges[std::min(k, edges.size() - 1)];
  Vec2 a = NodePos(*this, e.from), b = NodePos(*this, e.to);
  Vec2 d = b - a;
  double len = d.Norm();
  Vec2 along = len > 0 ? d * (1.0 / len) : Vec2{1, 0};
  Vec2 across{-along.y, along.x};
  double t = unit(rng), s = (unit(rng) - 0.5) * e.width;
  return a + d * t + across * s;
}

double Map::DistanceToNearestWall(Vec2 p) const {
  double best = kInf;
  if (walls.empty()) return best;
  auto consider = [&](int w) {
    best = std::min(best, PointSegmentDistance(p, walls[w].a, walls[w].b));
  };
  if (!index || !index->Covers(*this)) {
    for (size_t w = 0; w < walls.size(); ++w) consider(static_cast<int>(w));
    return best;
  }
  // Rings of cells around p; a wall not yet seen after ring k is at least
  // about (k + 0.75) cells away (see SpatialGrid's contract), so stop once
  // the best distance found is within k cells.
  const SpatialGrid& grid = index->walls();
  for (int ring = 0;; ++ring) {
    bool inside = grid.ForEachCellOnRing(p, ring, [&](size_t cell) {
      for (int w : grid.Cell(cell)) consider(w);
    });
    if (!inside || best <= ring * grid.cell_size()) break;
  }
  return best;
}

bool Map::Visible(const Pose2& pose, int i) const {
  const Landmark& l = landmarks[i];
  Vec2 pos = pose.position(), target{l.x, l.y};
  Vec2 d = target - pos;
  double r = d.Norm();
  if (r < camera.min_range || r > camera.max_range) return false;
  if (std::abs(BearingTo(pose, target)) > camera.fov / 2) return false;
  if (std::abs(std::atan2(l.z - camera.mount_height, r)) > camera.vertical_fov / 2) return false;
  if (l.has_facing && (pos - target).Dot({std::cos(l.facing), std::sin(l.facing)}) <= 0)
    return false;
  Vec2 end = r > kSurfaceMargin ? target - d * (kSurfaceMargin / r) : pos;
  return LineOfSight(pos, end);
}

std::vector<int> Map::VisibleLandmarks(const Pose2& pose) const {
  std::vector<int> out;
  for (int i : LandmarksNear(pose.position(), camera.max_range))
    if (Visible(pose, i)) out.push_back(i);
  return out;
}

}  // namespace semloc::map
