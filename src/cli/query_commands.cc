// semloc query / semloc explain: questions to a knowledge base (a SQLite
// file, kb/sqlite_store.h) or to a rule program with its facts, in the rule
// language (rules/query.h).
#include <iostream>
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "cli/validators.h"
#include "common/error.h"
#include "contextmap/checked_map.h"
#include "contextmap/contextual_map.h"
#include "kb/database.h"
#include "kb/sqlite_store.h"
#include "map/map.h"
#include "rules/analysis.h"
#include "rules/diagnostics.h"
#include "rules/engine.h"
#include "rules/facts_io.h"
#include "rules/knowledge_base.h"
#include "rules/parser.h"
#include "rules/query.h"
#include "rules/runner.h"

namespace semloc::cli {
namespace {

struct Source {
  std::string kb;
  std::string map;  // answer from the map's contextual map instead
  std::string program;
  std::string fact_dir = ".";
};

void AddSourceOptions(CLI::App* command, Source* source) {
  command->add_option("--kb", source->kb,
                      "Knowledge base file (SQLite, see `semloc kb init`): its facts and its "
                      "stored rule programs (`semloc kb load --kb K rules.dl`)");
  command
      ->add_option("--map", source->map,
                   "Map file: ask its contextual map (map facts, ontology, node contexts of "
                   "rules/context.dl such as sees(Node, Heading, Landmark, Distance, Bearing))")
      ->excludes("--kb");
  command->add_option("--program", source->program,
                      "Rule program (.dl) whose rules are evaluated before answering; with --kb "
                      "it replaces the KB's stored programs");
  command
      ->add_option("-F,--fact-dir", source->fact_dir,
                   "Directory of the .facts files for the program's .input relations")
      ->capture_default_str();
}

// Fills `db` from the KB and the program's input facts; returns the parsed
// program (empty when none was given).
rules::Program LoadSources(const Source& source, kb::Database& db) {
  if (source.kb.empty() && source.program.empty()) {
    ThrowInput("nothing to ask: give --kb FILE (a knowledge base), --map MAP or --program FILE.dl");
  }
  if (!source.kb.empty()) kb::SqliteStore::Open(source.kb, true).LoadInto(db);
  rules::Program program;
  if (source.program.empty()) return program;
  rules::DiagnosticList diagnostics;
  program = rules::ParseProgramFile(source.program, diagnostics);
  diagnostics.ThrowIfErrors(program.sources);
  // Analyse once up front for the input relations' signatures (and to
  // report the program's own errors against the program, not the query).
  rules::Program declared = program;
  rules::DeclareDatabaseRelations(db, declared);
  std::map<std::string, std::string> sources = declared.sources;
  rules::AnalyzedProgram analyzed = rules::Analyze(std::move(declared), diagnostics);
  diagnostics.ThrowIfErrors(sources);
  std::cerr << diagnostics.Render(sources);
  for (const rules::RelationInfo& r : analyzed.relations) {
    if (!r.input) continue;
    kb::Relation& rel = db.Declare(r.name, r.types, r.attribute_names);
    rules::LoadInputRelation(r, source.fact_dir, rel, db.symbols(), nullptr);
  }
  return program;
}

Cell ToCell(const rules::QueryResult& result, const kb::Database& db, kb::Word w,
            kb::ColumnType type) {
  switch (type) {
    case kb::ColumnType::kSymbol:
      return std::string(result.SymbolText(db.symbols(), w));
    case kb::ColumnType::kNumber:
      return kb::ToNumber(w);
    case kb::ColumnType::kUnsigned:
      return kb::ToUnsigned(w);
    case kb::ColumnType::kFloat:
      return kb::ToFloat(w);
  }
  return std::string();
}

}  // namespace

void RegisterQueryCommands(CLI::App& app) {
  struct QueryArgs {
    Source source;
    std::string query;
    OutputFormat format = OutputFormat::kTable;
    uint64_t max_tuples = 10'000'000;
    double timeout = 60;
  };
  auto args = std::make_shared<QueryArgs>();
  CLI::App* query = app.add_subcommand(
      "query",
      "Ask the knowledge base: any rule body, e.g. 'near(X, robot), class(X, doorplate_a)'.\n"
      "With --kb the KB's stored rule programs are evaluated first, e.g. after\n"
      "`semloc kb load --kb K ontology/semloc.ttl rules/ontology.dl`:\n"
      "  semloc query --kb K 'instance_of(X, landmark)'\n"
      "Prints one row per binding, the variables as columns. Identifiers starting with a\n"
      "lowercase letter are symbol constants, capitalised ones variables, _ any value.");
  query->add_option("QUERY", args->query, "The query (a rule body)")->required();
  AddSourceOptions(query, &args->source);
  AddFormatOption(query, &args->format);
  query->add_option("--max-tuples", args->max_tuples, "Limit on derived tuples (exit 3)")
      ->capture_default_str();
  query->add_option("--timeout", args->timeout, "Limit on evaluation seconds (exit 3)")
      ->check(FinitePositive())
      ->capture_default_str();
  query->callback([args] {
    rules::EngineOptions options;
    options.max_tuples = args->max_tuples;
    options.timeout_seconds = args->timeout;
    options.max_iterations_option.clear();  // `semloc query` has none
    kb::Database kb_db;
    kb::Database* db = &kb_db;
    rules::Program program;
    std::unique_ptr<rules::KnowledgeBase> stored;  // --kb alone: its stored rules
    std::unique_ptr<map::Map> map;
    std::unique_ptr<contextmap::ContextualMap> contextual;
    if (!args->source.map.empty()) {
      if (!args->source.program.empty())
        ThrowInput("--map answers from the bundled context rules; --program goes with --kb");
      map = std::make_unique<map::Map>(contextmap::LoadCheckedMap(args->source.map));
      contextmap::BuildOptions build;
      build.engine = options;  // the limits hold for the node contexts too
      contextual = contextmap::ContextualMap::Build(*map, contextmap::DefaultRulesDir(), build);
      db = &contextual->database();
    } else if (!args->source.kb.empty() && args->source.program.empty()) {
      stored = rules::KnowledgeBase::Open(args->source.kb, /*read_only=*/true);
    } else {
      program = LoadSources(args->source, kb_db);
    }
    rules::QueryResult result;
    if (stored) {
      result = stored->Query(args->query, options);
    } else {
      result = rules::RunQuery(*db, args->query, args->source.program.empty() ? nullptr : &program,
                               options);
    }
    Table table;
    if (result.columns.empty()) {
      table.columns = {"holds"};
      table.rows.push_back({Cell(!result.rows.empty())});
    } else {
      table.columns = result.columns;
      for (const auto& row : result.rows) {
        std::vector<Cell> cells;
        for (size_t i = 0; i < row.size(); ++i)
          // stored->facts() holds every symbol of the stored rules' results.
          cells.push_back(ToCell(result, stored ? stored->facts() : *db, row[i], result.types[i]));
        table.rows.push_back(std::move(cells));
      }
    }
    PrintTable(table, args->format, std::cout);
  });

  struct ExplainArgs {
    Source source;
    std::string goal;
    int depth = 32;
    size_t limit = 10;
    std::string format = "text";
  };
  auto explain_args = std::make_shared<ExplainArgs>();
  CLI::App* explain = app.add_subcommand(
      "explain",
      "Why does a fact hold? Prints its proof tree (rules with file:line, premises).\n"
      "With --kb alone, derived facts are explained by the KB's stored rule programs and\n"
      "its stored facts are the leaves ([input fact]); --program uses that program instead.");
  explain->add_option("GOAL", explain_args->goal, "The fact, e.g. 'rejected(d7, R)'")->required();
  AddSourceOptions(explain, &explain_args->source);
  explain->add_option("--depth", explain_args->depth, "Levels of the proof tree to print")
      ->capture_default_str()
      ->check(AtLeastOne());
  explain->add_option("--limit", explain_args->limit, "Explain at most this many matches")
      ->capture_default_str()
      ->check(AtLeastOne());
  explain->add_option("--format", explain_args->format, "Output format: text or json")
      ->capture_default_str()
      ->check(CLI::IsMember({"text", "json"}));
  explain->callback([explain_args] {
    const Source& source = explain_args->source;
    if (!source.kb.empty() && source.program.empty()) {
      auto stored = rules::KnowledgeBase::Open(source.kb, /*read_only=*/true);
      std::cout << stored->Explain(explain_args->goal, explain_args->depth, explain_args->limit,
                                   explain_args->format == "json");
      return;
    }
    kb::Database db;
    rules::Program program = LoadSources(explain_args->source, db);
    rules::DeclareDatabaseRelations(db, program);
    rules::DiagnosticList diagnostics;
    std::map<std::string, std::string> sources = program.sources;
    rules::AnalyzedProgram analyzed = rules::Analyze(std::move(program), diagnostics);
    diagnostics.ThrowIfErrors(sources);
    rules::EngineOptions options;
    options.provenance = true;
    // `semloc explain` sets no limit: its messages name no option.
    options.max_tuples_option.clear();
    options.max_iterations_option.clear();
    options.timeout_option.clear();
    rules::Engine engine(analyzed, db, options);
    engine.Run();
    std::cout << rules::ExplainGoal(engine, explain_args->goal, explain_args->depth,
                                    explain_args->limit, explain_args->format == "json");
  });
}

}  // namespace semloc::cli
