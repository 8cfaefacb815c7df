#include "contextmap/geometry_functors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/geometry.h"
#include "rules/functors.h"

namespace semloc::contextmap {

int64_t GeometryFunctors::CrossesWall(double x1, double y1, double x2, double y2) const {
  return map_.LineOfSight({x1, y1}, {x2, y2}) ? 0 : 1;
}

int64_t GeometryFunctors::InsideWall(double x, double y, double tolerance) const {
  return WallDistance(x, y) <= tolerance ? 1 : 0;
}

double GeometryFunctors::WallDistance(double x, double y) const {
  double d = map_.DistanceToNearestWall({x, y});
  return std::isfinite(d) ? d : kNoWall;
}

double GeometryFunctors::Dist(double x1, double y1, double x2, double y2) {
  return std::hypot(x2 - x1, y2 - y1);
}

double GeometryFunctors::AngleDiff(double a, double b) { return semloc::AngleDiff(a, b); }

std::string GeometryFunctors::Fixed(double x, int64_t digits) {
  if (!std::isfinite(x)) return x != x ? "nan" : (x > 0 ? "inf" : "-inf");
  int d = static_cast<int>(std::clamp<int64_t>(digits, 0, 12));
  char buffer[400];  // 1e308 with 12 decimals fits
  std::snprintf(buffer, sizeof buffer, "%.*f", d, x);
  std::string text = buffer;
  // "-0.00" reads as a sign error to a person.
  if (text.find_first_not_of("-0.") == std::string::npos && text[0] == '-') text.erase(0, 1);
  return text;
}

void GeometryFunctors::Register(rules::FunctorRegistry& registry) const {
  using kb::ColumnType;
  constexpr ColumnType F = ColumnType::kFloat, N = ColumnType::kNumber, S = ColumnType::kSymbol;
  using Args = std::span<const kb::Word>;
  // The registry may outlive this object but not the map: capture the map.
  const map::Map* m = &map_;
  registry.Register(
      "crosses_wall", {F, F, F, F}, N, [m](Args a, kb::SymbolTable&) -> std::optional<kb::Word> {
        return kb::FromNumber(GeometryFunctors(*m).CrossesWall(
            kb::ToFloat(a[0]), kb::ToFloat(a[1]), kb::ToFloat(a[2]), kb::ToFloat(a[3])));
      });
  registry.Register("inside_wall", {F, F, F}, N,
                    [m](Args a, kb::SymbolTable&) -> std::optional<kb::Word> {
                      return kb::FromNumber(GeometryFunctors(*m).InsideWall(
                          kb::ToFloat(a[0]), kb::ToFloat(a[1]), kb::ToFloat(a[2])));
                    });
  registry.Register("wall_distance", {F, F}, F,
                    [m](Args a, kb::SymbolTable&) -> std::optional<kb::Word> {
                      return kb::FromFloat(
                          GeometryFunctors(*m).WallDistance(kb::ToFloat(a[0]), kb::ToFloat(a[1])));
                    });
  registry.RegisterFloat("dist", 4, [](std::span<const double> a) -> std::optional<double> {
    return Dist(a[0], a[1], a[2], a[3]);
  });
  registry.RegisterFloat("angle_diff", 2, [](std::span<const double> a) -> std::optional<double> {
    return AngleDiff(a[0], a[1]);
  });
  registry.Register(
      "fixed", {F, N}, S, [](Args a, kb::SymbolTable& symbols) -> std::optional<kb::Word> {
        return kb::FromSymbol(symbols.Intern(Fixed(kb::ToFloat(a[0]), kb::ToNumber(a[1]))));
      });
}

}  // namespace semloc::contextmap
