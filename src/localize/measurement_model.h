// Measurement models of the localizer: the paper's contextual model (eq 13)
// and the metric range-bearing baseline it argues against. Both see a frame's
// detections through BeginFrame() and then weight poses with Likelihood().
//
// Shared by both (LandmarkModel):
//  - Data association by mixture: a detection labelled with class c is
//    explained by the map's landmarks of class c; a label that names no class
//    of the map is skipped and counted as unmatched (it cannot inform the
//    pose; the plausibility filter, when configured, rejects such labels
//    before they get here).
//  - Only landmarks the camera could have seen are candidates: within its max
//    range and inside its field of view widened by 3 sigma_omega on each side
//    (a landmark further off-axis cannot have produced the detection), found
//    with Map::LandmarksNear. Queries are cached per 1 m cell of the
//    pose for the frame (radius max_range + the cell's half diagonal), so the
//    cost per particle depends on the local landmark density, not on the
//    map's size.
//  - Line of sight is cached per cache cell too: a landmark whose sight
//    lines from every point of the cell (shrunk by a rounding margin) are
//    clear of walls (no wall meets the convex hull of that box and the
//    landmark) needs no wall test per particle; the other pairs, and poses
//    on the cell's border, call Map::Visible as before, so the cached answer
//    equals Map::Visible's (see MeasurementOptions::cache_sight).
//  - Per frame the detections' classes get slots (one per distinct class);
//    a cell lists its landmarks grouped by slot, so a pose's candidates come
//    out grouped by class without sorting.
//  - Outlier floor, as AMCL's z_rand: each detection contributes
//    z_rand + p(o|z) * term(x), term in [0, 1], so one bad detection scales a
//    particle's weight by at most 1/z_rand instead of zeroing it, and a low
//    recognition score p(o|z) flattens the detection's influence.
//    MeasurementOptions::z_rand sets it; unset, it comes from the map's
//    camera when that states its false_positive_rate lambda (expected false
//    detections a frame, `semloc calibrate`): false detections as a Poisson
//    clutter process spread uniformly over the (class, distance symbol,
//    bearing sector in view) cells, as the planner's sensor model has them
//    (plan/sensor_confusion.h), so that each detection's factor is "a
//    landmark explains it, or clutter does" in the units of term(x). The
//    contextual model's term is eq 10's agreement f_c, a probability over
//    the observed symbols up to the normaliser Z = sum_s f_c(s) (Z_d for
//    distance, averaged over the predicted symbol; Z_b for the bearing), so
//        z_rand = lambda Z_d Z_b / (classes x distance symbols x sectors);
//    eq 10 also multiplies the term by the relation agreement with each
//    other detection of the frame, and a false detection's relations are
//    uniform (as the planner has them), so a frame of n matched detections
//    multiplies each one's floor by (Z_rel / relation symbols)^(n - 1), Z_rel
//    the relations' normaliser (z_rand() reports the floor of a frame's only
//    detection).
//    The metric model's term is the Gaussian of eqs 6-7 without its
//    normaliser 2 pi sigma_r(r) sigma_omega, and clutter is uniform in range
//    and bearing, so its floor depends on the detection's range r:
//        z_rand(r) = lambda 2 pi sigma_r(r) sigma_omega
//                    / (classes x (max_range - min_range) x fov).
//    Neither set nor stated: kDefaultZRand for every detection.
//  - Negative information (eq 9 over the whole class vector), only when the
//    map's camera knows its detection probability p_detect(r)
//    (map::Camera::KnowsDetectionProbability): every landmark that the map
//    says is visible from the pose (Map::Visible: fov, range, height, facing,
//    walls) but whose class the frame did not report multiplies the pose's
//    likelihood by the probability of missing it,
//        miss_floor + (1 - miss_floor) * (1 - p_detect(r_a)),
//    the mixture of "the landmark is hidden by something the map does not
//    hold (a person, an open door) or gone, and then missed for certain"
//    (probability miss_floor) and "in view and missed" (1 - p_detect). One
//    missed landmark thus scales a weight by at least miss_floor, never to 0
//    (the same role z_rand plays for detections). The factor is applied on
//    frames with no detection too (informative()). Without p_detect the
//    models draw nothing from unreported landmarks, as before.
// Parameters (sigmas, symbol thresholds, field of view, range) come from the
// map's camera and symbol definitions.
//
// Not thread-safe (per-frame scratch); one model per filter.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/geometry.h"
#include "context/symbol_model.h"
#include "log/detection_log.h"
#include "map/map.h"

