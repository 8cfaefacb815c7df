// GeometryFunctors: the few geometric predicates that are awkward in Datalog,
// offered to rule programs as user-defined functors (declared in
// rules/geometry.dl, called as @name(...)). Each one is a pure function of its
// arguments and of the map it was built for, so rules stay declarative:
//
//   @crosses_wall(x1, y1, x2, y2): number   1 if the closed segment crosses or
//                                           touches a map wall, else 0
//                                           (map::Map::LineOfSight)
//   @inside_wall(x, y, tolerance): number   1 if (x, y) lies within
//                                           `tolerance` metres of a wall
//   @wall_distance(x, y): float             distance to the nearest wall
//                                           (1e9 when the map has no walls)
//   @dist(x1, y1, x2, y2): float            Euclidean distance
//   @angle_diff(a, b): float                a - b wrapped into (-pi, pi]
//   @fixed(x, digits): symbol               x printed with `digits` decimals,
//                                           for human-readable reasons
//
// The object keeps a reference to the map: the map must outlive it.
#pragma once

#include <string>

#include "map/map.h"

namespace semloc::rules {
class FunctorRegistry;
}

namespace semloc::contextmap {

class GeometryFunctors {
 public:
  explicit GeometryFunctors(const map::Map& map) : map_(map) {}

  int64_t CrossesWall(double x1, double y1, double x2, double y2) const;
  int64_t InsideWall(double x, double y, double tolerance) const;
  double WallDistance(double x, double y) const;
  static double Dist(double x1, double y1, double x2, double y2);
  static double AngleDiff(double a, double b);
  static std::string Fixed(double x, int64_t digits);

  // Registers every functor above under its rule-language name.
  void Register(rules::FunctorRegistry& registry) const;

  // The value @wall_distance returns when the map has no walls.
  static constexpr double kNoWall = 1e9;

 private:
  const map::Map& map_;
};

}  // namespace semloc::contextmap
