// Plane geometry shared by the map, the localizer, the planner and the
// simulator: 2-D vectors, poses, angle arithmetic and segment tests.
// Units: metres and radians; angles counter-clockwise from +x.
#pragma once

#include <cmath>
#include <numbers>

namespace semloc {

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double Dot(Vec2 o) const { return x * o.x + y * o.y; }
  double Cross(Vec2 o) const { return x * o.y - y * o.x; }
  double Norm() const { return std::hypot(x, y); }
};

struct Pose2 {
  double x = 0, y = 0, theta = 0;
  Vec2 position() const { return {x, y}; }
};

// Wraps an angle into (-pi, pi].
inline double NormalizeAngle(double a) {
  a = std::remainder(a, 2 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
}

// Signed smallest difference a - b, in (-pi, pi].
inline double AngleDiff(double a, double b) { return NormalizeAngle(a - b); }

// Bearing of world point p as seen from pose (robot frame, left positive).
inline double BearingTo(const Pose2& pose, Vec2 p) {
  return NormalizeAngle(std::atan2(p.y - pose.y, p.x - pose.x) - pose.theta);
}

// True when the closed segments [a,b] and [c,d] intersect (touching counts).
bool SegmentsIntersect(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

// Distance from point p to the segment [a,b].
double PointSegmentDistance(Vec2 p, Vec2 a, Vec2 b);

}  // namespace semloc
