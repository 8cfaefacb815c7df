#include "rules/parser.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "rules/functors.h"
#include "rules/lexer.h"
#include "rules/preprocessor.h"

namespace semloc::rules {
namespace {

// Thrown inside the parser and caught at statement level.
struct SyntaxError {
  SourceLocation location;
  std::string message;
  std::string help;
  // Set for "nested too deeply": the backtracking between a parenthesised
  // body and a parenthesised expression must not retry, since both readings
  // nest as deeply (and retrying at every level would be quadratic).
  bool too_deep = false;
};

using Conjunction = std::vector<Literal>;
using Disjunction = std::vector<Conjunction>;

// Soufflé's range(from, to[, step]) has one result per value. Each call that
// is not already one side of `V = range(...)` becomes a fresh variable
// ("range#N", a name no program can write) bound by such an equality added
// to the conjunction the call is in: analysis then grounds and types it like
// any assignment, and the plan places a generator for it (PlanOp::kRange).
class RangeHoister {
 public:
  void Rewrite(Clause& c) {
    Conjunction extra;
    for (ExprPtr& a : c.head.args) a = Hoist(a, extra);
    Body(c.body);
    c.body.insert(c.body.end(), extra.begin(), extra.end());
  }
  void RewriteQuery(Conjunction& body) { Body(body); }

 private:
  void Body(Conjunction& body) {
    Conjunction extra;
    for (Literal& l : body) {
      if (l.kind != Literal::Kind::kComparison) {
        for (ExprPtr& a : l.atom.args) a = Hoist(a, extra);
        continue;
      }
      const bool assignment =
          l.op == "=" && ((l.lhs->kind == Expr::Kind::kVariable && IsRangeCall(*l.rhs)) ||
                          (l.rhs->kind == Expr::Kind::kVariable && IsRangeCall(*l.lhs)));
      l.lhs = assignment ? HoistArguments(l.lhs, extra) : Hoist(l.lhs, extra);
      l.rhs = assignment ? HoistArguments(l.rhs, extra) : Hoist(l.rhs, extra);
    }
    body.insert(body.end(), extra.begin(), extra.end());
  }

  // `e` with every range call in it replaced by its variable.
  ExprPtr Hoist(const ExprPtr& e, Conjunction& extra) {
    ExprPtr out = HoistArguments(e, extra);
    if (!IsRangeCall(*out)) return out;
    auto var = std::make_shared<Expr>();
    var->kind = Expr::Kind::kVariable;
    var->location = out->location;
    var->name = "range#" + std::to_string(++count_);  // IsRangeVariable
    Literal bind;
    bind.kind = Literal::Kind::kComparison;
    bind.op = "=";
    bind.lhs = std::make_shared<Expr>(*var);  // a node of its own: two occurrences
    bind.rhs = out;
    bind.location = out->location;
    extra.push_back(std::move(bind));
    return var;
  }

  // `e` with the range calls below it hoisted (an aggregate's into its body).
  ExprPtr HoistArguments(const ExprPtr& e, Conjunction& extra) {
    if (FindFunctorCall(*e, "range") == nullptr) return e;
    auto copy = std::make_shared<Expr>(*e);
    if (copy->kind == Expr::Kind::kAggregate) {
      Conjunction inner;
      for (ExprPtr& a : copy->args) a = Hoist(a, inner);
      copy->aggregate_body.insert(copy->aggregate_body.end(), inner.begin(), inner.end());
      Body(copy->aggregate_body);
      return copy;
    }
    for (ExprPtr& a : copy->args) a = Hoist(a, extra);
    return copy;
  }

  int count_ = 0;
};

std::string NormalizeSpace(std::string_view text) {
  std::string out;
  bool space = false;
  for (char c : text) {
    if (c == '\n' || c == '\t' || c == '\r' || c == ' ') {
      space = true;
    } else {
      if (space && !out.empty()) out += ' ';
      space = false;
      out += c;
    }
  }
  return out;
}

// ---- components (Soufflé's .comp / .init) --------------------------------
// A component is kept as the tokens of its body; each `.init` reads them
// again in an InstanceScope that qualifies the names the body declares
// (relation r of instance a is `a.r`) and binds the type parameters, so an
// instance is ordinary declarations and clauses by the time analysis sees it.

// Levels of components in components (definitions, instances, inheritance).
constexpr size_t kMaxComponentNesting = 64;

struct ComponentBaseRef {
  std::string name;
  std::vector<std::string> args;  // type names, as written
  SourceLocation location;
};

struct ComponentDefinition {
  std::string name;
  // Where the registry keeps it: the name, or for a definition inside a
  // component body the enclosing definition's key + "/" + name (nested
  // definitions are their component's, as in Soufflé).
  std::string key;
  size_t depth = 0;  // definitions it is inside
  std::vector<std::string> params;
  std::vector<ComponentBaseRef> bases;
  std::vector<Token> body;  // between the braces, then one kEnd token
  std::string_view text;    // the source the tokens' offsets index
  std::string file;
  SourceLocation location;
  bool instantiated = false;
};

// The names a body declares at its own level (not inside a nested .comp).
struct BodyNames {
  std::set<std::string> relations, types, instances, overrides;
  // Keys of the components whose bodies these are (where nested component
  // definitions are looked up); filled by CollectNames.
  std::vector<std::string> components;
  std::vector<size_t> definitions;  // token index of each `.comp` (ScanBody; not merged)
  void Add(const BodyNames& o) {
    relations.insert(o.relations.begin(), o.relations.end());
    types.insert(o.types.begin(), o.types.end());
    instances.insert(o.instances.begin(), o.instances.end());
    components.insert(components.end(), o.components.begin(), o.components.end());
  }
};

BodyNames ScanBody(const std::vector<Token>& body) {
  BodyNames names;
  int depth = 0;
  for (size_t i = 0; i + 1 < body.size(); ++i) {
    const Token& t = body[i];
    if (t.kind == TokenKind::kPunct && t.text == "{") ++depth;
    if (t.kind == TokenKind::kPunct && t.text == "}") --depth;
    if (depth != 0 || t.kind != TokenKind::kDirective || body[i + 1].kind != TokenKind::kIdentifier)
      continue;
    const std::string& name = body[i + 1].text;
    if (t.text == "comp") names.definitions.push_back(i);
    if (t.text == "decl") names.relations.insert(name);
    if (t.text == "type" || t.text == "symbol_type" || t.text == "number_type")
      names.types.insert(name);
    if (t.text == "init") names.instances.insert(name);
    if (t.text == "override") names.overrides.insert(name);
  }
  return names;
}

// Where a body is read: one instance (or, for a base component's body, the
// derived instance it is part of).
struct InstanceScope {
  std::string prefix;                            // "a." (nested: "a.b.")
  BodyNames names;                               // of the component and all its bases
  std::map<std::string, std::string> type_args;  // this body's parameters
  std::set<std::string> skip_heads;              // qualified: rules left to a derived .override
  const InstanceScope* outer = nullptr;
  bool syntax_only = false;  // a body no instance reads: checked, nothing instantiated
};

// A top-level .init, expanded once every file is read.
struct PendingInit {
  std::string name, component;
  std::vector<std::string> args;
  SourceLocation location;
};

// Shared by every file of one program, so that a component defined in an
// included file can be instantiated in the includer.
struct ComponentRegistry {
  explicit ComponentRegistry(DiagnosticList& out) : diagnostics(out) {}
  DiagnosticList& diagnostics;  // the program's
  std::map<std::string, ComponentDefinition> components;
  std::vector<PendingInit> pending;  // the top-level .init's, expanded once every file is read
  std::vector<std::string> active;   // keys of the instantiations being read, outermost first
  bool exhausted = false;            // a limit was hit (and reported): expand no more
  std::map<std::string, SourceLocation> instances;  // by prefix ("a.b."): where each was made
  size_t tokens_read = 0;                           // by every instance so far (kMaxInstanceTokens)
  size_t bodies_read = 0;                           // kMaxInstances
};

// The relation (type) `name` means in `scope`: a name the enclosing bodies
// declare is qualified by the innermost instance that declares it (a type
// parameter is its argument), any other is the program's own. `a.b` is
// qualified when `a` is an instance the body declares.
std::string QualifyRelation(const InstanceScope* scope, const std::string& name) {
  const size_t dot = name.find('.');
  const std::string head = name.substr(0, dot);
  for (const InstanceScope* s = scope; s != nullptr; s = s->outer) {
    if (dot == std::string::npos ? s->names.relations.count(head) > 0
                                 : s->names.instances.count(head) > 0)
      return s->prefix + name;
  }
  return name;
}

std::string QualifyType(const InstanceScope* scope, const std::string& name) {
  const size_t dot = name.find('.');
  for (const InstanceScope* s = scope; s != nullptr; s = s->outer) {
    if (dot == std::string::npos) {
      auto it = s->type_args.find(name);
      if (it != s->type_args.end()) return it->second;
      if (s->names.types.count(name) > 0) return s->prefix + name;
    } else if (s->names.instances.count(name.substr(0, dot)) > 0) {
      return s->prefix + name;
    }
  }
  return name;
}

// The component `name` means in `scope`: a type parameter's argument may be
// a component (`.init x = Selector` in `.comp Case<Selector>`).
std::string ComponentName(const InstanceScope* scope, const std::string& name) {
  for (const InstanceScope* s = scope; s != nullptr; s = s->outer) {
    auto it = s->type_args.find(name);
    if (it != s->type_args.end()) return it->second;
  }
  return name;
}

// Reads instance `name` of component `component` (type arguments `args`,
// already qualified) into `program`, inside `outer` (null: at the top).
// Throws SyntaxError at `at` for an unknown component, a wrong number of
// type arguments, an instance of a component inside itself, an inheritance
// cycle or a bad .override.
void Instantiate(Program& program, ComponentRegistry& registry, const InstanceScope* outer,
                 const std::string& name, const std::string& component,
                 const std::vector<std::string>& args, const SourceLocation& at);

class Parser : private TokenCursor {
 public:
  Parser(std::string_view text, std::string file, bool query_syntax, DiagnosticList& diagnostics,
         ComponentRegistry* components = nullptr)
      : TokenCursor(query_syntax ? Tokenize(text) : Preprocess(Tokenize(text))),
        text_(text),
        file_(std::move(file)),
        query_syntax_(query_syntax),
        diagnostics_(diagnostics),
        components_(components) {}
  // A component body (program syntax), read in `scope`.
  Parser(const ComponentDefinition& component, DiagnosticList& diagnostics,
         ComponentRegistry& components, const InstanceScope& scope)
      : TokenCursor(component.body),
        text_(component.text),
        file_(component.file),
        query_syntax_(false),
        diagnostics_(diagnostics),
        components_(&components),
        scope_(&scope) {}

