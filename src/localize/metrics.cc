#include "localize/metrics.h"

#include <algorithm>
#include <cmath>

namespace semloc::localize {
namespace {

nlohmann::json OrNull(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json RunMetrics::ToJson() const {
  return {{"ate_rmse_m", OrNull(ate_rmse_m)},
          {"converged", converged},
          {"time_to_converge_s", OrNull(time_to_converge_s)},
          {"ate_rmse_converged_m", OrNull(ate_rmse_converged_m)},
          {"node_accuracy", OrNull(node_accuracy)},
          {"frames", frames},
          {"frames_with_truth", frames_with_truth},
          {"detections_in", detections_in},
          {"detections_rejected", detections_rejected},
          {"detections_unmatched", detections_unmatched},
          {"mean_update_ms", mean_update_ms},
          {"p99_update_ms", p99_update_ms},
          {"final_particles", final_particles}};
}

void ComputeMetrics(const std::vector<FrameRecord>& records, RunMetrics& m,
                    ConvergenceCriterion criterion) {
  m.frames = static_cast<int>(records.size());
  std::vector<const FrameRecord*> truth;
  for (const FrameRecord& r : records)
    if (r.has_truth) truth.push_back(&r);
  m.frames_with_truth = static_cast<int>(truth.size());

  double se = 0;
  int correct = 0;
  for (const FrameRecord* r : truth) {
    se += r->error * r->error;
    correct += r->node_correct;
  }
  // Without a frame with truth there is no error to report: unset (null), not 0.
  m.ate_rmse_m.reset();
  m.node_accuracy.reset();
  if (!truth.empty()) {
    m.ate_rmse_m = std::sqrt(se / truth.size());
    m.node_accuracy = static_cast<double>(correct) / truth.size();
  }

  // next_bad[i]: first truth frame >= i whose error is not below the bound.
  size_t n = truth.size();
  std::vector<size_t> next_bad(n + 1, n);
  for (size_t i = n; i-- > 0;)
    next_bad[i] = truth[i]->error >= criterion.error_m ? i : next_bad[i + 1];
  m.converged = false;
  m.time_to_converge_s.reset();
  m.ate_rmse_converged_m.reset();
  for (size_t i = 0; i < n; ++i) {
    double until = truth[i]->t + criterion.hold_s;
    bool holds = next_bad[i] == n ? truth.back()->t >= until : truth[next_bad[i]]->t > until;
    if (!holds) continue;
    m.converged = true;
    m.time_to_converge_s = truth[i]->t - records.front().t;
    double s = 0;
    for (size_t j = i; j < n; ++j) s += truth[j]->error * truth[j]->error;
    m.ate_rmse_converged_m = std::sqrt(s / (n - i));
    break;
  }

  std::vector<double> ms;
  for (const FrameRecord& r : records) ms.push_back(r.update_ms);
  if (!ms.empty()) {
    double sum = 0;
    for (double v : ms) sum += v;
    m.mean_update_ms = sum / ms.size();
    std::sort(ms.begin(), ms.end());
    size_t k = static_cast<size_t>(std::ceil(0.99 * ms.size())) - 1;
    m.p99_update_ms = ms[std::min(k, ms.size() - 1)];
  }
}

}  // namespace semloc::localize
