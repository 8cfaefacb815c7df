#include "common/geometry.h"

#include <algorithm>

namespace semloc {

namespace {
int Orientation(Vec2 a, Vec2 b, Vec2 c) {
  double v = (b - a).Cross(c - a);
  constexpr double kEps = 1e-12;
  return v > kEps ? 1 : (v < -kEps ? -1 : 0);
}
bool OnSegment(Vec2 a, Vec2 b, Vec2 p) {
  return std::min(a.x, b.x) - 1e-12 <= p.x && p.x <= std::max(a.x, b.x) + 1e-12 &&
         std::min(a.y, b.y) - 1e-12 <= p.y && p.y <= std::max(a.y, b.y) + 1e-12;
}
}  // namespace

bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  int o1 = Orientation(a, b, c), o2 = Orientation(a, b, d);
  int o3 = Orientation(c, d, a), o4 = Orientation(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && OnSegment(a, b, c)) || (o2 == 0 && OnSegment(a, b, d)) ||
         (o3 == 0 && OnSegment(c, d, a)) || (o4 == 0 && OnSegment(c, d, b));
}

double PointSegmentDistance(Vec2 p, Vec2 a, Vec2 b) {
  Vec2 ab = b - a;
  double len2 = ab.Dot(ab);
  double t = len2 > 0 ? std::clamp((p - a).Dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + ab * t)).Norm();
}

}  // namespace semloc