namespace semloc::localize {

// The outlier floor when neither the options nor the map give one.
inline constexpr double kDefaultZRand = 0.05;

struct MeasurementOptions {
  // Outlier floor per detection, in (0, 1]; unset: from the map's camera's
  // false_positive_rate, else kDefaultZRand (see above).
  std::optional<double> z_rand;
  // Probability that a landmark the map shows in view is hidden or gone (see
  // above): the floor of the factor of one missed landmark, in (0, 1].
  double miss_floor = 0.05;
  // Apply negative information when the map knows p_detect (false: never,
  // for comparisons).
  bool negative_information = true;
  double cache_cell = 1.0;  // metres; candidate cache cell
  // Per frame and cache cell, decide once per landmark whether walls can
  // block its sight lines (exact; false tests every pose with Map::Visible).
  bool cache_sight = true;
};

// The two factors of p(z | x, m): the matched detections' terms and the
// negative information of the landmarks in view that were not reported.
struct LikelihoodTerms {
  double detections = 1;
  double negative = 1;
};

class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;
  // Prepares `detections` (already filtered); returns how many name a class
  // of the map (the others are unmatched and ignored).
  virtual int BeginFrame(std::span<const log::Detection> detections) = 0;
  // Number of matched detections of the current frame.
  virtual int matched() const = 0;
  // True when the current frame can tell poses apart: it has matched
  // detections, or the model applies negative information (then a frame
  // with no detection says which landmarks the robot does not see).
  virtual bool informative() const { return matched() > 0; }
  // p(z | x, m) of the current frame (1 when it is not informative).
  virtual double Likelihood(const Pose2& pose) = 0;
  // Likelihood(pose) split into its factors (product = Likelihood); the
  // default has no negative information.
  virtual LikelihoodTerms Terms(const Pose2& pose) { return {Likelihood(pose), 1.0}; }
};

// Common part: class table, detection matching, candidate landmarks.
class LandmarkModel : public MeasurementModel {
 public:
  LandmarkModel(const map::Map& map, MeasurementOptions options);
  int BeginFrame(std::span<const log::Detection> detections) override;
  int matched() const override { return static_cast<int>(dets_.size()); }
  bool informative() const override { return !dets_.empty() || negative_; }
  // Terms(pose).detections * Terms(pose).negative.
  double Likelihood(const Pose2& pose) final;
  LikelihoodTerms Terms(const Pose2& pose) final;

  const map::Map& map() const { return map_; }
  // True when the model applies negative information (the map knows
  // p_detect and the options allow it).
  bool negative_information() const { return negative_; }
  // Where the outlier floor comes from: "option", "map" or "default".
  const char* z_rand_source() const {
    return options_.z_rand ? "option" : floor_from_map_ ? "map" : "default";
  }
  // The floor of a detection (of a frame's only detection, for the
  // contextual model's floor from the map); NaN when it depends on the
  // detection's range (the metric model with the map's floor, see above).
  double z_rand() const { return z_rand_; }

