#include "context/context_facts.h"

#include <array>
#include <string_view>

#include "map/map.h"

namespace semloc::context {

// The map stage refuses the robot's own symbol as an id (map::kRobotId); it
// must be the one the frame facts use.
static_assert(std::string_view(map::kRobotId) == kRobotConstant);

std::vector<ContextFact> FrameContext(const SymbolModel& model,
                                      std::span<const log::Detection> detections) {
  std::vector<ContextFact> facts;
  for (size_t i = 0; i < detections.size(); ++i) {
    const log::Detection& d = detections[i];
    int s_r = model.DistanceSymbol(d.range);
    int s_w = SymbolModel::BearingSector(d.bearing);
    facts.push_back(
        {model.DistanceName(s_r), d.id, kRobotConstant, model.DistanceLikelihood(d.range)[s_r]});
    facts.push_back(
        {model.BearingName(s_w), d.id, kRobotConstant, model.BearingLikelihood(d.bearing)[s_w]});
    for (size_t j = 0; j < detections.size(); ++j) {
      if (j == i) continue;
      const log::Detection& e = detections[j];
      double zeta = e.bearing - d.bearing;
      double dist = DetectionDistance(d.range, d.bearing, e.range, e.bearing);
      int s_z = model.RelationSymbol(zeta, dist);
      facts.push_back(
          {model.RelationName(s_z), d.id, e.id, model.RelationLikelihood(zeta, dist)[s_z]});
    }
  }
  return facts;
}

void AssertContext(const SymbolModel& model, const std::vector<ContextFact>& facts,
                   kb::Database& db) {
  const std::vector<kb::ColumnType> types = {kb::ColumnType::kSymbol, kb::ColumnType::kSymbol};
  const std::vector<std::string> names = {"subject", "object"};
  const map::SymbolDefinitions& defs = model.definitions();
  for (const auto& s : defs.distance) db.Declare(s.name, types, names);
  for (const auto& s : defs.bearing) db.Declare(s, types, names);
  for (const auto& s : defs.relation) db.Declare(s, types, names);
  for (const ContextFact& f : facts) {
    std::array<kb::Word, 2> tuple = {kb::FromSymbol(db.symbols().Intern(f.subject)),
                                     kb::FromSymbol(db.symbols().Intern(f.object))};
    db.Find(f.relation)->Insert(tuple);
  }
}

}  // namespace semloc::context
