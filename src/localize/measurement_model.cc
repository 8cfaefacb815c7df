#include "localize/measurement_model.h"

#include <algorithm>
#include <bit>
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

// Eq 10's o-o band of two landmarks from the difference of their map
// positions (so it does not depend on the pose), with the squared
// thresholds band0 < band1: the number of thresholds at or below the
// distance, as SymbolModel::RelationBand, without a branch on it.
int PairBand(double dx, double dy, double band0, double band1) {
  double d2 = dx * dx + dy * dy;
  return static_cast<int>(d2 >= band0) + static_cast<int>(d2 >= band1);
}

}  // namespace

LandmarkModel::LandmarkModel(const map::Map& map, MeasurementOptions options)
    : map_(map), options_(options) {
  if (options_.z_rand) {
    if (!(*options_.z_rand > 0 && *options_.z_rand <= 1))
      ThrowInput("measurement model: z_rand must lie in (0, 1]");
    z_rand_ = *options_.z_rand;
  }
  if (!(options_.cache_cell > 0)) ThrowInput("measurement model: cache cell must be positive");
  if (!(options_.miss_floor > 0 && options_.miss_floor <= 1))
    ThrowInput("measurement model: miss_floor must lie in (0, 1]");
  negative_ = options_.negative_information && map.camera.KnowsDetectionProbability();
  for (const map::Landmark& l : map.landmarks) {
    auto [it, added] = class_of_.emplace(l.cls, static_cast<int>(class_of_.size()));
    landmark_class_.push_back(it->second);
  }
  slot_of_class_.assign(class_of_.size(), -1);
  if (!options_.z_rand && map.camera.KnowsFalsePositiveRate()) {
    floor_from_map_ = true;  // the model's constructor sets z_rand_
    class_clutter_rate_ =
        map.camera.false_positive_rate / static_cast<double>(std::max<size_t>(1, class_of_.size()));
  }
  slot_begin_.assign(1, 0);
  max_range2_ = map.camera.max_range * map.camera.max_range;
  double cone_half = map.camera.fov / 2 + 3 * map.symbols.sigma_omega;
  cone_cos_ = cone_half >= std::numbers::pi ? -1.0 : std::cos(cone_half);
  min_range2_ = map.camera.min_range * map.camera.min_range;
  walls_near_.resize(map.landmarks.size());
  walls_near_done_.assign(map.landmarks.size(), 0);
  for (const map::Landmark& l : map.landmarks) {
    double dz = l.z - map.camera.mount_height;
    sight_geometry_.push_back({dz * dz, {std::cos(l.facing), std::sin(l.facing)}, l.has_facing});
  }
  tan_half_hfov_ = map.camera.fov < std::numbers::pi ? std::tan(map.camera.fov / 2) : -1;
  if (map.camera.vertical_fov < std::numbers::pi) {
    double tan_half_vfov = std::tan(map.camera.vertical_fov / 2);
    tan2_half_vfov_ = tan_half_vfov * tan_half_vfov;
  }
}

int LandmarkModel::BeginFrame(std::span<const log::Detection> detections) {
  dets_.clear();
  std::fill(slot_of_class_.begin(), slot_of_class_.end(), -1);
  // One slot per distinct class among the matched detections, in order of
  // first appearance.
  int slots = 0;
  for (const log::Detection& d : detections) {
    auto it = class_of_.find(d.label);
    if (it == class_of_.end()) continue;
    int& slot = slot_of_class_[it->second];
    if (slot < 0) slot = slots++;
    dets_.push_back({it->second, slot, std::clamp(d.score, 0.0, 1.0), d.range, d.bearing});
  }
  slot_begin_.assign(slots + 1, 0);
  std::fill(cell_table_.begin(), cell_table_.end(), CellSlot{});
  cells_used_ = 0;
  last_cell_ = nullptr;
  PrepareFrame();
  return matched();
}

