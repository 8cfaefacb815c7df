#include "localize/pose_histogram.h"

#include <algorithm>
#include <cmath>

#include "localize/particle_filter.h"

namespace semloc::localize {

int64_t PoseXYKey(Vec2 p, const PoseBins& bins) {
  int64_t bx = static_cast<int64_t>(std::floor(p.x / bins.bin_xy)) & 0x1fffff;
  int64_t by = static_cast<int64_t>(std::floor(p.y / bins.bin_xy)) & 0x1fffff;
  return (bx << 42) | (by << 21);
}

int64_t PoseThetaKey(double theta, const PoseBins& bins) {
  int64_t bt = static_cast<int64_t>(std::floor((theta + std::numbers::pi) / bins.bin_theta));
  return bt & 0x1fffff;
}

double HistogramEntropy(std::vector<std::pair<int64_t, double>>& keyed) {
  std::sort(keyed.begin(), keyed.end());
  double total = 0;
  for (const auto& [key, w] : keyed) total += w;
  if (!(total > 0)) return 0;
  double h = 0;
  for (size_t i = 0; i < keyed.size();) {
    double w = 0;
    size_t j = i;
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) w += keyed[j].second;
    if (w > 0) h -= (w / total) * std::log(w / total);
    i = j;
  }
  return h;
}

double HistogramEntropy(std::span<const Particle> particles, const PoseBins& bins) {
  std::vector<std::pair<int64_t, double>> keyed;
  keyed.reserve(particles.size());
  for (const Particle& p : particles) keyed.emplace_back(PoseBinKey(p.pose, bins), p.weight);
  return HistogramEntropy(keyed);
}

}  // namespace semloc::localize
