// semloc kb init | load | dump: create a knowledge base file, load facts
// (JSON Lines, tab-separated .facts, Turtle; all or nothing) and rule
// programs (.dl, stored and evaluated on demand: rules/knowledge_base.h)
// into it, print it.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/commands.h"
#include "cli/output.h"
#include "common/error.h"
#include "common/text.h"
#include "kb/database.h"
#include "kb/fact_loader.h"
#include "kb/sqlite_store.h"
#include "ontology/turtle_loader.h"
#include "rules/knowledge_base.h"

namespace semloc::cli {
namespace {

Cell CellOf(const kb::Database& db, kb::Word w, kb::ColumnType type) {
  switch (type) {
    case kb::ColumnType::kSymbol:
      return db.Format(w, type);
    case kb::ColumnType::kNumber:
      return kb::ToNumber(w);
    case kb::ColumnType::kUnsigned:
      return kb::ToUnsigned(w);
    case kb::ColumnType::kFloat:
      return kb::ToFloat(w);
  }
  return std::string();
}

// A relation's tuples as a table whose columns are its attribute names.
Table RelationTable(const kb::Database& db, const kb::Relation& r) {
  Table t;
  t.columns = r.attribute_names();
  t.rows.reserve(r.size());
  for (uint32_t row = 0; row < r.size(); ++row) {
    std::vector<Cell> cells;
    for (size_t i = 0; i < r.arity(); ++i) cells.push_back(CellOf(db, r.Row(row)[i], r.types()[i]));
    t.rows.push_back(std::move(cells));
  }
  return t;
}

std::string Signature(const kb::Relation& r) {
  std::string s = r.name() + "(";
  for (size_t i = 0; i < r.arity(); ++i) {
    s += (i ? ", " : "") + r.attribute_names()[i] + ": " +
         std::string(kb::ColumnTypeName(r.types()[i]));
  }
  return s + ")";
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& n : names) joined += (joined.empty() ? "" : ", ") + n;
  return joined.empty() ? "none" : joined;
}

struct InitOptions {
  std::string kb;
  bool force = false;
};

void RunInit(const InitOptions& o) {
  kb::SqliteStore store = kb::SqliteStore::Create(o.kb, o.force);
  std::cout << "created knowledge base " << o.kb << " (schema version " << store.schema_version()
            << ")\n";
}

struct LoadOptions {
  std::string kb;
  std::vector<std::string> inputs;
  OutputFormat format = OutputFormat::kTable;
};

// Facts and Turtle files into `db` (the KnowledgeBase saves and checks them).
kb::LoadReport LoadFactInputs(kb::Database& db, const std::vector<std::string>& inputs) {
  // Turtle files (the ontology) go through serd; everything else is facts.
  std::vector<std::string> fact_inputs, turtle_inputs;
  for (const std::string& input : inputs)
    (std::filesystem::path(input).extension() == ".ttl" ? turtle_inputs : fact_inputs)
        .push_back(input);
  kb::LoadReport report;
  if (!fact_inputs.empty()) report = kb::LoadFactFiles(db, fact_inputs);
  if (!turtle_inputs.empty()) {
    ontology::DeclareTurtleRelations(db);
    const std::vector<std::string> relations = {"triple", "literal", "triple_float", "prefix"};
    std::vector<size_t> before;
    for (const auto& name : relations) before.push_back(db.Find(name)->size());
    size_t statements = 0;
    for (const std::string& path : turtle_inputs) {
      statements += ontology::LoadTurtle(path, db).statements;
      report.files.push_back(path);
    }
    for (size_t i = 0; i < relations.size(); ++i)
      report.relations.push_back({relations[i], db.Find(relations[i])->size() - before[i], 0});
    // Every statement is one triple(); the ones not new were already there.
    report.relations[report.relations.size() - relations.size()].duplicates =
        statements - report.relations[report.relations.size() - relations.size()].new_tuples;
  }
  return report;
}

void RunLoad(const LoadOptions& o) {
  auto knowledge = rules::KnowledgeBase::Open(o.kb);
  // Rule programs first, so that the base relations they declare type the
  // facts that follow; each program is analysed against the stored facts
  // and programs and refused with file:line:col if it does not analyse.
  std::vector<std::string> fact_inputs, programs;
  for (const std::string& input : o.inputs)
    (std::filesystem::path(input).extension() == ".dl" ? programs : fact_inputs).push_back(input);
  for (const std::string& program : programs) {
    knowledge->AddRules(program, ReadFile(program));
    std::cerr << knowledge->warnings();
  }
  kb::LoadReport report;
  if (!fact_inputs.empty()) {
    report =
        knowledge->LoadFacts([&](kb::Database& db) { return LoadFactInputs(db, fact_inputs); });
  }
  for (const std::string& program : programs) report.files.push_back(program);
  Table t;
  t.columns = {"relation", "new", "duplicate"};
  for (const auto& e : report.relations) {
    t.rows.push_back(
        {e.relation, static_cast<int64_t>(e.new_tuples), static_cast<int64_t>(e.duplicates)});
  }
  PrintTable(t, o.format, std::cout);
  if (o.format == OutputFormat::kTable) {
    std::cout << "loaded " << report.files.size() << " file(s) into " << o.kb << ": "
              << report.new_tuples() << " new tuple(s), " << report.duplicates() << " duplicate(s)";
    if (!programs.empty()) std::cout << ", " << programs.size() << " rule program(s)";
    std::cout << "\n";
  }
}

struct DumpOptions {
  std::string kb;
  std::string relation;
  OutputFormat format = OutputFormat::kTable;
};

void RunDump(const DumpOptions& o) {
  kb::SqliteStore store = kb::SqliteStore::Open(o.kb, /*read_only=*/true);
  kb::Database db;
  store.LoadInto(db);
  if (!o.relation.empty()) {
    const kb::Relation* r = db.Find(o.relation);
    if (r == nullptr) {
      ThrowInput("unknown relation '" + o.relation + "' in " + o.kb +
                 DidYouMean(o.relation, db.RelationNames()));
    }
    PrintTable(RelationTable(db, *r), o.format, std::cout);
    return;
  }
  switch (o.format) {
    case OutputFormat::kTable:
      for (const std::string& name : db.RelationNames()) {
        const kb::Relation& r = *db.Find(name);
        std::cout << Signature(r) << ": " << r.size() << " tuple(s)\n";
        if (!r.empty()) PrintTable(RelationTable(db, r), o.format, std::cout);
        std::cout << "\n";
      }
      return;
    case OutputFormat::kJson: {
      // {"relation": [rows as PrintTable writes them], ...} in declaration order.
      nlohmann::ordered_json all = nlohmann::ordered_json::object();
      for (const std::string& name : db.RelationNames()) {
        std::ostringstream rows;
        PrintTable(RelationTable(db, *db.Find(name)), o.format, rows);
        all[name] = nlohmann::ordered_json::parse(rows.str());
      }
      std::cout << all.dump(2) << "\n";
      return;
    }
    case OutputFormat::kCsv:
      ThrowInput("--format csv prints one table: name the RELATION to dump (relations: " +
                 JoinNames(db.RelationNames()) + ")");
  }
}

}  // namespace

