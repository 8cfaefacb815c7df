// The paper's metric-topological location x = [node, edge, rho, theta]
// (section II.B) and its motion model, eq 11.
//
// A location lies on edge `edge` (index into Map::edges) at distance `rho`
// from the edge's `from` node; `theta` is the robot's heading in the world
// frame (eq 11 compares it with the edge direction theta_c). `node` is the
// edge end nearer to the robot (the node it is "at" for planning).
//
// ProjectToGraph finds the location of a world pose by projecting it onto the
// nearest edge (a scan over the edges: it serves estimates and tests, not the
// per-particle hot path). MoveOnGraph is eq 11 as read in DESIGN.md: node and
// edge unchanged while on the edge, rho' = rho + d_rho cos(theta + d_theta -
// theta_c) + eps_rho, theta' = theta + d_theta + eps_theta; leaving [0, len]
// moves the particle through the end node onto the incident edge whose
// direction best matches the heading (a dead end stops it at the node).
#pragma once

#include <random>

#include "common/geometry.h"
#include "map/map.h"

namespace semloc::localize {

struct TopoLocation {
  int node = -1;     // index into Map::nodes; -1 when the map has no graph
  int edge = -1;     // index into Map::edges; -1 when the map has no edges
  double rho = 0;    // metres along the edge from its `from` node
  double theta = 0;  // world heading, radians
};

struct GraphMotionNoise {
  double sigma_rho = 0.05;    // metres per metre moved (eps_rho scales with |d_rho|)
  double sigma_theta = 0.05;  // radians per radian turned plus this floor
};

// Direction theta_c(i, j) of an edge (from -> to), and its length.
double EdgeDirection(const map::Map& map, int edge);
double EdgeLength(const map::Map& map, int edge);

// Nearest-edge projection; node = nearest node of the map when there are no
// edges (edge = -1), {-1, -1} when there are no nodes.
TopoLocation ProjectToGraph(const map::Map& map, const Pose2& pose);
// World pose of a location (the point at rho on its edge).
Pose2 PoseOnGraph(const map::Map& map, const TopoLocation& location);
// Eq 11 with sampled noise; without a graph (edge -1) returns `location`
// with only theta changed.
TopoLocation MoveOnGraph(const map::Map& map, const TopoLocation& location, double delta_rho,
                         double delta_theta, const GraphMotionNoise& noise, std::mt19937_64& rng);

}  // namespace semloc::localize