  // Program mode: parses statements into `program`; includes are handled
  // through `include` (path, location) callbacks.
  template <typename IncludeFn>
  void ParseProgram(Program& program, IncludeFn&& include) {
    while (!AtEnd()) {
      size_t start = position();
      try {
        Statement(program, include);
      } catch (const SyntaxError& e) {
        diagnostics_.AddError(e.location, e.message, e.help);
        Recover(start);
      }
    }
  }

  Disjunction ParseQueryBody() {
    try {
      Disjunction body = Body();
      if (!AtEnd() && !(IsPunct(".") && Peek(1).kind == TokenKind::kEnd)) {
        Fail(Peek(), "unexpected " + Describe(Peek()) + " after the query",
             "separate literals with ',' (and) or ';' (or)");
      }
      for (Conjunction& c : body) RangeHoister().RewriteQuery(c);
      return body;
    } catch (const SyntaxError& e) {
      diagnostics_.AddError(e.location, e.message, e.help);
      return {};
    }
  }

  Atom ParseGoalAtom() {
    try {
      if (Peek().kind != TokenKind::kIdentifier) {
        Fail(Peek(), "expected a relation name, found " + Describe(Peek()),
             "write a goal such as path(1, 3)");
      }
      Atom atom = ParseAtom();
      if (IsPunct(".")) Take();
      if (!AtEnd())
        Fail(Peek(), "unexpected " + Describe(Peek()) + " after the goal",
             "give exactly one atom, e.g. path(1, 3)");
      return atom;
    } catch (const SyntaxError& e) {
      diagnostics_.AddError(e.location, e.message, e.help);
      return {};
    }
  }

 private:
  // ---- nesting limit (kMaxExpressionDepth, parser.h) ------------------------
  // One level the parser recurses into — a parenthesis, a unary minus, the
  // right side of '^', a functor's arguments, an aggregate, a parenthesised
  // body — opened at token `t`, for the lifetime of the object. Bounding
  // these bounds the parser's own recursion. The level must leave room for
  // at least a leaf under it.
  class Level {
   public:
    Level(Parser& parser, const Token& t) : parser_(parser) {
      parser_.CheckDepth(t, 2);
      ++parser_.nesting_;
    }
    ~Level() { --parser_.nesting_; }
    Level(const Level&) = delete;
    Level& operator=(const Level&) = delete;

   private:
    Parser& parser_;
  };

  // Fails at `t` when `levels` more levels under the ones open now exceed
  // the limit.
  void CheckDepth(const Token& t, int levels) const {
    if (nesting_ + levels <= kMaxExpressionDepth) return;
    SyntaxError e{Where(t),
                  "expression nested too deeply (more than " + std::to_string(kMaxExpressionDepth) +
                      " levels)",
                  "split the expression with intermediate variables, e.g. A = ..., B = A + ...; "
                  "every operator, parenthesis, unary minus, functor call and aggregate counts "
                  "as one level"};
    e.too_deep = true;
    throw e;
  }

  // Depth of the tree under `e` (parentheses included), as Make recorded it.
  int LevelOf(const ExprPtr& e) const {
    auto it = levels_.find(e.get());
    return it == levels_.end() ? 1 : it->second;
  }
  int LevelOf(const Literal& l) const {
    int level = 0;
    if (l.kind == Literal::Kind::kComparison) {
      level = std::max(LevelOf(l.lhs), LevelOf(l.rhs));
    } else {
      for (const ExprPtr& a : l.atom.args) level = std::max(level, LevelOf(a));
    }
    return level;
  }

  // ---- token helpers (Peek, Take, IsPunct, ... come from TokenCursor) -------
  SourceLocation Where(const Token& t) const { return {file_, t.line, t.column}; }