void RegisterKbCommands(CLI::App& app) {
  CLI::App* kb =
      app.add_subcommand("kb", "Create, fill and inspect a knowledge base (SQLite file)");
  kb->require_subcommand(1);

  auto init_options = std::make_shared<InitOptions>();
  CLI::App* init = kb->add_subcommand("init", "Create an empty knowledge base file");
  init->add_option("--kb", init_options->kb, "Knowledge base file to create")->required();
  init->add_flag("--force", init_options->force, "Overwrite an existing non-empty file");
  init->callback([init_options] { RunInit(*init_options); });

  auto load_options = std::make_shared<LoadOptions>();
  CLI::App* load = kb->add_subcommand(
      "load",
      "Load facts and rule programs into a knowledge base: JSON Lines files\n"
      "({\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]} per line), tab-separated\n"
      "<relation>.facts files, directories of .facts files, Turtle (.ttl) files such\n"
      "as ontology/semloc.ttl (as triple/literal/triple_float/prefix relations), and\n"
      "rule programs (.dl, e.g. rules/ontology.dl). Facts load all or nothing. A program\n"
      "is analysed against the stored facts and programs first and refused with\n"
      "file:line:col if it does not analyse; it is stored with its .include'd files and\n"
      "loading the same path again replaces it. Programs load before the facts given\n"
      "with them. `semloc query --kb` and `semloc explain --kb` evaluate the stored rules;\n"
      "derived tuples are never stored, and facts of relations the rules derive are refused.");
  load->add_option("--kb", load_options->kb, "Knowledge base file (from `semloc kb init`)")
      ->required();
  load->add_option("inputs", load_options->inputs,
                   "Fact files, directories, Turtle files or rule programs (.dl)")
      ->required();
  AddFormatOption(load, &load_options->format);
  load->callback([load_options] { RunLoad(*load_options); });

  auto dump_options = std::make_shared<DumpOptions>();
  CLI::App* dump = kb->add_subcommand("dump", "Print the relations of a knowledge base");
  dump->add_option("--kb", dump_options->kb, "Knowledge base file")->required();
  dump->add_option("relation", dump_options->relation, "Print only this relation");
  AddFormatOption(dump, &dump_options->format);
  dump->callback([dump_options] { RunDump(*dump_options); });
}

}  // namespace semloc::cli
