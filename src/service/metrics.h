// Metrics: request counts and latencies of the service, rendered in the
// Prometheus text exposition format (version 0.0.4) for GET /metrics.
//
// Per endpoint (the route, e.g. "POST /query", never the raw path, so the
// number of series stays bounded) and status code: a counter; per endpoint:
// a latency histogram with fixed buckets. Gauges (facts, particles, ...) are
// supplied by the caller at render time. Thread-safe: Record() takes a
// short lock; handlers on many threads record concurrently.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace semloc::service {

struct Gauge {
  std::string name;  // e.g. "semloc_facts"
  std::string help;
  double value = 0;
  bool counter = false;  // TYPE counter instead of gauge
};

class Metrics {
 public:
  // Upper bounds of the latency histogram, seconds.
  static constexpr std::array<double, 10> kBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01,
                                                      0.025,  0.05,  0.1,    0.5,   2.5};

  Metrics();
  void Record(const std::string& endpoint, int status, double seconds);
  // Requests seen so far (all endpoints), for tests and the uptime line.
  uint64_t total() const;
  std::string RenderPrometheus(const std::vector<Gauge>& gauges) const;

 private:
  struct Latency {
    std::array<uint64_t, kBuckets.size()> buckets{};  // non-cumulative counts
    uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mu_;
  std::map<std::pair<std::string, int>, uint64_t> counts_;
  std::map<std::string, Latency> latency_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace semloc::service
