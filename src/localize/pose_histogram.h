// The pose histogram behind eq 15 (belief entropy) and KLD sampling: xy
// cells of bin_xy metres and heading bins of bin_theta radians (heading taken
// from -pi), packed into one int64 key. The filter's entropy and the
// planner's expected entropies (eq 19) both use it, so they agree exactly.
#pragma once

#include <cstdint>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

#include "common/geometry.h"

namespace semloc::localize {

struct Particle;

struct PoseBins {
  double bin_xy = 0.5;                               // metres
  double bin_theta = 10.0 * std::numbers::pi / 180;  // radians
};

// The xy part and the heading part of a bin key, or-ed together: poses that
// share a position (turns in place) can share the xy part.
int64_t PoseXYKey(Vec2 position, const PoseBins& bins);
int64_t PoseThetaKey(double theta, const PoseBins& bins);
inline int64_t PoseBinKey(const Pose2& pose, const PoseBins& bins) {
  return PoseXYKey(pose.position(), bins) | PoseThetaKey(pose.theta, bins);
}

// Eq 15, H = -sum_b p_b log p_b (nats), over (bin key, weight) pairs, p_b the
// bin's weight over the total weight (so the weights need not sum to 1; 0
// for an empty or all-zero set). Sorts `keyed` in place.
double HistogramEntropy(std::vector<std::pair<int64_t, double>>& keyed);
// Eq 15 of a particle set.
double HistogramEntropy(std::span<const Particle> particles, const PoseBins& bins);

}  // namespace semloc::localize
