#include "service/metrics.h"

#include <gtest/gtest.h>

#include <string>

namespace semloc::service {
namespace {

bool Has(const std::string& text, const std::string& line) {
  return text.find(line + "\n") != std::string::npos;
}

TEST(Metrics, CountsByEndpointAndCodeWithCumulativeBuckets) {
  Metrics m;
  m.Record("POST /query", 200, 0.0007);
  m.Record("POST /query", 200, 0.02);
  m.Record("POST /query", 400, 3.0);
  m.Record("GET /health", 200, 0.0001);
  EXPECT_EQ(m.total(), 4u);
  std::string t = m.RenderPrometheus({{"semloc_facts", "Facts.", 42, false}});
  EXPECT_TRUE(Has(t, "# TYPE semloc_requests_total counter"));
  EXPECT_TRUE(Has(t, "semloc_requests_total{endpoint=\"POST /query\",code=\"200\"} 2"));
  EXPECT_TRUE(Has(t, "semloc_requests_total{endpoint=\"POST /query\",code=\"400\"} 1"));
  EXPECT_TRUE(
      Has(t, "semloc_request_duration_seconds_bucket{endpoint=\"POST /query\",le=\"0.0005\"} 0"));
  EXPECT_TRUE(
      Has(t, "semloc_request_duration_seconds_bucket{endpoint=\"POST /query\",le=\"0.001\"} 1"));
  EXPECT_TRUE(
      Has(t, "semloc_request_duration_seconds_bucket{endpoint=\"POST /query\",le=\"0.025\"} 2"));
  EXPECT_TRUE(
      Has(t, "semloc_request_duration_seconds_bucket{endpoint=\"POST /query\",le=\"2.5\"} 2"));
  EXPECT_TRUE(
      Has(t, "semloc_request_duration_seconds_bucket{endpoint=\"POST /query\",le=\"+Inf\"} 3"));
  EXPECT_TRUE(Has(t, "semloc_request_duration_seconds_count{endpoint=\"POST /query\"} 3"));
  EXPECT_TRUE(Has(t, "# TYPE semloc_facts gauge"));
  EXPECT_TRUE(Has(t, "semloc_facts 42"));
}

TEST(Metrics, EscapesLabelValues) {
  Metrics m;
  m.Record("a\"b\\c", 200, 0);
  std::string t = m.RenderPrometheus({});
  EXPECT_NE(t.find("endpoint=\"a\\\"b\\\\c\""), std::string::npos);
}

}  // namespace
}  // namespace semloc::service