  static std::string Describe(const Token& t) {
    // A token is quoted whole up to 60 bytes: a 3 MB identifier in an
    // edited rule file must not become 3 MB of error message.
    constexpr size_t kShown = 60;
    auto shown = [&] {
      if (t.text.size() <= kShown) return t.text;
      size_t cut = kShown;
      while (cut > 0 && (static_cast<unsigned char>(t.text[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
      return t.text.substr(0, cut) + "... (" + std::to_string(t.text.size()) + " bytes)";
    };
    switch (t.kind) {
      case TokenKind::kEnd:
        // A component body's tokens end with its closing brace as kEnd.
        return t.text == "}" ? "'}' (the end of the component body)" : "end of input";
      case TokenKind::kDirective:
        return "'." + shown() + "'";
      case TokenKind::kPreprocessor:
        return "'#" + shown() + "'";
      case TokenKind::kString:
        return "string \"" + shown() + "\"";
      case TokenKind::kError:
        return t.text;
      default:
        return "'" + shown() + "'";
    }
  }

  [[noreturn]] void Fail(const Token& t, std::string message, std::string help = "") const {
    if (t.kind == TokenKind::kError) {
      // The preprocessor's errors carry their own help after "\nhelp: ".
      const size_t help_at = t.text.find("\nhelp: ");
      if (help_at != std::string::npos)
        throw SyntaxError{Where(t), t.text.substr(0, help_at), t.text.substr(help_at + 7)};
      throw SyntaxError{Where(t), t.text, "remove or fix the character at the caret"};
    }
    throw SyntaxError{Where(t), std::move(message), std::move(help)};
  }

  const Token& Expect(std::string_view punct, std::string_view what_for) {
    if (!IsPunct(punct)) {
      Fail(Peek(),
           "expected '" + std::string(punct) + "' " + std::string(what_for) + ", found " +
               Describe(Peek()),
           punct == "." ? "end every rule, fact and directive with '.'" : "");
    }
    return Take();
  }

  std::string ExpectIdentifier(std::string_view what) {
    if (Peek().kind != TokenKind::kIdentifier || Peek().text == "_") {
      Fail(Peek(), "expected " + std::string(what) + ", found " + Describe(Peek()));
    }
    return Take().text;
  }

  // Skips to just after the '.' ending the broken statement, or to the next
  // directive, so that parsing resumes at a statement boundary.
  void Recover(size_t start) {
    if (position() == start) Take();
    while (!AtEnd()) {
      if (Peek().kind == TokenKind::kDirective && position() != start) return;
      if (IsPunct(".")) {
        Take();
        return;
      }
      Take();
    }
  }

  // ---- statements ----------------------------------------------------------
  template <typename IncludeFn>
  void Statement(Program& program, IncludeFn& include) {
    const Token& t = Peek();
    if (t.kind == TokenKind::kDirective) {
      Directive(program, include);
      return;
    }
    if (t.kind != TokenKind::kIdentifier) {
      Fail(t, "expected a rule, a fact or a directive, found " + Describe(t),
           "a statement starts with a relation name (path(x, y) :- ...) or a directive (.decl)");
    }
    ClauseStatement(program);
  }

  template <typename IncludeFn>
  void Directive(Program& program, IncludeFn& include) {
    const Token& d = Take();
    SourceLocation where = Where(d);
    const std::string& word = d.text;
    if (word == "decl") {
      DeclStatement(program, where);
    } else if (word == "type" || word == "symbol_type" || word == "number_type") {
      TypeStatement(program, where, word);
    } else if (word == "input" || word == "output" || word == "printsize") {
      IoDirective::Kind kind = word == "input"    ? IoDirective::Kind::kInput
                               : word == "output" ? IoDirective::Kind::kOutput
                                                  : IoDirective::Kind::kPrintSize;
      IoStatement(program, where, kind);
    } else if (word == "include") {
      if (scope_ != nullptr) {
        throw SyntaxError{where, "'.include' inside a component body is not supported",
                          "include the file at the top level, before the component"};
      }
      if (Peek().kind != TokenKind::kString) {
        Fail(Peek(), "expected a quoted file name after .include, found " + Describe(Peek()),
             "write .include \"other.dl\"");
      }
      std::string path = Take().text;
      include(path, where);
    } else if (word == "functor" && scope_ != nullptr) {
      throw SyntaxError{where, "'.functor' inside a component body is not supported",
                        "declare the functor at the top level; every instance can call it"};
    } else if (word == "functor") {
      FunctorStatement(program, where);
    } else if (word == "pragma") {
      // Soufflé's command-line options written in the program: none of them
      // changes what a program means, and semloc has its own options.
      std::string options;
      while (Peek().kind == TokenKind::kString) options += " \"" + Take().text + "\"";
      if (options.empty()) {
        Fail(Peek(), "expected a quoted option after .pragma, found " + Describe(Peek()),
             "write .pragma \"key\" \"value\"");
      }
      diagnostics_.AddWarning(where, ".pragma" + options + " is ignored",
                              "semloc takes its options on the command line (semloc rules run "
                              "--help)");
    } else if (word == "plan") {
      // A query plan for the clause before it (.plan 0:(1,2), 1:(2,1)): an
      // optimisation hint only; semloc orders joins itself.
      while (Peek().kind == TokenKind::kNumber ||
             (Peek().kind == TokenKind::kPunct && (Peek().text == ":" || Peek().text == "(" ||
                                                   Peek().text == ")" || Peek().text == ",")))
        Take();
    } else if (components_ != nullptr && word == "comp") {
      // At the top a definition is registered; in a body it was, with its
      // enclosing definition (RegisterNested), and is only skipped here.
      ComponentStatement("", scope_ == nullptr);
    } else if (components_ != nullptr && word == "init") {
      InitStatement(program);
    } else if (components_ != nullptr && word == "override") {
      if (scope_ == nullptr) {
        throw SyntaxError{where, "'.override' belongs in the body of a component",
                          "write it in the component that inherits the relation's rules: "
                          ".comp B : A { .override r ... }"};
      }
      PlainIdentifier("a relation name after .override");  // ScanBody read it
    } else {
      throw SyntaxError{where, "directive '." + word + "' is not supported",
                        "semloc supports .decl, .type, .input, .output, .printsize, .include, "
                        ".functor, .comp, .init, .override, .pragma and .plan (both read and "
                        "ignored)"};
    }
  }

  // ---- components ----------------------------------------------------------
  std::string PlainIdentifier(std::string_view what) {
    const Token& t = Peek();
    std::string name = ExpectIdentifier(what);
    if (name.find('.') != std::string::npos) {
      Fail(t, "expected " + std::string(what) + " without a '.', found '" + name + "'",
           "'a.b' names b of component instance a; a declaration takes a plain name");
    }
    return name;
  }

  // The name a declaration of this body gets (qualified in an instance).
  std::string DeclaredName(std::string_view what) {
    std::string name = PlainIdentifier(what);
    return scope_ != nullptr ? scope_->prefix + name : name;
  }

  // `<T1, T2>` after a component name (none: empty), each qualified when
  // `qualify` (type arguments; parameters are plain names).
  std::vector<std::string> TypeList(bool qualify) {
    std::vector<std::string> out;
    if (!IsPunct("<")) return out;
    Take();
    while (true) {
      if (qualify)
        out.push_back(QualifyType(scope_, ExpectIdentifier("a type argument")));
      else
        out.push_back(PlainIdentifier("a type parameter"));
      if (!IsPunct(",")) break;
      Take();
    }
    Expect(">", "to close the type list");
    return out;
  }

  // .comp Name<T...> : Base<...>, ... { body }: kept as the body's tokens.
  void ComponentStatement(const std::string& key_prefix, bool define, size_t nesting = 0) {
    ComponentDefinition def;
    def.depth = nesting;
    const Token& name_token = Peek();
    def.location = Where(name_token);
    def.name = PlainIdentifier("a component name after .comp");
    const Token& params_at = Peek();
    def.params = TypeList(false);
    for (size_t i = 0; i < def.params.size(); ++i) {
      if (std::find(def.params.begin(), def.params.begin() + i, def.params[i]) !=
          def.params.begin() + i) {
        Fail(params_at,
             "component '" + def.name + "' names type parameter '" + def.params[i] + "' twice",
             "give each parameter its own name");
      }
    }
    if (IsPunct(":")) {
      Take();
      while (true) {
        ComponentBaseRef base;
        base.location = Where(Peek());
        base.name = PlainIdentifier("a base component name");
        base.args = TypeList(false);
        def.bases.push_back(std::move(base));
        if (!IsPunct(",")) break;
        Take();
      }
    }
    const Token& open = Expect("{", "to open the component body");
    int depth = 1;
    while (true) {
      const Token& t = Peek();
      if (t.kind == TokenKind::kEnd) {
        Fail(open, "the body of component '" + def.name + "' is not closed",
             "end the body with '}'");
      }
      if (t.kind == TokenKind::kPunct && t.text == "{") ++depth;
      if (t.kind == TokenKind::kPunct && t.text == "}" && --depth == 0) {
        Token end = Take();
        end.kind = TokenKind::kEnd;
        def.body.push_back(std::move(end));
        break;
      }
      if (define)
        def.body.push_back(Take());
      else
        Take();  // registered with its enclosing definition: only skipped
    }
    if (!define) return;
    def.text = text_;
    def.file = file_;
    def.key = key_prefix + def.name;
    auto [it, added] = components_->components.try_emplace(def.key, def);
    if (!added) {
      Fail(name_token, "component '" + def.name + "' is defined twice",
           "the first definition is at " + it->second.location.ToString() + "; rename one of them");
    }
    RegisterNested(it->second);
  }

  // The definitions at the top level of `outer`'s body, under its key
  // (whatever their order in the body: an .init may come first).
  void RegisterNested(const ComponentDefinition& outer) {
    for (size_t i : ScanBody(outer.body).definitions) {
      const Token& t = outer.body[i];
      if (outer.depth + 1 >= kMaxComponentNesting) {
        throw SyntaxError{Where(t),
                          "component definitions nested deeper than " +
                              std::to_string(kMaxComponentNesting) + " levels",
                          "define the inner components at the top level"};
      }
      InstanceScope none;
      none.syntax_only = true;
      Parser nested(outer, diagnostics_, *components_, none);
      nested.Seek(i + 1);
      try {
        nested.ComponentStatement(outer.key + "/", true, outer.depth + 1);
      } catch (const SyntaxError& e) {
        diagnostics_.AddError(e.location, e.message, e.help);
      }
    }
  }

  // .init name = Component<Args>: expanded at once inside a body (every
  // component is known by then), at the end of the program at the top.
  void InitStatement(Program& program) {
    PendingInit init;
    init.name = PlainIdentifier("an instance name after .init");
    Expect("=", "after the instance name");
    init.location = Where(Peek());
    init.component = ComponentName(scope_, PlainIdentifier("a component name"));
    init.args = TypeList(true);
    if (scope_ == nullptr) {
      components_->pending.push_back(std::move(init));
      return;
    }
    if (scope_->syntax_only) return;  // its parameters are not bound
    Instantiate(program, *components_, scope_, init.name, init.component, init.args, init.location);
  }

  void DeclStatement(Program& program, const SourceLocation& where) {
    Declaration decl;
    decl.location = Where(Peek());
    const Token& name = Peek();
    decl.name = DeclaredName("a relation name after .decl");
    // As in Soufflé, where these are keywords: `cat(x)` in a body is the
    // functor, so a relation of that name could never be used. (match and
    // contains may: where such a relation is declared, the name means it,
    // analysis.cc RelationsNamedLikeTextConstraints.)
    // bnot and lnot too: a body atom of that name would read as the operator.
    const bool prefix_operator = decl.name == "bnot" || decl.name == "lnot";
    const bool cast = decl.name == "as";  // as(value, type)
    if (IsBuiltinFunctor(decl.name) || decl.name == "count" || decl.name == "sum" ||
        decl.name == "mean" || prefix_operator || cast) {
      Fail(name,
           "'" + decl.name + "' is a built-in " +
               (prefix_operator                       ? "operator"
                : IsBuiltinFunctor(decl.name) || cast ? "functor"
                                                      : "aggregate") +
               " and cannot name a relation",
           "rename the relation, e.g. '" + decl.name + "_of'");
    }
    Expect("(", "after the relation name");
    if (!IsPunct(")")) {
      while (true) {
        Attribute attr;
        attr.location = Where(Peek());
        attr.name = PlainIdentifier("an attribute name");
        Expect(":", "between attribute name and type");
        attr.type_name =
            QualifyType(scope_, ExpectIdentifier("an attribute type (symbol, number, float)"));
        decl.attributes.push_back(std::move(attr));
        if (IsPunct(",")) {
          Take();
          continue;
        }
        break;
      }
    }
    Expect(")", "to close the attribute list");
    // Storage qualifiers: btree and brie are accepted as hints and ignored.
    bool equivalence = false;
    while (Peek().kind == TokenKind::kIdentifier) {
      const Token& q = Peek();
      if (q.text == "btree" || q.text == "brie" || q.text == "inline" || q.text == "magic" ||
          q.text == "overridable") {
        Take();
        continue;
      }
      if (q.text == "eqrel") {
        if (decl.attributes.size() != 2 ||
            decl.attributes[0].type_name != decl.attributes[1].type_name) {
          Fail(q, "an eqrel relation has two attributes of one type",
               "declare it as .decl " + decl.name + "(a: T, b: T) eqrel");
        }
        equivalence = true;
        Take();
        continue;
      }
      if (q.text == "btree_delete" || q.text == "choice") {
        Fail(q, "relation qualifier '" + q.text + "' is not supported",
             "declare a plain relation and write the rules explicitly");
      }
      break;
    }
    (void)where;
    if (equivalence) AddEquivalenceRules(program, decl);
    program.declarations.push_back(std::move(decl));
  }

  // `.decl r(a: T, b: T) eqrel` (Soufflé): r is an equivalence relation.
  // Soufflé stores it as a union-find; here it is the closure four rules
  // derive, which holds the same pairs: reflexive on the values r holds,
  // symmetric and transitive. The rules carry the declaration's location
  // and name the qualifier in their text (explanations show it).
  static void AddEquivalenceRules(Program& program, const Declaration& decl) {
    auto term = [&](const char* name) {
      Expr e;
      e.kind = name[0] == '_' ? Expr::Kind::kWildcard : Expr::Kind::kVariable;
      e.name = name;
      e.location = decl.location;
      return std::make_shared<const Expr>(std::move(e));
    };
    auto atom = [&](const char* a, const char* b) {
      Atom at;
      at.relation = decl.name;
      at.location = decl.location;
      at.args = {term(a), term(b)};
      return at;
    };
    auto literal = [&](const char* a, const char* b) {
      Literal l;
      l.kind = Literal::Kind::kAtom;
      l.location = decl.location;
      l.atom = atom(a, b);
      return l;
    };
    struct Rule {
      const char* head[2];
      std::vector<std::pair<const char*, const char*>> body;
    };
    const Rule rules[] = {{{"X", "X"}, {{"X", "_"}}},
                          {{"X", "X"}, {{"_", "X"}}},
                          {{"Y", "X"}, {{"X", "Y"}}},
                          {{"X", "Z"}, {{"X", "Y"}, {"Y", "Z"}}}};
    for (const Rule& r : rules) {
      Clause c;
      c.head = atom(r.head[0], r.head[1]);
      for (const auto& [a, b] : r.body) c.body.push_back(literal(a, b));
      c.location = decl.location;
      c.text = ToString(c.head) + " :- ";
      for (size_t i = 0; i < c.body.size(); ++i) c.text += (i ? ", " : "") + ToString(c.body[i]);
      c.text += ".  (" + decl.name + " is eqrel)";
      c.id = static_cast<int>(program.clauses.size());
      c.equivalence_closure = true;
      program.clauses.push_back(std::move(c));
    }
  }

  void TypeStatement(Program& program, const SourceLocation& where, const std::string& word) {
    TypeDeclaration type;
    type.location = Where(Peek());
    type.name = DeclaredName("a type name");
    if (word == "symbol_type" || word == "number_type") {
      type.base = word == "symbol_type" ? "symbol" : "number";
    } else if (IsPunct("<:") || IsPunct("=")) {
      bool alias = IsPunct("=");
      Take();
      const Token& base_token = Peek();
      const SourceLocation base_where = Where(base_token);
      if (alias && base_token.kind == TokenKind::kPunct && base_token.text == "[") {
        Fail(base_token, "record types are not supported");
      }
      type.base = QualifyType(scope_, ExpectIdentifier("a base type (symbol, number, float)"));
      type.alias = alias;
      if (alias && IsPunct("{")) {
        Fail(Peek(), "algebraic data types (.type T = A {...} | B {...}) are not supported",
             "encode each branch as a relation, e.g. .decl a_branch(id: symbol, x: number)");
      }
      if (!alias && IsPunct("|")) {
        Fail(Peek(), "a union type is declared with '=', not '<:'", "write .type T = A | B");
      }
      if (alias && IsPunct("|")) {
        // A union (Soufflé): every member is a subtype of the new type.
        type.alias = false;
        type.union_members.push_back(type.base);
        type.union_member_locations.push_back(base_where);
        while (IsPunct("|")) {
          Take();
          type.union_member_locations.push_back(Where(Peek()));
          type.union_members.push_back(
              QualifyType(scope_, ExpectIdentifier("a member type of the union")));
        }
      }
    } else {
      Fail(Peek(), "expected '<:' or '=' after the type name, found " + Describe(Peek()),
           "write .type Name <: symbol (or number, float)");
    }
    (void)where;
    program.types.push_back(std::move(type));
  }

  void IoStatement(Program& program, const SourceLocation& where, IoDirective::Kind kind) {
    while (true) {
      IoDirective io;
      io.kind = kind;
      io.location = Where(Peek());
      io.relation = QualifyRelation(scope_, ExpectIdentifier("a relation name"));
      if (IsPunct("(")) {
        Take();
        while (!IsPunct(")")) {
          std::string key = ExpectIdentifier("a parameter name such as filename");
          Expect("=", "after the parameter name");
          const Token& v = Take();
          if (v.kind != TokenKind::kString && v.kind != TokenKind::kIdentifier &&
              v.kind != TokenKind::kNumber) {
            Fail(v, "expected a parameter value, found " + Describe(v));
          }
          io.parameters[key] = v.text;
          if (IsPunct(","))
            Take();
          else if (!IsPunct(")"))
            Fail(Peek(), "expected ',' or ')', found " + Describe(Peek()));
        }
        Take();
      }
      program.directives.push_back(std::move(io));
      if (IsPunct(",")) {
        Take();
        continue;
      }
      break;
    }
    (void)where;
  }

  void FunctorStatement(Program& program, const SourceLocation& where) {
    FunctorDeclaration f;
    f.location = Where(Peek());
    f.name = ExpectIdentifier("a functor name after .functor");
    Expect("(", "after the functor name");
    while (!IsPunct(")")) {
      // Either `name: type` or just `type` (older Soufflé syntax).
      std::string first = ExpectIdentifier("a parameter");
      if (IsPunct(":")) {
        Take();
        first = ExpectIdentifier("a parameter type");
      }
      f.parameter_types.push_back(first);
      if (IsPunct(","))
        Take();
      else if (!IsPunct(")"))
        Fail(Peek(), "expected ',' or ')', found " + Describe(Peek()));
    }
    Take();
    Expect(":", "before the functor's result type");
    f.result_type = ExpectIdentifier("the functor's result type");
    if (IsIdent("stateful")) {
      Fail(Peek(), "stateful functors are not supported",
           "declare the functor without 'stateful'; it receives plain values");
    }
    (void)where;
    program.functors.push_back(std::move(f));
  }

  void ClauseStatement(Program& program) {
    const Token& first = Peek();
    std::vector<Atom> heads;
    heads.push_back(ParseAtom());
    while (IsPunct(",")) {
      Take();
      heads.push_back(ParseAtom());
    }
    if (IsPunct("<=") && heads.size() == 1) {
      Fail(Peek(), "subsumptive clauses (head <= head :- body) are not supported",
           "derive the dominated tuples into a relation of their own and keep the others with "
           "a negation: best(X, Y) :- r(X, Y), !dominated(X, Y)");
    }
    Disjunction body = {Conjunction{}};
    if (IsPunct(":-")) {
      Take();
      body = Body();
    }
    const Token& dot = Expect(".", "at the end of the rule");
    std::string text = NormalizeSpace(text_.substr(first.offset, dot.end - first.offset));
    if (scope_ != nullptr)
      text += "  (in instance " + scope_->prefix.substr(0, scope_->prefix.size() - 1) + ")";
    for (Atom& head : heads) {
      if (scope_ != nullptr && scope_->skip_heads.count(head.relation) > 0) continue;
      for (Conjunction& conj : body) {
        Clause c;
        c.head = head;
        c.body = conj;
        c.location = head.location;
        c.text = text;
        c.id = static_cast<int>(program.clauses.size());
        RangeHoister().Rewrite(c);
        program.clauses.push_back(std::move(c));
      }
    }
  }

  Atom ParseAtom() {
    Atom atom;
    atom.location = Where(Peek());
    if (Peek().kind != TokenKind::kIdentifier || Peek().text == "_") {
      Fail(Peek(), "expected a relation name, found " + Describe(Peek()));
    }
    atom.relation = QualifyRelation(scope_, Take().text);
    atom.args = Arguments(atom.relation, "after the relation name '" + atom.relation + "'");
    return atom;
  }

  // ---- bodies --------------------------------------------------------------
  Disjunction Body() {
    Disjunction out = ConjunctionAlternatives();
    while (IsPunct(";")) {
      Take();
      Disjunction more = ConjunctionAlternatives();
      for (Conjunction& c : more) out.push_back(std::move(c));
    }
    return out;
  }

  // One conjunction, possibly containing parenthesised disjunctions, as the
  // list of its alternatives (distributing , over ;).
  Disjunction ConjunctionAlternatives() {
    Disjunction out = {Conjunction{}};
    while (true) {
      Disjunction lit = LiteralAlternatives();
      if (lit.size() == 1) {
        // The common case, a plain literal: append it in place. (Copying
        // every alternative per literal made a body of n literals cost n^2
        // literal copies: 0.2 s for 2000 atoms.)
        for (Conjunction& a : out) a.insert(a.end(), lit[0].begin(), lit[0].end());
      } else {
        Disjunction product;
        for (const Conjunction& a : out) {
          for (const Conjunction& b : lit) {
            Conjunction c = a;
            c.insert(c.end(), b.begin(), b.end());
            product.push_back(std::move(c));
          }
        }
        out = std::move(product);
      }
      if (out.size() > 4096) {
        Fail(Peek(), "the rule body has too many alternatives (more than 4096)",
             "split the rule into several rules");
      }
      if (IsPunct(",")) {
        Take();
        continue;
      }
      return out;
    }
  }

  static bool IsComparison(const Token& t) {
    if (t.kind != TokenKind::kPunct) return false;
    return t.text == "<" || t.text == "<=" || t.text == ">" || t.text == ">=" || t.text == "=" ||
           t.text == "!=";
  }

  Disjunction LiteralAlternatives() {
    const Token& t = Peek();
    if (IsPunct("!")) {
      Take();
      if (IsPunct("(")) {
        Fail(Peek(), "negation of a parenthesised formula is not supported",
             "negate single atoms: !a(X), or use != for comparisons");
      }
      if (IsTextConstraintCall()) return {{TextConstraint(t, "!")}};
      Literal lit;
      lit.kind = Literal::Kind::kNegatedAtom;
      lit.location = Where(t);
      if (Peek().kind != TokenKind::kIdentifier || IsBuiltinFunctor(Peek().text) ||
          !IsPunct("(", 1)) {
        Fail(Peek(), "expected an atom after '!', found " + Describe(Peek()),
             "negation applies to atoms such as !edge(X, Y)");
      }
      lit.atom = ParseAtom();
      return {{lit}};
    }
    if (IsPunct("(") && !not_a_body_.contains(position())) {
      // Either a parenthesised disjunction or a comparison starting with a
      // parenthesised expression: try the first, fall back to the second.
      // Whether the first reading fails depends on the tokens alone, so a
      // '(' where it failed is remembered and not tried again: the second
      // reading may meet the same '(' again inside an aggregate's body, and
      // retrying at every level made nested ones exponential (a 300-byte
      // query took 27 s to parse).
      size_t save = position();
      try {
        Level level(*this, Take());
        Disjunction inner = Body();
        if (IsPunct(")") && !IsComparison(Peek(1)) && !IsArithmetic(Peek(1))) {
          Take();
          return inner;
        }
      } catch (const SyntaxError& e) {
        if (e.too_deep) throw;
      }
      not_a_body_.insert(save);
      Seek(save);
    }
    if (IsTextConstraintCall()) return {{TextConstraint(t, "")}};
    if (t.kind == TokenKind::kIdentifier && IsPunct("(", 1) && !IsBuiltinFunctor(t.text) &&
        t.text != "as" && !AtPrefixWordOperator()) {
      Literal lit;
      lit.kind = Literal::Kind::kAtom;
      lit.location = Where(t);
      lit.atom = ParseAtom();
      return {{lit}};
    }
    if ((IsIdent("true") || IsIdent("false")) && !IsComparison(Peek(1)) && !IsArithmetic(Peek(1))) {
      // Soufflé's boolean constraints, as the comparisons 0 = 0 and 0 = 1.
      Literal lit;
      lit.kind = Literal::Kind::kComparison;
      lit.location = Where(t);
      lit.op = "=";
      Expr zero;
      zero.kind = Expr::Kind::kNumber;
      zero.location = lit.location;
      Expr other = zero;
      other.number = Take().text == "true" ? 0 : 1;
      lit.lhs = Make(std::move(zero));
      lit.rhs = Make(std::move(other));
      return {{lit}};
    }
    Literal lit;
    lit.kind = Literal::Kind::kComparison;
    lit.location = Where(t);
    lit.lhs = Expression();
    if (!IsComparison(Peek())) {
      Fail(Peek(),
           "expected a comparison operator (< <= > >= = !=) after the expression, found " +
               Describe(Peek()),
           "a body literal is an atom such as edge(X, Y) or a comparison such as X < Y");
    }
    lit.op = Take().text;
    lit.rhs = Expression();
    return {{lit}};
  }

  bool IsTextConstraintCall() const {
    return Peek().kind == TokenKind::kIdentifier && IsTextConstraint(Peek().text) &&
           IsPunct("(", 1);
  }

  // match(pattern, text) or contains(part, text) at the cursor, `negation`
  // "!" when a '!' (token `first`) came before it.
  Literal TextConstraint(const Token& first, const std::string& negation) {
    Literal lit;
    lit.kind = Literal::Kind::kComparison;
    lit.location = Where(first);
    const Token& name = Take();
    lit.op = negation + name.text;
    std::vector<ExprPtr> args = Arguments(name.text, "after '" + name.text + "'");
    if (args.size() != 2) {
      // Not the constraint: an atom of a relation of that name, if one is
      // declared (the analysis says what is wrong when none is).
      lit.kind = negation.empty() ? Literal::Kind::kAtom : Literal::Kind::kNegatedAtom;
      lit.atom = {name.text, std::move(args), Where(name)};
      lit.op.clear();
      return lit;
    }
    lit.lhs = std::move(args[0]);
    lit.rhs = std::move(args[1]);
    return lit;
  }

  static bool IsArithmetic(const Token& t) {
    if (t.kind == TokenKind::kIdentifier) return IsBinaryWordOperator(t.text);
    return t.kind == TokenKind::kPunct && (t.text == "+" || t.text == "-" || t.text == "*" ||
                                           t.text == "/" || t.text == "%" || t.text == "^");
  }

  // ---- expressions ---------------------------------------------------------
  // Every node is made here, recording the depth of its tree: one more than
  // its deepest argument or aggregate-body term.
  ExprPtr Make(Expr e) {
    int level = 0;
    for (const ExprPtr& a : e.args) level = std::max(level, LevelOf(a));
    for (const Literal& l : e.aggregate_body) level = std::max(level, LevelOf(l));
    ExprPtr made = std::make_shared<const Expr>(std::move(e));
    levels_[made.get()] = level + 1;
    return made;
  }

  // Operator chains (1 + 1 + ...) grow the tree without recursing in the
  // parser, so their depth is checked here, at the operator that makes it
  // too deep.
  ExprPtr Binary(const Token& op, ExprPtr lhs, ExprPtr rhs) {
    CheckDepth(op, 1 + std::max(LevelOf(lhs), LevelOf(rhs)));
    Expr e;
    e.kind = Expr::Kind::kBinary;
    e.location = lhs->location;
    e.name = op.text;
    e.args = {std::move(lhs), std::move(rhs)};
    return Make(std::move(e));
  }

  // Soufflé's word operators, loosest first, each level binding looser than
  // the next and all looser than + and - (its parser's precedence table).
  static constexpr std::string_view kWordOperators[][3] = {
      {"lor"}, {"lxor"}, {"land"}, {"bor"}, {"bxor"}, {"band"}, {"bshl", "bshr", "bshru"}};
  static constexpr size_t kWordLevels = std::size(kWordOperators);

  static bool OnLevel(size_t level, std::string_view word) {
    for (std::string_view op : kWordOperators[level])
      if (!op.empty() && word == op) return true;
    return false;
  }

  static bool IsBinaryWordOperator(std::string_view word) {
    for (size_t level = 0; level < kWordLevels; ++level)
      if (OnLevel(level, word)) return true;
    return false;
  }

  bool AtWordOperator(size_t level) const {
    return Peek().kind == TokenKind::kIdentifier && OnLevel(level, Peek().text);
  }

  ExprPtr Expression() { return WordOperation(0); }

  ExprPtr WordOperation(size_t level) {
    if (level == kWordLevels) return Additive();
    ExprPtr lhs = WordOperation(level + 1);
    while (AtWordOperator(level)) {
      const Token& op = Take();
      lhs = Binary(op, lhs, WordOperation(level + 1));
    }
    return lhs;
  }

  ExprPtr Additive() {
    ExprPtr lhs = Term();
    while (IsPunct("+") || IsPunct("-")) {
      const Token& op = Take();
      lhs = Binary(op, lhs, Term());
    }
    return lhs;
  }

  ExprPtr Term() {
    ExprPtr lhs = Unary();
    while (IsPunct("*") || IsPunct("/") || IsPunct("%")) {
      const Token& op = Take();
      lhs = Binary(op, lhs, Unary());
    }
    return lhs;
  }

  // bnot and lnot as prefix operators: followed by something that starts a
  // term (else the word is a constant, e.g. r(bnot)).
  bool AtPrefixWordOperator() const {
    const Token& t = Peek();
    if (t.kind != TokenKind::kIdentifier || (t.text != "bnot" && t.text != "lnot")) return false;
    const Token& next = Peek(1);
    return next.kind == TokenKind::kNumber || next.kind == TokenKind::kFloat ||
           next.kind == TokenKind::kString || next.kind == TokenKind::kIdentifier ||
           (next.kind == TokenKind::kPunct &&
            (next.text == "(" || next.text == "-" || next.text == "@"));
  }

  // Unary minus, bnot and lnot bind less tightly than ^ (Soufflé: -2^2 = -4).
  ExprPtr Unary() {
    if (AtPrefixWordOperator()) {
      const Token& op = Take();
      Expr e;
      e.kind = Expr::Kind::kUnary;
      e.name = op.text;
      e.location = Where(op);
      Level level(*this, op);
      e.args = {Unary()};
      return Make(std::move(e));
    }
    if (IsPunct("-")) {
      const Token& minus = Take();
      if (Peek().kind == TokenKind::kNumber && !IsPunct("^", 1)) {
        return NumberLiteral(Take(), true, Where(minus));
      }
      if (Peek().kind == TokenKind::kFloat && !IsPunct("^", 1)) {
        ExprPtr f = FloatLiteral(Take());
        Expr e = *f;
        e.real = -e.real;
        e.location = Where(minus);
        return Make(std::move(e));
      }
      Expr e;
      e.kind = Expr::Kind::kUnary;
      e.name = "-";
      e.location = Where(minus);
      Level level(*this, minus);
      e.args = {Unary()};
      return Make(std::move(e));
    }
    return Power();
  }

  // ^ is right-associative and binds tighter than unary minus.
  ExprPtr Power() {
    ExprPtr base = Primary();
    if (IsPunct("^")) {
      const Token& op = Take();
      ExprPtr exponent;
      {
        Level level(*this, op);
        exponent = Unary();
      }
      return Binary(op, base, exponent);
    }
    return base;
  }

  ExprPtr NumberLiteral(const Token& t, bool negative, SourceLocation where) {
    uint64_t value = 0;
    std::string_view digits = t.text;
    int base = 10;
    if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) {
      base = 16;
      digits.remove_prefix(2);
    } else if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'b' || digits[1] == 'B')) {
      base = 2;
      digits.remove_prefix(2);
    }
    auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value, base);
    if (ec == std::errc::result_out_of_range && ptr == digits.data() + digits.size()) {
      Fail(t, "number " + std::string(negative ? "-" : "") + t.text + " is out of range",
           "integers are 64 bits: a number -9223372036854775808 to 9223372036854775807, an "
           "unsigned up to 18446744073709551615; use a float for larger values");
    }
    if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size()) {
      Fail(t, "'" + t.text + "' is not a valid number",
           "numbers are decimal, 0x hexadecimal or 0b binary, within the range of int64");
    }
    constexpr uint64_t kMaxPositive = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
    if (negative && value > kMaxPositive + 1) {
      Fail(t, "number -" + t.text + " is out of range",
           "numbers are 64-bit signed integers, -9223372036854775808 to 9223372036854775807; "
           "use a float for larger values");
    }
    Expr e;
    e.kind = Expr::Kind::kNumber;
    e.location = std::move(where);
    e.number = negative ? static_cast<int64_t>(0 - value) : static_cast<int64_t>(value);
    e.unsigned_literal = !negative && value > kMaxPositive;  // up to 2^64 - 1: an unsigned
    return Make(std::move(e));
  }

