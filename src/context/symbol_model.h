// SymbolModel: the qualitative abstraction of the paper's section II.A and
// eqs 5-8. Turns metric camera measurements (range r~, bearing w~, and the
// relation between two detections) into the map's qualitative symbols, both
// as the single most likely symbol and as a distribution over the symbol
// alphabet (the soft likelihoods the localizer uses).
//
// Encodings (DESIGN "Ontology and contextual map"): distance symbols are
// ordinal 0..D-1 (nearby, near, far); bearing sectors are circular 0..7,
// sector k centred on k*pi/4 counter-clockwise from the robot's front; o-o
// relation symbols are ordinal 0..5 = left_far, left_near, left_nearby,
// right_nearby, right_near, right_far. Relation(a, b) says on which side of a
// the object b lies as seen by the robot (left when b's bearing is larger)
// and in which o-o distance band, as in the paper's Table I (o2 is right of
// o1 there: right_near(o1, o2)).
//
// All parameters come from map::SymbolDefinitions; nothing is a constant
// here. The model is immutable after construction and thread-safe.
#pragma once

#include <array>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "map/map.h"

namespace semloc::context {

inline constexpr int kBearingSectors = 8;
inline constexpr int kRelationSymbols = 6;

// f_c of eq 10 on symbol encodings: exp(-d^2), d the ordinal or circular
// index difference.
double SymbolAgreement(int d);

class SymbolModel {
 public:
  // Throws Error(kInput) when the definitions cannot define the alphabets
  // (no distance symbols, not 8 bearing names, not 6 relation names or not
  // 2 relation bands, non-increasing thresholds).
  explicit SymbolModel(const map::SymbolDefinitions& defs);

  int distance_symbols() const { return static_cast<int>(distance_upper_.size()); }
  const map::SymbolDefinitions& definitions() const { return defs_; }

  // Most likely symbols (the thresholds of the map).
  int DistanceSymbol(double range) const;
  // Same from a squared range (no sqrt on the localizer's hot path).
  int DistanceSymbolSquared(double range_squared) const;
  static int BearingSector(double bearing);
  // Sector of the robot-frame direction (x forward, y left) without atan2.
  static int BearingSectorOfVector(double x, double y);
  // Relation of b relative to a: side from the sign of the bearing
  // difference (b left of a when bearing_b > bearing_a), band from the o-o
  // distance.
  int RelationSymbol(double bearing_difference, double oo_distance) const;
  int RelationBand(double oo_distance) const;
  static int RelationFromSideBand(bool left, int band);

  // sigma_r of eq 6: grows linearly with range (map: sigma_r0 + per_m * r).
  double SigmaR(double range) const;

  // Soft symbols of a measurement (eqs 6-8). The distance symbol and the
  // o-o band are the mass of the measurement's Gaussian inside the bin of
  // every symbol, with the thresholds the hard symbols above use, so that a
  // measurement and a pose that agree on the metric value agree on its most
  // likely symbol (both switch at the same threshold).
  //
  // Departure from the paper's eq 6: eq 6 writes p(s^r | o, z) as
  // N(r^s - r~; sigma_r^2) around a reference range r^s per symbol,
  // normalized over the alphabet. With sigma_r depending on r~ only, that
  // distribution's most likely symbol changes at the midpoint of two
  // references, not at the threshold (`upper`) that eq 5 and the particle's
  // predicted symbol use: with thresholds 1.5 / 4.0 and references
  // 1.0 / 2.5 / 6.0 m an exact measurement at 4.1 m read `near` (p 0.74)
  // while the pose 4.1 m from the landmark predicts `far`, so eq 10
  // penalised poses for being right (MRCLAM robot 2: 6.7 nats over 7.7 s,
  // docs/localizer.md). The bin mass keeps eq 6's Gaussian and sigma_r(r~)
  // and reads "the symbol whose bin holds the true range". The references
  // are then not used by the localizer (the planner still uses them as a
  // symbol's typical range). Eq 8's band had the same flaw (references at
  // the band midpoints put its first boundary at 1.75 m for a 1.5 m
  // threshold). Eq 7 stays a Gaussian around the sector centres: the
  // sectors are equal arcs whose boundaries are the midpoints of their
  // centres, so it already switches where the hard sector does (the sector
  // mass was measured too and was worse on the semantic map).

