#include "context/symbol_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/error.h"

namespace semloc::context {
namespace {

// Definitions with round numbers so that the expected values below can be
// computed by hand from eqs 6-8.
map::SymbolDefinitions TestDefinitions() {
  map::SymbolDefinitions d;
  d.distance = {{"nearby", 1.5, 1.0}, {"near", 4.0, 2.5}, {"far", 1e9, 6.0}};
  d.bearing = {"front", "left_front", "left",  "left_rear",
               "rear",  "right_rear", "right", "right_front"};
  d.relation = {"left_far", "left_near", "left_nearby", "right_nearby", "right_near", "right_far"};
  d.relation_upper = {1.5, 4.0};
  d.sigma_r0 = 0.3;
  d.sigma_r_per_m = 0.1;
  d.sigma_omega = 0.15;
  d.sigma_zeta = 0.2;
  return d;
}

TEST(SymbolModelTest, HardSymbolsFollowThresholdsAndSectors) {
  SymbolModel m(TestDefinitions());
  EXPECT_EQ(m.DistanceSymbol(0.5), 0);
  EXPECT_EQ(m.DistanceSymbol(1.5), 1);  // upper bound is exclusive
  EXPECT_EQ(m.DistanceSymbol(3.99), 1);
  EXPECT_EQ(m.DistanceSymbol(40), 2);
  EXPECT_EQ(m.DistanceSymbolSquared(2.0 * 2.0), 1);
  EXPECT_EQ(SymbolModel::BearingSector(0.0), 0);
  EXPECT_EQ(SymbolModel::BearingSector(0.6), 1);   // 34 deg: left_front
  EXPECT_EQ(SymbolModel::BearingSector(-0.6), 7);  // right_front
  EXPECT_EQ(SymbolModel::BearingSector(std::numbers::pi), 4);
  EXPECT_EQ(SymbolModel::BearingSector(-std::numbers::pi / 2), 6);
  EXPECT_EQ(m.BearingName(1), "left_front");
}

TEST(SymbolModelTest, SectorOfVectorAgreesWithAtan2Sector) {
  for (int i = 0; i < 3600; ++i) {
    double a = -std::numbers::pi + (i + 0.5) * 2 * std::numbers::pi / 3600;
    ASSERT_EQ(SymbolModel::BearingSectorOfVector(2 * std::cos(a), 2 * std::sin(a)),
              SymbolModel::BearingSector(a))
        << "angle " << a;
  }
}

TEST(SymbolModelTest, SectorOfVectorOnTheAxesAndAtTheOrigin) {
  // The sector boundaries' neighbours and the degenerate vectors the sweep
  // above does not reach: on an axis the near-axis sector wins, and the
  // zero vector (a landmark at the camera) reads front, as atan2(0, 0) = 0.
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(1, 0), 0);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(0, 1), 2);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(-1, 0), 4);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(0, -1), 6);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(0, 0), 0);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(-0.0, 0), 0);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(1, 1), 1);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(-1, 1), 3);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(-1, -1), 5);
  EXPECT_EQ(SymbolModel::BearingSectorOfVector(1, -1), 7);
}

TEST(SymbolModelTest, DistanceSymbolSquaredAgreesWithDistanceSymbol) {
  SymbolModel m(TestDefinitions());
  // Every 1 cm up to 20 m, and the thresholds themselves (a range on a
  // threshold belongs to the bin above it).
  for (int i = 0; i <= 2000; ++i) {
    double r = i * 0.01;
    ASSERT_EQ(m.DistanceSymbolSquared(r * r), m.DistanceSymbol(r)) << r;
  }
  for (double r : {1.5, 4.0}) EXPECT_EQ(m.DistanceSymbolSquared(r * r), m.DistanceSymbol(r)) << r;
  EXPECT_EQ(m.DistanceSymbolSquared(1e300), m.distance_symbols() - 1);
}

TEST(SymbolModelTest, RelationSideFromBearingDifferenceBandFromDistance) {
  SymbolModel m(TestDefinitions());
  // b to the left of a (larger bearing), 1 m apart: left_nearby (2).
  EXPECT_EQ(m.RelationName(m.RelationSymbol(0.3, 1.0)), "left_nearby");
  EXPECT_EQ(m.RelationName(m.RelationSymbol(-0.3, 2.0)), "right_near");
  EXPECT_EQ(m.RelationName(m.RelationSymbol(-0.3, 9.0)), "right_far");
  EXPECT_EQ(m.RelationName(m.RelationSymbol(0.3, 9.0)), "left_far");
}

