// PlausibilityFilter: the DetectionFilter that evaluates the plausibility
// rules (rules/plausibility.dl) frame-scoped on the rule engine.
//
// The map, the ontology and the static part of the rules are materialized
// once (contextmap::ContextualMap with a rules::FrameSession); each frame's
// detections become the facts det/det_seq/det_z/det_height_px (and
// robot_pose when a pose is given), the rules derive rejected(Det, Reason)
// and accepted(Det), and the frame's facts are dropped again, so the cost of
// a frame does not grow with the map.
//
// Pose: the filter runs before localization, so by default no pose is used
// and only the checks that need none apply (docs/filter.md). FilterWithPose
// adds robot_pose(x, y, theta) for the frame; Filter() uses the frame's
// ground truth instead when Options::pose_from_truth is set (evaluations).
//
// A detection with several reasons is rejected once, its reasons sorted and
// joined by "; "; one that no rule rejects but accepted(Det) leaves out is
// rejected with kNotAcceptedReason (a rule set may tighten accepted). The
// rules must declare the relations the filter fills and reads with the
// column types it uses (det(symbol, symbol, float, float, float), ...,
// rejected(symbol, symbol), accepted(symbol)); otherwise construction throws
// Error(kInput) naming the declaration. The map must outlive the filter. Not
// thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "contextmap/contextual_map.h"
#include "filter/detection_filter.h"
#include "map/map.h"

namespace semloc::filter {

inline constexpr std::string_view kNotAcceptedReason =
    "not accepted: no rule rejects it, but accepted(Det) leaves it out";

class PlausibilityFilter : public DetectionFilter {
 public:
  struct Options {
    std::string rules_dir;      // empty: contextmap::DefaultRulesDir()
    std::string ontology_path;  // empty: <rules_dir>/../ontology/semloc.ttl
    bool pose_from_truth = false;
    bool provenance = false;  // keep proof trees, for Explain()
    rules::EngineOptions engine;
  };

  // The frame relations the rules read.
  static const std::vector<std::string>& FrameRelations();

  explicit PlausibilityFilter(const map::Map& map);
  PlausibilityFilter(const map::Map& map, Options options);

  FilterResult Filter(const log::Frame& frame) override;
  FilterResult FilterWithPose(const log::Frame& frame, const std::optional<Pose2>& pose) override;

  // The proof trees (text, one per reason) of rejected(detection_id, R) in
  // `frame`, or "" when the detection is accepted. Needs Options::provenance
  // (throws Error(kRuntime) otherwise) and a detection of the frame
  // (Error(kInput) otherwise).
  std::string Explain(const log::Frame& frame, const std::optional<Pose2>& pose,
                      const std::string& detection_id, int max_depth = 30);

  // The pose Filter() would use for `frame`.
  std::optional<Pose2> PoseFor(const log::Frame& frame) const;

  contextmap::ContextualMap& contextual_map() { return *map_; }

 private:
  // Loads the frame's facts into the session (between BeginFrame and EndFrame).
  void InsertFrame(const log::Frame& frame, const std::optional<Pose2>& pose);
  FilterResult ReadResult(const log::Frame& frame);

  Options options_;
  std::unique_ptr<contextmap::ContextualMap> map_;
};

}  // namespace semloc::filter
