#include "service/localizer_session.h"

#include "common/error.h"

namespace semloc::service {

using nlohmann::json;

LocalizerSession::LocalizerSession(const map::Map& map, localize::RunOptions options,
                                   std::unique_ptr<filter::DetectionFilter> detection_filter)
    : map_(map),
      options_(std::move(options)),
      detection_filter_(std::move(detection_filter)),
      model_(localize::MakeMeasurementModel(options_.model, map, options_.measurement)),
      pf_(map, options_.filter) {
  if (map.landmarks.empty()) ThrowInput(map.source_path + ": the map has no landmarks");
  InitGlobal();
}

void LocalizerSession::InitGlobal() {
  pf_.InitGlobal();
  frames_ = 0;
  t_ = 0;
}

void LocalizerSession::InitAround(const Pose2& pose, double sigma_xy, double sigma_theta) {
  pf_.InitAround(pose, sigma_xy, sigma_theta);
  frames_ = 0;
  t_ = 0;
}

localize::FrameOutcome LocalizerSession::Step(const log::Frame& frame) {
  localize::FrameOutcome step =
      localize::StepFrame(map_, frame, detection_filter_.get(), *model_, pf_);
  frames_++;
  t_ = frame.t;
  return step;
}

localize::BeliefFile LocalizerSession::Belief() const { return {map_.name, t_, pf_.particles()}; }

json LocalizerSession::Summary() const {
  localize::Estimate estimate = pf_.ComputeEstimate();
  return SummaryOf(estimate, localize::LocateEstimate(map_, estimate.pose));
}

json LocalizerSession::Summary(const localize::FrameOutcome& last) const {
  return SummaryOf(last.estimate, last.location);
}

json LocalizerSession::SummaryOf(const localize::Estimate& est,
                                 const localize::EstimateLocation& loc) const {
  json location = json::object();
  location["node"] = loc.nearest_node >= 0 ? json(map_.nodes[loc.nearest_node].id) : json(nullptr);
  if (loc.topo.edge >= 0) {
    const map::Edge& e = map_.edges[loc.topo.edge];
    location["edge"] = map_.nodes[e.from].id + "-" + map_.nodes[e.to].id;
    location["rho"] = loc.topo.rho;
    location["theta_edge"] = loc.theta_edge;
  } else {
    location["edge"] = nullptr;
  }
  json hypotheses = json::array();
  for (const localize::Hypothesis& h : est.hypotheses) {
    hypotheses.push_back({{"x", h.pose.x},
                          {"y", h.pose.y},
                          {"theta", h.pose.theta},
                          {"weight", h.weight},
                          {"particles", h.particles}});
  }
  return {{"t", t_},
          {"frames", frames_},
          {"particles", pf_.particles().size()},
          {"entropy", pf_.Entropy()},
          {"estimate", {{"x", est.pose.x}, {"y", est.pose.y}, {"theta", est.pose.theta}}},
          {"location", std::move(location)},
          {"hypotheses", std::move(hypotheses)}};
}

json FrameStepJson(const localize::FrameOutcome& step) {
  json accepted = json::array();
  for (const log::Detection& d : step.filtered.accepted) accepted.push_back(d.id);
  json rejected = json::array();
  for (const filter::Rejection& r : step.filtered.rejected)
    rejected.push_back({{"id", r.detection_id}, {"reason", r.reason}});
  return {{"accepted", std::move(accepted)},
          {"rejected", std::move(rejected)},
          {"unmatched", step.unmatched()},
          {"resampled", step.update.resampled}};
}

}  // namespace semloc::service
