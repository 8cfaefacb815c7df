#include "service/metrics.h"

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <sstream>

namespace semloc::service {
namespace {

// Label values escape backslash, double quote and newline.
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

// Shortest text that reads back as the same double.
// Counts print as integers.
std::string Number(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return std::to_string(static_cast<int64_t>(v));
  return nlohmann::json(v).dump();
}

}  // namespace

Metrics::Metrics() : start_(std::chrono::steady_clock::now()) {}

void Metrics::Record(const std::string& endpoint, int status, double seconds) {
  std::lock_guard lock(mu_);
  counts_[{endpoint, status}]++;
  Latency& l = latency_[endpoint];
  l.count++;
  l.sum += seconds;
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) {
      l.buckets[i]++;
      break;
    }
  }
}

uint64_t Metrics::total() const {
  std::lock_guard lock(mu_);
  uint64_t n = 0;
  for (const auto& [key, count] : counts_) n += count;
  return n;
}

std::string Metrics::RenderPrometheus(const std::vector<Gauge>& gauges) const {
  std::ostringstream o;
  std::lock_guard lock(mu_);
  o << "# HELP semloc_requests_total HTTP requests handled, by endpoint and status code.\n"
    << "# TYPE semloc_requests_total counter\n";
  for (const auto& [key, count] : counts_) {
    o << "semloc_requests_total{endpoint=\"" << Escape(key.first) << "\",code=\"" << key.second
      << "\"} " << count << "\n";
  }
  o << "# HELP semloc_request_duration_seconds Time to handle a request, by endpoint.\n"
    << "# TYPE semloc_request_duration_seconds histogram\n";
  for (const auto& [endpoint, l] : latency_) {
    std::string label = "endpoint=\"" + Escape(endpoint) + "\"";
    uint64_t cumulative = 0;
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      cumulative += l.buckets[i];
      o << "semloc_request_duration_seconds_bucket{" << label << ",le=\"" << Number(kBuckets[i])
        << "\"} " << cumulative << "\n";
    }
    o << "semloc_request_duration_seconds_bucket{" << label << ",le=\"+Inf\"} " << l.count << "\n"
      << "semloc_request_duration_seconds_sum{" << label << "} " << Number(l.sum) << "\n"
      << "semloc_request_duration_seconds_count{" << label << "} " << l.count << "\n";
  }
  double uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  o << "# HELP semloc_uptime_seconds Seconds since the service started.\n"
    << "# TYPE semloc_uptime_seconds gauge\n"
    << "semloc_uptime_seconds " << Number(uptime) << "\n";
  for (const Gauge& g : gauges) {
    o << "# HELP " << g.name << " " << g.help << "\n"
      << "# TYPE " << g.name << " " << (g.counter ? "counter" : "gauge") << "\n"
      << g.name << " " << Number(g.value) << "\n";
  }
  return o.str();
}

}  // namespace semloc::service
