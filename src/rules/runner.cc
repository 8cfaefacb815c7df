#include "rules/runner.h"

#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "common/error.h"
#include "common/output_file.h"
#include "rules/diagnostics.h"
#include "rules/facts_io.h"
#include "rules/parser.h"
#include "rules/provenance.h"

namespace semloc::rules {
namespace {

char Delimiter(const std::map<std::string, std::string>& params) {
  auto it = params.find("delimiter");
  if (it == params.end() || it->second.empty()) return '\t';
  if (it->second == "\\t") return '\t';
  return it->second[0];
}

std::string FileFor(const std::string& dir, const std::map<std::string, std::string>& params,
                    const std::string& default_name) {
  auto it = params.find("filename");
  std::filesystem::path name = it == params.end() ? default_name : it->second;
  if (name.is_absolute()) return name.string();
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

void LoadInputRelation(const RelationInfo& info, const std::string& fact_dir, kb::Relation& rel,
                       kb::SymbolTable& symbols, std::string* warnings) {
  std::set<std::string> read;
  for (const auto& params : info.input_parameters) {
    std::string path = FileFor(fact_dir, params, info.name + ".facts");
    if (!read.insert(path).second) continue;
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      ThrowInput(path + ": is a directory, not the facts file of input relation '" + info.name +
                 "'");
    if (!std::filesystem::exists(path, ec)) {
      if (warnings != nullptr) {
        *warnings += "warning: no facts file '" + path + "' for input relation '" + info.name +
                     "'; it starts empty\n";
      }
      continue;
    }
    LoadFactsFile(path, rel, symbols, Delimiter(params));
  }
}

void LoadInputs(Engine& engine, const std::string& fact_dir, std::string* warnings) {
  const AnalyzedProgram& program = engine.program();
  for (size_t r = 0; r < program.relations.size(); ++r) {
    const RelationInfo& info = program.relations[r];
    if (!info.input) continue;
    LoadInputRelation(info, fact_dir, engine.relation(static_cast<int>(r)),
                      engine.database().symbols(), warnings);
  }
}

void WriteOutputs(Engine& engine, const std::string& output_dir, std::ostream& out) {
  const AnalyzedProgram& program = engine.program();
  bool dir_ready = false;
  std::vector<std::unique_ptr<OutputFile>> pending;  // written, not yet committed
  for (size_t r = 0; r < program.relations.size(); ++r) {
    const RelationInfo& info = program.relations[r];
    const kb::Relation& rel = engine.relation(static_cast<int>(r));
    std::set<std::string> written;  // "-" for stdout, else the path
    for (const auto& params : info.output_parameters) {
      auto io = params.find("IO");
      char delimiter = Delimiter(params);
      if (output_dir == "-" || (io != params.end() && io->second == "stdout")) {
        if (!written.insert("-").second) continue;
        std::string text = "---------------\n" + info.name + "\n===============\n";
        FormatFacts(rel, engine.database().symbols(), text, delimiter);
        text += "===============\n";
        out << text;
        continue;
      }
      std::string path = FileFor(output_dir, params, info.name + ".csv");
      if (!written.insert(path).second) continue;
      if (!dir_ready) {
        std::error_code ec;
        std::filesystem::create_directories(output_dir, ec);
        if (ec)
          ThrowRuntime("cannot create output directory '" + output_dir + "': " + ec.message());
        dir_ready = true;
      }
      auto file = std::make_unique<OutputFile>(path);
      std::string text;
      FormatFacts(rel, engine.database().symbols(), text, delimiter);
      file->stream() << text;
      pending.push_back(std::move(file));
    }
    if (info.printsize) out << info.name << "\t" << rel.size() << "\n";
  }
  // Only now, with every file written in full, is any previous one replaced.
  for (const auto& file : pending) file->Commit();
}

std::vector<uint32_t> MatchGoal(Engine& engine, const Atom& goal, const std::string& goal_text) {
  const AnalyzedProgram& program = engine.program();
  std::map<std::string, std::string> sources = {{goal.location.file, goal_text}};
  DiagnosticList diagnostics;
  int id = program.RelationId(goal.relation);
  if (id < 0) {
    diagnostics.AddError(goal.location,
                         "relation '" + goal.relation + "' is not declared" +
                             program.DidYouMeanRelation(goal.relation),
                         "ask about a relation of the program");
    diagnostics.ThrowIfErrors(sources);
  }
  const kb::Relation& rel = engine.relation(id);
  if (goal.args.size() != rel.arity()) {
    diagnostics.AddError(goal.location,
                         "relation '" + goal.relation + "' has " + std::to_string(rel.arity()) +
                             " attributes but the goal gives " + std::to_string(goal.args.size()),
                         "give one argument per attribute; use _ for any value");
    diagnostics.ThrowIfErrors(sources);
  }
  // Bound columns and their values; symbols never seen cannot match.
  std::vector<std::pair<size_t, kb::Word>> bound;
  std::map<std::string, size_t> first_column;
  std::vector<std::pair<size_t, size_t>> equal;
  bool impossible = false;
  for (size_t c = 0; c < goal.args.size(); ++c) {
    const Expr& a = *goal.args[c];
    kb::ColumnType type = rel.types()[c];
    auto mismatch = [&](const char* given) {
      diagnostics.AddError(a.location,
                           "attribute " + std::to_string(c + 1) + " of '" + goal.relation +
                               "' is " + kb::ColumnTypeWithArticle(type) + ", the goal gives " +
                               given,
                           "give a value of the attribute's type, or _");
    };
    switch (a.kind) {
      case Expr::Kind::kWildcard:
        break;
      case Expr::Kind::kVariable: {
        auto [it, inserted] = first_column.try_emplace(a.name, c);
        if (!inserted) equal.push_back({it->second, c});
        break;
      }
      case Expr::Kind::kNumber:
      case Expr::Kind::kFloat:
        if (auto cell = NumericLiteralCell(a, type))
          bound.push_back({c, *cell});
        else
          mismatch(a.kind == Expr::Kind::kFloat ? "a float"
                   : a.unsigned_literal         ? "a number beyond int64"
                   : a.number < 0               ? "a negative number"
                                                : "a number");
        break;
      case Expr::Kind::kString:
        if (type != kb::ColumnType::kSymbol) {
          mismatch("a symbol");
        } else if (auto sym = engine.database().symbols().Find(a.name)) {
          bound.push_back({c, kb::FromSymbol(*sym)});
        } else {
          impossible = true;
        }
        break;
      default:
        diagnostics.AddError(a.location, "a goal argument must be a constant, a variable or _",
                             "write e.g. path(1, X)");
    }
  }
  diagnostics.ThrowIfErrors(sources);
  std::vector<uint32_t> rows;
  if (impossible) return rows;
  for (uint32_t r = 0; r < rel.size(); ++r) {
    std::span<const kb::Word> t = rel.Row(r);
    bool ok = true;
    for (const auto& [c, v] : bound) ok = ok && t[c] == v;
    for (const auto& [a, b] : equal) ok = ok && t[a] == t[b];
    if (ok) rows.push_back(r);
  }
  return rows;
}

std::string ExplainGoal(Engine& engine, const std::string& goal_text, int depth, size_t limit,
                        bool json) {
  DiagnosticList diagnostics;
  Atom goal = ParseGoal(goal_text, "<goal>", diagnostics);
  diagnostics.ThrowIfErrors({{"<goal>", goal_text}});
  std::vector<uint32_t> rows = MatchGoal(engine, goal, goal_text);
  if (rows.empty()) {
    ThrowInput("no tuple matches " + goal_text +
               ": it does not follow from these facts and rules\nhelp: check the constants, "
               "or ask with variables, e.g. " +
               goal.relation + "(X, ...)");
  }
  int relation = engine.program().RelationId(goal.relation);
  ProofPrinter printer(engine.program(), engine.database(), engine.relations(),
                       engine.provenance());
  if (rows.size() > limit) rows.resize(limit);
  if (json) {
    nlohmann::json out = nlohmann::json::array();
    for (uint32_t row : rows) out.push_back(printer.Json(relation, row, depth));
    return out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  }
  std::string out;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i) out += "\n";
    out += printer.Text(relation, rows[i], depth);
  }
  return out;
}

}  // namespace semloc::rules
