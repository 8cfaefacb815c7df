#include "contextmap/contextual_map.h"

#include <cstdlib>
#include <filesystem>

#include "common/error.h"
#include "common/install_layout.h"
#include "map/map_facts.h"
#include "ontology/turtle_loader.h"
#include "rules/diagnostics.h"
#include "rules/parser.h"

namespace semloc::contextmap {

void AddCameraIntrinsics(const map::Map& map, kb::Database& db) {
  using kb::ColumnType;
  constexpr ColumnType F = ColumnType::kFloat;
  kb::Relation& rel = db.Declare("camera_intrinsics", {F, F, F, F}, {"fx", "fy", "cx", "cy"});
  const map::Camera& c = map.camera;
  std::vector<kb::Word> row = {kb::FromFloat(c.fx), kb::FromFloat(c.fy), kb::FromFloat(c.cx),
                               kb::FromFloat(c.cy)};
  rel.Insert(row);
}

const std::vector<RequiredRelation>& NodeContextRelations() {
  using kb::ColumnType;
  constexpr ColumnType S = ColumnType::kSymbol;
  static const std::vector<RequiredRelation> kRelations = {{"sees", {S, S, S, S, S}},
                                                           {"relation", {S, S, S, S, S}}};
  return kRelations;
}

ContextualMap::ContextualMap(const map::Map& map)
    : map_(map), db_(std::make_unique<kb::Database>()), geometry_(map) {}

std::unique_ptr<ContextualMap> ContextualMap::Build(const map::Map& map,
                                                    const std::string& rules_dir,
                                                    const BuildOptions& options) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(rules_dir))
    ThrowInput(rules_dir + ": rules folder not found (give --rules DIR)");
  std::unique_ptr<ContextualMap> cm(new ContextualMap(map));

  // The programs become one by including each from a generated main file
  // placed in rules_dir, so that their own .include lines resolve there and
  // shared files (geometry.dl, contextual_map.dl) are read once.
  std::string text;
  for (const std::string& p : options.programs) {
    if (!fs::exists(fs::path(rules_dir) / p))
      ThrowInput((fs::path(rules_dir) / p).string() + ": rule program not found");
    text += ".include \"" + p + "\"\n";
  }
  rules::DiagnosticList diagnostics;
  rules::Program program =
      rules::ParseProgramText(text, (fs::path(rules_dir) / "contextual-map").string(), diagnostics);
  std::map<std::string, std::string> sources = program.sources;
  rules::AnalyzedProgram analyzed;
  if (!diagnostics.HasErrors()) analyzed = rules::Analyze(std::move(program), diagnostics);
  diagnostics.ThrowIfErrors(sources);
  if (!diagnostics.diagnostics().empty()) cm->warnings_ = diagnostics.Render(sources);
  cm->program_ = std::make_unique<rules::AnalyzedProgram>(std::move(analyzed));
  const std::string main_program = options.programs.empty()
                                       ? rules_dir
                                       : (fs::path(rules_dir) / options.programs.back()).string();
  const bool node_contexts = options.programs == std::vector<std::string>{"context.dl"};
  for (const RequiredRelation& r : options.required ? *options.required
                                   : node_contexts  ? NodeContextRelations()
                                                    : std::vector<RequiredRelation>{})
    cm->program_->RequireRelation(r.name, r.types, options.user, main_program);

  kb::Database& db = *cm->db_;
  map::AddMapFacts(map, db);
  AddCameraIntrinsics(map, db);
  std::string ontology = options.ontology_path.empty()
                             ? (fs::path(rules_dir) / ".." / "ontology" / "semloc.ttl").string()
                             : options.ontology_path;
  ontology::LoadTurtle(ontology, db);
  cm->ontology_path_ = ontology;
  cm->rules_dir_ = rules_dir;

  cm->geometry_.Register(cm->functors_);
  cm->session_ = std::make_unique<rules::FrameSession>(*cm->program_, db, options.frame_relations,
                                                       options.engine, &cm->functors_);
  cm->session_->Materialize();
  return cm;
}

std::vector<std::vector<std::string>> ContextualMap::Rows(const std::string& relation) const {
  return db_->FormattedRows(relation);
}

std::string DefaultRulesDir() {
  if (const char* env = std::getenv("SEMLOC_RULES_DIR"); env != nullptr && *env != '\0') return env;
  return ShippedFilesDir() + "/rules";
}

}  // namespace semloc::contextmap