 protected:
  struct MatchedDetection {
    int cls = 0;   // class index
    int slot = 0;  // index of its class among the frame's distinct reported classes
    double score = 1, range = 0, bearing = 0;
  };
  // A landmark within max range of the pose and inside the widened view
  // cone, in the robot frame (x forward, y left).
  struct Candidate {
    int landmark = 0;
    int slot = -1;          // its class's slot; -1 for an unreported class
    double x = 0, y = 0;    // the landmark, world frame
    double wx = 0, wy = 0;  // landmark - pose, world frame
    double lx = 0, ly = 0;  // robot frame
    double r2 = 0;          // squared range
    // No wall can block the sight line from anywhere in the inner box of
    // the pose's cache cell (only computed when sight_needed_).
    bool sight_clear = false;
  };
  // Hook for the models' per-frame tables.
  virtual void PrepareFrame() {}
  // The matched detections' factor of p(z | x, m) for `pose` (dets_ not
  // empty); candidates_ already holds FindCandidates(pose).
  virtual double DetectionLikelihood(const Pose2& pose) = 0;
  // Fills candidates_ for `pose`: first the landmarks of observed classes
  // inside the widened view cone, grouped by slot (slot q's are
  // candidates_[slot_begin_[q] .. slot_begin_[q + 1]), each group in
  // ascending landmark order), then, with negative information, the
  // landmarks of the other classes inside the cone (up to unreported_end_).
  // candidates_ is a buffer as long as the cell's entries: the elements
  // from unreported_end_ on are scratch.
  void FindCandidates(const Pose2& pose);
  // The negative-information factor (header comment) over the unreported
  // candidates.
  double MissFactor(const Pose2& pose) const;
  // Number of distinct classes among the frame's matched detections.
  int slots() const { return static_cast<int>(slot_begin_.size()) - 1; }
  // Number of candidates of observed classes (all slots).
  int observed_candidates() const { return slot_begin_.back(); }

  const map::Map& map_;
  MeasurementOptions options_;
  std::vector<int> landmark_class_;                // class of each landmark
  std::unordered_map<std::string, int> class_of_;  // label -> class
  std::vector<MatchedDetection> dets_;
  std::vector<int> slot_of_class_;     // per class: its slot this frame, -1 when unreported
  std::vector<Candidate> candidates_;  // see FindCandidates
  std::vector<int> slot_begin_;        // slots() + 1 offsets into candidates_
  int unreported_end_ = 0;             // end of the unreported candidates
  bool negative_ = false;
  // The outlier floor (options, else default; a model deriving it from the
  // map's false_positive_rate sets it in its constructor).
  double z_rand_ = kDefaultZRand;
  bool floor_from_map_ = false;  // no option, and the map states its rate
  // The map camera's false_positive_rate divided by the classes of the map:
  // the clutter rate of one class, when the floor comes from the map.
  double class_clutter_rate_ = 0;
  double max_range2_ = 0, min_range2_ = 0;
  double cone_cos_ = -1;       // cos of the candidate cone's half angle
  bool sight_needed_ = false;  // set by models that use Candidate::sight_clear

  // Map::Visible(pose, candidate.landmark) for a candidate found by
  // FindCandidates(pose), skipping the wall test when sight_clear.
  bool CandidateVisible(const Pose2& pose, const Candidate& candidate) const;
  // Map::Visible's tests of a sight_clear candidate (no wall in the way) on
  // its robot-frame vector, in squared / tangent form (equal up to rounding
  // at the boundaries): range and horizontal field of view ...
  bool InRangeAndFieldOfView(const Candidate& c) const;
  // ... and vertical field of view and facing.
  bool InVerticalViewAndFacing(const Candidate& c) const;
  double tan_half_hfov_ = -1;  // < 0: horizontal field of view >= pi