  ExprPtr FloatLiteral(const Token& t) {
    Expr e;
    e.kind = Expr::Kind::kFloat;
    e.location = Where(t);
    std::istringstream in(t.text);
    in.imbue(std::locale::classic());
    in >> e.real;
    if (in.fail()) Fail(t, "'" + t.text + "' is not a valid float");
    return Make(std::move(e));
  }

  // "(" expression, ... ")" of an atom, functor or function call named
  // `what`; `opened` says where the "(" was expected (its error message).
  std::vector<ExprPtr> Arguments(const std::string& what, const std::string& opened) {
    Expect("(", opened);
    std::vector<ExprPtr> args;
    if (!IsPunct(")")) {
      while (true) {
        args.push_back(Expression());
        if (IsPunct(",")) {
          Take();
          continue;
        }
        break;
      }
    }
    if (!IsPunct(")")) {
      Fail(Peek(),
           "expected ',' or ')' in the arguments of '" + what + "', found " + Describe(Peek()),
           "separate arguments with ',' and close the list with ')'");
    }
    Take();
    return args;
  }

  bool AtAggregate() const {
    const Token& t = Peek();
    if (t.kind != TokenKind::kIdentifier) return false;
    if (t.text == "count") return IsPunct(":", 1);
    if (t.text == "sum" || t.text == "mean") return true;
    if (t.text == "min" || t.text == "max") return !IsPunct("(", 1);
    return false;
  }

