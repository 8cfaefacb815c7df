#include "rules/authoring/test_file.h"

#include <filesystem>
#include <set>

#include "common/error.h"
#include "common/text.h"
#include "rules/diagnostics.h"
#include "rules/lexer.h"
#include "rules/parser.h"

namespace semloc::rules::authoring {
namespace {

namespace fs = std::filesystem;

// Thrown inside the parser to abandon one statement; the caller skips to the
// statement's end and goes on, so that one run reports every broken line.
struct StatementError {};

class TestParser : private TokenCursor {
 public:
  TestParser(const std::string& text, const std::string& path)
      : TokenCursor(text), text_(text), path_(path) {
    folder_ = fs::path(path).parent_path();
  }

  TestFile Parse() {
    TestFile file;
    file.path = path_;
    file.text = text_;
    CaseSetup common;
    std::set<std::string> names;
    while (!AtEnd()) {
      try {
        if (IsPunct("}")) {
          // SkipStatement() leaves a '}' for the case it closes; at the top
          // level it closes none and must be taken here, or nothing moves on.
          Fail(Take(), "a '}' that closes no case",
               "remove it, or open the case with case \"name\" {");
        }
        if (IsIdent("case") && Peek(1).kind == TokenKind::kString) {
          TestCase c = ParseCase(common);
          if (!names.insert(c.name).second) {
            diagnostics_.AddError(c.location, "a second case named \"" + c.name + "\"",
                                  "give every case of a file its own name");
          }
          file.cases.push_back(std::move(c));
        } else if (IsIdent("expect") || IsIdent("expect_not") || IsIdent("expect_count")) {
          Fail(Peek(), "an expectation outside a case",
               "put expectations inside case \"name\" { ... }");
        } else {
          ParseSetupStatement(common);
        }
      } catch (const StatementError&) {
        SkipStatement();
      }
    }
    // Paths are checked once, where they are named.
    std::vector<std::string> seen;
    if (file.cases.empty() && !diagnostics_.HasErrors()) {
      diagnostics_.AddError({path_, 1, 1}, "the file has no test case",
                            "add case \"what it checks\" { facts... expect atom. }");
    }
    for (TestCase& c : file.cases) {
      if (c.setup.rule_sets.empty()) {
        diagnostics_.AddError(c.location, "case \"" + c.name + "\" names no rule set",
                              "add `rules \"../plausibility.dl\".` to the case or the file");
      }
      if (c.setup.maps.size() > 1) {
        diagnostics_.AddError(c.setup.maps[1].location, "a case runs on at most one map",
                              "drop one of the map lines (a case's own map line replaces the "
                              "file-wide one)");
      }
    }
    diagnostics_.ThrowIfErrors({{path_, text_}});
    return file;
  }

 private:
  // ---- tokens (Peek, Take, IsPunct, IsIdent come from TokenCursor) ---------
  SourceLocation Where(const Token& t) const { return {path_, t.line, t.column}; }

  [[noreturn]] void Fail(const Token& t, std::string message, std::string help = "") {
    if (t.kind == TokenKind::kError) {
      diagnostics_.AddError(Where(t), t.text);
    } else {
      diagnostics_.AddError(Where(t), std::move(message), std::move(help));
    }
    throw StatementError{};
  }

  static std::string Describe(const Token& t) {
    switch (t.kind) {
      case TokenKind::kEnd:
        return "the end of the file";
      case TokenKind::kString:
        return "string \"" + t.text + "\"";
      case TokenKind::kDirective:
        return "'." + t.text + "'";
      default:
        return "'" + t.text + "'";
    }
  }

  void Expect(std::string_view punct, const std::string& why) {
    if (!IsPunct(punct)) {
      Fail(Peek(), "expected '" + std::string(punct) + "' " + why + ", found " + Describe(Peek()));
    }
    Take();
  }

  // Skips past the next '.' at bracket depth 0 (or up to a '}' closing the
  // enclosing case, which is left for the case parser).
  void SkipStatement() {
    int depth = 0;
    while (!AtEnd()) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kPunct) {
        if (t.text == "(") ++depth;
        if (t.text == ")" && depth > 0) --depth;
        if (t.text == "}" && depth == 0) return;
        if (t.text == "." && depth == 0) {
          Take();
          return;
        }
      }
      Take();
    }
  }