  // Eq 6: p(s^r = k | o, z) = Phi((u_k - r~) / sigma_r(r~)) -
  // Phi((u_{k-1} - r~) / sigma_r(r~)), u the distance thresholds (u_{-1} =
  // -inf, u_{D-1} = +inf).
  std::vector<double> DistanceLikelihood(double range) const;
  // Eq 7 (read sigma_omega^2): N(w^s - w~, sigma_omega^2) with w^s = k*pi/4
  // and the circular difference, normalized over the 8 sectors.
  std::array<double, kBearingSectors> BearingLikelihood(double bearing) const;
  // Eq 8: the relation symbol's two components. The side: P(left) = mass of
  // N(zeta~, sigma_zeta^2) above 0 = Phi(zeta~ / sigma_zeta) (the boundary
  // of RelationSymbol). The band: the mass of N(d~, SigmaR(d~)^2) inside
  // each o-o band [relation_upper] (o-o distances are as uncertain as
  // ranges). The six symbols get P(side) * P(band); the result sums to 1.
  std::array<double, kRelationSymbols> RelationLikelihood(double bearing_difference,
                                                          double oo_distance) const;

  // Names of the encodings.
  const std::string& DistanceName(int s) const;
  const std::string& BearingName(int s) const;
  const std::string& RelationName(int s) const;

 private:
  map::SymbolDefinitions defs_;
  std::vector<double> distance_upper_;          // last is +inf
  std::vector<double> distance_upper_squared_;  // for DistanceSymbolSquared
  std::vector<double> relation_upper_;          // 3 bands, last +inf
};

// The two symbol functions of the localizer's per-particle loop, inline and
// without branches on the measurement: which bin or sector a particle's
// landmark falls in changes from particle to particle, and the branches of
// the first-match forms were mispredicted often enough to dominate them.

inline int SymbolModel::DistanceSymbolSquared(double range_squared) const {
  // The first bin whose upper threshold exceeds the range, as the number of
  // thresholds it does not lie below (they increase; the last is +inf and
  // not counted, so a NaN lands in the last bin as in a first-match scan).
  int symbol = 0;
  for (size_t i = 0; i + 1 < distance_upper_squared_.size(); ++i)
    symbol += static_cast<int>(!(range_squared < distance_upper_squared_[i]));
  return symbol;
}

inline int SymbolModel::BearingSectorOfVector(double x, double y) {
  // tan(pi/8): the sector boundaries lie at +-pi/8 around each axis and
  // diagonal, so two comparisons find the octant pair without atan2.
  constexpr double kTan = 0.41421356237309503;
  const double ax = std::abs(x), ay = std::abs(y);
  // Sector by (near the x axis, near the y axis, x >= 0, y > 0): near the x
  // axis front (0) or rear (4); else near the y axis left (2) or right (6);
  // else the diagonal of the quadrant (x != 0 and y != 0 there).
  static constexpr int kSectorOf[16] = {5, 3, 7, 1, 6, 2, 6, 2, 4, 4, 0, 0, 4, 4, 0, 0};
  const int key = static_cast<int>(ay <= kTan * ax) << 3 | static_cast<int>(ax <= kTan * ay) << 2 |
                  static_cast<int>(x >= 0) << 1 | static_cast<int>(y > 0);
  return kSectorOf[key];
}

// Mass of N(mean, sigma^2) on [lower, upper] (either bound may be
// infinite): Phi((upper - mean) / sigma) - Phi((lower - mean) / sigma),
// computed without cancellation in the tails.
double GaussianMass(double mean, double sigma, double lower, double upper);

// Expected f_c under a soft observed symbol: sum_s p(s) exp(-(s - predicted)^2)
// for ordinal alphabets, and with the circular difference for bearings. The
// localizer tabulates these once per detection and frame.
double ExpectedOrdinalAgreement(std::span<const double> p, int predicted);
double ExpectedCircularAgreement(std::span<const double> p, int predicted);

// The o-o distance between two detections from their ranges and bearings
// (law of cosines).
double DetectionDistance(double range_a, double bearing_a, double range_b, double bearing_b);

}  // namespace semloc::context