  ExprPtr Aggregate() {
    const Token& t = Take();
    Level level(*this, t);
    Expr e;
    e.kind = Expr::Kind::kAggregate;
    e.location = Where(t);
    e.name = t.text;
    e.aggregate_op = t.text == "count" ? AggregateOp::kCount
                     : t.text == "sum" ? AggregateOp::kSum
                     : t.text == "min" ? AggregateOp::kMin
                     : t.text == "max" ? AggregateOp::kMax
                                       : AggregateOp::kMean;
    if (e.aggregate_op != AggregateOp::kCount) e.args.push_back(Expression());
    Expect(":", "after the aggregate");
    Disjunction body;
    if (IsPunct("{")) {
      Take();
      body = Body();
      Expect("}", "to close the aggregate body");
    } else {
      Literal lit;
      lit.kind = Literal::Kind::kAtom;
      lit.location = Where(Peek());
      lit.atom = ParseAtom();
      body = {{lit}};
    }
    if (body.size() != 1) {
      throw SyntaxError{e.location, "disjunction inside an aggregate body is not supported",
                        "aggregate over a helper relation that collects the alternatives"};
    }
    e.aggregate_body = std::move(body[0]);
    return Make(std::move(e));
  }

  // Soufflé's type cast as(value, Type): the value unchanged, typed as Type.
  ExprPtr Cast() {
    const Token& t = Take();
    Level level(*this, t);
    Expr e;
    e.kind = Expr::Kind::kCast;
    e.location = Where(t);
    Expect("(", "after 'as'");
    e.args.push_back(Expression());
    Expect(",", "between the value and the type of as(value, type)");
    e.name = QualifyType(scope_, ExpectIdentifier("a type name in as(value, type)"));
    Expect(")", "to close as(value, type)");
    return Make(std::move(e));
  }

