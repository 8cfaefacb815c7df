// The entropy of eq 15 on a pose histogram, exactly as
// localize::ParticleFilter::Entropy computes it: xy cells of bin_xy metres
// and heading bins of bin_theta radians (heading taken from -pi), H = -sum_b
// p_b log p_b (nats) with p_b the weight in bin b. Unlike the filter (whose
// weights are normalised), the weights here need not sum to 1: p_b is the bin
// weight over the total (0 for an empty or all-zero set).
//
// TODO(lead): ParticleFilter::BinKey/Entropy (src/localize) and these are the
// same computation; the planner keeps its own copy only because localize may
// not depend on plan. planner_test checks the two agree.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "common/geometry.h"
#include "localize/particle_filter.h"

namespace semloc::plan {

struct HistogramBins {
  double bin_xy = 0.5;                               // metres
  double bin_theta = 10.0 * 3.14159265358979 / 180;  // radians
};

// The bin of a pose (ParticleFilter::BinKey's packing): the xy part and the
// heading part or-ed together, so that poses sharing a position (turns)
// can share the xy part.
int64_t HistogramXYKey(Vec2 position, const HistogramBins& bins);
int64_t HistogramThetaKey(double theta, const HistogramBins& bins);
inline int64_t HistogramBinKey(const Pose2& pose, const HistogramBins& bins) {
  return HistogramXYKey(pose.position(), bins) | HistogramThetaKey(pose.theta, bins);
}

// Eq 15 over (bin key, weight) pairs; sorts `keyed` in place.
double HistogramEntropy(std::vector<std::pair<int64_t, double>>& keyed);

// Eq 15 of a particle set.
double HistogramEntropy(std::span<const localize::Particle> particles, const HistogramBins& bins);

}  // namespace semloc::plan
