#include "localize/measurement_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace semloc::localize {
namespace {

// exp(-1): eq 9's value for an observed class the pose cannot see.
const double kNotVisible = std::exp(-1.0);

}  // namespace

LandmarkModel::LandmarkModel(const map::Map& map, MeasurementOptions options)
    : map_(map), options_(options) {
  if (!(options_.z_rand > 0)) ThrowInput("measurement model: z_rand must be positive");
  if (!(options_.cache_cell > 0)) ThrowInput("measurement model: cache cell must be positive");
  for (const map::Landmark& l : map.landmarks) {
    auto [it, added] = class_of_.emplace(l.cls, static_cast<int>(class_of_.size()));
    landmark_class_.push_back(it->second);
  }
  class_observed_.assign(class_of_.size(), 0);
  max_range2_ = map.camera.max_range * map.camera.max_range;
  double cone_half = map.camera.fov / 2 + 3 * map.symbols.sigma_omega;
  cone_cos_ = cone_half >= std::numbers::pi ? -1.0 : std::cos(cone_half);
  min_range2_ = map.camera.min_range * map.camera.min_range;
}

int LandmarkModel::BeginFrame(std::span<const log::Detection> detections) {
  dets_.clear();
  std::fill(class_observed_.begin(), class_observed_.end(), 0);
  for (const log::Detection& d : detections) {
    auto it = class_of_.find(d.label);
    if (it == class_of_.end()) continue;
    dets_.push_back({it->second, std::clamp(d.score, 0.0, 1.0), d.range, d.bearing});
    class_observed_[it->second] = 1;
  }
  cell_cache_.clear();
  PrepareFrame();
  return matched();
}

const std::vector<int>& LandmarkModel::CellCandidates(const Pose2& pose) {
  double cell = options_.cache_cell;
  int64_t cx = static_cast<int64_t>(std::floor(pose.x / cell));
  int64_t cy = static_cast<int64_t>(std::floor(pose.y / cell));
  int64_t key = (cx << 32) ^ (cy & 0xffffffff);
  auto [it, added] = cell_cache_.try_emplace(key);
  if (added) {
    Vec2 centre{(cx + 0.5) * cell, (cy + 0.5) * cell};
    double radius = map_.camera.max_range + cell * std::numbers::sqrt2 / 2;
    for (int i : map_.LandmarksNear(centre, radius))
      if (class_observed_[landmark_class_[i]]) it->second.push_back(i);
  }
  return it->second;
}

void LandmarkModel::FindCandidates(const Pose2& pose) {
  candidates_.clear();
  const std::vector<int>& cell = CellCandidates(pose);
  double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (int i : cell) {
    const map::Landmark& l = map_.landmarks[i];
    double wx = l.x - pose.x, wy = l.y - pose.y;
    double r2 = wx * wx + wy * wy;
    if (r2 > max_range2_) continue;
    double lx = c * wx + s * wy, ly = -s * wx + c * wy;
    // Inside the view cone: angle to the front <= cone_half_, i.e.
    // lx >= cos(cone_half_) * range, tested on squares without a sqrt.
    bool in_cone = cone_cos_ >= 0 ? lx > 0 && lx * lx >= cone_cos_ * cone_cos_ * r2
                                  : lx >= 0 || lx * lx <= cone_cos_ * cone_cos_ * r2;
    if (!in_cone) continue;
    candidates_.push_back({i, landmark_class_[i], wx, wy, lx, ly, r2});
  }
}

// ---------------------------------------------------------------------------

ContextualModel::ContextualModel(const map::Map& map, MeasurementOptions options)
    : LandmarkModel(map, options), symbols_(map.symbols) {
  nd_ = symbols_.distance_symbols();
  for (double u : map.symbols.relation_upper) band_upper2_.push_back(u * u);
  tan_half_fov_ = map.camera.fov < std::numbers::pi ? std::tan(map.camera.fov / 2) : -1;
  class_visible_.assign(class_observed_.size(), -1);
}

void ContextualModel::PrepareFrame() {
  size_t n = dets_.size();
  e_dist_.assign(n * nd_, 0);
  e_bear_.assign(n, {});
  e_rel_.assign(n * n, {});
  for (size_t j = 0; j < n; ++j) {
    const MatchedDetection& d = dets_[j];
    std::vector<double> pr = symbols_.DistanceLikelihood(d.range);
    auto pw = symbols_.BearingLikelihood(d.bearing);
    for (int s = 0; s < nd_; ++s) e_dist_[j * nd_ + s] = context::ExpectedOrdinalAgreement(pr, s);
    for (int s = 0; s < context::kBearingSectors; ++s)
      e_bear_[j][s] = context::ExpectedCircularAgreement(pw, s);
    for (size_t k = 0; k < n; ++k) {
      if (k == j) continue;
      const MatchedDetection& e = dets_[k];
      auto pz = symbols_.RelationLikelihood(
          e.bearing - d.bearing,
          context::DetectionDistance(d.range, d.bearing, e.range, e.bearing));
      for (int s = 0; s < context::kRelationSymbols; ++s)
        e_rel_[j * n + k][s] = context::ExpectedOrdinalAgreement(pz, s);
    }
  }
}