  ExprPtr Primary() {
    const Token& t = Peek();
    switch (t.kind) {
      case TokenKind::kNumber:
        return NumberLiteral(Take(), false, Where(t));
      case TokenKind::kFloat:
        return FloatLiteral(Take());
      case TokenKind::kString: {
        Expr e;
        e.kind = Expr::Kind::kString;
        e.location = Where(t);
        e.name = Take().text;
        return Make(std::move(e));
      }
      case TokenKind::kIdentifier:
        break;
      case TokenKind::kPunct:
        if (t.text == "(") {
          ExprPtr inner;
          {
            Level level(*this, Take());
            inner = Expression();
          }
          Expect(")", "to close the parenthesis");
          // The parenthesis counts as a level of its own (the node is new
          // and referenced only here).
          levels_[inner.get()] = LevelOf(inner) + 1;
          return inner;
        }
        if (t.text == "@") {
          Level level(*this, Take());
          Expr e;
          e.kind = Expr::Kind::kUserFunctor;
          e.location = Where(t);
          e.name = ExpectIdentifier("a functor name after '@'");
          e.args = Arguments("@" + e.name, "after '@" + e.name + "'");
          return Make(std::move(e));
        }
        if (t.text == "$") Fail(t, "ADTs ('$') are not supported");
        if (t.text == "[")
          Fail(t, "records ([...]) are not supported",
               "pass each field as an attribute of its own");
        [[fallthrough]];
      default:
        Fail(t, "expected a term (variable, constant or expression), found " + Describe(t),
             "arguments are variables, \"strings\", numbers, functors or arithmetic");
    }
    if (AtAggregate()) return Aggregate();
    if (t.text == "as" && IsPunct("(", 1)) return Cast();
    if (IsPunct("(", 1)) {
      if (!IsBuiltinFunctor(t.text)) {
        Fail(t, "unknown functor '" + t.text + "'",
             "built-in functors are cat, strlen, substr, to_string, to_number, min, max, abs, "
             "sqrt, sin, cos, atan2, floor, ceil, ...; user-defined ones are called as @name(...)");
      }
      Level level(*this, t);
      Expr e;
      e.kind = Expr::Kind::kFunctor;
      e.location = Where(t);
      e.name = Take().text;
      e.args = Arguments(e.name, "after '" + e.name + "'");
      return Make(std::move(e));
    }
    Take();
    Expr e;
    e.location = Where(t);
    if (t.text == "_") {
      e.kind = Expr::Kind::kWildcard;
      e.name = "_";
    } else if (query_syntax_ && std::islower(static_cast<unsigned char>(t.text[0]))) {
      e.kind = Expr::Kind::kString;
      e.name = t.text;
    } else {
      if (t.text.find('.') != std::string::npos && !query_syntax_) {
        Fail(t,
             "'" + t.text +
                 "' is not a variable name (a name with '.' is a relation of a "
                 "component instance)",
             "name variables with letters, digits and _");
      }
      e.kind = Expr::Kind::kVariable;
      e.name = t.text;
    }
    return Make(std::move(e));
  }