TEST(SymbolModelTest, DistanceLikelihoodIsTheMassOfEq6sGaussianInEachThresholdBin) {
  SymbolModel m(TestDefinitions());
  // r~ = 2.0: sigma_r = 0.3 + 0.1 * 2 = 0.5 (grows with distance). Bins from
  // the thresholds 1.5 / 4.0: nearby Phi((1.5 - 2) / 0.5) = Phi(-1) =
  // 0.158655, near Phi(4) - Phi(-1) = 0.999968 - 0.158655 = 0.841313, far
  // 1 - Phi(4) = 3.1671e-5. (Eq 6 around the references 1.0 / 2.5 / 6.0 gave
  // 0.182426 / 0.817574 / 1e-14.)
  EXPECT_DOUBLE_EQ(m.SigmaR(2.0), 0.5);
  std::vector<double> p = m.DistanceLikelihood(2.0);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0], 0.158655, 1e-6);
  EXPECT_NEAR(p[1], 0.841313, 1e-6);
  EXPECT_NEAR(p[2], 3.1671e-5, 1e-9);
  EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-12);
  // r~ = 4.1 m, 0.1 m beyond the near/far threshold (sigma 0.71): far
  // 1 - Phi(-0.1 / 0.71) = 0.556004, near 0.443871. Around the references it
  // read near with 0.74 while the hard symbol of 4.1 m is far.
  p = m.DistanceLikelihood(4.1);
  EXPECT_NEAR(p[2], 0.556004, 1e-6);
  EXPECT_NEAR(p[1], 0.443871, 1e-6);
}

TEST(SymbolModelTest, SoftAndHardSymbolsSwitchAtTheSameBoundaries) {
  // The mass on symbols >= k exceeds 1/2 exactly when the hard symbol is >= k
  // (it is 1/2 at a threshold itself, which the grid avoids): a measurement
  // reads the symbol the pose with that range predicts.
  SymbolModel m(TestDefinitions());
  for (int i = 0; i < 1000; ++i) {
    double r = 0.005 + 0.01 * i;
    std::vector<double> p = m.DistanceLikelihood(r);
    double at_least = 0;
    for (int k = m.distance_symbols() - 1; k >= 1; --k) {
      at_least += p[k];
      ASSERT_EQ(at_least > 0.5, m.DistanceSymbol(r) >= k) << "r " << r << " k " << k;
    }
    auto band = m.RelationLikelihood(0.3, r);  // left side: symbols 2, 1, 0
    ASSERT_EQ(band[0] + band[1] > 0.5 * (band[0] + band[1] + band[2]), m.RelationBand(r) >= 1)
        << "o-o " << r;
    ASSERT_EQ(band[0] > 0.5 * (band[0] + band[1] + band[2]), m.RelationBand(r) >= 2) << "o-o " << r;
  }
  // Bearings: the most likely sector is the hard one (eq 7 around the sector
  // centres; the sectors are equal arcs, so it switches at their boundaries).
  for (int i = 0; i < 720; ++i) {
    double w = -std::numbers::pi + (i + 0.5) * std::numbers::pi / 360;
    auto p = m.BearingLikelihood(w);
    int best = static_cast<int>(std::max_element(p.begin(), p.end()) - p.begin());
    ASSERT_EQ(best, SymbolModel::BearingSector(w)) << "w " << w;
  }
}

