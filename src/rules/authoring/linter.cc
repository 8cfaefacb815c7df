#include "rules/authoring/linter.h"

#include <filesystem>
#include <functional>
#include <set>

#include "common/error.h"
#include "rules/analysis.h"
#include "rules/parser.h"

namespace semloc::rules::authoring {
namespace {

std::string CanonicalPath(const std::string& path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

// Source rendering with variables renamed by first occurrence, so that two
// rules that differ only in variable names render alike.
class RenamingPrinter {
 public:
  std::string Expr(const rules::Expr& e) {
    using K = rules::Expr::Kind;
    switch (e.kind) {
      case K::kVariable: {
        auto [it, inserted] = names_.try_emplace(e.name, "V" + std::to_string(names_.size()));
        return it->second;
      }
      case K::kUnary:
        return rules::UnaryPrefix(e) + Expr(*e.args[0]);
      case K::kBinary:
        return "(" + Expr(*e.args[0]) + " " + e.name + " " + Expr(*e.args[1]) + ")";
      case K::kFunctor:
      case K::kUserFunctor:
        return (e.kind == K::kUserFunctor ? "@" : "") + e.name + "(" + Args(e.args) + ")";
      case K::kCast:
        return "as(" + Expr(*e.args[0]) + ", " + e.name + ")";
      case K::kAggregate: {
        std::string out(AggregateOpName(e.aggregate_op));
        if (!e.args.empty()) out += " " + Expr(*e.args[0]);
        out += " : {";
        for (const rules::Literal& l : e.aggregate_body) out += " " + Literal(l);
        return out + " }";
      }
      default:
        return ToString(e);
    }
  }
  std::string Atom(const rules::Atom& a) { return a.relation + "(" + Args(a.args) + ")"; }
  std::string Literal(const rules::Literal& l) {
    switch (l.kind) {
      case rules::Literal::Kind::kAtom:
        return Atom(l.atom);
      case rules::Literal::Kind::kNegatedAtom:
        return "!" + Atom(l.atom);
      case rules::Literal::Kind::kComparison:
        return rules::ComparisonText(l.op, Expr(*l.lhs), Expr(*l.rhs));
    }
    return "";
  }
  std::string Clause(const rules::Clause& c) {
    std::string out = Atom(c.head) + " :-";
    for (const rules::Literal& l : c.body) out += " " + Literal(l) + ",";
    return out;
  }

 private:
  std::string Args(const std::vector<ExprPtr>& args) {
    std::string out;
    for (size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + Expr(*args[i]);
    return out;
  }
  std::map<std::string, std::string> names_;
};

// Every relation a literal list reads, aggregate bodies included.
void CollectReads(const std::vector<Literal>& body, std::set<std::string>& out) {
  std::function<void(const Expr&)> visit = [&](const Expr& e) {
    if (e.kind == Expr::Kind::kAggregate) CollectReads(e.aggregate_body, out);
    for (const ExprPtr& a : e.args) visit(*a);
  };
  for (const Literal& l : body) {
    if (l.kind != Literal::Kind::kComparison) out.insert(l.atom.relation);
    ForEachTopExpression(l, visit);
  }
}

}  // namespace

LintResult LintPrograms(const std::vector<std::string>& files,
                        const std::vector<std::string>& external) {
  LintResult result;
  std::set<std::string> given;
  for (const std::string& f : files) given.insert(CanonicalPath(f));
  auto mine = [&](const SourceLocation& l) { return given.count(CanonicalPath(l.file)) > 0; };
  std::set<std::string> reported;  // location + message: disjuncts repeat warnings
  auto warn = [&](const SourceLocation& where, const std::string& message,
                  const std::string& help) {
    if (!mine(where) || !reported.insert(where.ToString() + message).second) return;
    result.diagnostics.AddWarning(where, message, help);
  };

  std::vector<AnalyzedProgram> programs;
  for (const std::string& f : files) {
    DiagnosticList diagnostics;
    Program parsed = ParseProgramFile(f, diagnostics);
    for (const auto& [k, v] : parsed.sources) result.sources[k] = v;
    AnalyzedProgram analyzed;
    if (!diagnostics.HasErrors()) analyzed = Analyze(std::move(parsed), diagnostics);
    diagnostics.ThrowIfErrors(result.sources);
    // The analysis' own warnings, singleton variables among them
    // (rules::FindSingletonVariables, which `rules check` reports alike).
    for (const Diagnostic& d : diagnostics.diagnostics()) warn(d.location, d.message, d.help);
    programs.push_back(std::move(analyzed));
  }

  // Uses over all the files together.
  std::set<std::string> used;
  for (const AnalyzedProgram& p : programs) {
    for (const Clause& c : p.program.clauses) {
      used.insert(c.head.relation);
      CollectReads(c.body, used);
    }
    for (const IoDirective& d : p.program.directives) used.insert(d.relation);
  }

  std::set<std::string> external_set(external.begin(), external.end());
  for (const AnalyzedProgram& p : programs) {
    for (const Declaration& d : p.program.declarations) {
      if (!used.count(d.name)) {
        warn(d.location, "relation '" + d.name + "' is declared and never used",
             "remove the declaration, or write the rule that uses it");
      }
    }

    // Which relations something fills, to a fixpoint.
    bool host_fed = true;
    for (const IoDirective& d : p.program.directives) {
      if (d.kind == IoDirective::Kind::kInput) host_fed = false;
    }
    std::set<std::string> has_clause;
    // An eqrel declaration's closure rules (parser.cc) do not fill it: its
    // facts still come from the host, an .input or rules of the program's own.
    for (const Clause& c : p.program.clauses)
      if (!c.equivalence_closure) has_clause.insert(c.head.relation);
    std::set<std::string> filled;
    for (const RelationInfo& r : p.relations) {
      if (r.input || external_set.count(r.name) || (host_fed && !has_clause.count(r.name)))
        filled.insert(r.name);
    }
    auto can_hold = [&](const Clause& c) {
      for (const Literal& l : c.body) {
        if (l.kind == Literal::Kind::kAtom && !filled.count(l.atom.relation)) return false;
      }
      return true;
    };
    for (bool changed = true; changed;) {
      changed = false;
      for (const Clause& c : p.program.clauses) {
        if (!filled.count(c.head.relation) && can_hold(c)) {
          filled.insert(c.head.relation);
          changed = true;
        }
      }
    }
    for (const Clause& c : p.program.clauses) {
      if (c.equivalence_closure) continue;
      for (const Literal& l : c.body) {
        if (l.kind != Literal::Kind::kAtom || filled.count(l.atom.relation)) continue;
        bool derived = has_clause.count(l.atom.relation) > 0;
        warn(l.location,
             "this rule can never fire: nothing fills '" + l.atom.relation + "'" +
                 (derived ? " (none of its rules can fire)" : " (no fact, no rule, no .input)"),
             derived ? "fix the rules of '" + l.atom.relation + "' or drop this one"
                     : "add the rule that derives '" + l.atom.relation +
                           "', an .input directive, or check the relation's name");
        break;
      }
    }

    for (const IoDirective& d : p.program.directives) {
      if (d.kind != IoDirective::Kind::kOutput) continue;
      int id = p.RelationId(d.relation);
      if (id >= 0 && !has_clause.count(d.relation) && !p.relations[id].input) {
        warn(d.location, "'.output " + d.relation + "' but no rule or fact derives it",
             "write the rules that derive '" + d.relation + "', or drop the .output");
      }
    }

    std::map<std::string, SourceLocation> seen;
    for (const Clause& c : p.program.clauses) {
      std::string key = RenamingPrinter().Clause(c);
      auto [it, inserted] = seen.try_emplace(key, c.location);
      if (inserted || it->second.ToString() == c.location.ToString()) continue;
      warn(c.location, "this rule duplicates the rule at " + it->second.ToString(),
           "remove one of them");
    }
  }
  return result;
}

}  // namespace semloc::rules::authoring