  std::string_view text_;
  std::string file_;
  bool query_syntax_;
  DiagnosticList& diagnostics_;
  ComponentRegistry* components_ = nullptr;      // null: components are refused
  const InstanceScope* scope_ = nullptr;         // set while reading a component body
  int nesting_ = 0;                              // Level objects alive
  std::unordered_map<const Expr*, int> levels_;  // tree depth by node, see Make
  std::unordered_set<size_t> not_a_body_;        // '(' positions that are no parenthesised body
};

// ---- component instances -------------------------------------------------
// Instances of instances multiply (two of a component holding two of
// another, 40 levels deep, are 2^40 bodies): the bodies every instance reads
// are bounded in all, far above what a program written by hand expands to.
constexpr size_t kMaxInstanceTokens = 10'000'000;
constexpr size_t kMaxInstances = 10'000;

// Component `name` as seen from `scope`: a definition nested in one of the
// components being read (innermost instance first, a component before its
// bases), else the program's own.
ComponentDefinition& FindComponent(ComponentRegistry& registry, const InstanceScope* scope,
                                   const std::string& name, size_t arg_count,
                                   const SourceLocation& at) {
  auto it = registry.components.end();
  for (const InstanceScope* s = scope; s != nullptr && it == registry.components.end();
       s = s->outer) {
    for (const std::string& key : s->names.components) {
      it = registry.components.find(key + "/" + name);
      if (it != registry.components.end()) break;
    }
  }
  if (it == registry.components.end()) it = registry.components.find(name);
  if (it == registry.components.end()) {
    throw SyntaxError{at, "no component named '" + name + "'",
                      "define it with .comp " + name + " { ... }"};
  }
  if (it->second.params.size() != arg_count) {
    throw SyntaxError{at,
                      "component '" + name + "' takes " + std::to_string(it->second.params.size()) +
                          " type argument(s), given " + std::to_string(arg_count),
                      "write .init x = " + name + (it->second.params.empty() ? "" : "<type, ...>") +
                          " as defined at " + it->second.location.ToString()};
  }
  return it->second;
}

struct BoundComponent {
  ComponentDefinition& definition;
  std::map<std::string, std::string> type_args;  // its parameters' arguments
};

// Base `base` of a body read in `scope`: its arguments qualified there, and
// a type parameter may stand for the base component itself (`.comp A<T> : T`).
BoundComponent BindBase(ComponentRegistry& registry, const ComponentBaseRef& base,
                        const InstanceScope& scope) {
  ComponentDefinition& def = FindComponent(registry, scope.outer, ComponentName(&scope, base.name),
                                           base.args.size(), base.location);
  BoundComponent bound{def, {}};
  for (size_t i = 0; i < base.args.size(); ++i)
    bound.type_args[def.params[i]] = QualifyType(&scope, base.args[i]);
  return bound;
}

// The scope `bound`'s parameters are read in, inside `outer` (for lookups
// only: no instance prefix or names of its own).
InstanceScope ScopeOf(const BoundComponent& bound, const InstanceScope* outer) {
  InstanceScope scope;
  scope.type_args = bound.type_args;
  scope.outer = outer;
  return scope;
}

// One walk of CollectNames over a component and its bases.
struct NameWalk {
  std::vector<std::string> lineage;  // the components being collected (a base among them: a cycle)
  size_t bodies = 0;                 // visited (a base inherited twice is visited twice)
  SourceLocation at;                 // the .init (or definition) it is for
  std::set<std::string> seen;        // components visited
};

// The names `component` (its parameters bound in `scope`) and its bases
// declare, into `names`.
void CollectNames(ComponentRegistry& registry, const ComponentDefinition& component,
                  const InstanceScope& scope, BodyNames& names, NameWalk& walk) {
  std::vector<std::string>& lineage = walk.lineage;
  if (++walk.bodies > kMaxInstances) {
    registry.exhausted = true;
    throw SyntaxError{
        walk.at,
        "component inheritance expands to more than " + std::to_string(kMaxInstances) + " bodies",
        "a component that inherits one base twice (or two that share one) reads "
        "it twice; inherit each once"};
  }
  lineage.push_back(component.key);
  BodyNames own = ScanBody(component.body);
  // Inherited along two paths (D : B, C with B : A and C : A, or D : A, A),
  // a base would make its declarations twice.
  if (!walk.seen.insert(component.key).second && (!own.relations.empty() || !own.types.empty())) {
    throw SyntaxError{walk.at,
                      "component '" + component.name +
                          "' is inherited twice by this instance, so its declarations would be "
                          "made twice",
                      "inherit it along one path only"};
  }
  names.Add(own);
  names.components.push_back(component.key);
  for (const ComponentBaseRef& base : component.bases) {
    BoundComponent bound = BindBase(registry, base, scope);
    if (std::find(lineage.begin(), lineage.end(), bound.definition.key) != lineage.end()) {
      std::string chain;
      for (const std::string& c : lineage) chain += c + " : ";
      throw SyntaxError{base.location,
                        "component inheritance cycle: " + chain + bound.definition.key,
                        "a component cannot inherit from itself"};
    }
    if (lineage.size() >= kMaxComponentNesting) {
      throw SyntaxError{
          base.location,
          "component inheritance deeper than " + std::to_string(kMaxComponentNesting) + " levels",
          "flatten the components"};
    }
    CollectNames(registry, bound.definition, ScopeOf(bound, scope.outer), names, walk);
  }
  lineage.pop_back();
}

// Reads `component`'s bases, then its body, as part of `instance`: with
// `type_args` for its parameters, leaving out the rules of `skip_heads`.
void ExpandBody(Program& program, ComponentRegistry& registry, ComponentDefinition& component,
                std::map<std::string, std::string> type_args, std::set<std::string> skip_heads,
                const InstanceScope& instance, const SourceLocation& init_at) {
  InstanceScope body = instance;
  body.type_args = std::move(type_args);
  body.skip_heads = skip_heads;
  const BodyNames own = ScanBody(component.body);
  std::vector<BoundComponent> bases;
  for (const ComponentBaseRef& base : component.bases)
    bases.push_back(BindBase(registry, base, body));
  // A derived component's .override r: its bases' rules for r are left out.
  BodyNames inherited;
  if (!own.overrides.empty()) {
    for (const BoundComponent& bound : bases) {
      NameWalk walk{{component.key}, 0, init_at, {}};
      CollectNames(registry, bound.definition, ScopeOf(bound, body.outer), inherited, walk);
    }
  }
  for (const std::string& r : own.overrides) {
    if (inherited.relations.count(r) == 0) {
      throw SyntaxError{component.location,
                        "component '" + component.name + "' overrides '" + r +
                            "', which none of its bases declares",
                        "remove the .override or declare " + r + " in a base component"};
    }
    skip_heads.insert(instance.prefix + r);
  }
  for (BoundComponent& bound : bases) {
    ExpandBody(program, registry, bound.definition, std::move(bound.type_args), skip_heads,
               instance, init_at);
  }
  component.instantiated = true;
  registry.tokens_read += component.body.size();
  if (registry.tokens_read > kMaxInstanceTokens || ++registry.bodies_read > kMaxInstances) {
    registry.exhausted = true;
    throw SyntaxError{init_at,
                      "the component instances expand to more than " +
                          std::to_string(kMaxInstances) + " bodies or " +
                          std::to_string(kMaxInstanceTokens) + " tokens in all",
                      "instantiate fewer components (an instance of a component that holds "
                      "instances reads all of them)"};
  }
  Parser parser(component, registry.diagnostics, registry, body);
  parser.ParseProgram(program, [](const std::string&, const SourceLocation&) {});
}

void Instantiate(Program& program, ComponentRegistry& registry, const InstanceScope* outer,
                 const std::string& name, const std::string& component,
                 const std::vector<std::string>& args, const SourceLocation& at) {
  if (registry.exhausted) return;  // the limit's error was given once
  ComponentDefinition& def = FindComponent(registry, outer, component, args.size(), at);
  std::vector<std::string>& active = registry.active;
  if (std::find(active.begin(), active.end(), def.key) != active.end()) {
    std::string chain;
    for (const std::string& c : active) chain += c + " -> ";
    throw SyntaxError{
        at,
        "component '" + component + "' is instantiated inside itself (" + chain + component + ")",
        "an instance cannot hold an instance of its own component"};
  }
  if (active.size() >= kMaxComponentNesting) {
    throw SyntaxError{at,
                      "component instances nested too deeply (more than " +
                          std::to_string(kMaxComponentNesting) + " levels)",
                      "flatten the components"};
  }
  InstanceScope instance;
  instance.prefix = (outer != nullptr ? outer->prefix : "") + name + ".";
  auto [made, fresh] = registry.instances.try_emplace(instance.prefix, at);
  if (!fresh) {
    throw SyntaxError{at,
                      "instance '" + instance.prefix.substr(0, instance.prefix.size() - 1) +
                          "' is made twice (first at " + made->second.ToString() + ")",
                      "give each .init its own name"};
  }
  instance.outer = outer;
  std::map<std::string, std::string> type_args;
  for (size_t i = 0; i < args.size(); ++i) type_args[def.params[i]] = args[i];
  InstanceScope bound;
  bound.type_args = type_args;
  bound.outer = outer;
  NameWalk walk{{}, 0, at, {}};
  CollectNames(registry, def, bound, instance.names, walk);
  active.push_back(def.key);
  struct Pop {
    std::vector<std::string>& stack;
    ~Pop() { stack.pop_back(); }
  } pop{active};
  ExpandBody(program, registry, def, std::move(type_args), {}, instance, at);
}

class ProgramReader {
 public:
  ProgramReader(Program& program, DiagnosticList& diagnostics)
      : program_(program), diagnostics_(diagnostics), components_(diagnostics) {}

