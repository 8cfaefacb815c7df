#include "rules/query.h"

#include <functional>
#include <set>

#include "common/error.h"
#include "rules/analysis.h"
#include "rules/parser.h"

namespace semloc::rules {
namespace {

constexpr const char* kQueryFile = "<query>";

void CollectVariables(const Expr& e, std::vector<ExprPtr>& out, std::set<std::string>& seen,
                      const ExprPtr& self);

void CollectBody(const std::vector<Literal>& body, std::vector<ExprPtr>& out,
                 std::set<std::string>& seen) {
  for (const Literal& l : body) {
    if (l.kind == Literal::Kind::kComparison) {
      CollectVariables(*l.lhs, out, seen, l.lhs);
      CollectVariables(*l.rhs, out, seen, l.rhs);
    } else if (l.kind == Literal::Kind::kAtom) {
      for (const ExprPtr& a : l.atom.args) CollectVariables(*a, out, seen, a);
    } else {
      for (const ExprPtr& a : l.atom.args) CollectVariables(*a, out, seen, a);
    }
  }
}

// Variables in first-appearance order; those only inside aggregates are
// local to them and not columns.
void CollectVariables(const Expr& e, std::vector<ExprPtr>& out, std::set<std::string>& seen,
                      const ExprPtr& self) {
  if (e.kind == Expr::Kind::kVariable) {
    if (!IsRangeVariable(e.name) && seen.insert(e.name).second) out.push_back(self);
    return;
  }
  if (e.kind == Expr::Kind::kAggregate) return;
  for (const ExprPtr& a : e.args) CollectVariables(*a, out, seen, a);
}

}  // namespace

void DeclareDatabaseRelations(const kb::Database& db, Program& program) {
  std::set<std::string> declared;
  for (const Declaration& d : program.declarations) declared.insert(d.name);
  for (const std::string& name : db.RelationNames()) {
    if (declared.count(name) || name == kQueryRelation) continue;
    const kb::Relation* rel = db.Find(name);
    Declaration d;
    d.name = name;
    d.from_database = true;
    for (size_t i = 0; i < rel->arity(); ++i) {
      d.attributes.push_back(
          {rel->attribute_names()[i], std::string(kb::ColumnTypeName(rel->types()[i])), {}});
    }
    program.declarations.push_back(std::move(d));
  }
}

QueryResult RunQuery(kb::Database& db, std::string_view query, const Program* rules,
                     EngineOptions options, const FunctorRegistry* functors) {
  DiagnosticList diagnostics;
  std::vector<std::vector<Literal>> alternatives = ParseQuery(query, kQueryFile, diagnostics);
  Program program = rules ? *rules : Program{};
  program.sources[kQueryFile] = std::string(query);
  diagnostics.ThrowIfErrors(program.sources);
  if (alternatives.empty()) ThrowInput("the query is empty\nhelp: write a rule body such as p(X)");

  DeclareDatabaseRelations(db, program);

  // Columns: the variables of the first alternative, then new ones of later ones.
  std::vector<ExprPtr> columns;
  std::set<std::string> seen;
  for (const auto& alt : alternatives) CollectBody(alt, columns, seen);
  for (auto& alt : alternatives) {
    Clause c;
    c.head.relation = std::string(kQueryRelation);
    c.head.location = {kQueryFile, 1, 1};
    c.head.args = columns;
    c.body = alt;
    c.location = c.head.location;
    c.text = std::string(query);
    c.id = static_cast<int>(program.clauses.size());
    program.clauses.push_back(std::move(c));
  }
  std::map<std::string, std::string> sources = program.sources;
  AnalyzeOptions analyze_options;
  analyze_options.inferred_relation = std::string(kQueryRelation);
  AnalyzedProgram analyzed = Analyze(std::move(program), diagnostics, analyze_options);
  diagnostics.ThrowIfErrors(sources);
  if (db.Find(std::string(kQueryRelation))) db.Drop(std::string(kQueryRelation));

  Engine engine(analyzed, db, options, functors);
  engine.Run();
  QueryResult result;
  const kb::Relation& answers = engine.relation(analyzed.RelationId(kQueryRelation));
  for (const ExprPtr& v : columns) result.columns.push_back(v->name);
  result.types = answers.types();
  for (uint32_t r = 0; r < answers.size(); ++r) {
    std::span<const kb::Word> t = answers.Row(r);
    result.rows.emplace_back(t.begin(), t.end());
  }
  db.Drop(std::string(kQueryRelation));
  return result;
}

}  // namespace semloc::rules