  // ---- statements -------------------------------------------------------------
  TestCase ParseCase(const CaseSetup& common) {
    TestCase c;
    c.location = Where(Take());
    c.name = Take().text;
    Expect("{", "to open the case");
    CaseSetup own;
    while (!IsPunct("}")) {
      if (AtEnd()) {
        diagnostics_.AddError(c.location, "case \"" + c.name + "\" is not closed",
                              "end the case with '}'");
        throw StatementError{};
      }
      try {
        if (IsIdent("case") && Peek(1).kind == TokenKind::kString) {
          Fail(Peek(), "a case inside case \"" + c.name + "\"",
               "close the case with '}' before the next one");
        }
        if (IsIdent("expect") || IsIdent("expect_not") || IsIdent("expect_count")) {
          c.expectations.push_back(ParseExpectation());
        } else {
          ParseSetupStatement(own);
        }
      } catch (const StatementError&) {
        SkipStatement();
      }
    }
    Take();  // }
    if (c.expectations.empty()) {
      diagnostics_.AddError(c.location, "case \"" + c.name + "\" expects nothing",
                            "add expect atom. / expect_not atom. / expect_count relation = N.");
    }
    // A case's own rule sets and map replace the file-wide ones; facts and
    // ontologies add to them.
    c.setup.rule_sets = own.rule_sets.empty() ? common.rule_sets : own.rule_sets;
    c.setup.maps = own.maps.empty() ? common.maps : own.maps;
    c.setup.ontologies = common.ontologies;
    c.setup.ontologies.insert(c.setup.ontologies.end(), own.ontologies.begin(),
                              own.ontologies.end());
    c.setup.fact_paths = common.fact_paths;
    c.setup.fact_paths.insert(c.setup.fact_paths.end(), own.fact_paths.begin(),
                              own.fact_paths.end());
    c.setup.facts = common.facts;
    c.setup.facts.insert(c.setup.facts.end(), own.facts.begin(), own.facts.end());
    return c;
  }

  // rules "a.dl", "b.dl". | map "m.json". | ontology "o.ttl". | given "f". | fact.
  void ParseSetupStatement(CaseSetup& setup) {
    const Token& t = Peek();
    if (t.kind == TokenKind::kIdentifier && Peek(1).kind == TokenKind::kString) {
      std::vector<NamedPath>* into = nullptr;
      bool want_file = true;
      if (t.text == "rules") {
        into = &setup.rule_sets;
      } else if (t.text == "map") {
        into = &setup.maps;
      } else if (t.text == "ontology") {
        into = &setup.ontologies;
      } else if (t.text == "given") {
        into = &setup.fact_paths;
        want_file = false;
      } else {
        Fail(t,
             "unknown statement '" + t.text + "'" +
                 DidYouMean(t.text, {"rules", "map", "ontology", "given", "case"}),
             "statements are rules, map, ontology, given, case, facts and expectations");
      }
      Take();
      while (true) {
        const Token& s = Peek();
        if (s.kind != TokenKind::kString) Fail(s, "expected a quoted path, found " + Describe(s));
        Take();
        into->push_back(ResolvePath(s, t.text, want_file));
        if (!IsPunct(",")) break;
        Take();
      }
      Expect(".", "to end the statement");
      return;
    }
    if (t.kind == TokenKind::kIdentifier && IsPunct("(", 1)) {
      Atom fact = ParseAtomStatement();
      for (const ExprPtr& a : fact.args) {
        if (a->kind != Expr::Kind::kString && a->kind != Expr::Kind::kNumber &&
            a->kind != Expr::Kind::kFloat) {
          diagnostics_.AddError(
              a->location, "a given fact must be ground: '" + ToString(*a) + "' is not a constant",
              "write symbols as bare lowercase words or \"quoted\", and numbers "
              "as 1, -2 or 0.5");
        }
      }
      setup.facts.push_back(std::move(fact));
      return;
    }
    std::string hint;
    if (t.kind == TokenKind::kIdentifier) {
      hint = DidYouMean(t.text, {"expect", "expect_not", "expect_count", "rules", "map", "ontology",
                                 "given", "case"});
    }
    Fail(t,
         "expected a fact, an expectation or one of rules/map/ontology/given/case, found " +
             Describe(t) + hint,
         "a fact looks like det(d1, doorplate_a, 0.9, 2.0, 0.1).");
  }

  NamedPath ResolvePath(const Token& s, const std::string& what, bool want_file) {
    NamedPath p;
    p.location = Where(s);
    fs::path given(s.text);
    p.path = (given.is_absolute() ? given : folder_ / given).lexically_normal().string();
    std::error_code ec;
    bool exists = want_file ? fs::is_regular_file(p.path, ec) : fs::exists(p.path, ec);
    if (!exists) {
      std::string kind = what == "rules"   ? "rule set"
                         : what == "given" ? "facts file or folder"
                                           : what + " file";
      std::vector<std::string> siblings;
      fs::path dir = fs::path(p.path).parent_path();
      for (const auto& e : fs::directory_iterator(dir.empty() ? "." : dir, ec)) {
        siblings.push_back(e.path().filename().string());
      }
      std::string hint = DidYouMean(fs::path(p.path).filename().string(), siblings);
      diagnostics_.AddError(
          p.location,
          "the " + kind + " '" + s.text + "' does not exist (looked for " + p.path + ")" + hint,
          "paths are relative to the folder of the test file");
    }
    return p;
  }