  // After every file is read: the top-level .init's, then a syntax check of
  // the components no instance read (their errors would go unseen).
  void Finish() {
    for (const PendingInit& init : components_.pending) {
      try {
        Instantiate(program_, components_, nullptr, init.name, init.component, init.args,
                    init.location);
      } catch (const SyntaxError& e) {
        diagnostics_.AddError(e.location, e.message, e.help);
      }
    }
    for (auto& [name, def] : components_.components) {
      if (def.instantiated) continue;
      Program unused;
      InstanceScope scope;
      scope.names = ScanBody(def.body);
      scope.names.components.push_back(def.key);
      scope.syntax_only = true;
      Parser parser(def, diagnostics_, components_, scope);
      parser.ParseProgram(unused, [](const std::string&, const SourceLocation&) {});
    }
  }

  void ReadText(std::string_view text, const std::string& file) {
    std::error_code ec;
    std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
    std::string key = ec ? file : canonical.string();
    seen_.insert(key);
    stack_.push_back(key);
    program_.sources[file] = std::string(text);
    Parser parser(program_.sources[file], file, false, diagnostics_, &components_);
    parser.ParseProgram(program_, [&](const std::string& path, const SourceLocation& where) {
      Include(file, path, where);
    });
    stack_.pop_back();
  }

  // Included files are looked up here instead of on disk when set (stored
  // programs of a knowledge base carry their includes).
  void UseIncludeFiles(const std::map<std::string, std::string>* files) { files_ = files; }

  void ReadFile(const std::string& file, const SourceLocation& from) {
    if (files_ != nullptr) {
      auto it = files_->find(file);
      if (it == files_->end()) {
        diagnostics_.AddError(from, "included file '" + file + "' is not stored with the program",
                              "load the program again so that its includes are stored");
        return;
      }
      ReadText(it->second, file);
      return;
    }
    // A directory opens as a stream on Linux and reads as empty: name it
    // instead of silently reading no rules.
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) {
      diagnostics_.AddError(from, "'" + file + "' is a directory, not a rule file",
                            "name a .dl file; .include paths are relative to the including file");
      return;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      diagnostics_.AddError(from, "cannot read rule file '" + file + "'",
                            "check the path; .include paths are relative to the including file");
      return;
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    ReadText(buffer.str(), file);
  }

 private:
  void Include(const std::string& from_file, const std::string& path, const SourceLocation& where) {
    std::filesystem::path target = std::filesystem::path(path);
    if (target.is_relative()) target = std::filesystem::path(from_file).parent_path() / target;
    std::string file = target.lexically_normal().string();
    std::error_code ec;
    std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
    std::string key = ec ? file : canonical.string();
    for (size_t i = 0; i < stack_.size(); ++i) {
      if (stack_[i] == key) {
        std::string chain;
        for (size_t j = i; j < stack_.size(); ++j) chain += stack_[j] + " -> ";
        chain += key;
        diagnostics_.AddError(where, "include cycle: " + chain,
                              "remove one of the .include directives in the cycle");
        return;
      }
    }
    if (seen_.count(key)) return;  // included before: read each file once
    ReadFile(file, where);
  }

  Program& program_;
  DiagnosticList& diagnostics_;
  ComponentRegistry components_;
  const std::map<std::string, std::string>* files_ = nullptr;
  std::set<std::string> seen_;
  std::vector<std::string> stack_;
};

}  // namespace

bool IsBuiltinFunctor(std::string_view name) { return FindBuiltin(name) != nullptr; }

Program ParseProgramFile(const std::string& path, DiagnosticList& diagnostics) {
  Program program;
  ProgramReader reader(program, diagnostics);
  reader.ReadFile(path, SourceLocation{path, 0, 0});
  reader.Finish();
  return program;
}

Program ParseProgramText(std::string_view text, const std::string& file_name,
                         DiagnosticList& diagnostics,
                         const std::map<std::string, std::string>* include_files) {
  Program program;
  ProgramReader reader(program, diagnostics);
  reader.UseIncludeFiles(include_files);
  reader.ReadText(text, file_name);
  reader.Finish();
  return program;
}

std::vector<std::vector<Literal>> ParseQuery(std::string_view text, const std::string& file_name,
                                             DiagnosticList& diagnostics) {
  Parser parser(text, file_name, true, diagnostics);
  return parser.ParseQueryBody();
}

Atom ParseGoal(std::string_view text, const std::string& file_name, DiagnosticList& diagnostics) {
  Parser parser(text, file_name, true, diagnostics);
  return parser.ParseGoalAtom();
}

}  // namespace semloc::rules
