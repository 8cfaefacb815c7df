// ContextualMap: the contextual map of paper II.A in the fact store — the
// map's facts (map/map_facts.h, plus the camera intrinsics), the ontology
// (ontology/semloc.ttl through ontology::LoadTurtle) with its rules
// (rules/ontology.dl), the geometry functors (geometry_functors.h) and the
// node contexts of rules/context.dl (sees/relation: the topological-semantic
// distance map the planner queries).
//
// Build() loads the rule programs named in BuildOptions::programs (files in
// `rules_dir`, evaluated together as one program) and materializes their
// static part once in a rules::FrameSession. Programs that read per-frame
// input (the plausibility rules) name those relations in
// BuildOptions::frame_relations; callers then run frames on session().
//
// Errors: a rule file that does not parse or analyse, an unreadable or
// invalid ontology: Error(kInput) with file:line:col. The map must outlive
// the ContextualMap (the geometry functors read it). Not thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contextmap/geometry_functors.h"
#include "kb/database.h"
#include "map/map.h"
#include "rules/analysis.h"
#include "rules/engine.h"
#include "rules/frame_session.h"
#include "rules/functors.h"

namespace semloc::contextmap {

// A relation that C++ code reads or fills, and the column types it assumes.
struct RequiredRelation {
  std::string name;
  std::vector<kb::ColumnType> types;
};

// The node contexts the planner and the commands read from context.dl.
const std::vector<RequiredRelation>& NodeContextRelations();

struct BuildOptions {
  // Rule files, relative to rules_dir, evaluated as one program (context.dl
  // includes contextual_map.dl, which includes ontology.dl).
  std::vector<std::string> programs = {"context.dl"};
  // Relations each frame fills (see rules::FrameSession).
  std::vector<std::string> frame_relations;
  // Relations the caller will read or fill, checked after the analysis
  // (rules::AnalyzedProgram::RequireRelation, naming `user` and the last of
  // `programs`): a rule set edited by hand that drops or reshapes one is
  // refused before anything is evaluated. Unset: NodeContextRelations()
  // when `programs` is context.dl alone, else none.
  std::optional<std::vector<RequiredRelation>> required;
  std::string user = "the contextual map (the planner's predictions)";
  // The ontology; empty: <rules_dir>/../ontology/semloc.ttl.
  std::string ontology_path;
  rules::EngineOptions engine;
};

class ContextualMap {
 public:
  // See the header comment.
  static std::unique_ptr<ContextualMap> Build(const map::Map& map, const std::string& rules_dir,
                                              const BuildOptions& options = {});

  ContextualMap(const ContextualMap&) = delete;
  ContextualMap& operator=(const ContextualMap&) = delete;

  const map::Map& map() const { return map_; }
  kb::Database& database() { return *db_; }
  const rules::AnalyzedProgram& program() const { return *program_; }
  rules::FrameSession& session() { return *session_; }
  rules::Engine& engine() { return session_->engine(); }
  // Warnings the rule analysis produced (rendered), e.g. singleton variables.
  const std::string& warnings() const { return warnings_; }
  // The Turtle file and the rules folder it was built from (for messages).
  const std::string& ontology_path() const { return ontology_path_; }
  const std::string& rules_dir() const { return rules_dir_; }

  // The rows of a relation as display text, one vector a tuple (tests, CLI).
  std::vector<std::vector<std::string>> Rows(const std::string& relation) const;

 private:
  explicit ContextualMap(const map::Map& map);

  const map::Map& map_;
  std::unique_ptr<kb::Database> db_;
  GeometryFunctors geometry_;
  rules::FunctorRegistry functors_;
  std::unique_ptr<rules::AnalyzedProgram> program_;
  std::unique_ptr<rules::FrameSession> session_;
  std::string warnings_;
  std::string ontology_path_, rules_dir_;
};

// Declares camera_intrinsics(fx, fy, cx, cy) with the map camera's row: the
// camera facts of map::AddMapFacts leave out the intrinsics, and the
// apparent-size rule of rules/plausibility.dl needs fy.
void AddCameraIntrinsics(const map::Map& map, kb::Database& db);

// The rules folder a command uses when none is given: $SEMLOC_RULES_DIR, else
// the shipped rules/ (common/install_layout.h: the installed copy, or the
// source tree's).
std::string DefaultRulesDir();

}  // namespace semloc::contextmap