  // The atom from here to the '.' that ends it, parsed by ParseGoal on the
  // file text with everything else blanked, so that locations stay file
  // positions. Leaves the position after the '.'.
  Atom ParseAtomText(size_t begin, size_t end) {
    std::string padded(text_.size(), ' ');
    for (size_t i = 0; i < text_.size(); ++i) {
      if (text_[i] == '\n') padded[i] = '\n';
    }
    padded.replace(begin, end - begin, text_, begin, end - begin);
    DiagnosticList local;
    Atom atom = ParseGoal(padded, path_, local);
    for (const Diagnostic& d : local.diagnostics()) {
      diagnostics_.AddError(d.location, d.message, d.help);
    }
    if (local.HasErrors()) throw StatementError{};
    return atom;
  }

  // Finds the token index of the first `stop` punctuation at depth 0 from
  // the current position (or fails at the end of the case/file).
  size_t FindAtDepth0(std::string_view stop, const std::string& what) {
    int depth = 0;
    for (size_t i = position(); i < token_count(); ++i) {
      const Token& t = TokenAt(i);
      if (t.kind == TokenKind::kError) Fail(t, t.text);
      if (t.kind == TokenKind::kEnd || (t.kind == TokenKind::kPunct && t.text == "}")) {
        // The statement is unfinished: let the atom parser say where it
        // goes wrong (e.g. a missing ')'), else say what is missing.
        if (t.offset > Peek().offset) ParseAtomText(Peek().offset, t.offset);
        Fail(t, "expected '" + std::string(stop) + "' " + what + ", found " + Describe(t));
      }
      if (t.kind != TokenKind::kPunct) continue;
      if (t.text == "(") ++depth;
      if (t.text == ")") --depth;
      if (depth == 0 && t.text == stop) return i;
    }
    Fail(Peek(), "unexpected end of the file");
  }

  Atom ParseAtomStatement() {
    size_t dot = FindAtDepth0(".", "to end the fact");
    Atom atom = ParseAtomText(Peek().offset, TokenAt(dot).end);
    Seek(dot + 1);
    return atom;
  }

  Expectation ParseExpectation() {
    Expectation e;
    const Token& keyword = Take();
    e.location = Where(keyword);
    size_t start = Peek().offset;
    if (keyword.text == "expect_count") {
      e.kind = Expectation::Kind::kCount;
      size_t eq = FindAtDepth0("=", "before the count (expect_count relation = N.)");
      if (Peek().kind != TokenKind::kIdentifier) {
        Fail(Peek(),
             "expected a relation or an atom after expect_count, found " + Describe(Peek()));
      }
      if (eq == position() + 1) {
        e.whole_relation = true;
        e.atom.relation = Peek().text;
        e.atom.location = Where(Peek());
      } else {
        e.atom = ParseAtomText(start, TokenAt(eq).offset);
      }
      Seek(eq + 1);
      bool negative = IsPunct("-");
      if (negative) Take();
      const Token& n = Peek();
      if (n.kind != TokenKind::kNumber || negative) {
        Fail(n, "expected a count (a whole number >= 0), found " + Describe(n),
             "write e.g. expect_count rejected = 2.");
      }
      try {
        e.count = std::stoll(n.text);
      } catch (const std::exception&) {
        Fail(n, "'" + n.text + "' is not a count", "write a decimal number such as 2");
      }
      Take();
      size_t end = Peek().end;
      Expect(".", "to end the expectation");
      e.text = keyword.text + " " + text_.substr(start, end - start);
      return e;
    }
    e.kind = keyword.text == "expect" ? Expectation::Kind::kPresent : Expectation::Kind::kAbsent;
    if (Peek().kind != TokenKind::kIdentifier || !IsPunct("(", 1)) {
      Fail(Peek(), "expected an atom after " + keyword.text + ", found " + Describe(Peek()),
           "write e.g. " + keyword.text + " rejected(d1, _).");
    }
    size_t dot = FindAtDepth0(".", "to end the expectation");
    e.atom = ParseAtomText(start, TokenAt(dot).end);
    e.text = keyword.text + " " + text_.substr(start, TokenAt(dot).end - start);
    Seek(dot + 1);
    return e;
  }

  const std::string& text_;
  std::string path_;
  fs::path folder_;
  DiagnosticList diagnostics_;
};

}  // namespace

TestFile ParseTestText(const std::string& text, const std::string& path) {
  return TestParser(text, path).Parse();
}

TestFile ParseTestFile(const std::string& path) { return ParseTestText(ReadFile(path), path); }

}  // namespace semloc::rules::authoring