double ContextualModel::Likelihood(const Pose2& pose) {
  if (dets_.empty()) return 1.0;
  FindCandidates(pose);
  size_t nc = candidates_.size();
  dsym_.resize(nc);
  bsym_.resize(nc);
  for (size_t i = 0; i < nc; ++i) {
    dsym_[i] = symbols_.DistanceSymbolSquared(candidates_[i].r2);
    bsym_[i] = context::SymbolModel::BearingSectorOfVector(candidates_[i].lx, candidates_[i].ly);
  }
  for (const MatchedDetection& d : dets_) class_visible_[d.cls] = -1;

  size_t n = dets_.size();
  double weight = 1.0;
  for (size_t j = 0; j < n; ++j) {
    const MatchedDetection& d = dets_[j];
    // Context term, eq 10 (symbol term folded in as expectations).
    double context = 0;
    for (size_t a = 0; a < nc; ++a) {
      const Candidate& ca = candidates_[a];
      if (ca.cls != d.cls) continue;
      double term = e_dist_[j * nd_ + dsym_[a]] * e_bear_[j][bsym_[a]];
      for (size_t k = 0; k < n && term > 0; ++k) {
        if (k == j) continue;
        double best = -1;
        for (size_t b = 0; b < nc; ++b) {
          const Candidate& cb = candidates_[b];
          if (b == a || cb.cls != dets_[k].cls) continue;
          // Side of b relative to a from the sign of the cross product of
          // their directions (no atan2), band from the landmarks' distance.
          bool left = ca.wx * cb.wy - ca.wy * cb.wx > 0;
          double dx = ca.wx - cb.wx, dy = ca.wy - cb.wy, d2 = dx * dx + dy * dy;
          int band = d2 < band_upper2_[0] ? 0 : d2 < band_upper2_[1] ? 1 : 2;
          best = std::max(
              best, e_rel_[j * n + k][context::SymbolModel::RelationFromSideBand(left, band)]);
        }
        if (best >= 0) term *= best;
      }
      context += term;
    }
    context = std::min(context, 1.0);
    // Object term, eq 9, computed once per class and pose.
    signed char& visible = class_visible_[d.cls];
    if (visible < 0) {
      visible = 0;
      for (size_t a = 0; a < nc && !visible; ++a) {
        const Candidate& ca = candidates_[a];
        if (ca.cls != d.cls || ca.r2 < min_range2_) continue;
        if (tan_half_fov_ >= 0 && (ca.lx <= 0 || std::abs(ca.ly) > tan_half_fov_ * ca.lx)) continue;
        visible = map_.Visible(pose, ca.landmark) ? 1 : 0;
      }
    }
    double object = visible ? 1.0 : kNotVisible;
    weight *= options_.z_rand + d.score * object * context;
  }
  return weight;
}

// ---------------------------------------------------------------------------

MetricModel::MetricModel(const map::Map& map, MeasurementOptions options)
    : LandmarkModel(map, options) {
  context::SymbolModel check(map.symbols);  // validates the noise definitions
  inv_sigma_w_ = 1.0 / map.symbols.sigma_omega;
}

void MetricModel::PrepareFrame() {
  inv_sigma_r_.clear();
  for (const MatchedDetection& d : dets_)
    inv_sigma_r_.push_back(1.0 / (map_.symbols.sigma_r0 + map_.symbols.sigma_r_per_m * d.range));
}

double MetricModel::Likelihood(const Pose2& pose) {
  if (dets_.empty()) return 1.0;
  FindCandidates(pose);
  double weight = 1.0;
  for (size_t j = 0; j < dets_.size(); ++j) {
    const MatchedDetection& d = dets_[j];
    double sum = 0;
    for (const Candidate& c : candidates_) {
      if (c.cls != d.cls) continue;
      double er = (d.range - std::sqrt(c.r2)) * inv_sigma_r_[j];
      double ew = AngleDiff(d.bearing, std::atan2(c.ly, c.lx)) * inv_sigma_w_;
      sum += std::exp(-0.5 * (er * er + ew * ew));
    }
    weight *= options_.z_rand + d.score * std::min(sum, 1.0);
  }
  return weight;
}

std::unique_ptr<MeasurementModel> MakeMeasurementModel(const std::string& name, const map::Map& map,
                                                       MeasurementOptions options) {
  if (name == "contextual") return std::make_unique<ContextualModel>(map, options);
  if (name == "metric") return std::make_unique<MetricModel>(map, options);
  ThrowInput("unknown measurement model '" + name + "': use contextual or metric");
}

}  // namespace semloc::localize