const LandmarkModel::Cell& LandmarkModel::CellCandidates(const Pose2& pose) {
  double cell_size = options_.cache_cell;
  int64_t cx = static_cast<int64_t>(std::floor(pose.x / cell_size));
  int64_t cy = static_cast<int64_t>(std::floor(pose.y / cell_size));
  int64_t key = (cx << 32) ^ (cy & 0xffffffff);
  // Consecutive particles often share a cell (resampling copies neighbours
  // next to each other).
  if (last_cell_ && key == last_key_) return *last_cell_;
  last_key_ = key;
  CellSlot& slot_of_key = FindCellSlot(key);
  if (slot_of_key.cell >= 0) return *(last_cell_ = &cells_[slot_of_key.cell]);
  slot_of_key = {key, static_cast<int>(cells_used_)};
  if (cells_used_ == cells_.size()) cells_.emplace_back();
  Cell& cell = cells_[cells_used_++];
  last_cell_ = &cell;
  cell.entries.clear();
  cell.slot_end.assign(slots(), 0);
  Vec2 centre{(cx + 0.5) * cell_size, (cy + 0.5) * cell_size};
  double radius = map_.camera.max_range + cell_size * std::numbers::sqrt2 / 2;
  // The sight cache holds for the cell's bounds shrunk a little; a pose
  // outside them (on the cell's border, or just beyond it through rounding
  // in floor()) tests its walls with Map::Visible. Shrinking rather than
  // widening keeps a wall that runs along the border (walls on whole metres,
  // cells of 1 m) from making the whole cell "not clear".
  const double slack = 1e-6 * (1 + std::abs(centre.x) + std::abs(centre.y));
  cell.inner_min = {cx * cell_size + slack, cy * cell_size + slack};
  cell.inner_max = {(cx + 1) * cell_size - slack, (cy + 1) * cell_size - slack};
  auto sight_clear = [&](int i) {
    return options_.cache_sight && SightClearFromCell(cell.inner_min.x, cell.inner_min.y,
                                                      cell.inner_max.x, cell.inner_max.y, i);
  };
  // Ascending landmark indices; grouped by slot with a stable counting sort
  // so each group keeps that order (the order the models sum in).
  const std::vector<int> near = map_.LandmarksNear(centre, radius);
  for (int i : near) {
    int slot = slot_of_class_[landmark_class_[i]];
    if (slot >= 0) ++cell.slot_end[slot];
  }
  for (size_t q = 1; q < cell.slot_end.size(); ++q) cell.slot_end[q] += cell.slot_end[q - 1];
  const size_t observed = cell.slot_end.empty() ? 0 : cell.slot_end.back();
  cell.entries.resize(observed);
  std::vector<int>& fill = fill_scratch_;
  fill.assign(slots(), 0);
  for (int q = 1; q < slots(); ++q) fill[q] = cell.slot_end[q - 1];
  for (int i : near) {
    const map::Landmark& l = map_.landmarks[i];
    int slot = slot_of_class_[landmark_class_[i]];
    if (slot >= 0) {
      cell.entries[fill[slot]++] = {l.x, l.y, i, sight_needed_ && sight_clear(i)};
    } else if (negative_) {
      // Landmarks of unreported classes matter only to negative
      // information, which always asks whether they are visible.
      cell.entries.push_back({l.x, l.y, i, sight_clear(i)});
    }
  }
  return cell;
}