 private:
  // The landmarks near one cache cell, copied into a compact array so that
  // the per-pose loop touches no map::Landmark.
  struct CellEntry {
    double x = 0, y = 0;
    int landmark = 0;
    bool sight_clear = false;
  };
  struct Cell {
    // Landmarks of reported classes grouped by slot (ascending index within
    // a slot), then those of unreported classes (only with negative
    // information).
    std::vector<CellEntry> entries;
    // Slot q's entries are entries[slot_end[q - 1] .. slot_end[q]) (from 0
    // for q = 0); the unreported ones follow slot_end.back().
    std::vector<int> slot_end;
    // The box of poses for which CellEntry::sight_clear holds (the cell,
    // shrunk by a rounding margin).
    Vec2 inner_min, inner_max;
  };
  const Cell& CellCandidates(const Pose2& pose);
  // True when no wall meets the convex hull of the cell [x0, x1] x [y0, y1]
  // and landmark i.
  bool SightClearFromCell(double x0, double y0, double x1, double y1, int i);
  // Walls that can meet a sight line to landmark i (within max range plus
  // two cell diagonals of it), computed on first use.
  const std::vector<int>& WallsNear(int i);
  // Cells of the current frame: cell key -> index into cells_, an
  // open-addressing hash table (linear probing, at most half full, cell < 0:
  // empty) cleared per frame (with std::unordered_map the cell lookup took
  // 1.35 M of FindCandidates' 9.4 M instructions per update of 10,000
  // particles, now 0.84 M). cells_ keeps its vectors' capacity from frame to
  // frame (cells_used_ are live).
  struct CellSlot {
    int64_t key = 0;
    int cell = -1;
  };
  std::vector<CellSlot> cell_table_;
  // The slot of `key` in cell_table_: its own, or the empty one it goes in.
  CellSlot& FindCellSlot(int64_t key);
  std::vector<Cell> cells_;
  size_t cells_used_ = 0;
  std::vector<int> fill_scratch_;    // CellCandidates' counting sort
  int64_t last_key_ = 0;             // cell of the previous query
  const Cell* last_cell_ = nullptr;  // its entry (null: none)
  std::vector<std::vector<int>> walls_near_;
  std::vector<char> walls_near_done_;
  // Per landmark, what InVerticalViewAndFacing needs (so it reads no
  // map::Landmark): the squared height above the camera and the unit front
  // normal.
  struct SightGeometry {
    double dz2 = 0;
    Vec2 facing;
    bool has_facing = false;
  };
  std::vector<SightGeometry> sight_geometry_;
  double tan2_half_vfov_ = -1;  // squared; < 0: vertical field of view >= pi
};

// Eq 13: w = prod_j [p(o|z) p(s|o,z) p(o|x,m) p(s|x,o,m)], per detection j:
//  - recognition p(o|z): the detection's score;
//  - symbol x context term, eqs 5-8 and 10, with soft symbols: the observed
//    symbols are distributions (SymbolModel likelihoods), the particle
//    predicts hard symbols s_x for each candidate landmark a from its pose,
//    and f_c(s - s_x) = exp(-d^2) is replaced by its expectation under the
//    observed distribution. Eq 10 sums over landmarks a of the class:
//    E f_c(s^r) E f_c(s^w) prod_k max_b E f_c(s^zeta_jk - s^zeta_x(a, b)),
//    k the frame's other matched detections and b the candidates of k's class
//    (a max over b instead of eq 10's sum keeps the factor in [0, 1] and
//    independent of how many same-class neighbours the map has; a k with no
//    candidate near the pose leaves the factor at 1, its own term pays). The
//    sum over a is capped at 1.
//  - object term eq 9: exp(-||o - o_x||^2) on the observed class: 1 when the
//    map says a landmark of class c is visible from the pose (Map::Visible:
//    field of view, range, height, facing, walls), exp(-1) when not. The
//    classes the pose predicts but the frame does not report are eq 9's
//    other components: with p_detect known they are the negative-information
//    factor of LandmarkModel (per landmark, 1 - p_detect(r) instead of a
//    fixed exp(-1)); without it they are not penalised (cameras miss
//    detections at a rate nobody stated).
class ContextualModel : public LandmarkModel {
 public:
  ContextualModel(const map::Map& map, MeasurementOptions options = {});
  const context::SymbolModel& symbols() const { return symbols_; }

