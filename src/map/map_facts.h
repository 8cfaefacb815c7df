// AddMapFacts: writes a Map into the fact store as the relations below, so
// that rule programs (rules/*.dl) can reason over the map. Declares each
// relation (idempotent: calling twice adds nothing new) and inserts one
// tuple per element. The schema, with the matching `.decl` lines for rule
// authors, is in docs/maps.md.
//
//   landmark(id: symbol, cls: symbol, x: float, y: float, z: float)
//   landmark_facing(id: symbol, theta: float)     only landmarks with a facing
//   landmark_size(id: symbol, w: float, h: float)
//   wall(id: symbol, x1: float, y1: float, x2: float, y2: float)
//   node(id: symbol, x: float, y: float)
//   edge(from: symbol, to: symbol, width: float)   as written in the file
//   camera(fov: float, max_range: float, min_range: float, mount_height: float)
//   camera_vertical_fov(vfov: float)
//   distance_symbol(name: symbol, index: number, upper: float, reference: float)
//                                                  last upper is +inf
//   bearing_symbol(name: symbol, index: number)    centre = index * pi/4
//   relation_symbol(name: symbol, index: number)
//   relation_band(index: number, upper: float)     o-o distance band bounds
//   symbol_noise(sigma_r0: float, sigma_r_per_m: float, sigma_omega: float,
//                sigma_zeta: float)
//   map_bounds(xmin: float, ymin: float, xmax: float, ymax: float)
//   map_info(name: symbol, step_length: float)
#pragma once

#include "kb/database.h"
#include "map/map.h"

namespace semloc::map {

void AddMapFacts(const Map& map, kb::Database& db);

}  // namespace semloc::map
