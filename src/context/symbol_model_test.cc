#include "context/symbol_model.h"

#include <gtest/gtest.h>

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

TEST(SymbolModelTest, RelationSideFromBearingDifferenceBandFromDistance) {
  SymbolModel m(TestDefinitions());
  // b to the left of a (larger bearing), 1 m apart: left_nearby (2).
  EXPECT_EQ(m.RelationName(m.RelationSymbol(0.3, 1.0)), "left_nearby");
  EXPECT_EQ(m.RelationName(m.RelationSymbol(-0.3, 2.0)), "right_near");
  EXPECT_EQ(m.RelationName(m.RelationSymbol(-0.3, 9.0)), "right_far");
  EXPECT_EQ(m.RelationName(m.RelationSymbol(0.3, 9.0)), "left_far");
}

TEST(SymbolModelTest, DistanceLikelihoodIsEq6Normalized) {
  SymbolModel m(TestDefinitions());
  // r~ = 2.0: sigma_r = 0.3 + 0.1 * 2 = 0.5 (grows with distance).
  EXPECT_DOUBLE_EQ(m.SigmaR(2.0), 0.5);
  // Unnormalized N(r^s - r~): nearby exp(-0.5 (-1/0.5)^2) = e^-2 = 0.135335,
  // near exp(-0.5 (0.5/0.5)^2) = e^-0.5 = 0.606531, far e^-32 ~ 1.3e-14.
  // Normalized: 0.135335 / 0.741866 = 0.182426, 0.606531 / 0.741866 = 0.817574.
  std::vector<double> p = m.DistanceLikelihood(2.0);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0], 0.182426, 1e-6);
  EXPECT_NEAR(p[1], 0.817574, 1e-6);
  EXPECT_NEAR(p[2], 0.0, 1e-12);
  EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-12);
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
  // Band references: 1.5/2 = 0.75, (1.5+4)/2 = 2.75, 4 + 2.5/2 = 5.25.
  ASSERT_EQ(m.relation_references().size(), 3u);
  EXPECT_DOUBLE_EQ(m.relation_references()[2], 5.25);
  // zeta~ = -0.2 (right), d~ = 2.0: P(left) = Phi(-0.2/0.2) = Phi(-1) = 0.158655.
  // Band, sigma 0.5: e^-3.125 = 0.043937, e^-1.125 = 0.324652, e^-21.125;
  // normalized 0.119203, 0.880797. right_near = 0.841345 * 0.880797 = 0.741054,
  // left_near = 0.158655 * 0.880797 = 0.139743, right_nearby = 0.100291.
  auto p = m.RelationLikelihood(-0.2, 2.0);
  EXPECT_NEAR(p[4], 0.741054, 1e-6);  // right_near
  EXPECT_NEAR(p[1], 0.139743, 1e-6);  // left_near
  EXPECT_NEAR(p[3], 0.100291, 1e-6);  // right_nearby
  double total = 0;
  for (double v : p) total += v;
  EXPECT_NEAR(total, 1.0, 1e-12);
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