 private:
  void PrepareFrame() override;
  double DetectionLikelihood(const Pose2& pose) override;
  // Eq 9's object term for the observed class of `slot`: 1 when the map
  // says one of its candidates is visible from the pose, exp(-1) when none
  // is. The one place that decides eq 9 for a detection (a soft
  // field-of-view edge would return a value between the two here).
  double ObjectTerm(const Pose2& pose, int slot) const;
  context::SymbolModel symbols_;
  int nd_ = 0;  // distance symbols
  // The outlier floor of this frame's detections: z_rand_, times
  // relation_clutter_ per other detection when it comes from the map.
  double frame_floor_ = kDefaultZRand;
  double relation_clutter_ = 1;  // Z_rel / relation symbols (header comment)
  // Per matched detection: E f_c tables over the predicted symbol.
  std::vector<double> e_dist_;                                        // j * nd_ + s
  std::vector<std::array<double, context::kBearingSectors>> e_bear_;  // j
  // Eq 10's max over the candidates b of detection k's class, tabulated per
  // frame on the set of relation symbols those candidates have to a: for
  // the pair of detections (j, k) and a set `mask` of relation symbols (bit
  // s for symbol s), best_relation_[mask * n * n + j * n + k] is
  // max_{s in mask} E f_c(s^zeta_jk - s), and 1 for the empty set (a k with
  // no candidate leaves the factor unchanged). Per pose the candidates then
  // need only each one's symbol set per class slot, and the max over b is
  // one lookup, with the same value. Mask-major, so that the few masks a
  // frame's poses produce (one symbol each when every class has one
  // candidate) share cache lines across the pairs.
  static constexpr int kRelationMasks = 1 << context::kRelationSymbols;
  std::vector<double> best_relation_;
  // Per matched detection j: the frame's other matched detections k, in
  // ascending order (the order eq 10's product is taken in), each as the
  // pair's index j * n + k and k's slot.
  struct Partner {
    int pair = 0;
    int slot = 0;
  };
  std::vector<Partner> partners_;    // j * (n - 1) + the k's rank
  std::vector<double> band_upper2_;  // squared o-o band thresholds
  // 1 << SymbolModel::RelationFromSideBand(left, band), tabulated.
  uint8_t relation_bit_[2][3] = {};
  // Per-pose scratch: predicted distance and bearing symbols per candidate;
  // per candidate a and slot q (a * slots() + q) the set of relation
  // symbols s^zeta_x(a, b) of the candidates b != a of slot q; per
  // detection eq 10's context term; eq 9's object term per slot (< 0: not
  // yet computed).
  std::vector<int> dsym_, bsym_;
  std::vector<uint8_t> relation_mask_;
  std::vector<double> context_;
  std::vector<double> slot_object_;
};

// Baseline: per detection, a mixture over the candidate landmarks of its
// class of exp(-(r~ - r_a)^2 / 2 sigma_r^2 - (w~ - w_a)^2 / 2 sigma_w^2),
// capped at 1, with sigma_r = sigma_r0 + sigma_r_per_m * r~ and sigma_w =
// sigma_omega from the map's symbol noise (the same noise the contextual
// model's eqs 6-7 use), and the same recognition weight and floor.
// With p_detect known it applies the same negative information.
class MetricModel : public LandmarkModel {
 public:
  MetricModel(const map::Map& map, MeasurementOptions options = {});

 private:
  void PrepareFrame() override;
  double DetectionLikelihood(const Pose2& pose) override;
  std::vector<double> inv_sigma_r_;
  std::vector<double> floor_;       // per matched detection: its outlier floor
  double clutter_per_sigma_r_ = 0;  // floor_ = this x sigma_r(r) with the map's floor
  double inv_sigma_w_ = 0;
  // Per-pose scratch: range and bearing of each candidate.
  std::vector<double> range_, bearing_;
};

// The outlier floor model `name` uses on `map` with `options`, for reports:
// its value (NaN when it depends on the detection) and its source.
struct OutlierFloor {
  double z_rand = kDefaultZRand;
  const char* source = "default";
};
OutlierFloor DescribeOutlierFloor(const std::string& name, const map::Map& map,
                                  const MeasurementOptions& options);

// "contextual" or "metric"; throws Error(kInput) otherwise.
std::unique_ptr<MeasurementModel> MakeMeasurementModel(const std::string& name, const map::Map& map,
                                                       MeasurementOptions options = {});

}  // namespace semloc::localize