LandmarkModel::CellSlot& LandmarkModel::FindCellSlot(int64_t key) {
  // Grow (and rehash) before the table is half full, so probes stay short.
  if (2 * (cells_used_ + 1) > cell_table_.size()) {
    std::vector<CellSlot> old = std::move(cell_table_);
    cell_table_.assign(std::max<size_t>(64, 2 * old.size()), CellSlot{});
    for (const CellSlot& c : old)
      if (c.cell >= 0) FindCellSlot(c.key) = c;
  }
  const size_t mask = cell_table_.size() - 1;
  // Fibonacci hashing: neighbouring cells spread over the table.
  size_t h = static_cast<size_t>(static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull >> 20) & mask;
  while (cell_table_[h].cell >= 0 && cell_table_[h].key != key) h = (h + 1) & mask;
  return cell_table_[h];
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
  const Cell& cell = CellCandidates(pose);
  const size_t entries = cell.entries.size();
  if (entries == 0) {
    std::fill(slot_begin_.begin(), slot_begin_.end(), 0);
    unreported_end_ = 0;
    return;
  }
  if (candidates_.size() < entries) candidates_.resize(entries);
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double cone_cos2 = cone_cos_ * cone_cos_;
  const bool inner = pose.x >= cell.inner_min.x && pose.x <= cell.inner_max.x &&
                     pose.y >= cell.inner_min.y && pose.y <= cell.inner_max.y;
  // Writes entry e to `out` and says whether it lies inside the view cone.
  // Every entry is written and the count advances by the test's outcome:
  // whether a landmark is in view differs from particle to particle, and a
  // branch on it was mispredicted often enough to cost most of this loop.
  auto in_cone = [&](const CellEntry& e, int slot, Candidate& out) {
    double wx = e.x - pose.x, wy = e.y - pose.y;
    double r2 = wx * wx + wy * wy;
    double lx = c * wx + s * wy, ly = -s * wx + c * wy;
    out = {e.landmark, slot, e.x, e.y, wx, wy, lx, ly, r2, e.sight_clear && inner};
    // Angle to the front <= the cone's half angle, i.e. lx >= cos(half) *
    // range, tested on squares without a sqrt.
    bool in_angle = cone_cos_ >= 0 ? (lx > 0) & (lx * lx >= cone_cos2 * r2)
                                   : (lx >= 0) | (lx * lx <= cone_cos2 * r2);
    return static_cast<int>((r2 <= max_range2_) & in_angle);
  };
  Candidate* out = candidates_.data();
  int count = 0;
  size_t k = 0;
  for (int q = 0; q < slots(); ++q) {
    slot_begin_[q] = count;
    for (const size_t end = cell.slot_end[q]; k < end; ++k)
      count += in_cone(cell.entries[k], q, out[count]);
  }
  slot_begin_[slots()] = count;
  for (; k < entries; ++k) count += in_cone(cell.entries[k], -1, out[count]);
  unreported_end_ = count;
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
  for (int i = observed_candidates(); i < unreported_end_; ++i) {
    const Candidate& c = candidates_[i];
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

bool LandmarkModel::InRangeAndFieldOfView(const Candidate& c) const {
  if (c.r2 < min_range2_ || c.r2 > max_range2_) return false;
  if (tan_half_hfov_ >= 0) return c.lx > 0 && std::abs(c.ly) <= tan_half_hfov_ * c.lx;
  return std::abs(std::atan2(c.ly, c.lx)) <= map_.camera.fov / 2;
}

bool LandmarkModel::InVerticalViewAndFacing(const Candidate& c) const {
  const SightGeometry& g = sight_geometry_[c.landmark];
  if (tan2_half_vfov_ >= 0 && g.dz2 > tan2_half_vfov_ * c.r2) return false;
  return !g.has_facing || -(c.wx * g.facing.x + c.wy * g.facing.y) > 0;
}

bool LandmarkModel::CandidateVisible(const Pose2& pose, const Candidate& c) const {
  if (!c.sight_clear) return map_.Visible(pose, c.landmark);
  return InRangeAndFieldOfView(c) && InVerticalViewAndFacing(c);
}

// ---------------------------------------------------------------------------

ContextualModel::ContextualModel(const map::Map& map, MeasurementOptions options)
    : LandmarkModel(map, options), symbols_(map.symbols) {
  nd_ = symbols_.distance_symbols();
  for (double u : map.symbols.relation_upper) band_upper2_.push_back(u * u);
  sight_needed_ = true;
  frame_floor_ = z_rand_;
  if (floor_from_map_) {
    // Header comment: lambda / classes x Z_d Z_b / (distance symbols x
    // sectors in view), and Z_rel / relation symbols per other detection;
    // a uniform p(s) = 1 makes the Expected*Agreement sums the normalisers
    // (ordinal ones averaged over the predicted symbol).
    auto ordinal_normaliser = [](int symbols) {
      std::vector<double> ones(symbols, 1.0);
      double z = 0;
      for (int s = 0; s < symbols; ++s) z += context::ExpectedOrdinalAgreement(ones, s) / symbols;
      return z;
    };
    std::vector<double> ones_b(context::kBearingSectors, 1.0);
    const double z_b = context::ExpectedCircularAgreement(ones_b, 0);
    z_rand_ = std::min(1.0, class_clutter_rate_ * ordinal_normaliser(nd_) * z_b /
                                (nd_ * map.camera.BearingSectorsInView()));
    relation_clutter_ = ordinal_normaliser(context::kRelationSymbols) / context::kRelationSymbols;
  }
  static_assert(context::kRelationSymbols <= 8, "relation symbol sets are 8-bit masks");
  for (int left = 0; left < 2; ++left)
    for (int band = 0; band < 3; ++band)
      relation_bit_[left][band] =
          static_cast<uint8_t>(1u << context::SymbolModel::RelationFromSideBand(left != 0, band));
}

void ContextualModel::PrepareFrame() {
  size_t n = dets_.size();
  // The clutter floor of a detection with n - 1 partners (header comment).
  frame_floor_ =
      floor_from_map_ && n > 1
          ? std::min(1.0, z_rand_ * std::pow(relation_clutter_, static_cast<double>(n - 1)))
          : z_rand_;
  slot_object_.assign(slots(), -1);
  e_dist_.assign(n * nd_, 0);
  e_bear_.assign(n, {});
  best_relation_.assign(n * n * kRelationMasks, 1.0);
  partners_.clear();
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
      const size_t pair = j * n + k;
      partners_.push_back({static_cast<int>(pair), e.slot});
      std::array<double, context::kRelationSymbols> agreement;
      for (int r = 0; r < context::kRelationSymbols; ++r)
        agreement[r] = context::ExpectedOrdinalAgreement(pz, r);
      // best(mask) = max(best(mask without its lowest symbol), E f_c of that
      // symbol); best(0) stays 1.
      auto best = [&](int mask) -> double& { return best_relation_[mask * n * n + pair]; };
      for (int mask = 1; mask < kRelationMasks; ++mask) {
        double lowest = agreement[std::countr_zero(static_cast<unsigned>(mask))];
        int rest = mask & (mask - 1);
        best(mask) = rest == 0 ? lowest : std::max(best(rest), lowest);
      }
    }
  }
}

