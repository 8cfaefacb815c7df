#include "localize/topology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace semloc::localize {
namespace {

Vec2 NodePos(const map::Map& map, int i) { return {map.nodes[i].x, map.nodes[i].y}; }

// End node nearer to rho on edge e.
int NearerEnd(const map::Map& map, int e, double rho) {
  return rho <= EdgeLength(map, e) / 2 ? map.edges[e].from : map.edges[e].to;
}

}  // namespace

double EdgeDirection(const map::Map& map, int edge) {
  Vec2 d = NodePos(map, map.edges[edge].to) - NodePos(map, map.edges[edge].from);
  return std::atan2(d.y, d.x);
}

double EdgeLength(const map::Map& map, int edge) {
  return (NodePos(map, map.edges[edge].to) - NodePos(map, map.edges[edge].from)).Norm();
}

TopoLocation ProjectToGraph(const map::Map& map, const Pose2& pose) {
  TopoLocation loc;
  loc.theta = pose.theta;
  if (map.nodes.empty()) return loc;
  Vec2 p = pose.position();
  double best = std::numeric_limits<double>::infinity();
  for (int e = 0; e < static_cast<int>(map.edges.size()); ++e) {
    Vec2 a = NodePos(map, map.edges[e].from), b = NodePos(map, map.edges[e].to);
    double d = PointSegmentDistance(p, a, b);
    if (d < best) {
      best = d;
      Vec2 ab = b - a;
      double len2 = ab.Dot(ab);
      double t = len2 > 0 ? std::clamp((p - a).Dot(ab) / len2, 0.0, 1.0) : 0.0;
      loc.edge = e;
      loc.rho = t * std::sqrt(len2);
    }
  }
  loc.node = loc.edge >= 0 ? NearerEnd(map, loc.edge, loc.rho) : map.NearestNode(p);
  return loc;
}

Pose2 PoseOnGraph(const map::Map& map, const TopoLocation& location) {
  if (location.edge < 0) {
    if (location.node < 0) return {0, 0, location.theta};
    return {map.nodes[location.node].x, map.nodes[location.node].y, location.theta};
  }
  Vec2 a = NodePos(map, map.edges[location.edge].from);
  double c = EdgeDirection(map, location.edge);
  return {a.x + location.rho * std::cos(c), a.y + location.rho * std::sin(c), location.theta};
}

TopoLocation MoveOnGraph(const map::Map& map, const TopoLocation& location, double delta_rho,
                         double delta_theta, const GraphMotionNoise& noise, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  TopoLocation out = location;
  out.theta = NormalizeAngle(location.theta + delta_theta +
                             unit(rng) * noise.sigma_theta * (1 + std::abs(delta_theta)));
  if (location.edge < 0) return out;
  double theta_c = EdgeDirection(map, location.edge);
  double eps_rho = unit(rng) * noise.sigma_rho * std::abs(delta_rho);
  out.rho = location.rho + delta_rho * std::cos(location.theta + delta_theta - theta_c) + eps_rho;
  // Leave the edge through an end node as often as the motion carries over
  // (bounded by the number of edges so that a degenerate graph cannot loop).
  for (size_t hops = 0; hops <= map.edges.size(); ++hops) {
    double len = EdgeLength(map, out.edge);
    if (out.rho >= 0 && out.rho <= len) break;
    const map::Edge& cur = map.edges[out.edge];
    int through = out.rho > len ? cur.to : cur.from;
    double overshoot = out.rho > len ? out.rho - len : -out.rho;
    int next = -1;
    double best = -2;
    for (int e = 0; e < static_cast<int>(map.edges.size()); ++e) {
      if (e == out.edge) continue;
      const map::Edge& cand = map.edges[e];
      if (cand.from != through && cand.to != through) continue;
      // Direction leaving `through` along the candidate edge.
      double dir = EdgeDirection(map, e) + (cand.from == through ? 0 : std::numbers::pi);
      double align = std::cos(AngleDiff(out.theta, dir));
      if (align > best) best = align, next = e;
    }
    if (next < 0) {  // dead end: stop at the node
      out.rho = out.rho > len ? len : 0;
      break;
    }
    out.edge = next;
    out.rho = map.edges[next].from == through ? overshoot : EdgeLength(map, next) - overshoot;
  }
  out.node = NearerEnd(map, out.edge, out.rho);
  return out;
}

}  // namespace semloc::localize
