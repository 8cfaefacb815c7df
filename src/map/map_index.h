// MapIndex: the spatial grids behind Map's geometry queries (internal).
// Built once from a Map's contents; remembers the sizes it was built for so
// that Map can tell when it is stale.
#pragma once

#include <cstddef>
#include <vector>

#include "map/map.h"
#include "map/spatial_grid.h"

namespace semloc::map {

class MapIndex {
 public:
  explicit MapIndex(const Map& map);

  // True when the index still describes `map` (same numbers of elements).
  bool Covers(const Map& map) const {
    return map.walls.size() == walls_ && map.landmarks.size() == landmarks_ &&
           map.edges.size() == edges_ && map.nodes.size() == nodes_;
  }

  const SpatialGrid& walls() const { return wall_grid_; }
  const SpatialGrid& landmarks() const { return landmark_grid_; }
  const SpatialGrid& corridors() const { return corridor_grid_; }
  const SpatialGrid& nodes() const { return node_grid_; }
  // True when corridor cell `cell` lies wholly inside one edge's corridor:
  // Map::InFreeSpace then answers "free" for a point of it without a
  // distance test. A corridor (points within width/2 of a segment) is
  // convex, so a cell whose four corners are inside it is inside it; the
  // corners must clear the border by kInteriorMargin, so that a point
  // rounded into the cell from just across its side is still inside.
  bool CorridorCellInside(size_t cell) const { return corridor_inside_[cell] != 0; }
  static constexpr double kInteriorMargin = 1e-9;  // metres
  // Each edge's corridor (centre line and half width), by edge index, for
  // Map::FreeReach's per-point loop; like the grids, a snapshot of the map's
  // geometry when the index was built.
  struct CorridorSegment {
    Vec2 a, b;
    double half_width = 0;
  };
  const std::vector<CorridorSegment>& corridor_segments() const { return corridor_segments_; }
  // Cumulative corridor areas, for SampleFreeSpace.
  const std::vector<double>& cumulative_area() const { return cumulative_area_; }

 private:
  size_t walls_, landmarks_, edges_, nodes_;
  SpatialGrid wall_grid_, landmark_grid_, corridor_grid_, node_grid_;
  std::vector<double> cumulative_area_;
  std::vector<CorridorSegment> corridor_segments_;
  std::vector<unsigned char> corridor_inside_;  // per corridor cell, see CorridorCellInside
};

}  // namespace semloc::map
