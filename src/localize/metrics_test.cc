#include "localize/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace semloc::localize {
namespace {

std::vector<FrameRecord> Records(const std::vector<double>& errors, double dt) {
  std::vector<FrameRecord> r;
  for (size_t i = 0; i < errors.size(); ++i)
    r.push_back({i * dt, true, errors[i], errors[i] < 0.5, 1.0 + i});
  return r;
}

TEST(MetricsTest, ConvergesAtFirstFrameThatHoldsForTenSeconds) {
  // Frames every 2 s: errors 3, 2, 0.5 (t = 4), 1.5 (t = 6), then 0.2 from
  // t = 8 on, for 12 frames (to t = 30). t = 4 does not hold (t = 6 bad);
  // t = 8 holds through t = 18: time_to_converge_s = 8.
  std::vector<double> e = {3, 2, 0.5, 1.5};
  for (int i = 0; i < 12; ++i) e.push_back(0.2);
  RunMetrics m;
  ComputeMetrics(Records(e, 2.0), m);
  EXPECT_TRUE(m.converged);
  ASSERT_TRUE(m.time_to_converge_s.has_value());
  EXPECT_DOUBLE_EQ(*m.time_to_converge_s, 8.0);
  EXPECT_NEAR(*m.ate_rmse_converged_m, 0.2, 1e-12);
  // ATE over all 16: sqrt((9 + 4 + 0.25 + 2.25 + 12 * 0.04) / 16) = sqrt(15.98 / 16).
  ASSERT_TRUE(m.ate_rmse_m.has_value() && m.node_accuracy.has_value());
  EXPECT_NEAR(*m.ate_rmse_m, std::sqrt(15.98 / 16), 1e-12);
  EXPECT_NEAR(*m.node_accuracy, 12.0 / 16, 1e-12);  // errors < 0.5 marked correct
  EXPECT_EQ(m.frames, 16);
  // update_ms = 1..16: mean 8.5, p99 = the 16th value.
  EXPECT_DOUBLE_EQ(m.mean_update_ms, 8.5);
  EXPECT_DOUBLE_EQ(m.p99_update_ms, 16.0);
}

TEST(MetricsTest, NotConvergedWhenTheLogEndsTooSoon) {
  RunMetrics m;
  ComputeMetrics(Records({3, 0.1, 0.1, 0.1}, 2.0), m);  // good for only 4 s
  EXPECT_FALSE(m.converged);
  EXPECT_FALSE(m.time_to_converge_s.has_value());
  nlohmann::json j = m.ToJson();
  EXPECT_TRUE(j["time_to_converge_s"].is_null());
  EXPECT_TRUE(j["ate_rmse_converged_m"].is_null());
  for (const char* key : {"ate_rmse_m", "converged", "node_accuracy", "frames", "detections_in",
                          "detections_rejected", "mean_update_ms", "p99_update_ms"})
    EXPECT_TRUE(j.contains(key)) << key;
}

}  // namespace
}  // namespace semloc::localize
