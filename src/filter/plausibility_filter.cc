#include "filter/plausibility_filter.h"

#include <algorithm>
#include <map>
#include <set>

#include "common/error.h"
#include "rules/provenance.h"

namespace semloc::filter {

namespace {

// EndFrame() on every way out of a frame, so that an error (a limit hit)
// leaves the session in its static state.
class FrameScope {
 public:
  explicit FrameScope(rules::FrameSession& session) : session_(session) { session_.BeginFrame(); }
  ~FrameScope() {
    if (session_.in_frame()) session_.EndFrame();
  }
  FrameScope(const FrameScope&) = delete;
  FrameScope& operator=(const FrameScope&) = delete;

 private:
  rules::FrameSession& session_;
};

}  // namespace

namespace {

// The frame relations InsertFrame fills, with the column types it writes.
const std::vector<contextmap::RequiredRelation>& FrameRelationTypes() {
  using kb::ColumnType;
  constexpr ColumnType S = ColumnType::kSymbol, F = ColumnType::kFloat, N = ColumnType::kNumber;
  static const std::vector<contextmap::RequiredRelation> kRelations = {{"det", {S, S, F, F, F}},
                                                                       {"det_seq", {S, N}},
                                                                       {"det_z", {S, F}},
                                                                       {"det_height_px", {S, F}},
                                                                       {"robot_pose", {F, F, F}}};
  return kRelations;
}

}  // namespace

const std::vector<std::string>& PlausibilityFilter::FrameRelations() {
  static const std::vector<std::string> kRelations = [] {
    std::vector<std::string> names;
    for (const auto& r : FrameRelationTypes()) names.push_back(r.name);
    return names;
  }();
  return kRelations;
}

PlausibilityFilter::PlausibilityFilter(const map::Map& map) : PlausibilityFilter(map, Options{}) {}

PlausibilityFilter::PlausibilityFilter(const map::Map& map, Options options)
    : options_(std::move(options)) {
  contextmap::BuildOptions build;
  build.programs = {"plausibility.dl"};
  build.frame_relations = FrameRelations();
  build.required = FrameRelationTypes();
  build.required->push_back({"rejected", {kb::ColumnType::kSymbol, kb::ColumnType::kSymbol}});
  build.required->push_back({"accepted", {kb::ColumnType::kSymbol}});
  build.user = "the plausibility filter";
  build.ontology_path = options_.ontology_path;
  build.engine = options_.engine;
  build.engine.provenance = options_.provenance;
  map_ = contextmap::ContextualMap::Build(
      map, options_.rules_dir.empty() ? contextmap::DefaultRulesDir() : options_.rules_dir, build);
}

std::optional<Pose2> PlausibilityFilter::PoseFor(const log::Frame& frame) const {
  return options_.pose_from_truth ? frame.truth : std::nullopt;
}

FilterResult PlausibilityFilter::Filter(const log::Frame& frame) {
  return FilterWithPose(frame, PoseFor(frame));
}

void PlausibilityFilter::InsertFrame(const log::Frame& frame, const std::optional<Pose2>& pose) {
  rules::FrameSession& session = map_->session();
  kb::SymbolTable& symbols = map_->database().symbols();
  for (size_t i = 0; i < frame.detections.size(); ++i) {
    const log::Detection& d = frame.detections[i];
    kb::Word id = kb::FromSymbol(symbols.Intern(d.id));
    std::vector<kb::Word> det = {id, kb::FromSymbol(symbols.Intern(d.label)),
                                 kb::FromFloat(d.score), kb::FromFloat(d.range),
                                 kb::FromFloat(d.bearing)};
    session.Insert("det", det);
    std::vector<kb::Word> seq = {id, kb::FromNumber(static_cast<int64_t>(i))};
    session.Insert("det_seq", seq);
    if (d.z) {
      std::vector<kb::Word> z = {id, kb::FromFloat(*d.z)};
      session.Insert("det_z", z);
    }
    if (d.height_px) {
      std::vector<kb::Word> h = {id, kb::FromFloat(*d.height_px)};
      session.Insert("det_height_px", h);
    }
  }
  if (pose) {
    std::vector<kb::Word> p = {kb::FromFloat(pose->x), kb::FromFloat(pose->y),
                               kb::FromFloat(pose->theta)};
    session.Insert("robot_pose", p);
  }
}

FilterResult PlausibilityFilter::ReadResult(const log::Frame& frame) {
  rules::FrameSession& session = map_->session();
  const kb::SymbolTable& symbols = map_->database().symbols();
  const kb::Relation& rejected = session.relation("rejected");
  std::map<std::string, std::vector<std::string>, std::less<>> reasons;
  for (size_t r = session.static_size("rejected"); r < rejected.size(); ++r) {
    auto row = rejected.Row(static_cast<uint32_t>(r));
    reasons[std::string(symbols.Text(kb::ToSymbol(row[0])))].emplace_back(
        symbols.Text(kb::ToSymbol(row[1])));
  }
  // The rules' own accepted relation has the last word too: a detection that
  // no rule rejects but that accepted leaves out is not passed on either
  // (the shipped rules accept exactly what they do not reject).
  const kb::Relation& accepted = session.relation("accepted");
  std::set<std::string, std::less<>> accepted_ids;
  for (size_t r = session.static_size("accepted"); r < accepted.size(); ++r)
    accepted_ids.emplace(symbols.Text(kb::ToSymbol(accepted.Row(static_cast<uint32_t>(r))[0])));
  FilterResult result;
  for (const log::Detection& d : frame.detections) {
    auto it = reasons.find(d.id);
    if (it == reasons.end()) {
      if (accepted_ids.count(d.id)) {
        result.accepted.push_back(d);
      } else {
        result.rejected.push_back({d.id, std::string(kNotAcceptedReason)});
      }
      continue;
    }
    std::vector<std::string>& list = it->second;
    std::sort(list.begin(), list.end());
    std::string joined;
    for (const std::string& reason : list) joined += (joined.empty() ? "" : "; ") + reason;
    result.rejected.push_back({d.id, joined});
  }
  return result;
}

FilterResult PlausibilityFilter::FilterWithPose(const log::Frame& frame,
                                                const std::optional<Pose2>& pose) {
  FrameScope scope(map_->session());
  InsertFrame(frame, pose);
  map_->session().Evaluate();
  return ReadResult(frame);
}

std::string PlausibilityFilter::Explain(const log::Frame& frame, const std::optional<Pose2>& pose,
                                        const std::string& detection_id, int max_depth) {
  if (!options_.provenance)
    ThrowRuntime("PlausibilityFilter::Explain needs a filter built with provenance on");
  bool present = std::any_of(frame.detections.begin(), frame.detections.end(),
                             [&](const log::Detection& d) { return d.id == detection_id; });
  if (!present) ThrowInput("no detection '" + detection_id + "' in this frame");
  rules::FrameSession& session = map_->session();
  FrameScope scope(session);
  InsertFrame(frame, pose);
  session.Evaluate();
  rules::Engine& engine = session.engine();
  const kb::Database& db = map_->database();
  uint32_t relation = static_cast<uint32_t>(map_->program().RelationId("rejected"));
  const kb::Relation& rejected = session.relation("rejected");
  rules::ProofPrinter printer(map_->program(), db, engine.relations(), engine.provenance());
  std::vector<std::pair<std::string, std::string>> trees;  // reason, proof
  for (size_t r = session.static_size("rejected"); r < rejected.size(); ++r) {
    auto row = rejected.Row(static_cast<uint32_t>(r));
    if (db.symbols().Text(kb::ToSymbol(row[0])) != detection_id) continue;
    trees.emplace_back(std::string(db.symbols().Text(kb::ToSymbol(row[1]))),
                       printer.Text(relation, static_cast<uint32_t>(r), max_depth));
  }
  std::sort(trees.begin(), trees.end());
  std::string out;
  for (const auto& [reason, tree] : trees) out += tree;
  return out;
}

}  // namespace semloc::filter
