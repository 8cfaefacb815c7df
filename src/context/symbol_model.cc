#include "context/symbol_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/error.h"

namespace semloc::context {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSector = std::numbers::pi / 4;

// Phi((x - mean) / sigma), the N(mean, sigma^2) mass below x, and its
// complement, each through erfc so that neither cancels in its own tail.
double MassBelow(double x, double mean, double sigma) {
  return 0.5 * std::erfc(-(x - mean) / (sigma * std::numbers::sqrt2));
}
double MassAbove(double x, double mean, double sigma) {
  return 0.5 * std::erfc((x - mean) / (sigma * std::numbers::sqrt2));
}

// Unnormalized Gaussian density exp(-d^2 / (2 sigma^2)) (eq 7); the
// 1/(sigma sqrt(2 pi)) factor is common to every symbol and cancels in the
// normalization over the alphabet.
double Gauss(double d, double sigma) { return std::exp(-0.5 * (d / sigma) * (d / sigma)); }

// p[k] = mass of N(mean, sigma^2) inside bin k = [upper[k-1], upper[k])
// (bin 0 from -inf; the last upper bound is +inf, so the masses sum to 1):
// the soft symbol of a measurement whose hard symbol the same bounds decide.
void BinMasses(double mean, double sigma, std::span<const double> upper, std::span<double> p) {
  double lower = -kInf;
  for (size_t k = 0; k < upper.size(); ++k) {
    p[k] = GaussianMass(mean, sigma, lower, upper[k]);
    lower = upper[k];
  }
}

// Normalizes in place (the bin masses sum to 1 up to rounding); a vector
// without mass (only with non-finite input) becomes a point mass on
// `fallback`.
template <typename Container>
void Normalize(Container& p, int fallback) {
  double total = 0;
  for (double v : p) total += v;
  if (total > 0 && std::isfinite(total)) {
    for (double& v : p) v /= total;
  } else {
    std::fill(p.begin(), p.end(), 0.0);
    p[fallback] = 1.0;
  }
}

}  // namespace

double GaussianMass(double mean, double sigma, double lower, double upper) {
  if (!(upper > lower)) return 0;
  // Take the difference on the side of the mean where both terms are small.
  if (lower >= mean) return MassAbove(lower, mean, sigma) - MassAbove(upper, mean, sigma);
  if (upper <= mean) return MassBelow(upper, mean, sigma) - MassBelow(lower, mean, sigma);
  return 1 - MassBelow(lower, mean, sigma) - MassAbove(upper, mean, sigma);
}

double SymbolAgreement(int d) { return std::exp(-static_cast<double>(d) * d); }

SymbolModel::SymbolModel(const map::SymbolDefinitions& defs) : defs_(defs) {
  if (defs.distance.empty()) ThrowInput("symbol definitions: no distance symbols");
  if (defs.bearing.size() != kBearingSectors)
    ThrowInput("symbol definitions: need 8 bearing sectors, got " +
               std::to_string(defs.bearing.size()));
  if (defs.relation.size() != kRelationSymbols)
    ThrowInput("symbol definitions: need 6 o-o relation symbols, got " +
               std::to_string(defs.relation.size()));
  if (defs.relation_upper.size() != 2)
    ThrowInput("symbol definitions: need 2 o-o distance bands (nearby, near), got " +
               std::to_string(defs.relation_upper.size()));
  if (!(defs.sigma_r0 > 0) || !(defs.sigma_r_per_m >= 0) || !(defs.sigma_omega > 0) ||
      !(defs.sigma_zeta > 0))
    ThrowInput("symbol definitions: noise sigmas must be positive");
  for (size_t i = 0; i < defs.distance.size(); ++i) {
    double upper = i + 1 == defs.distance.size() ? kInf : defs.distance[i].upper;
    if (!distance_upper_.empty() && !(upper > distance_upper_.back()))
      ThrowInput("symbol definitions: distance thresholds must increase");
    distance_upper_.push_back(upper);
    distance_upper_squared_.push_back(upper * upper);
  }
  if (!(defs.relation_upper[0] > 0) || !(defs.relation_upper[1] > defs.relation_upper[0]))
    ThrowInput("symbol definitions: o-o distance bands must be positive and increase");
  relation_upper_ = {defs.relation_upper[0], defs.relation_upper[1], kInf};
}