TEST(SymbolModelTest, BearingLikelihoodIsEq7WithSigmaOmegaSquared) {
  SymbolModel m(TestDefinitions());
  // w~ = 0.3, sigma_omega = 0.15: front: exp(-0.5 (0.3/0.15)^2) = e^-2 =
  // 0.135335; left_front: centre pi/4, exp(-0.5 (0.485398/0.15)^2) =
  // e^-5.23585 = 0.0053233; others < 1e-10. Normalized: 0.962160, 0.037840.
  auto p = m.BearingLikelihood(0.3);
  EXPECT_NEAR(p[0], 0.962160, 1e-6);
  EXPECT_NEAR(p[1], 0.037840, 1e-6);
  EXPECT_NEAR(p[7], 0.0, 1e-9);
  double total = 0;
  for (double v : p) total += v;
  EXPECT_NEAR(total, 1.0, 1e-12);
  // Circular: a bearing just below +pi and one just above -pi agree.
  auto q1 = m.BearingLikelihood(std::numbers::pi - 0.01);
  auto q2 = m.BearingLikelihood(-std::numbers::pi + 0.01);
  EXPECT_NEAR(q1[4], q2[4], 1e-12);
  EXPECT_GT(q1[4], 0.99);
}

TEST(SymbolModelTest, RelationLikelihoodIsEq8SideTimesBand) {
  SymbolModel m(TestDefinitions());
  // zeta~ = -0.2 (right), d~ = 2.0: P(left) = Phi(-0.2/0.2) = Phi(-1) = 0.158655.
  // Band masses, sigma 0.5, bands 1.5 / 4.0: nearby Phi(-1) = 0.158655, near
  // 0.841313, far 3.2e-5. right_near = 0.841345 * 0.841313 = 0.707834,
  // left_near = 0.158655 * 0.841313 = 0.133479, right_nearby = 0.841345 *
  // 0.158655 = 0.133484.
  auto p = m.RelationLikelihood(-0.2, 2.0);
  EXPECT_NEAR(p[4], 0.707834, 1e-6);  // right_near
  EXPECT_NEAR(p[1], 0.133479, 1e-6);  // left_near
  EXPECT_NEAR(p[3], 0.133484, 1e-6);  // right_nearby
  double total = 0;
  for (double v : p) total += v;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(SymbolModelTest, GaussianMassByHand) {
  // N(0, 1) on [-1, 1]: 2 Phi(1) - 1 = 0.682689; deep in a tail the
  // difference keeps its digits: [8, 9] = Q(8) - Q(9) = 6.2198e-16.
  EXPECT_NEAR(GaussianMass(0, 1, -1, 1), 0.682689, 1e-6);
  EXPECT_NEAR(GaussianMass(0, 1, 8, 9) / 6.2198e-16, 1.0, 1e-4);
  EXPECT_NEAR(GaussianMass(-5, 1, -14, -13) / 6.2198e-16, 1.0, 1e-4);
  EXPECT_EQ(GaussianMass(0, 1, 1, 1), 0.0);
}

TEST(SymbolModelTest, ExpectedAgreementIsFcUnderTheSoftSymbol) {
  // f_c(d) = exp(-d^2): p = (0.2, 0.8, 0), predicted 0:
  // 0.2 * 1 + 0.8 * e^-1 = 0.2 + 0.294304 = 0.494304.
  std::vector<double> p = {0.2, 0.8, 0.0};
  EXPECT_NEAR(ExpectedOrdinalAgreement(p, 0), 0.494304, 1e-6);
  // Circular over 8: mass on sector 7 is one step from sector 0, not seven.
  std::vector<double> q(8, 0.0);
  q[7] = 1.0;
  EXPECT_NEAR(ExpectedCircularAgreement(q, 0), std::exp(-1.0), 1e-12);
  EXPECT_NEAR(ExpectedOrdinalAgreement(q, 0), std::exp(-49.0), 1e-25);
}

TEST(SymbolModelTest, DetectionDistanceIsLawOfCosines) {
  // sqrt(1 + 25 - 10 cos 0.6) = 4.212677.
  EXPECT_NEAR(DetectionDistance(1.0, 0.6, 5.0, 0.0), 4.212677, 1e-6);
}

TEST(SymbolModelTest, RejectsBadDefinitions) {
  map::SymbolDefinitions d = TestDefinitions();
  d.bearing.pop_back();
  EXPECT_THROW(SymbolModel{d}, Error);
  d = TestDefinitions();
  d.relation_upper = {4.0, 1.5};
  EXPECT_THROW(SymbolModel{d}, Error);
  d = TestDefinitions();
  d.sigma_omega = 0;
  EXPECT_THROW(SymbolModel{d}, Error);
}

}  // namespace
}  // namespace semloc::context