double ContextualModel::ObjectTerm(const Pose2& pose, int slot) const {
  for (int a = slot_begin_[slot]; a < slot_begin_[slot + 1]; ++a) {
    const Candidate& ca = candidates_[a];
    if (ca.sight_clear) {
      if (InRangeAndFieldOfView(ca) && InVerticalViewAndFacing(ca)) return 1.0;
      continue;
    }
    // Cheap rejections first: Map::Visible's range and field-of-view tests
    // in squared / tangent form, which skip its wall test for most poses.
    if (ca.r2 < min_range2_) continue;
    if (tan_half_hfov_ >= 0 && (ca.lx <= 0 || std::abs(ca.ly) > tan_half_hfov_ * ca.lx)) continue;
    if (map_.Visible(pose, ca.landmark)) return 1.0;
  }
  return kNotVisible;
}

double ContextualModel::DetectionLikelihood(const Pose2& pose) {
  // Raw pointers into the per-frame and per-pose tables: the loops below
  // store only to locals, so the compiler keeps them in registers.
  const size_t nc = observed_candidates();
  const size_t nslots = slots();
  const Candidate* cand = candidates_.data();
  if (dsym_.size() < nc) {
    dsym_.resize(nc);
    bsym_.resize(nc);
  }
  relation_mask_.assign(nc * nslots, 0);
  int* dsym = dsym_.data();
  int* bsym = bsym_.data();
  uint8_t* mask = relation_mask_.data();
  for (size_t i = 0; i < nc; ++i) {
    dsym[i] = symbols_.DistanceSymbolSquared(cand[i].r2);
    bsym[i] = context::SymbolModel::BearingSectorOfVector(cand[i].lx, cand[i].ly);
  }
  // Eq 10's predicted o-o relations s^zeta_x(a, b), once per pose, as the
  // symbol set of each candidate a towards each slot's candidates b != a.
  // The cross product of the two directions gives the side (exactly
  // antisymmetric, so one product serves both orders), the landmarks' map
  // distance the band. Pairs within a slot are only read when the class has
  // two detections; they are cheaper to set than to skip.
  // a's fields, the band thresholds and the bits (relation_bit_ packed
  // into one word, byte left * 3 + band) are held in locals: the byte stores
  // to the masks may alias anything, and would make the compiler reload
  // them for every pair.
  const double band0 = band_upper2_[0], band1 = band_upper2_[1];
  uint64_t bits = 0;
  for (int left = 0; left < 2; ++left)
    for (int band = 0; band < 3; ++band)
      bits |= static_cast<uint64_t>(relation_bit_[left][band]) << (8 * (left * 3 + band));
  auto bit = [bits](bool left, int band) {
    return static_cast<uint8_t>(bits >> (8 * (static_cast<int>(left) * 3 + band)));
  };
  for (size_t a = 0; a < nc; ++a) {
    const double ax = cand[a].x, ay = cand[a].y, awx = cand[a].wx, awy = cand[a].wy;
    const int a_slot = cand[a].slot;
    uint8_t* mask_of_a = mask + a * nslots;
    for (size_t b = a + 1; b < nc; ++b) {
      const Candidate& cb = cand[b];
      const double cross = awx * cb.wy - awy * cb.wx;
      const int band = PairBand(ax - cb.x, ay - cb.y, band0, band1);
      mask_of_a[cb.slot] |= bit(cross > 0, band);
      mask[b * nslots + a_slot] |= bit(cross < 0, band);
    }
  }
  std::fill(slot_object_.begin(), slot_object_.end(), -1.0);

  const size_t n = dets_.size();
  const MatchedDetection* dets = dets_.data();
  const int* slot_begin = slot_begin_.data();
  const double* e_dist = e_dist_.data();
  const double* best_relation = best_relation_.data();
  const size_t nn = n * n;
  if (context_.size() < n) context_.resize(n);
  double* context = context_.data();
  // Context term, eq 10 (symbol term folded in as expectations), of every
  // detection j: summed over the candidates a of its class; per other
  // detection k the max over the candidates b of its class (1 when it has
  // none). All of them first, then eq 9 and the product below: this loop
  // has no call and no branch on the values, so the products of several
  // detections run side by side.
  for (size_t j = 0; j < n; ++j) {
    const int sj = dets[j].slot;
    const std::array<double, context::kBearingSectors>& e_bear = e_bear_[j];
    const Partner* partners = partners_.data() + j * (n - 1);
    double sum = 0;
    for (int a = slot_begin[sj]; a < slot_begin[sj + 1]; ++a) {
      const uint8_t* mask_of_a = mask + a * nslots;
      double term = e_dist[j * nd_ + dsym[a]] * e_bear[bsym[a]];
      for (size_t p = 0; p + 1 < n; ++p)
        term *= best_relation[mask_of_a[partners[p].slot] * nn + partners[p].pair];
      sum += term;
    }
    context[j] = sum;
  }
  double weight = 1.0;
  for (size_t j = 0; j < n; ++j) {
    if (context[j] == 0) {
      // z_rand + score * object * 0, without computing eq 9.
      weight *= frame_floor_;
      continue;
    }
    // Object term, eq 9, once per class and pose.
    double& object = slot_object_[dets[j].slot];
    if (object < 0) object = ObjectTerm(pose, dets[j].slot);
    weight *= frame_floor_ + dets[j].score * object * std::min(context[j], 1.0);
  }
  return weight;
}