int SymbolModel::DistanceSymbol(double range) const {
  for (size_t i = 0; i < distance_upper_.size(); ++i)
    if (range < distance_upper_[i]) return static_cast<int>(i);
  return distance_symbols() - 1;
}

int SymbolModel::BearingSector(double bearing) {
  int k = static_cast<int>(std::lround(NormalizeAngle(bearing) / kSector));
  return ((k % kBearingSectors) + kBearingSectors) % kBearingSectors;
}

int SymbolModel::RelationBand(double oo_distance) const {
  if (oo_distance < relation_upper_[0]) return 0;
  if (oo_distance < relation_upper_[1]) return 1;
  return 2;
}

int SymbolModel::RelationFromSideBand(bool left, int band) { return left ? 2 - band : 3 + band; }

int SymbolModel::RelationSymbol(double bearing_difference, double oo_distance) const {
  return RelationFromSideBand(NormalizeAngle(bearing_difference) > 0, RelationBand(oo_distance));
}

double SymbolModel::SigmaR(double range) const {
  return defs_.sigma_r0 + defs_.sigma_r_per_m * std::max(0.0, range);
}

std::vector<double> SymbolModel::DistanceLikelihood(double range) const {
  std::vector<double> p(distance_upper_.size());
  BinMasses(range, SigmaR(range), distance_upper_, p);
  Normalize(p, DistanceSymbol(range));
  return p;
}

std::array<double, kBearingSectors> SymbolModel::BearingLikelihood(double bearing) const {
  std::array<double, kBearingSectors> p{};
  for (int s = 0; s < kBearingSectors; ++s)
    p[s] = Gauss(AngleDiff(s * kSector, bearing), defs_.sigma_omega);
  Normalize(p, BearingSector(bearing));
  return p;
}

std::array<double, kRelationSymbols> SymbolModel::RelationLikelihood(double bearing_difference,
                                                                     double oo_distance) const {
  double zeta = NormalizeAngle(bearing_difference);
  // The side's boundary is zeta = 0, the same as RelationSymbol's.
  double p_left = MassAbove(0, zeta, defs_.sigma_zeta);
  std::array<double, 3> band{};
  BinMasses(oo_distance, SigmaR(oo_distance), relation_upper_, band);
  Normalize(band, RelationBand(oo_distance));
  std::array<double, kRelationSymbols> p{};
  for (int b = 0; b < 3; ++b) {
    p[RelationFromSideBand(true, b)] = p_left * band[b];
    p[RelationFromSideBand(false, b)] = (1 - p_left) * band[b];
  }
  return p;
}

const std::string& SymbolModel::DistanceName(int s) const { return defs_.distance.at(s).name; }
const std::string& SymbolModel::BearingName(int s) const { return defs_.bearing.at(s); }
const std::string& SymbolModel::RelationName(int s) const { return defs_.relation.at(s); }

double ExpectedOrdinalAgreement(std::span<const double> p, int predicted) {
  double e = 0;
  for (size_t s = 0; s < p.size(); ++s)
    e += p[s] * SymbolAgreement(static_cast<int>(s) - predicted);
  return e;
}

double ExpectedCircularAgreement(std::span<const double> p, int predicted) {
  int n = static_cast<int>(p.size());
  double e = 0;
  for (int s = 0; s < n; ++s) {
    int d = std::abs(s - predicted) % n;
    e += p[s] * SymbolAgreement(std::min(d, n - d));
  }
  return e;
}

double DetectionDistance(double range_a, double bearing_a, double range_b, double bearing_b) {
  double d2 = range_a * range_a + range_b * range_b -
              2 * range_a * range_b * std::cos(bearing_a - bearing_b);
  return std::sqrt(std::max(0.0, d2));
}

}  // namespace semloc::context
