#include "localize/measurement_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace semloc::localize {
namespace {

// exp(-1): eq 9's value for an observed class the pose cannot see.
const double kNotVisible = std::exp(-1.0);

double Cross(Vec2 o, Vec2 a, Vec2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// p inside or on the triangle abc (either orientation).
bool InTriangle(Vec2 p, Vec2 a, Vec2 b, Vec2 c) {
  double d1 = Cross(a, b, p), d2 = Cross(b, c, p), d3 = Cross(c, a, p);
  bool neg = d1 < 0 || d2 < 0 || d3<0, pos = d1> 0 || d2 > 0 || d3 > 0;
  return !(neg && pos);
}

}  // namespace

LandmarkModel::LandmarkModel(const map::Map& map, MeasurementOptions options)
    : map_(map), options_(options) {
  if (!(options_.z_rand > 0)) ThrowInput("measurement model: z_rand must be positive");
  if (!(options_.cache_cell > 0)) ThrowInput("measurement model: cache cell must be positive");
  if (!(options_.miss_floor > 0 && options_.miss_floor <= 1))
    ThrowInput("measurement model: miss_floor must lie in (0, 1]");
  negative_ = options_.negative_information && map.camera.KnowsDetectionProbability();
  for (const map::Landmark& l : map.landmarks) {
    auto [it, added] = class_of_.emplace(l.cls, static_cast<int>(class_of_.size()));
    landmark_class_.push_back(it->second);
  }
  class_observed_.assign(class_of_.size(), 0);
  max_range2_ = map.camera.max_range * map.camera.max_range;
  double cone_half = map.camera.fov / 2 + 3 * map.symbols.sigma_omega;
  cone_cos_ = cone_half >= std::numbers::pi ? -1.0 : std::cos(cone_half);
  min_range2_ = map.camera.min_range * map.camera.min_range;
  walls_near_.resize(map.landmarks.size());
  walls_near_done_.assign(map.landmarks.size(), 0);
  for (const map::Landmark& l : map.landmarks)
    facing_dir_.push_back({std::cos(l.facing), std::sin(l.facing)});
  tan_half_hfov_ = map.camera.fov < std::numbers::pi ? std::tan(map.camera.fov / 2) : -1;
  tan_half_vfov_ =
      map.camera.vertical_fov < std::numbers::pi ? std::tan(map.camera.vertical_fov / 2) : -1;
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
  last_cell_ = nullptr;
  PrepareFrame();
  return matched();
}

const std::vector<LandmarkModel::CellEntry>& LandmarkModel::CellCandidates(const Pose2& pose) {
  double cell = options_.cache_cell;
  int64_t cx = static_cast<int64_t>(std::floor(pose.x / cell));
  int64_t cy = static_cast<int64_t>(std::floor(pose.y / cell));
  int64_t key = (cx << 32) ^ (cy & 0xffffffff);
  // Consecutive particles often share a cell (resampling copies neighbours
  // next to each other); element references of an unordered_map stay valid.
  if (last_cell_ && key == last_key_) return *last_cell_;
  auto [it, added] = cell_cache_.try_emplace(key);
  last_key_ = key;
  last_cell_ = &it->second;
  if (added) {
    Vec2 centre{(cx + 0.5) * cell, (cy + 0.5) * cell};
    double radius = map_.camera.max_range + cell * std::numbers::sqrt2 / 2;
    // The cell's bounds, widened a little so that rounding in floor() never
    // leaves a pose of this cell outside them.
    const double slack = 1e-6 * (1 + std::abs(centre.x) + std::abs(centre.y));
    for (int i : map_.LandmarksNear(centre, radius)) {
      // Landmarks of unreported classes matter only to negative information,
      // which always asks whether they are visible.
      bool observed = class_observed_[landmark_class_[i]] != 0;
      if (!observed && !negative_) continue;
      bool clear = (observed ? sight_needed_ : true) && options_.cache_sight &&
                   SightClearFromCell(cx * cell - slack, cy * cell - slack, (cx + 1) * cell + slack,
                                      (cy + 1) * cell + slack, i);
      it->second.push_back({i, clear, observed});
    }
  }
  return it->second;
}

const std::vector<int>& LandmarkModel::WallsNear(int i) {
  if (!walls_near_done_[i]) {
    walls_near_done_[i] = 1;
    const map::Landmark& l = map_.landmarks[i];
    double reach = map_.camera.max_range + 2 * options_.cache_cell * std::numbers::sqrt2;
    for (size_t w = 0; w < map_.walls.size(); ++w)
      if (PointSegmentDistance({l.x, l.y}, map_.walls[w].a, map_.walls[w].b) <= reach)
        walls_near_[i].push_back(static_cast<int>(w));
  }
  return walls_near_[i];
}

bool LandmarkModel::SightClearFromCell(double x0, double y0, double x1, double y1, int i) {
  // Every sight line of Map::Visible runs from a pose in the cell towards the
  // landmark and stops short of it, so it lies in the convex hull of the cell
  // and the landmark. That hull is covered by the fan of triangles (landmark,
  // corner k, corner k+1); a wall meets the fan only if it crosses one of
  // the fan's edges or has an end inside a triangle.
  const map::Landmark& l = map_.landmarks[i];
  Vec2 p{l.x, l.y};
  const Vec2 corner[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  for (int w : WallsNear(i)) {
    Vec2 a = map_.walls[w].a, b = map_.walls[w].b;
    for (int k = 0; k < 4; ++k) {
      Vec2 c = corner[k], d = corner[(k + 1) % 4];
      if (SegmentsIntersect(a, b, p, c) || SegmentsIntersect(a, b, c, d) ||
          InTriangle(a, p, c, d) || InTriangle(b, p, c, d))
        return false;
    }
  }
  return true;
}

void LandmarkModel::FindCandidates(const Pose2& pose) {
  candidates_.clear();
  unreported_.clear();
  const std::vector<CellEntry>& cell = CellCandidates(pose);
  double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (const CellEntry& e : cell) {
    int i = e.landmark;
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
    (e.observed ? candidates_ : unreported_)
        .push_back({i, landmark_class_[i], wx, wy, lx, ly, r2, e.sight_clear});
  }
}

double LandmarkModel::MissFactor(const Pose2& pose) const {
  // Eq 9, p(o | x, m) = exp(-||o - o_x||^2), compares the whole class
  // vector: a class the pose predicts but the frame lacks counts as much as
  // one reported but not predicted. With the camera's detection probability
  // known, that component is the probability of the miss itself: a landmark
  // in view at range r goes unreported with 1 - p_detect(r), mixed with
  // miss_floor for "hidden by something unmapped, or gone" (the header
  // comment), so that a map error costs a pose a bounded factor.
  // Each landmark in view is reported independently with p_detect(r) (the
  // camera's sensor model), so the probability that none of the unreported
  // ones was reported is the product over landmarks, not over classes: two
  // look-alikes in view and neither reported is less likely than one.
  // Landmarks of reported classes are left out: the detections are
  // associated by mixture, so which of them went unreported is unknown.
  const double floor = options_.miss_floor;
  double factor = 1.0;
  for (const Candidate& c : unreported_) {
    if (!CandidateVisible(pose, c)) continue;
    double p_detect = map_.camera.DetectionProbability(std::sqrt(c.r2));
    factor *= floor + (1 - floor) * (1 - p_detect);
  }
  return factor;
}

LikelihoodTerms LandmarkModel::Terms(const Pose2& pose) {
  LikelihoodTerms t;
  if (!informative()) return t;
  FindCandidates(pose);
  if (!dets_.empty()) t.detections = DetectionLikelihood(pose);
  if (negative_) t.negative = MissFactor(pose);
  return t;
}

double LandmarkModel::Likelihood(const Pose2& pose) {
  LikelihoodTerms t = Terms(pose);
  return t.detections * t.negative;
}

bool LandmarkModel::CandidateVisible(const Pose2& pose, const Candidate& c) const {
  if (!c.sight_clear) return map_.Visible(pose, c.landmark);
  // Map::Visible's other tests on the candidate's robot-frame vector, in
  // squared / tangent form (equal up to rounding at the boundaries).
  const map::Landmark& l = map_.landmarks[c.landmark];
  const map::Camera& cam = map_.camera;
  if (c.r2 < cam.min_range * cam.min_range || c.r2 > cam.max_range * cam.max_range) return false;
  if (tan_half_hfov_ >= 0) {
    if (c.lx <= 0 || std::abs(c.ly) > tan_half_hfov_ * c.lx) return false;
  } else if (std::abs(std::atan2(c.ly, c.lx)) > cam.fov / 2) {
    return false;
  }
  double dz = l.z - cam.mount_height;
  if (tan_half_vfov_ >= 0 && dz * dz > tan_half_vfov_ * tan_half_vfov_ * c.r2) return false;
  const Vec2& n = facing_dir_[c.landmark];
  if (l.has_facing && -(c.wx * n.x + c.wy * n.y) <= 0) return false;
  return true;
}

// ---------------------------------------------------------------------------

ContextualModel::ContextualModel(const map::Map& map, MeasurementOptions options)
    : LandmarkModel(map, options), symbols_(map.symbols) {
  nd_ = symbols_.distance_symbols();
  for (double u : map.symbols.relation_upper) band_upper2_.push_back(u * u);
  tan_half_fov_ = map.camera.fov < std::numbers::pi ? std::tan(map.camera.fov / 2) : -1;
  class_visible_.assign(class_observed_.size(), -1);
  sight_needed_ = true;
}

void ContextualModel::PrepareFrame() {
  size_t n = dets_.size();
  // One slot per distinct class among the frame's detections.
  slot_of_class_.assign(class_observed_.size(), -1);
  slot_classes_ = 0;
  det_slot_.resize(n);
  for (size_t j = 0; j < n; ++j) {
    int& slot = slot_of_class_[dets_[j].cls];
    if (slot < 0) slot = static_cast<int>(slot_classes_++);
    det_slot_[j] = slot;
  }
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

double ContextualModel::DetectionLikelihood(const Pose2& pose) {
  size_t nc = candidates_.size();
  dsym_.resize(nc);
  bsym_.resize(nc);
  for (size_t i = 0; i < nc; ++i) {
    dsym_[i] = symbols_.DistanceSymbolSquared(candidates_[i].r2);
    bsym_[i] = context::SymbolModel::BearingSectorOfVector(candidates_[i].lx, candidates_[i].ly);
  }
  for (const MatchedDetection& d : dets_) class_visible_[d.cls] = -1;
  // Candidates grouped by the slot of their class (counting sort, stable so
  // the sums below run in candidate order): the loops over a and b visit
  // only landmarks of the class they need.
  size_t slots = slot_classes_;
  slot_begin_.assign(slots + 1, 0);
  for (size_t i = 0; i < nc; ++i) ++slot_begin_[slot_of_class_[candidates_[i].cls] + 1];
  for (size_t q = 0; q < slots; ++q) slot_begin_[q + 1] += slot_begin_[q];
  slot_items_.resize(nc);
  slot_fill_.assign(slot_begin_.begin(), slot_begin_.end() - 1);
  for (size_t i = 0; i < nc; ++i)
    slot_items_[slot_fill_[slot_of_class_[candidates_[i].cls]]++] = static_cast<int>(i);

  size_t n = dets_.size();
  double weight = 1.0;
  for (size_t j = 0; j < n; ++j) {
    const MatchedDetection& d = dets_[j];
    const int sj = det_slot_[j];
    // Context term, eq 10 (symbol term folded in as expectations).
    double context = 0;
    for (int ia = slot_begin_[sj]; ia < slot_begin_[sj + 1]; ++ia) {
      const int a = slot_items_[ia];
      const Candidate& ca = candidates_[a];
      double term = e_dist_[j * nd_ + dsym_[a]] * e_bear_[j][bsym_[a]];
      for (size_t k = 0; k < n && term > 0; ++k) {
        if (k == j) continue;
        const int sk = det_slot_[k];
        double best = -1;
        for (int ib = slot_begin_[sk]; ib < slot_begin_[sk + 1]; ++ib) {
          const int b = slot_items_[ib];
          if (b == a) continue;
          const Candidate& cb = candidates_[b];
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
      for (int ia = slot_begin_[sj]; ia < slot_begin_[sj + 1] && !visible; ++ia) {
        const Candidate& ca = candidates_[slot_items_[ia]];
        if (ca.r2 < min_range2_) continue;
        if (tan_half_fov_ >= 0 && (ca.lx <= 0 || std::abs(ca.ly) > tan_half_fov_ * ca.lx)) continue;
        visible = CandidateVisible(pose, ca) ? 1 : 0;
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

double MetricModel::DetectionLikelihood(const Pose2& /*pose*/) {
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