// ---------------------------------------------------------------------------

MetricModel::MetricModel(const map::Map& map, MeasurementOptions options)
    : LandmarkModel(map, options) {
  context::SymbolModel check(map.symbols);  // validates the noise definitions
  inv_sigma_w_ = 1.0 / map.symbols.sigma_omega;
  if (floor_from_map_) {
    z_rand_ = std::nan("");  // per detection
    // Header comment: clutter density lambda / (classes x range span x fov)
    // in the units of the unnormalised Gaussian, per metre of sigma_r.
    const map::Camera& c = map.camera;
    clutter_per_sigma_r_ = class_clutter_rate_ * 2 * std::numbers::pi * map.symbols.sigma_omega /
                           ((c.max_range - c.min_range) * std::min(c.fov, 2 * std::numbers::pi));
  }
}

void MetricModel::PrepareFrame() {
  inv_sigma_r_.clear();
  floor_.clear();
  for (const MatchedDetection& d : dets_) {
    const double sigma_r = map_.symbols.sigma_r0 + map_.symbols.sigma_r_per_m * d.range;
    inv_sigma_r_.push_back(1.0 / sigma_r);
    floor_.push_back(floor_from_map_ ? std::min(1.0, clutter_per_sigma_r_ * sigma_r) : z_rand_);
  }
}

double MetricModel::DetectionLikelihood(const Pose2& /*pose*/) {
  // Range and bearing of each candidate once per pose (a class may have
  // several detections).
  const size_t nc = observed_candidates();
  if (range_.size() < nc) {
    range_.resize(nc);
    bearing_.resize(nc);
  }
  for (size_t i = 0; i < nc; ++i) {
    range_[i] = std::sqrt(candidates_[i].r2);
    bearing_[i] = std::atan2(candidates_[i].ly, candidates_[i].lx);
  }
  double weight = 1.0;
  for (size_t j = 0; j < dets_.size(); ++j) {
    const MatchedDetection& d = dets_[j];
    double sum = 0;
    for (int a = slot_begin_[d.slot]; a < slot_begin_[d.slot + 1]; ++a) {
      double er = (d.range - range_[a]) * inv_sigma_r_[j];
      double ew = AngleDiff(d.bearing, bearing_[a]) * inv_sigma_w_;
      sum += std::exp(-0.5 * (er * er + ew * ew));
    }
    weight *= floor_[j] + d.score * std::min(sum, 1.0);
  }
  return weight;
}

OutlierFloor DescribeOutlierFloor(const std::string& name, const map::Map& map,
                                  const MeasurementOptions& options) {
  std::unique_ptr<MeasurementModel> model = MakeMeasurementModel(name, map, options);
  const auto& landmarks = static_cast<const LandmarkModel&>(*model);
  return {landmarks.z_rand(), landmarks.z_rand_source()};
}

std::unique_ptr<MeasurementModel> MakeMeasurementModel(const std::string& name, const map::Map& map,
                                                       MeasurementOptions options) {
  if (name == "contextual") return std::make_unique<ContextualModel>(map, options);
  if (name == "metric") return std::make_unique<MetricModel>(map, options);
  ThrowInput("unknown measurement model '" + name + "': use contextual or metric");
}

}  // namespace semloc::localize
